"""Stability (fold parity) against an independent reduced energy; completeness; regime counts; pockets."""

from __future__ import annotations

import math

import numpy as np
import pytest
from bending_reduced_energy import morse_index, reduced_energy

from elastocap.statics.bending import (
    bending_equilibria,
    bending_regime_counts,
    bending_state,
    bending_structure,
    bending_trapped_pockets,
)
from elastocap.statics.bending.pocket import pocket_solution
from elastocap.statics.bending.structure import contact_grid, model_of

#: points with 1, 3 and 5 equilibria, index 0, 1 and 2 states, both edges, with and without adhesion
STABILITY_POINTS = [
    (100.0, 7.0, 1e-2, 0.0, "clamped"),
    (100.0, 8.05, 1e-3, 0.0, "clamped"),
    (1000.0, 23.0, 1e-3, 0.0, "pinned"),
    (100.0, 8.233, 1e-3, 0.05, "pinned"),
]


@pytest.mark.parametrize("point", STABILITY_POINTS)
def test_fold_parity_matches_the_morse_index(point):
    eqs = bending_equilibria(point[0], point[1], bending=point[2], adhesion=point[3], edge=point[4])
    assert len(eqs) >= 3
    for e in eqs:
        index, eig, grad = morse_index(e)
        assert np.min(np.abs(eig)) > 1e-2  # the index is resolved
        assert np.max(np.abs(grad)) < 1e-5  # and the state is a critical point of the reduced energy
        assert index == e.unstable_modes
        assert reduced_energy(
            e.r_m, e.c if e.contact else None, e.gamma, e.hinf, e.bending, e.adhesion, e.edge
        ) == pytest.approx(e.energy, rel=1e-10, abs=1e-12)


def test_energy_release_at_the_contact_edge():
    """The oracle's ``dE/dC = (pi C / Gamma)(beta H''(C+)^2 - 2 Gamma W)`` against differences of its energy."""
    from bending_reduced_energy import energy_slope_in_c

    e = bending_equilibria(10.0, 2.0, bending=1e-2, adhesion=0.5)[-1]
    for f in (0.9, 1.0, 1.05):
        c, r = e.c * f, e.r_m * 1.01
        h = 1e-5 * c
        fd = (reduced_energy(r, c + h, 10.0, 2.0, 1e-2, 0.5) - reduced_energy(r, c - h, 10.0, 2.0, 1e-2, 0.5)) / (2 * h)
        assert fd == pytest.approx(energy_slope_in_c(r, c, 10.0, 2.0, 1e-2, 0.5), rel=1e-6)


def test_five_equilibria_two_stable_with_adhesion():
    eqs = bending_equilibria(100.0, 8.233, bending=1e-3, adhesion=0.05, edge="pinned")
    assert len(eqs) == 5
    assert sorted(e.unstable_modes for e in eqs) == [0, 0, 1, 1, 2]


def _dense_count(gamma, beta, hinf, n=3000):
    """Equilibria at ``hinf`` counted as sign changes of ``H_inf - hinf`` on a dense scan of both
    branch parametrisations (no folds, no pieces)."""
    model = model_of(gamma, beta, 0.0, "clamped", 0.5)
    st = bending_structure(gamma, bending=beta)
    r_end = st.onset_radius or 1.0
    r = np.geomspace(1e-3, r_end, n)[:-1]
    h_nc = np.array([model.hinf("non-contact", float(x)) for x in r])
    theta = np.unique(np.concatenate([np.linspace(1e-6, contact_grid(model.ell)[-1], n), contact_grid(model.ell)]))
    h_c = np.array([model.hinf("contact", float(t)) for t in theta])
    count = 0
    for h in (h_nc, h_c):
        g = h[np.isfinite(h)] - hinf
        count += int(np.sum(g[:-1] * g[1:] < 0.0))
    return count


@pytest.mark.parametrize("gamma, beta", [(100.0, 1e-3), (100.0, 1e-2), (1000.0, 1e-4)])
def test_nothing_is_missed_against_a_dense_scan(gamma, beta):
    st = bending_structure(gamma, bending=beta)
    heights = sorted({p.h_hi for p in st.pieces} | {p.h_lo for p in st.pieces if math.isfinite(p.h_lo)})
    heights = [h for k, h in enumerate(heights) if k == 0 or h > heights[k - 1] * (1 + 1e-9)]  # one per fold
    probes = [0.5 * (a + b) for a, b in zip(heights, heights[1:])] + [heights[-1] * 1.1]
    for h in probes:
        assert len(bending_equilibria(gamma, h, bending=beta)) == _dense_count(gamma, beta, h, n=600), h


