"""Uncertainty propagation (elastocap.lab.uncertainty): linearised against sampling, an exact identity
of the finite differences, the bands of figure 6 against the point propagation, and its display by
`elastocap lab`.

The paper's oil on PVS (section 'Experiments'): gamma_s = 32.1 +- 0.2 mN/m, theta = 23.5 +- 2.5 deg,
at experiment 1's tension, volume and a gap inside the bistable window (three equilibria).
"""

import json
import math

import numpy as np
import pytest

from elastocap.cli import main
from elastocap.lab.materials import build_system
from elastocap.lab.uncertainty import branch_bands, linearised, propagate, sampled, system_outputs

FIELDS = dict(liquid="mineral-oil", sheet="pvs", radius="15 mm", tension="4.9 N/m", volume="7.8 uL", gap="0.75 mm")


@pytest.fixture(scope="module")
def system():
    return build_system(**FIELDS)


@pytest.fixture(scope="module")
def linear(system):
    return propagate(system)


def test_the_paper_uncertainties_reach_the_system(system):
    sig = system.sigmas
    assert sig["surface_tension"] == pytest.approx(0.2e-3, rel=1e-12)
    assert sig["contact_angle"] == pytest.approx(math.radians(2.5), rel=1e-12)


def test_linearised_agrees_with_sampling(system, linear):
    """400 seeded draws: the sample standard deviation has a relative standard error of
    1/sqrt(2 n) = 3.5 %, so 12 % is a 3.4-sigma band; the mean moves by less than a quarter sigma
    (its standard error is sigma/20, the curvature adds less over +- 2.5 deg)."""
    kinds = [(e.contact, e.stable) for e in system.equilibria()]
    assert kinds == [(False, True), (False, False), (True, True)]  # bistable: the three force outputs
    mean, std = sampled(system, lambda s: system_outputs(s, kinds=kinds), n=400, seed=0)
    assert set(linear.values) == set(mean) and len(mean) >= 8
    for name, value in linear.values.items():
        sigma = linear.sigmas[name]
        assert sigma > 0.0 and math.isfinite(sigma), name
        assert std[name] == pytest.approx(sigma, rel=0.12), name
        assert abs(mean[name] - value) < 0.25 * sigma, name


def test_the_finite_differences_obey_the_wetting_tension_identity(system, linear):
    """The model depends on gamma_s and theta only through gamma_s cos(theta) (eq:NonDim), so for
    every output dy/dtheta = -gamma_s tan(theta) dy/dgamma_s: the two contributions are in the ratio
    sigma_gamma cos(theta) / (gamma_s sin(theta) sigma_theta), exactly up to the differences' O(STEP^2)."""
    g, th = system.surface_tension, system.contact_angle
    sg, st = system.sigmas["surface_tension"], system.sigmas["contact_angle"]
    expected = sg * math.cos(th) / (g * math.sin(th) * st)
    for name, parts in linear.parts.items():
        assert parts["surface_tension"] / parts["contact_angle"] == pytest.approx(expected, rel=1e-5), name


def test_an_output_linear_in_a_field_has_the_exact_sigma(system):
    """The force scale gamma_s cos(theta) L^4 / V is linear in gamma_s: sigma = scale * sigma_gamma / gamma_s."""
    s = system.with_(contact_angle="23.5 deg")  # gamma_s keeps its uncertainty, theta none
    prop = linearised(s, lambda x: {"scale": x.force_scale})
    assert prop.sigmas["scale"] == pytest.approx(s.force_scale * 0.2 / 32.1, rel=1e-10)


def test_no_uncertainty_no_spread(system):
    nominal = system.nominal()
    assert nominal.sigmas == {}
    prop = propagate(nominal)
    assert all(v == 0.0 for v in prop.sigmas.values())


def test_the_bands_of_figure_6_are_the_point_propagation(system):
    df = branch_bands(system, n=40)
    assert {"sigma_force", "sigma_r_m"} <= set(df.columns)
    row = df[(df.contact & df.stable) & np.isfinite(df.sigma_force)].iloc[len(df) // 8]
    at = system.with_(gap=float(row.gap), uncertainties=system.sigmas)
    kinds = [(e.contact, e.stable) for e in at.equilibria()]
    k = next(i for i, (c, st) in enumerate(kinds, 1) if c and st)
    prop = propagate(at)
    assert prop.values[f"force[{k}]"] == pytest.approx(row.force, rel=1e-9)
    assert prop.sigmas[f"force[{k}]"] == pytest.approx(row.sigma_force, rel=1e-4)
    # next to a fold a branch does not exist within the uncertainty: NaN, never a number
    assert df.sigma_force.isna().any() and np.isnan(df.sigma_force.iloc[-1])


def test_lab_shows_the_propagated_sigmas(system, linear, tmp_path, capsys):
    opts = [
        "--liquid",
        "mineral-oil",
        "--sheet",
        "pvs",
        "--radius",
        "15mm",
        "--tension",
        "4.9N/m",
        "--volume",
        "7.8uL",
        "--gap",
        "0.75mm",
        "--no-dynamics",
        "--no-detach",
    ]
    assert main(["lab", *opts, "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    for name, entry in rep["uncertainty"].items():
        assert entry["sigma"] == pytest.approx(linear.sigmas[name], rel=1e-9), name
    fig = tmp_path / "fig6-bands.png"
    assert main(["lab", *opts, "--uncertainty-figure", str(fig)]) == 0
    out = capsys.readouterr().out
    assert f"{linear.values['force[3]'] * 1e3:.4g} +- {linear.sigmas['force[3]'] * 1e3:.2g} mN" in out
    assert f"lower fold at {linear.values['gap_lower_fold'] * 1e3:.4g} +- " in out
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_lab_refuses_an_unwritable_uncertainty_figure_before_computing(tmp_path, capsys):
    bad = tmp_path / "missing-dir" / "fig.png"
    assert main(["lab", "--preset", "experiment-1", "--no-dynamics", "--uncertainty-figure", str(bad)]) == 2
    assert "--uncertainty-figure" in capsys.readouterr().err
