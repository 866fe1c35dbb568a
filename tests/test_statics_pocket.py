"""Trapped-pocket equilibria: impossible without adhesion, a sealed one-parameter family with it."""

import math

import pytest
from reduced_energy import morse_index
from scipy.integrate import quad

import elastocap as ec
from elastocap.statics.pocket import pocket_radius, trapped_pocket_equilibria

CASES = [
    (100.0, 6.0, 1.0, 0.01),
    (100.0, 6.0, 1.0, 0.05),
    (100.0, 8.3, 0.01, 1e-4),
    (1e3, 15.0, 0.3, 0.02),
    (5.0, 2.1, 1.0, 0.002),
]


def pockets():
    for g, h, w, vp in CASES:
        for p in trapped_pocket_equilibria(g, h, w, vp):
            yield p


def test_no_pocket_without_adhesion():
    """H = H' = 0 at the ring's inner edge and H'(0) = 0 force H = 0 in the pocket: no volume."""
    assert trapped_pocket_equilibria(100.0, 6.0, 0.0, 0.01) == []
    with pytest.raises(ValueError, match="`adhesion` must be > 0"):
        pocket_radius(100.0, 0.0, 0.01)


def test_both_stabilities_occur_and_ring_has_width():
    kinds = {p.stable for p in pockets()}
    assert kinds == {True, False}
    for p in pockets():
        assert 0.0 < p.c_inner < p.c_outer < p.r_m < 1.0


def test_volume_is_one_and_the_pocket_holds_its_own():
    for p in pockets():
        inner = 2 * math.pi * quad(lambda r: r * p.profile(r), 0.0, p.c_inner, epsabs=1e-15, epsrel=1e-13)[0]
        outer = (
            2 * math.pi * quad(lambda r: r * p.profile(r), p.c_outer, p.r_m, epsabs=1e-15, epsrel=1e-13, limit=200)[0]
        )
        assert inner == pytest.approx(p.pocket_volume, rel=1e-10)
        assert inner + outer == pytest.approx(1.0, abs=1e-10)
        assert p.profile(p.r_m) == pytest.approx(p.h_m, rel=1e-12)
        assert p.profile(1.0) == pytest.approx(p.hinf, rel=1e-12)


def test_young_dupre_on_both_edges_of_the_ring():
    for p in pockets():
        sigma = math.sqrt(2 * p.gamma * p.adhesion)
        d = 1e-7 * p.c_inner
        inner = (p.profile(p.c_inner - d) - p.profile(p.c_inner)) / d
        outer = (p.profile(p.c_outer + d) - p.profile(p.c_outer)) / d
        assert inner == pytest.approx(sigma, rel=1e-5) and outer == pytest.approx(sigma, rel=1e-5)
        # uniform pocket pressure: -(1/Gamma) lap H = P_p on the parabola
        r = 0.5 * p.c_inner
        h = 1e-4 * p.c_inner
        lap = (p.profile(r + h) - 2 * p.profile(r) + p.profile(r - h)) / h**2 + (
            p.profile(r + h) - p.profile(r - h)
        ) / (2 * h) / r
        assert -lap / p.gamma == pytest.approx(p.pocket_pressure, rel=1e-6)


def test_force_two_ways_and_energy_by_quadrature():
    for p in pockets():
        sigma = math.sqrt(2 * p.gamma * p.adhesion)
        pressure_line = (
            2 * math.pi * (p.r_m**2 - p.c_outer**2) / p.h_m
            + 2 * math.pi * p.c_outer * sigma / p.gamma
            - p.pocket_pressure * math.pi * p.c_inner**2
            + 2 * math.pi * p.c_inner * sigma / p.gamma
        )
        assert p.force == pytest.approx(pressure_line, rel=1e-12)
        d = 1e-6
        clamp = 2 * math.pi / p.gamma * (p.profile(1.0) - p.profile(1.0 - d)) / d
        assert clamp == pytest.approx(p.force, rel=1e-5)

        def slope2(r, h=1e-7):
            return ((p.profile(min(r + h, 1.0)) - p.profile(r - h)) / (min(r + h, 1.0) - r + h)) ** 2

        dirichlet = sum(
            quad(lambda r: r * slope2(r), a, b, limit=200, epsabs=1e-13)[0]
            for a, b in [(0.0, p.c_inner), (p.c_outer, p.r_m), (p.r_m, 1.0)]
        )
        u = (
            math.pi / p.gamma * dirichlet
            - 2 * math.pi * p.r_m**2
            - math.pi * p.adhesion * (p.c_outer**2 - p.c_inner**2)
        )
        assert p.energy == pytest.approx(u, rel=1e-7)


def test_virtual_work_and_the_pocket_wants_to_drain():
    """dU/dH_inf = F at fixed V_p; dU/dV_p = P_p - P_outer > 0: a leaking seal empties the pocket."""
    for g, h, w, vp in CASES:
        here = trapped_pocket_equilibria(g, h, w, vp)
        for i, p in enumerate(here):
            dh, dv = 1e-6 * h, 1e-7
            up, dn = trapped_pocket_equilibria(g, h + dh, w, vp), trapped_pocket_equilibria(g, h - dh, w, vp)
            assert (up[i].energy - dn[i].energy) / (2 * dh) == pytest.approx(p.force, rel=1e-6)
            vu, vd = trapped_pocket_equilibria(g, h, w, vp + dv), trapped_pocket_equilibria(g, h, w, vp - dv)
            dudv = (vu[i].energy - vd[i].energy) / (2 * dv)
            assert dudv == pytest.approx(p.pocket_pressure - p.outer_pressure, rel=1e-6)
            assert dudv > 0.0


def test_pocket_energy_is_convex_in_its_radius_with_minimum_at_young_dupre():
    """At fixed V_p the pocket's energy 4 V_p^2/(pi Gamma C_1^4) + pi W C_1^2 (shape minimised) has its
    only minimum at the Young-Dupre radius: the pocket is stable, the state as stable as its outer drop."""
    for p in pockets():

        def e(c):
            return 4 * p.pocket_volume**2 / (math.pi * p.gamma * c**4) + math.pi * p.adhesion * c * c

        c = p.c_inner
        h = 1e-4 * c
        assert (e(c + h) - e(c - h)) / (2 * h) == pytest.approx(0.0, abs=1e-6 * e(c) / c)
        assert e(c + h) - 2 * e(c) + e(c - h) > 0.0
        assert p.stable == p.outer.stable
        assert (morse_index(p.outer)[0] == 0) == p.stable


def test_bad_pocket_volumes_are_refused():
    for bad in (0.0, 1.0, -0.1, math.nan, "0.1"):
        with pytest.raises(ValueError, match="`pocket_volume`"):
            trapped_pocket_equilibria(100.0, 6.0, 1.0, bad)


def test_exported():
    assert ec.trapped_pocket_equilibria is trapped_pocket_equilibria
