"""The ``elastocap simulate`` command."""

import json

import numpy as np

from elastocap.cli import main
from elastocap.dynamics import load


def test_simulate_json_and_netcdf(tmp_path, capsys):
    out = tmp_path / "run.nc"
    rc = main(["simulate", "--gamma", "1", "--hinf", "5", "--t-end", "1e-2", "--cells", "60", "-o", str(out), "--json"])
    assert rc == 0
    info = json.loads(capsys.readouterr().out)
    assert info["status"] == "completed" and info["cells"] == 60
    eq = info["equilibrium"]
    assert eq["contact"] is False and abs(eq["force_rel_diff"]) < 1e-4
    for key in ("force", "r_m", "h_m", "h_min", "volume_error", "wall_time", "steps"):
        assert key in info
    res = load(out)
    assert np.isclose(res.force[-1], info["force"], rtol=1e-15)


def test_simulate_table(capsys):
    assert main(["simulate", "--gamma", "1", "--hinf", "5", "--t-end", "1e-3", "--cells", "40"]) == 0
    text = capsys.readouterr().out
    assert "completed" in text and "force F" in text and "static F (non-contacting)" in text


def test_simulate_bad_input(capsys):
    assert main(["simulate", "--gamma", "1", "--hinf", "0.2", "--t-end", "1"]) == 2
    assert "floods" in capsys.readouterr().err
    assert main(["simulate", "--gamma", "-1", "--hinf", "5", "--t-end", "1"]) == 2
    assert main(["simulate", "--gamma", "1", "--hinf", "5", "--t-end", "0"]) == 2
    assert main(["simulate", "--gamma", "1", "--hinf", "5", "--t-end", "1", "--cells", "2"]) == 2
    err = capsys.readouterr().err
    assert err.count("elastocap: error:") == 3 and "--cells" in err


def test_simulate_progress_bar_on_a_terminal(monkeypatch, capsys):
    import sys

    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    assert main(["simulate", "--gamma", "1", "--hinf", "5", "--t-end", "1e-3", "--cells", "40", "--json"]) == 0
    out = capsys.readouterr()
    assert json.loads(out.out)["status"] == "completed"  # stdout stays pure JSON
