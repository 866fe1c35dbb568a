"""Every equilibrium on a grid: equilibria_grid and equilibria_batch against equilibria point by point
(near folds, the cusp, flooding and the ends of the representable range, with and without
adhesion), against the reduced energy (stationarity, Morse index) and virtual work, and the
regime map against the piece-range counting it replaced."""

import math
from fractions import Fraction
from types import SimpleNamespace

import numpy as np
import pytest
from reduced_energy import gradient_and_hessian

import elastocap as ec
from elastocap.physics import Physics
from elastocap.statics import branches as br
from elastocap.statics import equilibria, equilibria_batch, equilibria_grid, flooding_height, fold_points
from elastocap.statics import grid_kernels as gk
from elastocap.statics import grid_structure as gs
from elastocap.statics.regime import cusp
from elastocap.statics.structure import BRANCH_CONTACT, BRANCH_NONCONTACT, structure

#: r_m, force and energy of the grid agree with equilibria to this (the kernels repeat its arithmetic)
RTOL = 1e-12
ADHESIONS = [0.0, 0.01, 1.0]


def special_points(adhesion, seed=19, n_random=200):
    """(Gamma, H_inf) points where roots crowd or the range ends: random log-uniform points over the
    whole representable range and the laboratory range, points 1e-4 ... 1e-10 (relative) on both
    sides of every fold, of the flooding height and of the cusp, and the corners of the range."""
    rng = np.random.default_rng(seed)
    g = [10 ** rng.uniform(-8, 9, n_random), 10 ** rng.uniform(-2, 5, n_random)]
    h = [10 ** rng.uniform(-3, 6, n_random), 10 ** rng.uniform(-0.5, 2.5, n_random)]
    rel = np.array([1e-4, 1e-6, 1e-8, 1e-10])
    for gamma in np.geomspace(7.98, 1e5, 12 if adhesion else 25):
        marks = [f.hinf for f in fold_points(gamma, adhesion=adhesion)] + [flooding_height(gamma, adhesion=adhesion)]
        for mark in marks:
            x = mark * np.concatenate([1 - rel, 1 + rel])
            g.append(np.full(x.size, gamma))
            h.append(x)
    cp = cusp()
    for k in (1e-2, 1e-4, 1e-6):
        gamma = cp["gamma"] * (1 + k)
        g.append(np.full(7, gamma))
        h.append(cp["hinf"] * (1 + np.linspace(-3, 3, 7) * k))
    corners = [(1e-8, 1e-3), (1e-8, 1e6), (1e9, 1e-3), (1e9, 1e6), (1e9, 124.0), (1e-3, 1.0), (1e6, 1e-3)]
    g.append(np.array([c[0] for c in corners]))
    h.append(np.array([c[1] for c in corners]))
    return np.concatenate(g), np.concatenate(h)


def assert_same_as_equilibria(ds_or_batch, gammas, hinfs, adhesion):
    """The grid's equilibria at flat points are those of equilibria (count, flags, values)."""
    n_eq = 0
    for i, (g, h) in enumerate(zip(gammas, hinfs)):
        ref = equilibria(float(g), float(h), adhesion=adhesion)
        got = ds_or_batch(i)
        assert len(got) == len(ref), (g, h)
        for e, row in zip(ref, got):
            assert (row["stable"], row["contact"]) == (e.stable, e.contact), (g, h)
            for key in ("r_m", "force", "energy", "h_m", "c"):
                assert row[key] == pytest.approx(getattr(e, key), rel=RTOL, abs=1e-300), (g, h, key)
            n_eq += 1
    return n_eq


def grid_rows(ds):
    def row(i):
        n = int(ds.n_total.values[i])
        return [
            {key: ds[key].values[i, k].item() for key in ("r_m", "h_m", "c", "force", "energy", "stable", "contact")}
            for k in range(n)
        ]

    return row


@pytest.mark.parametrize("adhesion", ADHESIONS)
def test_grid_equals_equilibria_point_by_point(adhesion):
    g, h = special_points(adhesion)
    ds = equilibria_grid(g, h, adhesion=adhesion)
    assert ds.r_m.dims == ("point", "branch") and ds.sizes["point"] == g.size
    n_eq = assert_same_as_equilibria(grid_rows(ds), g, h, adhesion)
    assert n_eq > g.size // 2
    counts = set(np.unique(ds.n_total.values).tolist())
    assert counts >= ({0, 1, 3} if adhesion == 0.0 else {0, 1, 3})
    if adhesion == 0.01:
        assert 5 in counts  # after an upper corner fold


