"""Tables, fold curves, thresholds and capacity of the statics with bending, against the solver."""

from __future__ import annotations

import math

import numpy as np
import pytest

from elastocap.statics.bending import (
    bending_adhesive_capacity,
    bending_branch_table,
    bending_equilibria,
    bending_flooding_height,
    bending_fold_curves,
    bending_fold_points,
    bending_onset_height,
)

GAMMA, BETA = 100.0, 1e-3


def test_branch_table_rows_are_equilibria_and_folds_are_rows():
    df = bending_branch_table(GAMMA, bending=BETA, rows_per_piece=12)
    assert df.fold.sum() == len(bending_fold_points(GAMMA, bending=BETA))
    for _, row in df.iloc[::7].iterrows():
        eqs = bending_equilibria(GAMMA, float(row.hinf), bending=BETA)
        match = [e for e in eqs if abs(e.r_m - row.r_m) < 1e-9 and e.contact == row.contact]
        assert len(match) == 1
        assert match[0].force == pytest.approx(row.force, rel=1e-9)
        assert match[0].stable == row.stable
    assert np.all(df.r_m < 1.0)


def test_fold_curves_are_the_fold_points():
    gammas = [50.0, 200.0]
    fc = bending_fold_curves(gammas, bending=BETA)
    for g in gammas:
        folds = bending_fold_points(g, bending=BETA)
        rows = fc[fc.gamma == g]
        assert list(rows.kind) == [f.kind for f in folds]
        assert np.allclose(rows.hinf, [f.hinf for f in folds], rtol=1e-15)


def test_onset_height_is_where_the_centre_touches():
    h_on = bending_onset_height(GAMMA, bending=BETA)
    sides = [bending_equilibria(GAMMA, h_on * (1 + s * 1e-6), bending=BETA) for s in (-1, 1)]
    touching = [[e for e in side if not e.contact and 0.0 < e.h_center < 1e-4 * h_on] for side in sides]
    barely = [[e for e in side if e.contact and e.log_contact_ratio < -10.0] for side in sides]
    # the curve passes the onset monotonically here: the touching sheet on one side, a contact
    # disc far below the bending length on the other (the contacting branch leaves linearly in theta)
    assert sorted([len(t) for t in touching]) == [0, 1] and sorted([len(b) for b in barely]) == [0, 1]
    assert [len(t) for t in touching] != [len(b) for b in barely]
    assert bending_onset_height(0.5, bending=BETA) is None  # floods before it touches


def test_flooding_height_is_where_the_last_state_reaches_the_clamp():
    h_f = bending_flooding_height(GAMMA, bending=BETA)
    assert bending_equilibria(GAMMA, h_f * (1 - 1e-9), bending=BETA) == []
    last = bending_equilibria(GAMMA, h_f * (1 + 1e-6), bending=BETA)[-1]
    assert last.contact and 0.999 < last.r_m < 1.0


def test_adhesive_capacity_bounds_every_stable_force():
    cap = bending_adhesive_capacity(GAMMA, bending=BETA)
    df = bending_branch_table(GAMMA, bending=BETA, rows_per_piece=30)
    stable = df[df.stable]
    assert cap.force >= stable.force.max() * (1 - 1e-12)
    assert cap.where == "flood" and not cap.attained and cap.r_m == pytest.approx(1.0, abs=1e-9)
    # states just short of flooding come arbitrarily close to it
    h_near = cap.hinf * (1 + 1e-7)
    near = max(e.force for e in bending_equilibria(GAMMA, h_near, bending=BETA) if e.stable)
    assert near < cap.force and near == pytest.approx(cap.force, rel=1e-4)
    assert math.isfinite(cap.hinf)
