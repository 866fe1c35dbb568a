"""The ``equilibria`` sweep task on whole batches (the compiled grid statics) against its
point-by-point twin, which calls :func:`elastocap.statics.equilibria` once per point.

* every column agrees to 1e-12 relative (the grid statics repeats the single point's arithmetic;
  the tolerance allows for round-off, not for a different root), with the same absences (NaN);
* near the folds of the regime map (Gamma = 100: 6.7086 < H_inf < 8.3427), at flooding and with
  adhesion, bending and edge given per point or for the whole batch;
* a bad point (out of range, bad physics, more equilibria than the columns hold) fails alone,
  with the message the point-by-point task gives;
* ``flooded`` is "no equilibrium" of the full physics (with bending too).
"""

import math

import numpy as np
import pytest

from elastocap import statics
from elastocap.sweep import load_sweep, run_sweep
from elastocap.sweep.tasks import MAX_BRANCHES, TASKS, equilibria_batched_task, equilibria_task

REL = 1e-12
GAMMA = np.array([1.0, 10.0, 100.0, 100.0, 100.0, 100.0, 100.0, 1e3, 1e4, 0.05, 100.0])
HINF = np.array([2.0, 5.0, 6.70, 6.71, 8.34, 8.35, 2.0, 7.0, 12.0, 0.4, 2.1838])


def _point(kwargs, i):
    """Point ``i``'s physics as a sweep gives it to the point-by-point task: Python scalars."""
    pick = {k: (v[i] if np.ndim(v) else v) for k, v in kwargs.items()}
    return {k: v.item() if isinstance(v, np.generic) else v for k, v in pick.items()}


def _pointwise(gamma, hinf, kwargs):
    """The point-by-point task's columns at each point, or its error text."""
    rows = []
    for i, (g, h) in enumerate(zip(gamma, hinf)):
        try:
            rows.append(equilibria_task(float(g), float(h), **_point(kwargs, i)))
        except Exception as exc:  # noqa: BLE001 - compared with the batched task's error
            rows.append(f"{type(exc).__name__}: {exc}")
    return rows


def _assert_matches(out, rows):
    for i, ref in enumerate(rows):
        if isinstance(ref, str):
            assert out["error"][i] == ref
            continue
        assert out["error"][i] == ""
        for key, want in ref.items():
            got = out[key][i]
            if math.isnan(want):
                assert math.isnan(got), (i, key)
            else:
                assert got == pytest.approx(want, rel=REL, abs=1e-300), (i, key)


@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"adhesion": 0.1},
        {"adhesion": np.array([0.0, 0.1, 0.05, 0.05, 0.0, 0.2, 0.1, 0.0, 0.02, 0.0, 0.3])},
        {"adhesion": 0.05, "bending": 1e-3},
        {"adhesion": 0.05, "bending": 1e-3, "edge": np.array(["pinned", "clamped"] * 5 + ["pinned"], dtype=object)},
    ],
    ids=["membrane", "adhesion", "adhesion-per-point", "bending", "edge-per-point"],
)
def test_batched_equilibria_match_the_point_by_point_task(kwargs):
    out = equilibria_batched_task(GAMMA, HINF, **kwargs)
    assert set(out) == set(TASKS["equilibria"].outputs) | {"error"}
    _assert_matches(out, _pointwise(GAMMA, HINF, kwargs))


def test_the_regime_maps_counts_and_an_independent_identity():
    """Three equilibria at Gamma = 100 between the folds 6.7086 and 8.3427, one outside, none
    below flooding; each force is eq:AdhesForce's second form of the stored R_M and H_M."""
    out = equilibria_batched_task(GAMMA, HINF)
    assert out["n_equilibria"][2:6].tolist() == [1, 3, 3, 1]
    assert out["n_equilibria"][6] == 0 and out["flooded"][6] == 1
    for k in range(MAX_BRANCHES):
        rm, hm, f = out[f"r_m_{k}"], out[f"h_m_{k}"], out[f"force_{k}"]
        ok = ~np.isnan(f)
        np.testing.assert_allclose(f[ok], 2 * np.pi / GAMMA[ok] * (hm[ok] - HINF[ok]) / np.log(rm[ok]), rtol=1e-8)