def test_grid_rows_of_a_regime_map_equal_equilibria():
    """The column x row layout: each (Gamma, H_inf) cell holds equilibria(Gamma, H_inf)."""
    gam = np.geomspace(0.05, 1e5, 23)
    hin = np.geomspace(0.31, 300.0, 29)
    for w in (0.0, 0.05):
        ds = equilibria_grid(gam[:, None], hin[None, :], adhesion=w)
        assert ds.identical(equilibria_grid(gam[:, None], hin, adhesion=w))
        assert ds.r_m.dims == ("gamma", "hinf", "branch")
        assert ds.gamma.values.tolist() == gam.tolist() and ds.hinf.values.tolist() == hin.tolist()
        flat = ds.stack(point=("gamma", "hinf")).transpose("point", "branch")
        gg, hh = np.meshgrid(gam, hin, indexing="ij")
        assert_same_as_equilibria(grid_rows(flat), gg.ravel(), hh.ravel(), w)


def test_absence_is_nan_and_false_exactly_beyond_the_count():
    g, h = special_points(0.0, seed=3, n_random=100)
    ds = equilibria_grid(g, h)
    k = ds.branch.values[None, :]
    absent = k >= ds.n_total.values[:, None]
    for key in ("r_m", "h_m", "c", "force", "energy"):
        assert np.array_equal(np.isnan(ds[key].values), absent), key
    assert not (ds.stable.values & absent).any() and not (ds.contact.values & absent).any()
    with np.errstate(invalid="ignore"):
        rising = np.diff(ds.r_m.values, axis=1) > 0.0
    assert np.all(rising | absent[:, 1:])  # sorted by R_M, no duplicates
    assert np.array_equal(ds.n_contact.values, ds.contact.values.sum(axis=1))
    assert np.array_equal(ds.n_stable.values, ds.stable.values.sum(axis=1))
    assert np.array_equal(ds.n_noncontact.values + ds.n_contact.values, ds.n_total.values)
    assert ds.n_total.dtype == np.int8


def test_grid_equilibria_are_stationary_points_of_the_reduced_energy_with_its_morse_index():
    """Independent of the package: the reduced energy (tests/reduced_energy.py) is stationary at every
    grid equilibrium, its value is the grid's energy, and its Hessian has no negative eigenvalue
    exactly where the grid says stable."""
    pts = [
        (5.0, 1.9, 1.0),
        (100.0, 8.25, 0.01),
        (100.0, 8.3, 0.01),
        (100.0, 5.0, 0.3),
        (1e4, 50.0, 0.01),
        (0.5, 0.64, 1.0),
        (30.0, 4.0, 3.0),
        (100.0, 8.0, 0.0),
        (1e3, 20.0, 0.0),
    ]
    kinds = set()
    for w in sorted({p[2] for p in pts}):
        sub = [(g, h) for g, h, ww in pts if ww == w]
        ds = equilibria_grid([p[0] for p in sub], [p[1] for p in sub], adhesion=w)
        for i, (g, h) in enumerate(sub):
            for k in range(int(ds.n_total[i])):
                e = SimpleNamespace(
                    gamma=g,
                    hinf=h,
                    adhesion=w,
                    r_m=float(ds.r_m[i, k]),
                    c=float(ds.c[i, k]),
                    contact=bool(ds.contact[i, k]),
                )
                grad, eig, energy = gradient_and_hessian(e)
                assert np.max(np.abs(grad)) < 1e-5 * max(1.0, np.max(np.abs(eig)))
                assert energy == pytest.approx(float(ds.energy[i, k]), rel=1e-7, abs=1e-9)
                assert (np.sum(eig < 0.0) == 0) == bool(ds.stable[i, k]), (g, h, w, eig)
                kinds.add((e.contact, bool(ds.stable[i, k])))
    assert kinds == {(True, True), (True, False), (False, True), (False, False)}


