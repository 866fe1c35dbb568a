"""Statics with bending: agreement with an independent BVP solution, the conditions, force, energy, volume."""

from __future__ import annotations

import math

import numpy as np
import pytest
from bending_bvp import solve_bending_bvp
from scipy.integrate import quad

from elastocap.statics.bending import bending_equilibria, bending_state, bending_structure
from elastocap.statics.bending.structure import model_of

#: (Gamma, H_inf, beta, W, edge): contact and no contact, adhesion, both edges (default suite: beta >= 1e-4)
POINTS = [
    (100.0, 7.0, 1e-4, 0.0, "clamped"),
    (100.0, 8.2, 1e-4, 0.0, "clamped"),
    (1000.0, 20.0, 1e-3, 0.1, "pinned"),
    (10.0, 2.0, 1e-2, 0.5, "clamped"),
    (1.0, 0.6, 1e-1, 0.0, "pinned"),
    (3000.0, 10.0, 1.0, 0.0, "clamped"),
]
#: the slow sweep: beta from 1e-6 to 1, Gamma from 1 to 1e4
SWEEP = [
    (g, h, b, w, e)
    for b in (1e-6, 1e-5, 1e-3, 1e-1, 1.0)
    for (g, h) in ((1.0, 0.72), (100.0, 8.0), (1e4, 30.0))
    for w, e in ((0.0, "clamped"), (0.2, "pinned"))
]
TOL = 1e-7


def _check_against_bvp(gamma, hinf, beta, w, edge):
    eqs = bending_equilibria(gamma, hinf, bending=beta, adhesion=w, edge=edge)
    assert eqs, "every point of the list has equilibria"
    for e in eqs:
        # the oracle starts from the membrane's profile at parameters perturbed by 1e-3
        r = solve_bending_bvp(
            gamma,
            hinf,
            beta,
            r_m=e.r_m * (1 + 1e-3),
            q=e.pressure * (1 + 1e-3),
            c=(e.c * (1 - 1e-3) if e.contact else None),
            adhesion=w,
            edge=edge,
        )
        assert r["status"] == 0, r["message"]
        assert abs(r["volume"] - 1.0) < 1e-9
        assert r["r_m"] == pytest.approx(e.r_m, rel=TOL, abs=TOL)
        assert r["h_m"] == pytest.approx(e.h_m, rel=TOL)
        assert r["c"] == pytest.approx(e.c, rel=TOL, abs=TOL)
        assert r["force"] == pytest.approx(e.force, rel=TOL)
    return len(eqs)


@pytest.mark.parametrize("point", POINTS)
def test_every_equilibrium_solves_the_bvp(point):
    _check_against_bvp(*point)


@pytest.mark.slow
@pytest.mark.parametrize("point", SWEEP)
def test_bvp_sweep(point):
    _check_against_bvp(*point)


def _states():
    out = []
    for g, h, b, w, edge in POINTS:
        out += bending_equilibria(g, h, bending=b, adhesion=w, edge=edge)
    return out


STATES = _states()


@pytest.mark.parametrize("e", STATES, ids=lambda e: f"G{e.gamma:g}-H{e.hinf:g}-b{e.bending:g}-{e.edge}-C{e.c:.3f}")
def test_conditions_hold(e):
    """Edge, meniscus continuity of H..H''', contact conditions, meniscus height, unit volume."""
    assert e.profile(1.0) == pytest.approx(e.hinf, rel=1e-12)
    d1, d2 = e.derivative(1.0, 1), e.derivative(1.0, 2)
    scale = abs(e.derivative(0.5 * (e.r_m + 1.0), 1)) + 1e-300
    if e.edge == "clamped":
        assert abs(d1) < 1e-10 * max(scale, 1.0)
    else:
        assert abs(d2 + e.poisson_ratio * d1) < 1e-9 * max(abs(d2), 1.0)
    assert e.profile(e.r_m) == pytest.approx(e.h_m, rel=1e-12)
    for order in range(4):
        below, above = e.derivative(e.r_m * (1 - 1e-10), order), e.derivative(e.r_m * (1 + 1e-10), order)
        size = max(abs(below), abs(e.derivative(e.r_m * 0.9, order)), 1.0)
        assert abs(below - above) < 1e-6 * size, order
    lo = e.c
    if e.contact:
        c1 = e.c * (1 + 1e-12)
        assert abs(e.profile(c1)) < 1e-10 * e.h_m
        assert abs(e.slope(c1)) < 1e-8 * max(abs(e.slope(e.r_m)), 1.0)
        assert e.derivative(c1, 2) == pytest.approx(
            e.contact_curvature, rel=1e-6, abs=1e-8 * abs(e.derivative(e.r_m, 2))
        )
    else:
        assert abs(e.slope(1e-9)) < 1e-6
    vol = 2.0 * math.pi * quad(lambda r: r * e.profile(r), lo, e.r_m, epsabs=1e-14, epsrel=1e-13, limit=400)[0]
    assert vol == pytest.approx(1.0, rel=1e-9)


