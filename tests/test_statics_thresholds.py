"""The first-asked quantities: onset, flooding, contact loss, adhesive capacity (with adhesion W)."""

import math
import warnings

import numpy as np
import pytest

import elastocap as ec
from elastocap.lab import Q_, PhysicalSystem, preset
from elastocap.lab.system import UnitsWarning


@pytest.mark.parametrize("w", [0.0, 0.01, 1.0])
def test_contact_onset_height_is_where_the_membrane_touches(w):
    for g in (1.0, 10.0, 100.0, 1e4):
        h_on = ec.contact_onset_height(g, adhesion=w)
        assert h_on == ec.statics.onset_curve([g]).hinf.iloc[0]
        # the touching state is non-contacting on one side of h_on (which side depends on the branch)
        nc = [e for d in (1e-9, -1e-9) for e in ec.equilibria(g, h_on * (1 + d), adhesion=w) if not e.contact]
        assert min(abs(e.h_center) for e in nc) < 1e-6
    assert ec.contact_onset_height(0.5) is None  # floods before touching (Gamma < 8/pi^2)


def test_flooding_height_bounds_the_sharp_equilibria():
    for g in (0.1, 5.0, 100.0, 1e4):
        h = ec.flooding_height(g)
        assert ec.flooded(g, h * (1 - 1e-9))
        last = ec.equilibria(g, h * (1 + 1e-12))[-1]
        assert last.r_m == pytest.approx(1.0, abs=1e-6)
    # R_M = 1 without contact: H_inf = H_M = (1 + sqrt(1 + pi^2 Gamma)) / (2 pi) -> 1/pi, the rigid drop
    assert ec.flooding_height(1e-8) == pytest.approx((1 + math.sqrt(1 + math.pi**2 * 1e-8)) / (2 * math.pi), rel=1e-14)


@pytest.mark.parametrize("hinf,w", [(5.0, 0.0), (20.0, 0.0), (2.0, 0.0), (5.0, 0.3), (3.0, 1.0), (60.0, 0.01)])
def test_contact_loss_gamma_is_where_the_large_contact_ends(hinf, w):
    loss = ec.contact_loss_gamma(hinf, adhesion=w)
    g = loss.gamma
    above = [e for e in ec.equilibria(g * (1 + 1e-7), hinf, adhesion=w) if e.stable]
    below = [e for e in ec.equilibria(g * (1 - 1e-7), hinf, adhesion=w) if e.stable]
    assert above[-1].contact
    if loss.kind == "fold":
        upper = ec.fold_of(g, "upper", adhesion=w)
        assert upper.hinf == pytest.approx(hinf, rel=1e-10)
        assert len(below) < len(above) or not below[-1].contact or below[-1].force < 0.5 * above[-1].force
    else:
        assert ec.contact_onset_height(g) == pytest.approx(hinf, rel=1e-10)
        assert not below[-1].contact
    if w == 0.0:  # the detachment module follows the same state from a given start
        from elastocap.detachment import peel_contact_loss

        start = above[-1].gamma * 1.5
        assert peel_contact_loss(start, hinf).gamma == pytest.approx(g, rel=1e-12)


def test_contact_loss_kinds_and_adhesion_delays_peeling():
    assert ec.contact_loss_gamma(2.0).kind == "onset"  # near the cusp the contact shrinks to C = 0
    assert ec.contact_loss_gamma(5.0).kind == "fold"
    g = [ec.contact_loss_gamma(5.0, adhesion=w).gamma for w in (0.0, 0.1, 1.0)]
    assert g[0] > g[1] > g[2]  # adhesion keeps contact at higher tension (lower Gamma)
    with pytest.raises(ValueError, match="no stable contacting equilibrium"):
        ec.contact_loss_gamma(5.0, gamma_start=10.0)


@pytest.mark.parametrize("gamma,w", [(1e-8, 0.0), (5.0, 0.0), (100.0, 0.0), (100.0, 1.0), (0.5, 1.0), (1e4, 0.01)])
def test_adhesive_capacity_is_the_sup_over_stable_states(gamma, w):
    cap = ec.adhesive_capacity(gamma, adhesion=w)
    lo = 0.98 * min(ec.flooding_height(gamma, adhesion=w), cap.hinf)
    hs = np.concatenate([np.geomspace(lo, 50.0 * lo, 400), cap.hinf * (1 + np.geomspace(1e-10, 1e-3, 40))])
    best = max((e.force for h in hs for e in ec.equilibria(gamma, float(h), adhesion=w) if e.stable), default=0)
    assert best <= cap.force * (1 + 1e-12)
    assert best == pytest.approx(cap.force, rel=1e-5)
    if not cap.attained:
        assert cap.where == "flood" and cap.r_m == pytest.approx(1.0, abs=1e-12)
    if gamma == 1e-8:
        assert cap.force == pytest.approx(2 * math.pi**2, rel=1e-7)  # rigid: 2/H^2 up to H = 1/pi


