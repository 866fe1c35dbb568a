"""Sweep specifications: --param syntax, task ids, validation (no cluster needed)."""

import numpy as np
import pytest

from elastocap.sweep.spec import SweepSpec, parse_param, parse_value, point_id


def test_generators_match_numpy():
    name, vals = parse_param("gamma=logspace:0:4:50")
    assert name == "gamma" and len(vals) == 50
    np.testing.assert_array_equal(vals, np.logspace(0, 4, 50))
    assert vals[0] == 1.0 and vals[-1] == 1e4
    _, vals = parse_param("hinf=linspace:1:20:40")
    np.testing.assert_array_equal(vals, np.linspace(1, 20, 40))
    _, vals = parse_param("g=geomspace:1:100:3")
    np.testing.assert_allclose(vals, [1, 10, 100], rtol=1e-15)
    assert parse_param("n=arange:0:10:2")[1] == [0.0, 2.0, 4.0, 6.0, 8.0]


def test_explicit_lists_and_scalars():
    assert parse_param("gamma=1,10,100") == ("gamma", [1, 10, 100])
    assert parse_param("hinf=2.5") == ("hinf", [2.5])
    assert parse_param("method=bdf,radau") == ("method", ["bdf", "radau"])
    assert parse_value(" 3 ") == 3 and isinstance(parse_value("3"), int)
    assert parse_value("1e3") == 1000.0 and isinstance(parse_value("1e3"), float)


@pytest.mark.parametrize(
    "bad",
    [
        "gamma",
        "=1,2",
        "gamma=",
        "gamma=linspace:1:2",
        "gamma=linspace:1:2:0",
        "gamma=logspace:a:b:3",
        "gamma=linspace:1:2:2.5",
        "1x=3",
        "g=arange:5:1",
    ],
)
def test_bad_params_name_the_option(bad):
    with pytest.raises(ValueError, match="param"):
        parse_param(bad)


def test_point_ids_deterministic_and_distinct():
    a = point_id("equilibria", {"gamma": 10.0, "hinf": 5.0})
    assert a == point_id("equilibria", {"hinf": 5.0, "gamma": 10.0})  # key order irrelevant
    assert len(a) == 16 and int(a, 16) >= 0
    assert a != point_id("equilibria", {"gamma": 10.0, "hinf": 5.000000000000001})  # exact floats
    assert a != point_id("simulate", {"gamma": 10.0, "hinf": 5.0})  # function is part of the id
    spec = SweepSpec("equilibria", axes={"gamma": np.logspace(0, 4, 30), "hinf": np.linspace(1, 20, 30)})
    ids = spec.ids()
    assert len(set(ids)) == 900 and ids == spec.ids()


def test_grid_order_shape_and_roundtrip():
    spec = SweepSpec("selftest", axes={"x": [3, 1, 2], "y": [0.5, 0.25]}, fixed={"sleep": 0})
    assert spec.kind == "grid" and spec.shape == (3, 2)
    pts = list(spec.iter_points())
    assert pts[0] == {"x": 3, "y": 0.5} and pts[1] == {"x": 3, "y": 0.25} and pts[-1] == {"x": 2, "y": 0.25}
    again = SweepSpec.from_json(spec.to_json())
    assert again.to_json() == spec.to_json() and list(again.axes) == ["x", "y"]
    assert again.ids() == spec.ids()
    lst = SweepSpec("selftest", points=[{"x": 1.0}, {"x": 2.0, "y": 3.0}])
    assert lst.kind == "list" and lst.shape == (2,)
    assert SweepSpec.from_json(lst.to_json()).ids() == lst.ids()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(), "exactly one"),
        (dict(axes={"x": [1]}, points=[{"x": 1}]), "exactly one"),
        (dict(axes={"x": []}), "empty"),
        (dict(axes={"x": [1, 1]}), "repeated"),
        (dict(axes={"x": [1.0, float("nan")]}), "finite"),
        (dict(axes={"x": [1]}, fixed={"x": 2}), "both"),
        (dict(points=[{"x": 1}, {"x": 1}]), "more than once"),
        (dict(points=[1, 2]), "dict"),
        (dict(axes={"x": [object()]}), "number"),
    ],
)
def test_spec_validation(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SweepSpec("selftest", **kwargs)