@pytest.mark.parametrize("e", STATES, ids=lambda e: f"G{e.gamma:g}-b{e.bending:g}-C{e.c:.3f}")
def test_two_force_formulas_agree(e):
    """The clamp's ``(2 pi/Gamma)[H'(1) - beta (lap H)'(1)]`` = wet-area pressure + contact-line force."""
    d1, d2, d3 = (e.derivative(1.0, k) for k in (1, 2, 3))
    clamp = 2.0 * math.pi / e.gamma * (d1 - e.bending * (d3 + d2 - d1))
    line = 0.0
    if e.contact:
        c1 = e.c * (1 + 1e-13)
        m1 = e.derivative(c1, 3) + e.derivative(c1, 2) / c1 - e.derivative(c1, 1) / c1**2
        line = -2.0 * math.pi * e.bending * e.c * m1 / e.gamma
    pressure = 2.0 * math.pi * (e.r_m**2 - e.c**2) / e.h_m
    assert clamp == pytest.approx(e.force, rel=1e-8)
    assert pressure + line == pytest.approx(e.force, rel=1e-6)
    if e.contact and e.adhesion == 0.0:
        assert e.contact_line_force >= 0.0  # without adhesion the plate can only push (compressive)


@pytest.mark.parametrize("e", STATES, ids=lambda e: f"G{e.gamma:g}-b{e.bending:g}-C{e.c:.3f}")
def test_energy_equals_its_integral(e):
    """``U`` (boundary-term identity) against quadrature of ``pi int R (H'^2 + beta (lap H)^2) dR / Gamma - ...``."""

    def density(r):
        d1, d2 = e.derivative(r, 1), e.derivative(r, 2)
        lap = d2 + d1 / r
        return r * (d1 * d1 + e.bending * lap * lap)

    ell = math.sqrt(e.bending)
    pts = sorted({v for v in (e.r_m - ell, e.r_m + ell, 1 - 3 * ell, 1 - ell) if e.c < v < 1.0})
    lo = max(e.c * (1 + 1e-12), 1e-12)
    total = sum(quad(density, a, b, epsabs=1e-14, epsrel=1e-12, limit=400)[0] for a, b in zip([lo, *pts], [*pts, 1.0]))
    if e.edge == "pinned":
        total -= e.bending * (1.0 - e.poisson_ratio) * e.slope(1.0) ** 2
    u = math.pi * total / e.gamma - 2.0 * math.pi * e.r_m**2 - math.pi * e.adhesion * e.c**2
    assert u == pytest.approx(e.energy, rel=1e-8, abs=1e-10)