def test_capacity_grows_with_adhesion():
    caps = [ec.adhesive_capacity(100.0, adhesion=w).force for w in (0.0, 0.1, 1.0)]
    assert caps[0] < caps[1] < caps[2]


# ---------------------------------------------------------------- the lab, in SI units
def _system(**kw):
    d = dict(
        surface_tension="32.1 mN/m",
        contact_angle="23.5 deg",
        tension="2 N/m",
        volume="10 uL",
        radius="15 mm",
        gap="0.3 mm",
    )
    d.update(kw)
    return PhysicalSystem(**d)


def test_adhesion_energy_enters_as_w_over_gamma_cos_theta():
    s = _system(adhesion_energy=Q_(29.0, "mJ/m^2"))
    assert s.adhesion == pytest.approx(29e-3 / (32.1e-3 * math.cos(math.radians(23.5))), rel=1e-12)
    assert s.with_(adhesion_energy="0 mJ/m^2").adhesion == 0.0 == _system().adhesion
    assert s.physics.adhesion == s.adhesion
    dim = ec.equilibria(s.gamma, s.hinf, adhesion=s.adhesion)
    si = s.equilibria()
    assert [e.force for e in si] == [s.force_to_si(e.force) for e in dim]
    assert s.report()["system"]["adhesion"] == s.adhesion and "w " in s.describe()
    tab = s.branch_table(n=100)
    assert tab.force.max() > _system().branch_table(n=100).force.max()
    with pytest.raises(ValueError, match="`adhesion_energy` must be an energy per area"):
        _system(adhesion_energy="3 mm")
    with pytest.raises(ValueError, match="`adhesion_energy` must be >= 0"):
        _system(adhesion_energy="-1 mJ/m^2")


def test_si_thresholds_match_the_dimensionless_ones():
    s = _system(adhesion_energy="5 mJ/m^2")
    w = s.adhesion
    assert s.contact_onset_gap() == pytest.approx(s.hinf_to_gap(ec.contact_onset_height(s.gamma)), rel=1e-14)
    assert s.flooding_gap() == pytest.approx(s.hinf_to_gap(ec.flooding_height(s.gamma, adhesion=w)), rel=1e-14)
    g_loss = ec.contact_loss_gamma(s.hinf, adhesion=w).gamma
    assert s.contact_loss_tension() == pytest.approx(s.tension_from_gamma(g_loss), rel=1e-12)
    assert s.contact_loss_tension() > s.tension  # peeling needs a higher tension than the test's 2 N/m
    cap = s.adhesive_capacity()
    assert cap.force == pytest.approx(s.force_to_si(ec.adhesive_capacity(s.gamma, adhesion=w).force), rel=1e-14)
    assert cap.gap == pytest.approx(s.flooding_gap(), rel=1e-9) and not cap.attained


def _warnings_of(**kw):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        _system(**kw)
    return [str(w.message) for w in caught if issubclass(w.category, UnitsWarning)]


def test_bare_numbers_are_si_and_implausible_ones_warn_with_the_fix():
    """volume=7.8 (meant: uL) is read as 7.8 m^3 and warns, showing how to give units."""
    msgs = _warnings_of(volume=7.8)
    assert len(msgs) == 1 and "read as 7.8 m**3" in msgs[0] and "'7.8 uL'" in msgs[0]
    assert _warnings_of(volume=7.8e-9, tension=2.0, gap=3e-4) == []  # plausible SI numbers: silent
    assert _warnings_of(volume=Q_(7.8, "m^3")) == []  # units given: trusted (the validity report judges)
    assert len(_warnings_of(adhesion_energy=29.0)) == 1  # 29 J/m^2: meant mJ/m^2
    assert _system(tension="2").tension == 2.0  # a string holding only a number is a bare number: SI
    with pytest.raises(ValueError, match=r"did you mean '23.5 deg'\?"):
        _system(contact_angle=23.5)
    s = _system(volume=Q_(7.8, "m^3"))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        s.with_(tension="3 N/m")  # the kept SI values are not "bare numbers"
    assert not [w for w in caught if issubclass(w.category, UnitsWarning)]
    assert s.validity(warn=False)["drop_aspect"].verdict == "violated"


def test_presets_are_unaffected():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        p = preset("load-test")
        assert p.adhesion == 0.0 and p.validity(warn=False)["drop_aspect"].verdict == "satisfied"