def test_regime_counts_agree_with_the_solver():
    gammas = [3.0, 30.0, 300.0]
    hinfs = list(np.geomspace(0.5, 40.0, 23))
    counts = bending_regime_counts(gammas, hinfs, bending=1e-3)
    for i, g in enumerate(gammas):
        for j, h in enumerate(hinfs):
            eqs = bending_equilibria(g, h, bending=1e-3)
            assert counts["n_total"][i, j] == len(eqs)
            assert counts["n_contact"][i, j] == sum(e.contact for e in eqs)
            assert counts["n_stable"][i, j] == sum(e.stable for e in eqs)


def test_pocket_solution_satisfies_its_conditions():
    """``H = A + q_p R^2/4 + c I0(R/l)`` with ``H = H' = 0``, ``H'' = kappa`` at ``C_1``; and no pocket without adhesion."""
    from scipy.special import iv

    kappa, ell, c1 = 3.0, 0.05, 0.2
    q_p, vol, h0 = pocket_solution(c1, kappa, ell)
    x1 = c1 / ell
    c = -q_p * c1 * ell / (2.0 * iv(1, x1))
    a = -q_p * c1**2 / 4.0 - c * iv(0, x1)

    def h(r):
        return a + q_p * r * r / 4.0 + c * iv(0, r / ell)

    eps = 1e-4
    assert abs(h(c1)) < 1e-12
    assert abs((h(c1 + eps) - h(c1 - eps)) / (2 * eps)) < 1e-6
    assert (h(c1 + eps) - 2 * h(c1) + h(c1 - eps)) / eps**2 == pytest.approx(kappa, rel=1e-5)
    assert h(0.0) == pytest.approx(h0, rel=1e-12)
    from scipy.integrate import quad

    assert 2 * math.pi * quad(lambda r: r * h(r), 0.0, c1, epsabs=1e-15, epsrel=1e-13)[0] == pytest.approx(
        vol, rel=1e-10
    )
    assert q_p < 0.0  # the pocket is pressurised
    assert pocket_solution(c1, 0.0, ell)[1] == 0.0
    assert bending_trapped_pockets(100.0, 3.0, bending=1e-3, adhesion=0.0, pocket_volume=0.1) == []


def test_pockets_with_adhesion_tend_to_the_membrane_pockets():
    from elastocap.statics import trapped_pocket_equilibria

    mem = trapped_pocket_equilibria(100.0, 3.0, 0.1, 0.05)
    bend = bending_trapped_pockets(100.0, 3.0, bending=1e-8, adhesion=0.1, pocket_volume=0.05)
    assert len(bend) == len(mem) >= 1
    for b, m in zip(bend, mem):
        assert b.c_inner == pytest.approx(m.c_inner, rel=1e-3)
        assert b.c_outer == pytest.approx(m.c_outer, rel=1e-3)
        assert b.force == pytest.approx(m.force, rel=1e-3)
        assert b.energy == pytest.approx(m.energy, rel=1e-3)


def test_state_at_a_flooded_parameter_is_none():
    st = bending_structure(1000.0, bending=1e-3)
    last = st.pieces[-1]
    assert last.p_hi_open
    theta_beyond = last.p_hi + 0.2 * (contact_grid(math.sqrt(1e-3))[-1] - last.p_hi)
    assert bending_state("contact", theta_beyond, 1000.0, 1e-3) is None


def test_inner_width_root_is_unique():
    """At fixed contact radius the annulus-width residual changes sign once (above the width floor)."""
    from elastocap.statics.bending import branches as bb

    columns = 0
    for beta in (1e-8, 1e-4, 1e-1):
        ell = math.sqrt(beta)
        for w_adh in (0.0, 1.0):
            for gamma in (1.0, 100.0, 1e4):
                kappa = bb.contact_curvature(gamma, beta, w_adh)
                for c in (1e-30, 1e-3, 0.3, 0.8):
                    for edge in ("clamped", "pinned"):
                        lx = math.log(c / ell)
                        w_min, w_max = bb.width_bounds(bb.theta_of(lx), ell)
                        widths = np.geomspace(w_min, w_max, 60)
                        f = np.array([bb._residual(lx, w, gamma, ell, kappa, edge, 0.5)[0] for w in widths])
                        assert np.sum(np.diff(np.sign(f)) != 0) <= 1
                        assert f[0] > 0.0  # thin annuli hold too little
                        columns += 1
    assert columns == 144


