"""Folds, branch tables, the regime map and the no-root-missed property."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import elastocap as ec
from elastocap.statics import branches as br
from elastocap.statics import regime


def brute_force_count(gamma, hinf, n=200_001):
    """Count sign changes of H_inf(parameter) - hinf on a very fine grid of both branches."""
    r_on = br.onset_radius(gamma)
    r = np.geomspace(1e-4, min(1.0, r_on), n)
    _, h_nc = br.noncontact_state(r, gamma)
    vals = [h_nc - hinf]
    if r_on < 1.0:
        s = np.linspace(0.0, 0.999999, n)
        r_c, _, _, h_c = br.contact_state(s, gamma)
        vals.append((h_c - hinf)[r_c < 1.0])
    f = np.concatenate(vals)
    return int(np.sum(np.sign(f[1:]) * np.sign(f[:-1]) < 0))


@settings(max_examples=60, deadline=None)
@given(lg=st.floats(-2.0, 5.0), lh=st.floats(-0.45, 2.5))
def test_no_root_missed_against_dense_scan(lg, lh):
    gamma, hinf = 10.0**lg, 10.0**lh
    assert len(ec.equilibria(gamma, hinf)) == brute_force_count(gamma, hinf)


@settings(max_examples=40, deadline=None)
@given(lg=st.floats(0.905, 5.0), frac=st.floats(0.0, 1.0))
def test_no_root_missed_inside_the_three_solution_band(lg, frac):
    """Points drawn between the two folds, where roots crowd: three, always."""
    gamma = 10.0**lg
    folds = ec.fold_points(gamma)
    lo, hi = folds[0].hinf, folds[1].hinf
    hinf = lo + (hi - lo) * (0.001 + 0.998 * frac)
    eqs = ec.equilibria(gamma, hinf)
    assert len(eqs) == 3 == brute_force_count(gamma, hinf)
    assert [e.stable for e in eqs] == [True, False, True]


def test_folds_are_exact_extrema():
    for gamma in (8.5, 10.0, 30.0, 100.0, 1e3, 1e4, 1e5):
        folds = ec.fold_points(gamma)
        assert [f.kind for f in folds] == ["lower", "upper"]
        for f in folds:
            d = (
                br.noncontact_dhinf(f.parameter, gamma)
                if f.branch == "non-contact"
                else br.contact_dhinf(f.parameter, gamma)
            )
            # |dH/dp| at the fold relative to its typical size away from it
            assert abs(d) < 1e-9 * max(1.0, f.hinf)
            # H_inf 1e-10 beyond the fold value has one equilibrium fewer than 1e-10 inside
            sgn = -1 if f.kind == "lower" else 1
            n_in = len(ec.equilibria(gamma, f.hinf - sgn * 1e-9 * f.hinf))
            n_out = len(ec.equilibria(gamma, f.hinf + sgn * 1e-9 * f.hinf))
            assert n_in - n_out == 2


def test_paper_values_at_gamma_100():
    lower, upper = ec.fold_points(100)
    assert lower.hinf == pytest.approx(6.708577226, rel=1e-9)
    assert upper.hinf == pytest.approx(8.342713977, rel=1e-9)
    assert not lower.c and upper.c > 0  # lower fold out of contact, upper fold in contact


def test_no_folds_below_the_cusp_and_cusp_is_double_root():
    cp = regime.cusp()
    assert 7.9 < cp["gamma"] < 8.0
    assert ec.fold_points(cp["gamma"] * 0.999) == []
    assert len(ec.fold_points(cp["gamma"] * 1.0001)) == 2
    assert abs(br.noncontact_dhinf(cp["r_m"], cp["gamma"])) < 1e-9


def test_branch_tables_rows_solve_the_equations_and_mark_stability():
    df = ec.branch_table(100.0, hinf_max=20.0, n=300)
    assert df.fold.sum() == 2
    for row in df.sample(40, random_state=1).itertuples():
        eqs = ec.equilibria(100.0, row.hinf)
        match = min(eqs, key=lambda e: abs(e.r_m - row.r_m))
        assert match.r_m == pytest.approx(row.r_m, rel=1e-9, abs=1e-12)
        assert match.force == pytest.approx(row.force, rel=1e-9)
        if not row.fold:
            assert match.stable == row.stable
    # monotone R_M along the curve, stable-unstable-stable pattern
    assert np.all(np.diff(df.r_m) > 0)
    pattern = [k for k, _ in __import__("itertools").groupby(df.stable)]
    assert pattern == [True, False, True]

    dg = ec.branch_table_gamma(5.0, n=300)
    assert dg.fold.sum() == 2
    for row in dg[~dg.fold].sample(40, random_state=2).itertuples():
        eqs = ec.equilibria(row.gamma, 5.0)
        match = min(eqs, key=lambda e: abs(e.r_m - row.r_m))
        assert match.r_m == pytest.approx(row.r_m, rel=1e-8)
        assert match.stable == row.stable and match.contact == row.contact
    for row in dg[dg.fold].itertuples():
        folds = ec.fold_points(row.gamma)
        assert min(abs(f.hinf - 5.0) for f in folds) < 1e-9


def test_regime_map_agrees_with_equilibria_and_boundaries():
    g = np.geomspace(0.05, 1e5, 37)
    h = np.geomspace(0.31, 300.0, 41)
    ds = ec.regime_map(g, h)
    for i in range(0, g.size, 3):
        for j in range(0, h.size, 4):
            eqs = ec.equilibria(float(g[i]), float(h[j]))
            assert int(ds.n_total[i, j]) == len(eqs)
            assert int(ds.n_contact[i, j]) == sum(e.contact for e in eqs)
            assert int(ds.n_stable[i, j]) == sum(e.stable for e in eqs)
    assert set(np.unique(ds.n_total)) == {0, 1, 3}
    # flooding curve: R_M = 1 exactly there
    fl = ec.statics.flood_curve(0.1, 1e4, 60)
    for row in fl.sample(12, random_state=0).itertuples():
        above = ec.equilibria(row.gamma, row.hinf * (1 + 1e-9))
        assert ec.flooded(row.gamma, row.hinf * (1 - 1e-9))
        assert above[-1].r_m == pytest.approx(1.0, abs=1e-6)
    # onset curve: H(0) = 0 and C = 0 there
    on = ec.statics.onset_curve(np.geomspace(1.0, 1e4, 9))
    for row in on.itertuples():
        e = min(ec.equilibria(row.gamma, row.hinf), key=lambda e: abs(e.r_m - row.r_m))
        assert e.h_center == pytest.approx(0.0, abs=1e-8) and e.c < 1e-6
    # fold curves: lower below upper, both start at the cusp
    fc = ec.statics.fold_curves(1e4, 60)
    lo = fc[fc.fold == "lower"].reset_index()
    up = fc[fc.fold == "upper"].reset_index()
    assert np.all(up.hinf.iloc[1:].to_numpy() > lo.hinf.iloc[1:].to_numpy())
    assert ec.statics.classify(100, 8) == "3 (1 C + 2 NC)"
    assert ec.statics.classify(100, 8.3) == "3 (2 C + 1 NC)"
    assert ec.statics.classify(100, 5) == "1 C"
    assert ec.statics.classify(1, 5) == "1 NC"
    assert ec.statics.classify(100, 1) == "flooded"


@pytest.mark.parametrize("gamma", [16.3, 16.36, 16.3612, 16.362, 16.4, 17.0])
def test_upper_fold_crossing_the_contact_onset(gamma):
    """Near Gamma ~ 16.36 the upper fold moves from the non-contacting to the contacting branch."""
    lo, hi = (f.hinf for f in ec.fold_points(gamma))
    for hinf in np.linspace(lo, hi, 9)[1:-1]:
        assert len(ec.equilibria(gamma, hinf)) == 3 == brute_force_count(gamma, hinf, 100_001)


def test_fold_kinds_next_to_the_contact_onset_junction():
    """At Gamma = 17.6527... the upper fold sits ~4e-9 (in s) from the junction: H_inf values tie
    to round-off there, so the fold kind must come from the derivative sign (found by the
    detachment engineer)."""
    for gamma in (17.65271104331145, 16.4, 20.0, 100.0):
        assert [f.kind for f in ec.fold_points(gamma)] == ["lower", "upper"]
    fc = ec.statics.fold_curves(1e3, 120)
    for _g, sub in fc.groupby("gamma"):
        assert sorted(sub.fold) == ["lower", "upper"]
        assert sub[sub.fold == "lower"].hinf.iloc[0] <= sub[sub.fold == "upper"].hinf.iloc[0]