@pytest.mark.parametrize("adhesion", [0.0, 0.1])
def test_virtual_work_along_the_grid(adhesion):
    """dU/dH_inf = F on every branch: energies of neighbouring grid columns give the force."""
    gam = np.array([3.0, 30.0, 100.0, 1e3])
    base = np.array([1.5, 4.0, 8.3, 20.0])
    step = 1e-5
    hin = base[:, None] * np.array([1 - step, 1.0, 1 + step])[None, :]
    ds = equilibria_grid(gam[:, None], hin, adhesion=adhesion)
    assert ds.r_m.dims == ("dim_0", "dim_1", "branch")
    for i in range(gam.size):
        n = ds.n_total.values[i]
        assert n[0] == n[1] == n[2] > 0
        for k in range(n[1]):
            du = (ds.energy.values[i, 2, k] - ds.energy.values[i, 0, k]) / (hin[i, 2] - hin[i, 0])
            assert du == pytest.approx(ds.force.values[i, 1, k], rel=1e-6)


# --------------------------------------------------------------------------- the batch encoding
@pytest.mark.parametrize("adhesion", [0.0, 0.01])
def test_batch_is_nan_free_and_equals_equilibria(adhesion):
    g, h = special_points(adhesion, seed=7, n_random=80)
    out = equilibria_batch(g, h, adhesion=adhesion)
    width = 3 if adhesion == 0.0 else 5
    assert sorted(k for k in out if k.startswith("present_")) == [f"present_{k}" for k in range(width)]
    for key, arr in out.items():
        assert arr.shape == (g.size,), key
        if arr.dtype.kind == "f":
            assert np.all(np.isfinite(arr)), key
    n = out["n_equilibria"]
    assert np.array_equal(out["flooded"], n == 0)
    assert np.array_equal(out["n_noncontact"] + out["n_contact"], n)
    for k in range(width):
        absent = ~out[f"present_{k}"]
        assert np.array_equal(absent, n <= k)
        for key in ("r_m", "h_m", "c", "force", "energy"):
            assert np.all(out[f"{key}_{k}"][absent] == 0.0)
        assert not out[f"stable_{k}"][absent].any() and not out[f"contact_{k}"][absent].any()

    def row(i):
        return [
            {key: out[f"{key}_{k}"][i].item() for key in ("r_m", "h_m", "c", "force", "energy", "stable", "contact")}
            for k in range(int(n[i]))
        ]

    assert_same_as_equilibria(row, g, h, adhesion)


def test_batch_width_and_its_checks():
    out = equilibria_batch([100.0, 1.0], [8.0, 2.0], max_branches=4)
    assert "present_3" in out and "present_4" not in out and out["n_equilibria"].tolist() == [3, 1]
    with pytest.raises(ValueError, match="more than `max_branches` = 2"):
        equilibria_batch([100.0], [8.0], max_branches=2)
    for bad in (0, -1, 2.5, True, "3"):
        with pytest.raises(ValueError, match="`max_branches` must be a positive integer"):
            equilibria_batch([100.0], [8.0], max_branches=bad)
    assert equilibria_batch(np.empty(0), np.empty(0))["n_equilibria"].shape == (0,)


# --------------------------------------------------------------------------- inputs and outputs
@pytest.mark.parametrize(
    "gamma,hinf,name",
    [
        (0.0, 5.0, "gamma"),
        (-1.0, 5.0, "gamma"),
        (math.nan, 5.0, "gamma"),
        (math.inf, 5.0, "gamma"),
        (2e9, 5.0, "gamma"),
        (1.0, 0.0, "hinf"),
        (1.0, 1e-151, "hinf"),
        (1.0, 1e151, "hinf"),
        (1.0, math.nan, "hinf"),
    ],
)
def test_a_bad_element_is_refused_by_name(gamma, hinf, name):
    with pytest.raises(ValueError, match=rf"`{name}` must"):
        equilibria_grid([1.0, gamma, 2.0], [3.0, hinf, 4.0])
    with pytest.raises(ValueError, match=rf"`{name}` must"):
        equilibria_batch([gamma], [hinf])


def test_other_bad_inputs():
    with pytest.raises(ValueError, match="must broadcast"):
        equilibria_grid([1.0, 2.0], [3.0, 4.0, 5.0])
    with pytest.raises(ValueError, match="`gamma` must be real numbers"):
        equilibria_grid(np.array([True, False]), [3.0, 4.0])
    with pytest.raises(ValueError, match="`hinf` must be real numbers"):
        equilibria_grid([1.0], np.array([1 + 2j]))
    with pytest.raises(ValueError, match="`gamma` must be real numbers"):
        equilibria_grid(["1.0"], [3.0])
    with pytest.raises(ValueError, match="`gamma` must be a real number"):
        equilibria_grid(np.array([1.0, "x"], dtype=object), [3.0])
    with pytest.raises(ValueError, match="`dims` must name 1"):
        equilibria_grid([1.0], [3.0], dims=("a", "b"))
    with pytest.raises(ValueError, match="`bending`"):
        equilibria_grid([1.0], [3.0], physics=Physics(bending=1e3))  # above the statics' range
    with pytest.raises(ValueError, match="`adhesion`"):
        equilibria_grid([1.0], [3.0], adhesion=-1.0)


