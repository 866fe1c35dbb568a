"""Every returned equilibrium solves the paper's equations; identities between force and energy."""

import math

import numpy as np
import pytest

import elastocap as ec
from elastocap.statics import branches as br

POINTS = [
    (100.0, 8.0),
    (100.0, 5.0),
    (100.0, 7.0),
    (1.0, 5.0),
    (10.0, 2.71),
    (0.5, 1.0),
    (1e4, 50.0),
    (1e5, 100.0),
    (30.0, 4.5),
    (1e3, 20.0),
    (0.02, 0.4),
    (8.5, 2.46),
]


def rm_trans(r, hinf, gamma):
    """Left-hand side of eq:RmTrans."""
    x = math.pi * hinf * r * r - 1.0
    l = 1.0 - 4.0 * math.log(r)
    return x * x + l * x - math.pi**2 / 4.0 * gamma * l * l * r**6


def contact_residuals(e):
    g, r, h, c = e.gamma, e.r_m, e.h_m, e.c
    lc = math.log(c / r)
    return (
        h - g / (2 * h) * (r * r - c * c + 2 * c * c * lc),  # eq:ContactCondition
        e.hinf - (h - g / h * (r * r - c * c) * math.log(r)),  # eq:ContactGrad
        1.0 - math.pi * g / h * (0.25 * (r**4 - c**4) + c * c * r * r * lc),  # eq:ContactVol
    )


def all_points():
    for g, h in POINTS:
        for e in ec.equilibria(g, h):
            yield e


@pytest.mark.parametrize("gamma,hinf", POINTS)
def test_governing_equations_hold(gamma, hinf):
    eqs = ec.equilibria(gamma, hinf)
    assert eqs, "these points are not flooded"
    for e in eqs:
        assert 0.0 < e.r_m < 1.0
        if e.contact:
            scale = max(1.0, e.hinf)
            assert max(abs(x) for x in contact_residuals(e)) < 1e-10 * scale
        else:
            # eq:RmTrans is a polynomial of size ~ (pi H_inf R_M^2)^2; compare relative to its terms
            x = math.pi * hinf * e.r_m**2
            assert abs(rm_trans(e.r_m, hinf, gamma)) < 1e-10 * max(1.0, x * x)
            assert e.c == 0.0


def test_profiles_volume_continuity_positivity():
    r_fine = np.linspace(0.0, 1.0, 20001)
    for e in all_points():
        # volume eq:VolND by high-order quadrature on the wet region, split at C and R_M
        from scipy.integrate import quad

        lo = e.c
        vol = 2 * math.pi * quad(lambda r: r * e.profile(r), lo, e.r_m, epsabs=1e-14, epsrel=1e-13, limit=200)[0]
        assert vol == pytest.approx(1.0, abs=1e-10)
        assert e.profile(e.r_m) == pytest.approx(e.h_m, rel=1e-12)
        assert e.profile(1.0) == pytest.approx(e.hinf, rel=1e-12)
        eps = 1e-7
        # continuity of H and of the slope at the meniscus (one-sided differences)
        left = (e.profile(e.r_m) - e.profile(e.r_m - eps)) / eps
        right = (e.profile(e.r_m + eps) - e.profile(e.r_m)) / eps
        assert left == pytest.approx(right, rel=1e-4, abs=1e-6)
        if e.contact:
            assert e.profile(e.c) == pytest.approx(0.0, abs=1e-13)
            assert abs((e.profile(e.c + eps) - e.profile(e.c)) / eps) < 1e-4 * max(1.0, e.gamma / e.h_m)
            assert np.all(e.profile(r_fine[r_fine <= e.c]) == 0.0)
        else:
            assert e.slope(0.0) == 0.0
        assert np.all(e.profile(r_fine) >= -1e-14)


def test_two_force_formulas_agree():
    for e in all_points():
        f1 = 2 * math.pi * (e.r_m**2 - e.c**2) / e.h_m
        f2 = 2 * math.pi / e.gamma * (e.h_m - e.hinf) / math.log(e.r_m)
        assert e.force == pytest.approx(f1, rel=1e-14)
        assert f1 == pytest.approx(f2, rel=1e-9)