def test_a_contact_disc_of_1e_34_is_an_equilibrium():
    """Next to the onset the contact radius depends exponentially on the state (log(C/l) ~ -1/theta)."""
    eqs = bending_equilibria(1000.0, 23.0, bending=1e-3, edge="pinned")
    tiny = [e for e in eqs if e.contact and e.c < 1e-30]
    assert len(tiny) == 1 and tiny[0].unstable_modes == 1
    assert tiny[0].log_contact_ratio == pytest.approx(math.log(tiny[0].c / math.sqrt(1e-3)), rel=1e-12)


def test_no_contacting_island_on_a_grid():
    """No contacting piece re-enters ``R_M < 1`` after flooding (the limitation of docs/bending.md)."""
    for beta in (1e-6, 1e-3, 1e-1):
        for gamma in np.geomspace(0.5, 3e3, 8):
            for w_adh in (0.0, 0.1):
                st = bending_structure(float(gamma), bending=beta, adhesion=w_adh)
                assert not any(p.p_lo_open for p in st.pieces)


def test_a_fold_pair_next_to_the_onset_corner_is_found():
    """Where the upper fold reaches the onset corner (beta = 1e-2, Gamma ~ 858) the contacting branch
    dips by 7e-4 within theta < 0.07 (C < 1e-13) before rising: two extra folds, 5 pieces."""
    st = bending_structure(857.6958985908938, bending=1e-2)
    assert [f.kind for f in st.folds] == ["lower", "upper", "lower", "upper"]
    assert st.folds[1].corner and not st.folds[2].corner
    assert st.folds[1].hinf - st.folds[2].hinf == pytest.approx(7.2e-4, rel=0.01)
    assert [p.modes for p in st.pieces] == [0, 1, 0, 1, 0]


@pytest.mark.slow
def test_sampling_finds_the_folds_of_a_four_times_finer_sampling(monkeypatch):
    import elastocap.statics.bending.structure as module

    def folds(g, b, w):
        module.structure.cache_clear()
        st = module.structure(float(g), b, w, "clamped", 0.5)
        return [(f.kind, round(f.hinf, 8)) for f in st.folds], [p.modes for p in st.pieces]

    for b in (1e-6, 1e-4, 1e-2, 1.0):
        for w in (0.0, 0.05):
            for g in np.geomspace(1.0, 1e4, 16):
                coarse = folds(g, b, w)
                with monkeypatch.context() as m:
                    for name, factor in (
                        ("CONTACT_SAMPLES_LOG", 4),
                        ("CONTACT_SAMPLES", 4),
                        ("NC_SAMPLES", 4),
                        ("JUNCTION_SAMPLES", 4),
                    ):
                        m.setattr(module, name, factor * getattr(module, name))
                    fine = folds(g, b, w)
                assert coarse == fine, (b, w, g)
                assert min(coarse[1]) >= 0
    module.structure.cache_clear()


@pytest.mark.parametrize("path", ["python", "compiled"])
def test_a_fold_unresolved_next_to_the_onset_corner_keeps_the_parity(path):
    """beta = 1e-4, Gamma = 28.19482-28.1949: the contacting branch turns within 1e-6 of its parameter
    span from the onset (an upper fold the samples do not resolve; at 28.1949 they do).  The corner
    was judged by the slopes dF/dH_inf there (~1e6, of either sign) and the single equilibrium at
    H_inf = 4 came out with 2 unstable modes; the forces compared at a probe height give 0, as the
    Morse index of the reduced energy does and as on either side of the window."""
    from elastocap.statics import compiled

    previous = compiled.set_mode(path)
    try:
        compiled.clear_caches()
        for gamma in np.linspace(28.1947, 28.1951, 9):
            (e,) = bending_equilibria(float(gamma), 4.0, bending=1e-4)
            assert e.contact and e.unstable_modes == 0, gamma
        assert [p.modes for p in bending_structure(28.19485, bending=1e-4).pieces] == [0, 1, 0]
    finally:
        compiled.set_mode(previous)
        compiled.clear_caches()
    (e,) = bending_equilibria(28.19485, 4.0, bending=1e-4)
    index, eig, _ = morse_index(e)
    assert index == 0 and np.min(np.abs(eig)) > 1e-2