def test_numbers_of_every_type_give_the_same_dataset():
    ref = equilibria_grid(np.array([[100.0], [1.0]]), np.array([[8.0, 2.0]]))
    for g in (
        [[Fraction(100)], [Fraction(1)]],
        np.array([[100], [1]], dtype=np.int32),
        np.array([[100.0], [1.0]], dtype=np.float32),
        np.array([[100.0], [1.0]], dtype=np.longdouble),
    ):
        assert equilibria_grid(g, np.array([[8.0, 2.0]])).identical(ref)
    scalar = equilibria_grid(100.0, 8.0)
    assert scalar.r_m.dims == ("branch",) and int(scalar.n_total) == 3


def test_physics_in_the_attrs_and_the_shorthand():
    a = equilibria_grid([100.0], [8.25], adhesion=0.01)
    b = equilibria_grid([100.0], [8.25], physics=Physics(adhesion=0.01, film=1e-3))
    assert a.identical(b)
    assert a.attrs["adhesion"] == 0.01 and a.attrs["film"] == 0.0 and a.attrs["bending"] == 0.0
    assert "adhesion 0.01" in a.attrs["physics"] and int(a.n_total[0]) == 5
    assert equilibria_grid([1.0], [2.0], dims=("run",)).r_m.dims == ("run", "branch")
    assert ec.equilibria_grid is equilibria_grid


# --------------------------------------------------------------------------- kernels and structures
def test_compiled_branch_functions_are_the_reference_ones():
    rng = np.random.default_rng(2)
    for _ in range(2000):
        g = float(10 ** rng.uniform(-8, 9))
        r, s, q = float(rng.uniform(1e-4, 1.0)), float(1 - 10 ** rng.uniform(-14, -1e-3)), float(rng.uniform(-40, 32))
        sig = math.sqrt(2 * g * 10 ** rng.uniform(-6, 3))
        pairs = [
            (gk.nc_hinf_slope(r, g), (br.noncontact_state(r, g)[1], br.noncontact_dhinf(r, g))),
            (gk.sharp_hinf_slope(s, g), (br.contact_state(s, g)[3], br.contact_dhinf(s, g))),
            (
                gk.adhesive_hinf_slope(q, g, sig),
                (br.adhesive_contact_state(q, g, sig)[3], br.adhesive_contact_dhinf(q, g, sig)),
            ),
        ]
        for got, ref in pairs:
            assert got == pytest.approx(ref, rel=1e-14, nan_ok=True)


def test_compiled_sharp_structure_is_the_python_structure():
    """The piece tables of grid_structure.sharp_tables are structure(gamma, 0)'s: same pieces, folds
    located to FOLD_XTOL (they are computed by the same iterations; equal to round-off here)."""
    rng = np.random.default_rng(11)
    cp = cusp()["gamma"]
    gam = np.concatenate(
        [
            10 ** rng.uniform(-8, 9, 1500),
            cp * (1 + 10 ** rng.uniform(-9, -1, 200)),
            16.36 + rng.uniform(-0.1, 0.1, 100),
            [17.65271104331145, 8 / math.pi**2, 8 / math.pi**2 * (1 + 1e-12), 7.97, 1e9, 1e-300],
        ]
    )
    n, w = gam.size, gs.WIDTH
    code = np.zeros((n, w), np.int64)
    floats = [np.zeros((n, w)) for _ in range(4)]
    flags = [np.zeros((n, w), np.bool_) for _ in range(3)]
    n_pieces, status = np.zeros(n, np.int64), np.zeros(n, np.int8)
    gs.sharp_tables(gam, code, *floats, *flags, n_pieces, status)
    assert not status.any()
    for j, g in enumerate(gam):
        pieces = structure(float(g), 0.0).pieces
        assert n_pieces[j] == len(pieces), g
        for k, p in enumerate(pieces):
            assert code[j, k] == (gk.NONCONTACT if p.branch == BRANCH_NONCONTACT else gk.SHARP)
            assert (flags[0][j, k], flags[1][j, k], flags[2][j, k]) == (p.p_lo_open, p.p_hi_open, p.stable)
            assert (floats[0][j, k], floats[1][j, k]) == pytest.approx((p.p_lo, p.p_hi), rel=1e-12, abs=1e-11)
            assert (floats[2][j, k], floats[3][j, k]) == pytest.approx((p.h_lo, p.h_hi), rel=1e-12)
    # below 8/pi^2, below the cusp, above it, and the upper fold at the onset junction (Gamma ~ 16.4)
    assert {int(x) for x in n_pieces} == {1, 2, 3, 4}
    assert BRANCH_CONTACT in {p.branch for p in structure(100.0, 0.0).pieces}