def test_energy_matches_quadrature_of_eq_QSEnergy():
    from scipy.integrate import quad

    for e in all_points():
        pts = [p for p in (e.c, e.r_m) if p > 0]
        integral = quad(lambda r: r * e.slope(r) ** 2, 0.0, 1.0, points=pts, epsabs=1e-13, epsrel=1e-12, limit=400)[0]
        u = math.pi * integral / e.gamma - 2 * math.pi * e.r_m**2
        assert e.energy == pytest.approx(u, rel=1e-8, abs=1e-10)


@pytest.mark.parametrize("gamma,hinf", [(100.0, 8.0), (100.0, 5.0), (1.0, 5.0), (1e3, 20.0), (30.0, 4.5), (10.0, 2.71)])
def test_virtual_work_dU_dHinf_equals_force(gamma, hinf):
    """dU/dH_inf at fixed Gamma equals F on every branch, stable or not (central differences)."""
    h = 1e-5 * hinf
    here = ec.equilibria(gamma, hinf)
    up = ec.equilibria(gamma, hinf + h)
    down = ec.equilibria(gamma, hinf - h)
    assert len(here) == len(up) == len(down)
    kinds = set()
    for e, eu, ed in zip(here, up, down):
        assert (e.contact, e.stable) == (eu.contact, eu.stable) == (ed.contact, ed.stable)
        du = (eu.energy - ed.energy) / (2 * h)
        assert du == pytest.approx(e.force, rel=1e-6)
        kinds.add((e.contact, e.stable))
    if (gamma, hinf) == (100.0, 8.0):
        assert kinds == {(False, True), (False, False), (True, True)}


def test_virtual_work_on_unstable_contacting_branch():
    # between contact onset (8.25597) and the upper fold (8.34271) the unstable middle state is in contact
    gamma, hinf, h = 100.0, 8.3, 1e-5
    mid = ec.equilibria(gamma, hinf)[1]
    assert mid.contact and not mid.stable
    du = (ec.equilibria(gamma, hinf + h)[1].energy - ec.equilibria(gamma, hinf - h)[1].energy) / (2 * h)
    assert du == pytest.approx(mid.force, rel=1e-6)


def test_rigid_limit():
    for hinf in (0.5, 1.0, 5.0, 30.0):
        ratios = [ec.equilibria(g, hinf)[0].force * hinf**2 / 2 for g in (1e-2, 1e-4, 1e-6, 1e-8)]
        errors = [abs(x - 1.0) for x in ratios]
        assert errors[-1] < 1e-6
        assert all(a > b for a, b in zip(errors, errors[1:]))  # monotone approach
    assert ec.rigid_force(4.0) == 2.0 / 16.0


def test_known_structure_from_the_paper():
    eqs = ec.equilibria(100, 8)
    assert len(eqs) == 3 and sum(e.contact for e in eqs) == 1
    assert [e.stable for e in eqs] == [True, False, True]
    eqs = ec.equilibria(100, 5)
    assert len(eqs) == 1 and eqs[0].contact and eqs[0].stable
    assert ec.flooded(100, 2.0) and not ec.flooded(100, 5.0)
    assert "R_M = 1" in ec.statics.flood_reason(100, 2.0)
    # contact raises the force by more than an order of magnitude (fig:EqlForce)
    nc, _, c = ec.equilibria(100, 8)
    assert c.force / nc.force > 10


def test_series_and_closed_forms_of_contact_functions_agree():
    for s in (0.94, 0.95, 0.96):  # either side of the switch at delta = 0.1 (s ~ 0.949)
        u = s * s
        a = 1 - u + u * math.log(u)
        b = (1 - u * u) / 4 + u / 2 * math.log(u)
        _, a2, b2 = br.contact_ab(s)
        assert a2 == pytest.approx(a, rel=1e-12) and b2 == pytest.approx(b, rel=1e-11)
    s = np.array([0.3, 0.94, 0.96])
    np.testing.assert_allclose(br.contact_ab(s)[1], [br.contact_ab(float(x))[1] for x in s], rtol=1e-15)


def test_bad_input():
    for bad in (0, -1, math.nan, math.inf, "3", None, True):
        with pytest.raises(ValueError, match="gamma"):
            ec.equilibria(bad, 5)
        with pytest.raises(ValueError, match="hinf"):
            ec.equilibria(5, bad)
    e = ec.equilibria(100, 5)[0]
    with pytest.raises(ValueError, match="r"):
        e.profile([0.5, 1.5])
