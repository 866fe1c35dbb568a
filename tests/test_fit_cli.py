"""Tests of ``elastocap fit`` (exit status, messages, --json, -o) and of the MCMC posterior."""

import json
import math
import sys
from types import SimpleNamespace

import numpy as np
import pytest
from fit_cases import SHORT_HOLD, protocol_file

from elastocap.cli import main
from elastocap.lab import synthetic_record, write_record

#: a 1 s hold: the cheapest run that still constrains the tension
TINY = SHORT_HOLD.replace("hold for 4 s", "hold for 1 s")


@pytest.fixture()
def files(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    protocol_file(tmp_path, TINY)
    write_record(tmp_path / "d.csv", synthetic_record(tmp_path / "p.toml", np.linspace(0, 1, 11), noise=3e-6, seed=0))
    return tmp_path


def _bad(tmp_path, text):
    (tmp_path / "bad.csv").write_bytes(text)
    return "bad.csv"


@pytest.mark.parametrize(
    "argv, msg",
    [
        (["d.csv", "--fit", "nope"], "--fit: unknown field 'nope'; allowed: surface_tension"),
        (["d.csv", "--fit", "tension,tension"], "--fit: field 'tension' is given twice"),
        (["d.csv", "--fit", "tension=5 mm"], "--fit: "),
        (["missing.csv", "--fit", "tension"], "record file 'missing.csv': does not exist"),
        (
            [b"time [s], gap [mm], force [kg]\n0,1,0\n1,1,0\n2,1,0\n", "--fit", "tension"],
            "column 'force' is the adhesive force, which must be a force; its unit 'kg' is not",
        ),
        ([b"time [s], gap [mm], force [blorps]\n0,1,0\n", "--fit", "tension"], "the unit of column 'force'"),
        ([b"time [s], force [mN]\n0,0\n1,0\n2,0\n", "--fit", "tension"], "missing column(s) 'gap'"),
        (
            [b"time [s], gap [mm], force [mN]\n0,0.7,0\n1,0.7,nan\n2,0.7,0\n", "--fit", "tension"],
            "line 3, column 'force': 'nan' is not a finite decimal number",
        ),
        ([b"", "--fit", "tension"], "holds no header"),
        (["d.csv", "--fit", "tension", "--protocol", "none.toml"], "none.toml"),
        (["d.csv", "--fit", "tension", "-o", "p.toml"], "exists and is not a directory"),
        (["d.csv", "--fit", "tension", "--max-evaluations", "0"], "--max-evaluations"),
        (["d.csv", "--fit", "adhesion_energy"], "`adhesion_energy` is not set in the protocol's system"),
    ],
)
def test_bad_input_exits_2_with_one_line_naming_it(files, capsys, argv, msg):
    if isinstance(argv[0], bytes):
        argv = [_bad(files, argv[0]), *argv[1:]]
    if "--protocol" not in argv:
        argv = [*argv, "--protocol", "p.toml"]
    before = sorted(p.name for p in files.iterdir())
    assert main(["fit", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and msg in err and "Traceback" not in err
    assert sorted(p.name for p in files.iterdir()) == before  # nothing written


def test_json_and_report_files(files, capsys):
    assert main(["fit", "d.csv", "--protocol", "p.toml", "--fit", "tension=6N/m", "--json", "-o", "rep"]) == 0
    out = json.loads(capsys.readouterr().out)
    f = out["fields"]["tension"]
    assert f["unit"] == "N/m" and f["start"] == pytest.approx(6.0) and f["identifiable"] is True
    assert f["interval_95"][0] < 4.9 < f["interval_95"][1]
    assert abs(f["estimate"] - 4.9) < 3 * f["std_error"]
    assert out["correlation"] == [[1.0]] and out["converged"] is True
    assert out["residual"]["samples"] == 11 and out["residual"]["dof"] == 10
    assert sorted(p.name for p in (files / "rep").iterdir()) == ["fit.csv", "fit.json", "fit.png"]
    assert json.loads((files / "rep" / "fit.json").read_text())["fields"]["tension"]["estimate"] == f["estimate"]
    assert (files / "rep" / "fit.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = (files / "rep" / "fit.csv").read_text().splitlines()
    assert rows[0].startswith("time [s], gap [mm], force [mN], model_force [mN]") and len(rows) == 12


def test_exit_1_when_the_optimiser_stops_at_the_limit(files, capsys):
    assert main(["fit", "d.csv", "--protocol", "p.toml", "--fit", "tension=8N/m", "--max-evaluations", "1"]) == 1
    out = capsys.readouterr().out
    assert "warning: the fit did not converge" in out and "status: not converged" in out


def test_mcmc_without_emcee_is_bad_input(files, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "emcee", None)  # import emcee -> ImportError
    assert main(["fit", "d.csv", "--protocol", "p.toml", "--fit", "tension", "--mcmc", "5"]) == 2
    assert "--mcmc needs emcee: pip install 'elastocap[fit]'" in capsys.readouterr().err
    from elastocap.lab.posterior import sample_posterior

    with pytest.raises(ValueError, match="needs emcee"):
        sample_posterior(None, None, steps=5)


def test_mcmc_end_to_end_writes_posterior_and_corner(files, capsys):
    pytest.importorskip("emcee")
    argv = [
        "fit",
        "d.csv",
        "--protocol",
        "p.toml",
        "--fit",
        "tension",
        "--mcmc",
        "8",
        "--walkers",
        "4",
        "--seed",
        "1",
        "--json",
        "-o",
        "rep",
    ]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    post = out["posterior"]
    assert post["walkers"] == 4 and post["steps"] == 8 and post["samples"] == 4 * 6
    lo, hi = post["fields"]["tension"]["interval_95"]
    assert 4.0 < lo <= hi < 6.0
    names = sorted(p.name for p in (files / "rep").iterdir())
    assert names == ["corner.png", "fit.csv", "fit.json", "fit.png", "posterior.csv"]
    assert (files / "rep" / "posterior.csv").read_text().startswith("tension [N/m]\n")


class _LinearModel:
    """A forward model linear in z: force = b z at n times (the posterior is known in closed form)."""

    def __init__(self, b, data):
        self.b, self.record = b, SimpleNamespace(force=data)

    def predict(self, z):
        return SimpleNamespace(force=self.b * z[0])


@pytest.mark.parametrize("sigma_given", [True, False])
def test_posterior_of_a_linear_model_matches_the_closed_form(sigma_given):
    """Flat prior on z: Gaussian with sd s/|b| (sigma known); Student t with n - 1 degrees of freedom
    and scale s_hat/|b| (unknown noise, Jeffreys' prior), module docstring of posterior."""
    pytest.importorskip("emcee")
    from elastocap.lab.fit_model import FitParameter
    from elastocap.lab.posterior import sample_posterior

    rng = np.random.default_rng(0)
    n, s = 12, 0.5
    b = np.linspace(0.5, 2.0, n)
    data = b * 0.3 + s * rng.standard_normal(n)
    z_hat = float(b @ data / (b @ b))
    if sigma_given:
        sd = s / math.sqrt(b @ b)
    else:
        s_hat = math.sqrt(float(np.sum((data - b * z_hat) ** 2)) / (n - 1))
        dof = n - 1
        sd = s_hat / math.sqrt(b @ b) * math.sqrt(dof / (dof - 2))
    result = SimpleNamespace(
        names=("tension",),
        covariance_z=np.array([[sd**2]]),
        z=np.array([z_hat]),
        sigma_given=sigma_given,
        parameters=(FitParameter("tension", 1.0),),
    )
    objective = SimpleNamespace(
        model=_LinearModel(b, data),
        scale=np.full(n, s if sigma_given else 1.0),
        lower=np.array([-50.0]),
        upper=np.array([50.0]),
        jobs=1,
    )
    post = sample_posterior(result, objective, steps=1500, walkers=8, seed=2)
    z = np.log(post.samples[:, 0])  # samples are in SI: tension = 1 * exp(z)
    assert z.mean() == pytest.approx(z_hat, abs=0.1 * sd)
    assert z.std() == pytest.approx(sd, rel=0.12)
    assert 0.2 < post.acceptance < 0.9


def test_wetting_tension_pair_is_flagged_with_finite_intervals(files, capsys):
    """The model sees surface tension and contact angle only through gamma cos(theta) (eq:DimlessVars):
    the Jacobian's two columns are parallel, the pair is flagged, and the intervals reach the bounds
    (found by the fuzz test: an angle's infinite interval once overflowed)."""
    argv = [
        "fit",
        "d.csv",
        "--protocol",
        "p.toml",
        "--fit",
        "surface_tension,contact_angle",
        "--max-evaluations",
        "1",
        "--json",
    ]
    assert main(argv) == 1  # not converged at one evaluation, but a complete report
    out = json.loads(capsys.readouterr().out)
    assert abs(out["correlation"][0][1]) > 0.999
    assert any("not separately identifiable" in f for f in out["flags"])
    lo, hi = out["fields"]["contact_angle"]["interval_95"]
    assert 0.0 < lo < hi < math.pi / 2
    assert out["fields"]["surface_tension"]["identifiable"] is False
