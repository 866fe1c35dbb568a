"""The compiled twin of the bending statics (curve structures and points) is the Python path bit for
bit; a point's equilibria do not depend on the calls made before it; the sample counts of the
structure module reach the compiled path; and equilibria_grid with bending is equilibria."""

import math

import numpy as np
import pytest

from elastocap.physics import Physics
from elastocap.statics import compiled, equilibria_grid
from elastocap.statics.bending import compiled as bending_compiled
from elastocap.statics.bending import structure as module
from elastocap.statics.bending.solve import find_bending_equilibria

#: (beta, W, edge, Gamma): the range of beta, both edges, with and without adhesion, no onset
#: (Gamma = 0.3), the fold pair born at the onset corner (beta = 1e-2, Gamma ~ 858), five equilibria
CURVES = [
    (b, w, e, g)
    for b in (1e-8, 1e-4, 1e-1, 50.0)
    for w in (0.0, 0.05)
    for e in ("clamped", "pinned")
    for g in (0.3, 30.0, 3e3)
] + [
    (1e-2, 0.0, "clamped", 857.6958985908938),
    (1e-3, 0.05, "pinned", 100.0),
    (1e-6, 1.0, "clamped", 1e4),
    (1e-3, 0.0, "pinned", 1000.0),
]


def exact(eqs):
    """Every field of every equilibrium, -0.0 told from 0.0 (repr) and the coefficients included."""
    return [(repr(e), repr(e.coefficients), repr(e.branch_parameter)) for e in eqs]


@pytest.fixture
def mode():
    previous = compiled.mode()
    yield compiled.set_mode
    compiled.set_mode(previous)
    compiled.clear_caches()


def both_paths(fn, set_mode):
    out = []
    for path in ("python", "compiled"):
        set_mode(path)
        compiled.clear_caches()
        out.append(fn())
    return out


@pytest.mark.parametrize("curve", CURVES, ids=lambda c: f"b{c[0]:g}-W{c[1]:g}-{c[2]}-G{c[3]:g}")
def test_compiled_curve_and_points_are_the_python_ones_bit_for_bit(curve, mode):
    beta, w, edge, gamma = curve
    physics = Physics(film=0.0, bending=beta, adhesion=w, edge=edge).statics

    def run():
        st = module.structure(gamma, beta, w, edge, 0.5)
        heights = sorted({p.h_hi for p in st.pieces} | {p.h_lo for p in st.pieces if math.isfinite(p.h_lo)})
        probes = list(np.geomspace(0.2, 400.0, 9)) + heights + [0.5 * (a + b) for a, b in zip(heights, heights[1:])]
        return repr(st), [exact(find_bending_equilibria(gamma, float(h), physics)) for h in probes]

    python, fast = both_paths(run, mode)
    assert python == fast
    assert sum(len(x) for x in python[1]) > 0


def test_the_onset_fold_pair_and_five_equilibria_are_in_the_sample():
    kinds = {c: [f.kind for f in module.structure(c[3], c[0], c[1], c[2], 0.5).folds] for c in CURVES}
    assert kinds[(1e-2, 0.0, "clamped", 857.6958985908938)] == ["lower", "upper", "lower", "upper"]
    assert (
        len(
            find_bending_equilibria(100.0, 8.233, Physics(film=0.0, bending=1e-3, adhesion=0.05, edge="pinned").statics)
        )
        == 5
    )


def test_a_point_does_not_depend_on_the_calls_before_it(mode):
    mode("python")
    physics = Physics(film=0.0, bending=1e-3, adhesion=0.05, edge="pinned").statics
    compiled.clear_caches()
    alone = exact(find_bending_equilibria(100.0, 8.233, physics))
    compiled.clear_caches()
    for h in np.geomspace(3.0, 30.0, 7):
        find_bending_equilibria(100.0, float(h), physics)
    module.model_of(100.0, 1e-3, 0.05, "pinned", 0.5).hinf("contact", 0.37)  # moves the shared model's guess
    assert exact(find_bending_equilibria(100.0, 8.233, physics)) == alone


def test_the_sample_counts_reach_the_compiled_path(mode, monkeypatch):
    for name in ("NC_SAMPLES", "CONTACT_SAMPLES", "JUNCTION_SAMPLES"):
        monkeypatch.setattr(module, name, 2 * getattr(module, name))
    python, fast = both_paths(lambda: repr(module.structure(300.0, 1e-3, 0.0, "clamped", 0.5)), mode)
    assert python == fast
    monkeypatch.undo()
    compiled.clear_caches()
    assert repr(module.structure(300.0, 1e-3, 0.0, "clamped", 0.5)) != python  # other samples, other pieces


def test_a_failed_kernel_falls_back_to_the_python_path(mode, monkeypatch):
    mode("python")
    compiled.clear_caches()
    physics = Physics(film=0.0, bending=1e-4).statics
    reference = exact(find_bending_equilibria(100.0, 7.0, physics))
    mode("compiled")
    compiled.clear_caches()
    real = bending_compiled._kernels()

    class Failing:
        @staticmethod
        def structure_arrays(*args):
            out = real.structure_arrays(*args)
            out[5][6] = 1.0
            return out

    monkeypatch.setattr(bending_compiled, "_kernels", lambda: Failing)
    assert exact(find_bending_equilibria(100.0, 7.0, physics)) == reference


@pytest.mark.parametrize("adhesion, edge", [(0.0, "clamped"), (0.05, "pinned")])
def test_grid_with_bending_is_equilibria(adhesion, edge):
    physics = Physics(film=0.0, bending=1e-3, adhesion=adhesion, edge=edge)
    gammas, hinfs = np.array([1.0, 30.0, 100.0, 1000.0]), np.geomspace(0.5, 40.0, 25)
    ds = equilibria_grid(gammas[:, None], hinfs, physics=physics)
    counts = []
    for i, g in enumerate(gammas):
        for j, h in enumerate(hinfs):
            ref = find_bending_equilibria(float(g), float(h), physics.statics)
            assert int(ds.n_total[i, j]) == len(ref)
            assert int(ds.n_stable[i, j]) == sum(e.stable for e in ref)
            for k, e in enumerate(ref):
                for key in ("r_m", "h_m", "c", "force", "energy"):
                    assert float(ds[key][i, j, k]) == getattr(e, key)
                assert bool(ds.contact[i, j, k]) == e.contact and bool(ds.stable[i, j, k]) == e.stable
            counts.append(len(ref))
    assert max(counts) >= 3 and min(counts) == 0  # folds and flooding are in the sample
