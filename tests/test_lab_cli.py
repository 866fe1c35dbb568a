"""Tests of ``elastocap lab`` and the TOML protocol files."""

from __future__ import annotations

import json

import numpy as np
import pytest

from elastocap.cli import main
from elastocap.lab import PRESETS
from elastocap.lab.files import read_protocol


def test_lab_preset_json_matches_library(capsys):
    assert main(["lab", "--preset", "load-test", "--json", "--no-dynamics", "--no-detach"]) == 0
    out = json.loads(capsys.readouterr().out)
    s = PRESETS["load-test"].system
    assert out["system"]["gamma"] == pytest.approx(s.gamma)
    (eq,) = out["equilibria"]
    assert eq["contact"] and eq["force_N"] > 2.7e-3 * 9.80665
    assert out["validity"]["aspect_ratio"]["verdict"] == "satisfied"


def test_lab_preset_table_and_overrides(capsys):
    assert main(["lab", "--preset", "experiment-1", "--gap", "2 mm", "--no-dynamics"]) == 0
    out = capsys.readouterr().out
    assert "Gamma = 1124.8   (paper: 1100)" in out
    assert "H_inf = 57.692" in out  # 2 mm * L^2 / V
    table = out.split("equilibria at h_inf = 2 mm")[1].split("will it hold")[0]
    assert table.count("non-contact") == 1 and "contact " not in table.replace("non-contact", "")


@pytest.mark.parametrize(
    "argv, msg",
    [
        (["lab"], "give --preset"),
        (["lab", "--preset", "nope"], "unknown preset"),
        (["lab", "--preset", "experiment-1", "--tension", "3 mm"], "--tension: --tension must be a tension"),
        (["lab", "run", "/nonexistent/x.toml"], "does not exist"),
    ],
)
def test_lab_usage_errors(argv, msg, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert msg in err and len(err.strip().splitlines()) == 1


def test_lab_list(capsys):
    assert main(["lab", "--list"]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in PRESETS)


def _write(tmp_path, text):
    p = tmp_path / "p.toml"
    p.write_text(text)
    return p


def test_read_protocol_file(tmp_path):
    p = _write(
        tmp_path, 'steps = ["hold for 1 s"]\n[system]\npreset = "experiment-2"\ngap = "800 um"\n[run]\nsamples = 3\n'
    )
    proto, opts = read_protocol(p)
    assert proto.system.gap == pytest.approx(8e-4)
    assert proto.system.tension == PRESETS["experiment-2"].system.tension
    assert [s.text for s in proto.steps] == ["hold for 1 s"] and opts == {"samples": 3}


@pytest.mark.parametrize(
    "text, msg",
    [
        ("steps = [\"hold for 1 s\"]\n[system]\npreset = 'load-test'\ncolour = 'red'\n", "colour"),
        ("steps = [\"dance\"]\n[system]\npreset = 'load-test'\n", "cannot parse protocol step"),
        ("[system]\ntension = '2 N/m'\n", "missing"),
        ("steps = 3\n[system]\npreset = 'load-test'\n", "list of strings"),
        ("steps = [\n", "not valid TOML"),
        ("[run]\nfoo = 1\n[system]\npreset = 'experiment-1'\n", "foo"),
    ],
)
def test_read_protocol_errors(tmp_path, text, msg):
    with pytest.raises(ValueError, match=msg):
        read_protocol(_write(tmp_path, text))


def test_lab_run_writes_netcdf_with_units(tmp_path, capsys):
    if not hasattr(pytest.importorskip("elastocap.dynamics"), "simulate"):
        pytest.skip("elastocap.dynamics.simulate missing")
    import xarray as xr

    p = _write(
        tmp_path,
        'steps = ["hold for 20 s", "ramp tension to 7.1 N/m over 10 s"]\n'
        '[system]\npreset = "tension-change"\n[run]\nsamples = 4\ncells = 80\n',
    )
    out = tmp_path / "r.nc"
    assert main(["lab", "run", str(p), "-o", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["status"] == "completed" and len(summary["steps"]) == 2
    with xr.open_dataset(out) as ds:
        assert ds["force"].attrs["units"] == "N" and ds["gap"].attrs["units"] == "m"
        np.testing.assert_allclose(ds["time"].values[-1], 30.0)
        np.testing.assert_allclose(ds["tension"].values[-1], 7.1)
        assert list(np.unique(ds["step"].values)) == [0, 1]


def test_lab_run_load_step_runs_under_force_control(tmp_path, capsys):
    """A load step runs (force control): the load-test sheet at T = 22 N/m drops 2.7 g after
    a 0.5 s wait, and the record shows the gap as an output."""
    import xarray as xr

    p = _write(
        tmp_path,
        'steps = ["hold for 0.5 s", "lift a 2.7 g load until detached or 1 hour"]'
        '\n[system]\npreset = "load-test"\ntension = "22.02 N/m"\n'
        "[run]\nsamples = 4\ncells = 80\n",
    )
    out = tmp_path / "x.nc"
    assert main(["lab", "run", str(p), "-o", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["status"] == "detached" and len(summary["steps"]) == 2
    assert summary["steps"][1]["force_mN"] == pytest.approx(2.7 * 9.80665, rel=1e-9)
    with xr.open_dataset(out) as ds:
        assert ds["gap"].values[-1] == pytest.approx(0.15 * 15e-3, rel=1e-6)
