"""Without adhesion the statics reproduce the numbers of version 0.1 to a few ulp.

``tests/data/statics_sharp_reference.json`` was written by elastocap 0.1 (commit 5d4e07f, before
the adhesive statics): all equilibria at 248 points (random log-uniform Gamma in [1e-2, 1e5],
H_inf in [0.3, 300], plus the paper's points), the folds and flooding heights at 40 values of
Gamma, three branch tables and a 30 x 30 regime map.

Exact equality across machines and library builds is not a property of floating-point code:
with numpy 2.4.6 and scipy 1.17.1 on x86-64 (the project's machine, and a fresh clone elsewhere)
the equilibria and folds still match exactly, but one or two rows of the branch tables at
Gamma = 100 and 1e4 differ by 1-3 ulp (H_inf = 4.6674412251098625 against 4.667441225109864).
The numbers are therefore held to :data:`MAX_ULP` units in the last place; the counts, flags and
branch names stay exact.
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
#: largest difference allowed, in units of the last place of the largest reference value compared
#: together (a table column, the equilibria of one point).  Measured: at most 3 (the energy, a sum
#: of O(1) terms, differed by 18 ulp of its own smaller values, 1.1 ulp of the column's largest)
MAX_ULP = 4


def ulps(actual, expected) -> float:
    """``max |actual - expected|`` in units of the last place of the largest ``|expected|``."""
    a, b = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    diff = float(np.max(np.abs(a - b), initial=0.0))
    return 0.0 if diff == 0.0 else diff / float(np.spacing(np.max(np.abs(b))))


def assert_ulp_close(actual, expected, context):
    assert np.shape(actual) == np.shape(expected), context
    assert ulps(actual, expected) <= MAX_ULP, (context, actual, expected)


def test_ulps_measures_units_in_the_last_place():
    x = 4.667441225109864
    assert ulps(x, np.nextafter(x, 0.0)) == 1.0 and ulps(x, x) == 0.0 and ulps(0.0, 0.0) == 0.0
    assert ulps(x, x * (1 + 1e-12)) > 1000


def test_equilibria_match_version_0_1():
    n = 0
    for pt in REF["points"]:
        eqs = ec.equilibria(pt["gamma"], pt["hinf"])
        assert len(eqs) == len(pt["equilibria"])
        for key in ("r_m", "h_m", "c", "force", "energy", "branch_parameter"):
            assert_ulp_close(
                [getattr(e, key) for e in eqs], [r[key] for r in pt["equilibria"]], (pt["gamma"], pt["hinf"], key)
            )
        for e, r in zip(eqs, pt["equilibria"]):
            assert (e.contact, e.stable, e.adhesion) == (r["contact"], r["stable"], 0.0)
            n += 1
    assert n == sum(len(pt["equilibria"]) for pt in REF["points"]) > 200


def test_folds_and_flooding_match_version_0_1():
    for ref in REF["folds"]:
        assert_ulp_close(flooding_height(ref["gamma"]), ref["flooding_height"], ref["gamma"])
        folds = fold_points(ref["gamma"])
        assert [f.kind for f in folds] == [OLD_KIND[f["kind"]] for f in ref["folds"]]
        for f, r in zip(folds, ref["folds"]):
            assert f.branch == r["branch"]
            for key in ("hinf", "r_m", "h_m", "c", "parameter"):
                assert_ulp_close(getattr(f, key), r[key], (ref["gamma"], f.kind, key))


@pytest.mark.parametrize("gamma", sorted(REF["branch_tables"], key=float))
def test_branch_tables_match_version_0_1(gamma):
    df = branch_table(float(gamma), hinf_max=50.0, n=60)
    for key, values in REF["branch_tables"][gamma].items():
        if isinstance(values[0], bool):
            assert df[key].tolist() == values, key
        else:
            assert_ulp_close(df[key].to_numpy(dtype=float), values, (gamma, key))


def test_regime_map_is_unchanged():
    m = REF["regime_map"]
    ds = regime_map(np.array(m["gamma"]), np.array(m["hinf"]))
    for key in ("n_noncontact", "n_contact", "n_stable"):
        assert ds[key].values.tolist() == m[key]
    assert math.isclose(ds.attrs["adhesion"], 0.0)