# --------------------------------------------------------------------------- the regime map
def piece_range_counts(gamma, hinfs, adhesion):
    """The regime map's counting before it used the grid: each piece of the structure holds one
    state for every H_inf in its closed range, less the ends it shares with the previous piece
    and the flooded ends.  An independent count from the same pieces, without roots."""
    n_nc, n_c, n_st = (np.zeros(hinfs.shape, dtype=np.int8) for _ in range(3))
    prev = None
    for p in structure(gamma, adhesion).pieces:
        inside = (hinfs >= min(p.h_lo, p.h_hi)) & (hinfs <= max(p.h_lo, p.h_hi))
        if prev is not None and not prev.p_hi_open and not p.p_lo_open:
            inside &= hinfs != p.h_lo
        if p.p_hi_open:
            inside &= hinfs != p.h_hi
        if p.p_lo_open:
            inside &= hinfs != p.h_lo
        if p.branch == BRANCH_CONTACT:
            n_c += inside
        else:
            n_nc += inside
        n_st += inside & p.stable
        prev = p
    return n_nc, n_c, n_st


@pytest.mark.parametrize("adhesion", [0.0, 0.01, 0.1, 1.0])
def test_regime_map_counts_are_the_piece_range_counts(adhesion):
    grids = [
        (np.geomspace(1e-3, 1e9, 41), np.geomspace(1e-2, 1e6, 43)),
        (np.geomspace(0.05, 1e5, 37), np.geomspace(0.31, 300.0, 41)),
        (np.linspace(7.9, 200.0, 31), np.linspace(4.0, 12.0, 37)),
    ]
    for gam, hin in grids:
        ds = ec.regime_map(gam, hin, adhesion=adhesion)
        for i, g in enumerate(gam):
            n_nc, n_c, n_st = piece_range_counts(float(g), hin, adhesion)
            assert ds.n_noncontact.values[i].tolist() == n_nc.tolist(), g
            assert ds.n_contact.values[i].tolist() == n_c.tolist(), g
            assert ds.n_stable.values[i].tolist() == n_st.tolist(), g
        assert np.array_equal(ds.n_total.values, ds.n_noncontact.values + ds.n_contact.values)


def test_docstring_examples_run():
    import doctest

    import elastocap.statics.grid

    result = doctest.testmod(elastocap.statics.grid)
    assert result.attempted >= 3 and result.failed == 0


def test_grid_of_a_bending_sheet_is_its_equilibria_point_by_point():
    """With bending stiffness the grid solves each point with the sheet's statics: the same
    equilibria (count, stability, R_M, force) as ``equilibria(..., bending=beta)``."""
    from elastocap import equilibria

    physics = Physics(bending=1e-3, adhesion=0.05, edge="pinned")  # five equilibria at (100, 8.233)
    gammas, hinfs = np.array([10.0, 100.0, 1000.0]), np.array([1.0, 5.0, 8.233, 30.0])
    ds = equilibria_grid(gammas[:, None], hinfs, physics=physics)
    assert ds.attrs["bending"] == 1e-3
    for i, g in enumerate(gammas):
        for j, h in enumerate(hinfs):
            ref = equilibria(g, h, physics=physics)
            assert int(ds.n_total[i, j]) == len(ref)
            for k, e in enumerate(ref):
                assert bool(ds.stable[i, j, k]) == e.stable
                assert float(ds.r_m[i, j, k]) == e.r_m and float(ds.force[i, j, k]) == e.force
    assert int(ds.n_total.sel(gamma=100.0, hinf=8.233)) == 5
