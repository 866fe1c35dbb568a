"""Tests of elastocap.lab units, PhysicalSystem and presets."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pint
import pytest
from closed_form_branches import branch_curve, equilibria_closed_form
from hypothesis import given, settings
from hypothesis import strategies as st

from elastocap.lab import PRESETS, PhysicalSystem, preset, ureg
from elastocap.lab.presets import STANDARD_GRAVITY
from elastocap.lab.system import ValidityWarning
from elastocap.lab.units import to_si

Q = ureg.Quantity


def base(**kw):
    d = dict(
        surface_tension="32.1 mN/m",
        contact_angle="23.5 deg",
        tension="4.9 N/m",
        volume="7.8 uL",
        radius="15 mm",
        gap="0.75 mm",
        viscosity="0.15 Pa s",
        youngs_modulus="200 kPa",
        thickness="100 um",
    )
    d.update(kw)
    return PhysicalSystem(**d)


# ------------------------------------------------------------------ units
def test_to_si_accepts_quantities_strings_and_floats():
    assert to_si("t", "4.9 N/m", "tension") == pytest.approx(4.9)
    assert to_si("t", Q(4900, "mN/m"), "tension") == pytest.approx(4.9)
    assert to_si("t", 4.9, "tension") == 4.9
    assert to_si("a", "90 deg", "angle") == pytest.approx(math.pi / 2)
    other = pint.UnitRegistry()  # quantities from a foreign registry are accepted too
    assert to_si("v", other.Quantity(7.8, "uL"), "volume") == pytest.approx(7.8e-9)


@pytest.mark.parametrize(
    "value, match",
    [
        ("3 mm", r"`tension` must be a tension \[force/length\], got 3 mm"),
        ("bogus units", "`tension` must be a tension"),
        (True, "`tension`"),
        (None, "`tension`"),
    ],
)
def test_to_si_rejects_wrong_dimension(value, match):
    with pytest.raises(ValueError, match=match):
        to_si("tension", value, "tension")


def test_constructor_errors_name_the_parameter():
    with pytest.raises(ValueError, match="`volume` must be a volume"):
        base(volume="7.8 mm")
    with pytest.raises(ValueError, match="`tension` must be positive"):
        base(tension="-1 N/m")
    with pytest.raises(ValueError, match="`contact_angle`"):
        base(contact_angle="95 deg")
    with pytest.raises(ValueError, match="`viscosity` is not set"):
        _ = base(viscosity=None).time_scale
    with pytest.raises(ValueError, match="unknown parameter"):
        base().with_(colour="red")


# ------------------------------------------------------------- groups, scales
def test_groups_are_dimensionless_and_scales_have_units():
    """Recompute eq:DimlessVars and the scales with pint quantities, independently."""
    gs, th, T, V, L = Q(32.1, "mN/m"), Q(23.5, "deg"), Q(4.9, "N/m"), Q(7.8, "uL"), Q(15, "mm")
    mu, h = Q(0.15, "Pa*s"), Q(0.75, "mm")
    s = base()
    gamma = (gs * L**6 * np.cos(th) / (T * V**2)).to("dimensionless").magnitude
    assert s.gamma == pytest.approx(gamma, rel=1e-12)
    assert s.hinf == pytest.approx((L**2 * h / V).to("").magnitude, rel=1e-12)
    tstar = (12 * mu * L**4 / (gs * V * np.cos(th))).to("s").magnitude
    assert s.time_scale == pytest.approx(tstar, rel=1e-12)
    assert s.force_scale == pytest.approx((gs * np.cos(th) * L**4 / V).to("N").magnitude)
    assert s.pressure_scale * s.radius**2 == pytest.approx(s.force_scale)


def test_rigid_force_in_si_matches_eq_FTinfty():
    """F_rigid = 2/H_inf^2 (eq:RigidForce) converted to SI is 2 gamma cos(theta) V / h^2."""
    s = base()
    f = s.force_to_si(2.0 / s.hinf**2)
    assert f == pytest.approx(2 * s.wetting_tension * s.volume / s.gap**2, rel=1e-12)


def test_stiff_membrane_equilibrium_force_approaches_rigid():
    """T -> infinity: the non-contacting equilibrium force tends to eq:FTinfty (in newtons)."""
    s = base(tension="1e6 N/m", gap="2 mm")
    (eq,) = s.equilibria()
    rigid = 2 * s.wetting_tension * s.volume / s.gap**2
    assert not eq.contact
    assert eq.force == pytest.approx(rigid, rel=0.05)


positive = st.floats(1e-3, 1e3, allow_nan=False, allow_infinity=False)


@settings(max_examples=40, deadline=None)
@given(gs=positive, th=st.floats(0, 1.5), T=positive, V=positive, L=positive, mu=positive, x=st.floats(1e-3, 1e3))
def test_round_trip_si_dimensionless_si(gs, th, T, V, L, mu, x):
    s = PhysicalSystem(
        Q(gs, "mN/m"), Q(th, "rad"), Q(T, "N/m"), Q(V, "uL"), Q(L, "mm"), gap=Q(L * 1e-2, "mm"), viscosity=Q(mu, "Pa*s")
    )
    rebuilt = s.with_(tension=Q(s.tension_from_gamma(s.gamma), "N/m"), gap=Q(s.hinf_to_gap(s.hinf), "m"))
    assert rebuilt.tension == pytest.approx(s.tension, rel=1e-12)
    assert rebuilt.gap == pytest.approx(s.gap, rel=1e-12)
    for to, frm in [
        (s.force_to_si, s.force_from_si),
        (s.time_to_si, s.time_from_si),
        (s.radius_to_si, s.radius_from_si),
        (s.pressure_to_si, s.pressure_from_si),
        (s.hinf_to_gap, s.gap_to_hinf),
        (s.height_to_si, s.height_from_si),
    ]:
        assert frm(to(x)) == pytest.approx(x, rel=1e-12)
    np.testing.assert_allclose(s.force_from_si(s.force_to_si(np.array([x, 2 * x]))), [x, 2 * x])


def test_conversions_accept_quantities():
    s = base()
    assert s.gap_to_hinf("0.75 mm") == pytest.approx(s.hinf)
    assert s.time_from_si(Q(1, "hour")) == pytest.approx(3600 / s.time_scale)
    with pytest.raises(ValueError, match="`force` must be a force"):
        s.force_from_si("3 mm")


# ------------------------------------------------------------------ presets
@pytest.mark.parametrize("name", ["experiment-1", "experiment-2", "experiment-3"])
def test_presets_reproduce_paper_gamma(name):
    p = PRESETS[name]
    assert p.system.gamma == pytest.approx(p.paper_gamma, rel=0.03)


def test_preset_time_scale_is_about_400_s():
    assert 350 < preset("experiment-1").time_scale < 450


def test_unknown_preset_lists_names():
    with pytest.raises(ValueError, match="allowed: experiment-1"):
        preset("nope")


def test_load_test_contacting_equilibrium_holds_the_load():
    """sec:AdhesionTest: at h_inf = 0.3 mm a contacting equilibrium holds more than 2.7 g."""
    p = PRESETS["load-test"]
    s = p.system
    assert s.wetting_tension == pytest.approx(0.029)
    weight = p.extras["load_mass"] * STANDARD_GRAVITY
    eqs = [e for e in s.equilibria() if e.contact and e.stable]
    assert eqs, "expected a stable contacting equilibrium"
    assert max(e.force for e in eqs) > weight
    # the contact radius lies inside the meniscus, which lies inside the clamp
    assert all(0 < e.c < e.r_m < s.radius for e in eqs)


def test_paper_experiments_are_valid():
    """Section 'Experiments': the experiments satisfy h/L<<1, gamma/T<<1, stretching; the bending
    length of the PVS sheet is below 0.1 L."""
    for name, p in PRESETS.items():
        with warnings.catch_warnings():
            warnings.simplefilter("error", ValidityWarning)
            rep = p.system.validity()
        assert rep.ok, name
        for key in ("aspect_ratio", "surface_tension", "stretching", "bending"):
            assert rep[key].verdict == "satisfied", (name, key)
        # T/(E tau) is 0.1-0.26: the paper does not check it; we report it marginal
        assert rep["hookean"].verdict in ("satisfied", "marginal")


def test_validity_warns_when_violated_and_reports_unknown():
    s = base(tension="0.05 N/m")  # gamma_s/T = 0.64, E tau (h/L)^2 / T = 1
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rep = s.validity()
    texts = [str(w.message) for w in caught if issubclass(w.category, ValidityWarning)]
    assert len(texts) == 2 and any("gamma_s/T" in t for t in texts)
    assert rep["surface_tension"].verdict == "violated"
    assert not rep.ok
    rep = base(youngs_modulus=None, thickness=None, gap=None).validity()
    assert rep["bending"].verdict == "unknown" and rep["aspect_ratio"].ratio is None
    assert rep.sheet_line() is None


# --------------------------------------------------- closed-form branches
def test_closed_form_folds_match_known_values():
    """Gamma = 100: three equilibria for 6.7086 < H_inf < 8.3427 (PREAMBLE numbers)."""
    tab = branch_curve(100.0)
    h = tab["hinf"]
    d = np.diff(h)
    folds = h[1:-1][np.sign(d[:-1]) != np.sign(d[1:])]
    np.testing.assert_allclose(folds, [6.7086, 8.3427], atol=2e-4)
    assert len(equilibria_closed_form(100.0, 7.5)) == 3
    assert [e["stable"] for e in equilibria_closed_form(100.0, 7.5)] == [True, False, True]
    assert len(equilibria_closed_form(100.0, 9.0)) == 1


def test_lab_equilibria_agree_with_closed_forms():
    s = preset("experiment-1")
    ref = equilibria_closed_form(s.gamma, s.hinf)
    got = s.equilibria()
    assert len(got) == len(ref) == 3
    for e, r in zip(got, ref):
        assert e.force == pytest.approx(s.force_to_si(r["force"]), rel=1e-3)
        assert e.r_m == pytest.approx(s.radius_to_si(r["r_m"]), rel=1e-3)
        assert e.contact == r["contact"]


def test_docstring_examples_run():
    import doctest

    import elastocap.lab.protocol
    import elastocap.lab.units

    for mod in (elastocap.lab.units, elastocap.lab.protocol):
        result = doctest.testmod(mod)
        assert result.attempted > 0 and result.failed == 0, mod.__name__


# ----------------------------------------------------------------- thin film of the dynamics
def test_film_thickness_is_eps_in_units_of_the_vertical_scale():
    from elastocap.contact import DEFAULT_FILM
    from elastocap.lab import preset

    s = preset("experiment-1")
    assert s.film == DEFAULT_FILM  # not given: the default film
    assert s.film_thickness_used == pytest.approx(DEFAULT_FILM * 7.8e-9 / 0.015**2, rel=1e-12)
    t = s.with_(film_thickness="35 nm")
    assert t.film == pytest.approx(35e-9 * 0.015**2 / 7.8e-9, rel=1e-12)  # eps = h_f L^2 / V
    assert t.physics.film == t.film and t.physics.contact.film == t.film
    assert t.with_(film_thickness=0).film == 0.0  # the paper's sharp model
    assert t.gamma == s.gamma and t.hinf == s.hinf  # the statics do not see the film


def test_film_thickness_bad_values():
    import warnings

    from elastocap.lab import preset
    from elastocap.lab.system import UnitsWarning

    s = preset("experiment-1")
    with pytest.raises(ValueError, match="`film_thickness` must be >= 0"):
        s.with_(film_thickness="-3 nm")
    with pytest.raises(ValueError, match="`film_thickness` must be a length"):
        s.with_(film_thickness="3 s")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(UnitsWarning, match="'35 nm'"):
            s.with_(film_thickness=35)  # 35 m, surely meant as nm


def test_protocol_runs_carry_the_system_film_and_adhesion():
    from elastocap.lab import Protocol, preset

    s = preset("experiment-1").with_(film_thickness="20 nm", adhesion_energy="0.3 mJ/m^2")
    res = Protocol(["hold for 1 s", "retract at 5 um/s for 2 s"], s).run(initial="noncontact", mesh=60)
    assert res.status == "completed"
    for seg in res.segments:
        assert seg.params["film"] == pytest.approx(s.film, rel=1e-12)
        assert seg.params["adhesion"] == pytest.approx(s.adhesion, rel=1e-12)
    with pytest.raises(ValueError, match="film_thickness"):
        Protocol(["hold for 1 s"], s.with_(film_thickness=0))