@pytest.mark.parametrize("point", POINTS[:4])
def test_virtual_work_on_every_piece(point):
    """``dU/dH_inf = F`` along every piece of the curve (central differences in the curve parameter)."""
    g, _, b, w, edge = point
    st = bending_structure(g, bending=b, adhesion=w, edge=edge)
    model = model_of(st.gamma, st.beta, st.adhesion, st.edge, st.nu)
    checked = 0
    for piece in st.pieces:
        lo = piece.p_lo if not math.isinf(piece.h_lo) else 0.3 * piece.p_hi
        for x in (0.3, 0.7):
            p = lo + x * (piece.p_hi - lo)
            dp = 1e-5 * (piece.p_hi - lo)
            ep, em = (
                bending_state(piece.branch, p + s * dp, g, b, adhesion=w, edge=edge, model=model) for s in (1, -1)
            )
            e0 = bending_state(piece.branch, p, g, b, adhesion=w, edge=edge, model=model)
            slope = (ep.energy - em.energy) / (ep.hinf - em.hinf)
            assert slope == pytest.approx(e0.force, rel=1e-5, abs=1e-9)
            checked += 1
    assert checked >= 4


def test_contact_onset_is_at_the_centre():
    """Non-contacting profiles are monotone in R: the sheet first touches at R = 0, never on a ring."""
    r = np.linspace(0.0, 1.0, 2001)
    for b in (1e-6, 1e-3, 1.0):
        for edge in ("clamped", "pinned"):
            st = bending_structure(100.0, bending=b, edge=edge)
            model = model_of(st.gamma, st.beta, st.adhesion, st.edge, st.nu)
            for p in np.linspace(0.05, 1.0, 12) * (st.onset_radius or 1.0):
                e = bending_state("non-contact", float(min(p, 1 - 1e-9)), 100.0, b, edge=edge, model=model)
                h = e.profile(r)
                assert np.argmin(h) == 0
                if edge == "clamped":
                    assert np.all(np.diff(h) >= -1e-13 * e.hinf)
                    assert e.coefficients[2] < 0.0  # q c1: the clamp layer holds the edge flat
            onset = bending_state("non-contact", st.onset_radius, 100.0, b, edge=edge, model=model)
            assert abs(onset.h_center) < 1e-12 * onset.hinf


def test_bad_input_names_the_parameter():
    for kwargs, name in (
        ({"bending": 0.0}, "bending"),
        ({"bending": 1e9}, "bending"),
        ({"bending": 1e-3, "edge": "free"}, "edge"),
        ({"bending": 1e-3, "edge": "pinned", "poisson_ratio": 0.7}, "poisson_ratio"),
        ({"bending": 1e-3, "adhesion": -1.0}, "adhesion"),
    ):
        with pytest.raises(ValueError, match=name):
            bending_equilibria(10.0, 2.0, **kwargs)
    with pytest.raises(ValueError, match="gamma"):
        bending_equilibria(-1.0, 2.0, bending=1e-3)


def test_result_object_behaves_like_an_equilibrium():
    e = bending_equilibria(100.0, 7.0, bending=1e-4)[-1]
    d = e.as_dict()
    for key in ("r_m", "h_m", "c", "force", "contact", "stable", "energy", "adhesion", "bending", "edge"):
        assert key in d
    assert e.contact and e.branch == "contact" and e.contact_slope == 0.0
    assert e.profile(0.5 * e.c) == 0.0
    with pytest.raises(ValueError, match="r"):
        e.profile(1.5)


def test_a_fold_at_the_onset_corner_with_no_slope_is_probed_not_divided_by_zero():
    """Gamma = 28.19481739790386, beta = 1e-4: H_inf is stationary over the slope step at the onset
    corner (it raised ZeroDivisionError); the Python path now agrees with its compiled twin (the
    grid) and with the state just below that Gamma."""
    import elastocap as ec
    from elastocap.physics import Physics
    from elastocap.statics.grid import equilibria_grid

    g, h = 28.19481739790386, 4.0
    (e,) = ec.equilibria(g, h, bending=1e-4)
    (below,) = ec.equilibria(g * (1 - 1e-7), h, bending=1e-4)
    assert e.contact and e.stable and below.stable
    assert e.force == pytest.approx(below.force, rel=1e-5)
    ds = equilibria_grid(np.array([g]), np.array([h]), physics=Physics(bending=1e-4))
    assert int(ds.n_total[0]) == 1 and bool(ds.stable[0, 0])
    assert float(ds.force[0, 0]) == pytest.approx(e.force, rel=1e-12)