def test_a_bad_point_fails_alone_with_the_point_by_point_message():
    gamma = np.array([100.0, -1.0, 100.0, 100.0, 100.0])
    hinf = np.array([8.0, 5.0, 0.0, 8.0, 8.233])
    adhesion = np.array([0.0, 0.0, 0.0, -0.1, 0.05])
    kwargs = {"adhesion": adhesion, "bending": np.array([0.0, 0.0, 0.0, 0.0, 1e-3]), "edge": "pinned"}
    out = equilibria_batched_task(gamma, hinf, **kwargs)
    rows = _pointwise(gamma, hinf, kwargs)
    assert [isinstance(r, str) for r in rows] == [False, True, True, True, True]
    assert "`gamma`" in rows[1] and "`hinf`" in rows[2] and "`adhesion`" in rows[3]
    assert "5 equilibria" in rows[4] and "at most 3 expected" in rows[4]  # the sheet's corner folds
    _assert_matches(out, rows)
    assert out["n_equilibria"][0] == 3


def test_flooded_is_no_equilibrium_of_the_full_physics():
    physics = statics.equilibria(100.0, 2.0, adhesion=0.05, bending=1e-3)
    out = equilibria_batched_task(np.array([100.0]), np.array([2.0]), adhesion=0.05, bending=1e-3)
    assert out["n_equilibria"][0] == len(physics) > 0 and out["flooded"][0] == 0.0
    assert statics.flooded(100.0, 2.0, 0.05)  # the membrane floods there: the sheet does not


def test_a_sweep_with_adhesion_as_an_axis_and_the_edge_as_a_string(tmp_path):
    grid = {"gamma": [10.0, 100.0], "hinf": [2.0, 7.0, 8.0], "adhesion": [0.0, 0.05]}
    rep = run_sweep(
        "equilibria",
        grid=grid,
        fixed={"bending": 1e-4, "edge": "pinned"},
        store=tmp_path / "s",
        workers=1,
        batch_size=5,
        progress=False,
    )
    assert rep.n_batches == 3 and rep.n_run == 12
    ds = load_sweep(tmp_path / "s")
    for g in grid["gamma"]:
        for h in grid["hinf"]:
            for w in grid["adhesion"]:
                p = ds.sel(gamma=g, hinf=h, adhesion=w)
                try:
                    ref = equilibria_task(g, h, adhesion=w, bending=1e-4, edge="pinned")
                except RuntimeError as exc:
                    assert str(p.status.values) == "failed" and str(exc) in str(p.error.values)
                    continue
                assert str(p.status.values) == "ok"
                for key, want in ref.items():
                    if math.isnan(want):
                        assert math.isnan(float(p[key]))
                    else:
                        assert float(p[key]) == pytest.approx(want, rel=REL, abs=1e-300), key


def test_id_text_is_the_joined_id_strings():
    """The manifest's and the batch names' text of task ids, written without a string per id."""
    from elastocap.sweep.spec import id_strings, id_text

    ids = np.array([0, 1, 2**64 - 1, 0x0123456789ABCDEF], dtype=np.uint64)
    hexes = id_strings(ids)
    assert id_text(ids) == ",".join(hexes)
    assert id_text(ids, quote='"') == ",".join(f'"{h}"' for h in hexes)
    assert id_text(ids, sep="") == "".join(hexes) and id_text(ids[:0]) == ""


def test_a_list_whose_points_give_different_parameters_runs_batched(tmp_path):
    """A point of a list that does not give ``adhesion`` gets the task's default (the membrane
    without adhesion), as it did point by point; selftest_batched's ``y`` its default 0."""
    from elastocap.sweep.spec import SweepSpec
    from elastocap.sweep.tasks import task_defaults

    spec = SweepSpec("selftest_batched", points=[{"x": 1.0, "y": 2.0}, {"x": 3.0}])
    cols = spec.columns_at([0, 1], task_defaults(TASKS["selftest_batched"]))
    assert cols["y"].tolist() == [2.0, 0.0]
    with pytest.raises(ValueError, match="`y` is missing"):
        spec.columns_at([0, 1])
    pts = [{"gamma": 100.0, "hinf": 8.0}, {"gamma": 100.0, "hinf": 8.0, "adhesion": 0.1}, {"gamma": 10.0, "hinf": 5.0}]
    run_sweep("equilibria", points=pts, store=tmp_path / "s", workers=1, progress=False)
    ds = load_sweep(tmp_path / "s")
    assert list(ds.status.values) == ["ok"] * 3
    for i, p in enumerate(pts):
        for key, want in equilibria_task(**p).items():
            got = float(ds[key].values[i])
            assert (math.isnan(got) and math.isnan(want)) or got == pytest.approx(want, rel=REL), (i, key)
