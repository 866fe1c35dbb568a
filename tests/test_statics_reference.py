"""Without adhesion the statics reproduce the numbers of version 0.1 bit for bit.

``tests/data/statics_sharp_reference.json`` was written by elastocap 0.1 (commit 5d4e07f, before
the adhesive statics): all equilibria at 248 points (random log-uniform Gamma in [1e-2, 1e5],
H_inf in [0.3, 300], plus the paper's points), the folds and flooding heights at 40 values of
Gamma, three branch tables and a 30 x 30 regime map.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest

import elastocap as ec
from elastocap.statics import branch_table, flooding_height, fold_points, regime_map

REF = json.loads((Path(__file__).parent / "data" / "statics_sharp_reference.json").read_text())
OLD_KIND = {"min": "lower", "max": "upper"}


def test_equilibria_are_bit_for_bit():
    n = 0
    for pt in REF["points"]:
        eqs = ec.equilibria(pt["gamma"], pt["hinf"])
        assert len(eqs) == len(pt["equilibria"])
        for e, r in zip(eqs, pt["equilibria"]):
            for key in ("r_m", "h_m", "c", "force", "energy", "branch_parameter"):
                assert getattr(e, key) == r[key], (pt["gamma"], pt["hinf"], key)
            assert (e.contact, e.stable, e.adhesion) == (r["contact"], r["stable"], 0.0)
            n += 1
    assert n == sum(len(pt["equilibria"]) for pt in REF["points"]) > 200


def test_folds_and_flooding_are_bit_for_bit():
    for ref in REF["folds"]:
        assert flooding_height(ref["gamma"]) == ref["flooding_height"]
        folds = fold_points(ref["gamma"])
        assert [f.kind for f in folds] == [OLD_KIND[f["kind"]] for f in ref["folds"]]
        for f, r in zip(folds, ref["folds"]):
            assert (f.hinf, f.r_m, f.h_m, f.c, f.parameter, f.branch) == \
                (r["hinf"], r["r_m"], r["h_m"], r["c"], r["parameter"], r["branch"])


@pytest.mark.parametrize("gamma", sorted(REF["branch_tables"], key=float))
def test_branch_tables_are_bit_for_bit(gamma):
    df = branch_table(float(gamma), hinf_max=50.0, n=60)
    for key, values in REF["branch_tables"][gamma].items():
        assert df[key].tolist() == values, key


def test_regime_map_is_unchanged():
    m = REF["regime_map"]
    ds = regime_map(np.array(m["gamma"]), np.array(m["hinf"]))
    for key in ("n_noncontact", "n_contact", "n_stable"):
        assert ds[key].values.tolist() == m[key]
    assert math.isclose(ds.attrs["adhesion"], 0.0)
