"""Every public entry point gives the same answer whatever numeric type carries a number.

Numbers are converted once, at the public boundary (``elastocap.params.as_float``); before
that, ``simulate(np.int64(100), ...)`` skipped the default mesh's neck refinement (an
``isinstance(gamma, (int, float))`` test) and moved F by 0.4 %.  The values below are exactly
representable in every type, so "the same answer" means equal results (compared by ``==`` on
results computed in this process by the same code, which is exact on any machine).
"""

from fractions import Fraction

import numpy as np
import pytest

import elastocap as ec
from elastocap import Physics
from elastocap.detachment import optimal_detachment, peel_then_yank, yank
from elastocap.dynamics import growth_rate
from elastocap.params import as_float
from elastocap.statics import (
    adhesive_capacity,
    branch_table,
    classify,
    contact_loss_gamma,
    contact_onset_height,
    flood_reason,
    flooding_height,
    fold_of,
    fold_points,
    regime_map,
    trapped_pocket_equilibria,
)

TYPES = [
    int,
    float,
    np.int64,
    np.int32,
    np.uint16,
    np.float32,
    np.float64,
    np.longdouble,
    Fraction,
    lambda x: np.asarray(x, dtype=float),
]
IDS = ["int", "float", "int64", "int32", "uint16", "float32", "float64", "longdouble", "Fraction", "0-d array"]


def _key(value):
    """A comparable form of a result (dataclasses compare by value; frames and arrays by content)."""
    if hasattr(value, "to_dict") and hasattr(value, "columns"):
        return value.to_dict("list")
    if hasattr(value, "to_dict") and hasattr(value, "data_vars"):
        return value.to_dict()
    if hasattr(value, "as_dict"):
        return value.as_dict()
    if isinstance(value, list):
        return [_key(v) for v in value]
    return value


CALLS = {
    "equilibria": lambda g, h: ec.equilibria(g, h),
    "equilibria with adhesion": lambda g, h: ec.equilibria(g, h, adhesion=h / 80),
    "physics object": lambda g, h: ec.equilibria(g, h, physics=Physics(adhesion=h / 80, film=h / 8000)),
    "flooded": lambda g, h: ec.flooded(g, h),
    "flood_reason": lambda g, h: flood_reason(g, h / 4),
    "fold_points": lambda g, h: fold_points(g),
    "fold_of": lambda g, h: fold_of(g, "upper"),
    "flooding_height": lambda g, h: flooding_height(g),
    "contact_onset_height": lambda g, h: contact_onset_height(g),
    "adhesive_capacity": lambda g, h: adhesive_capacity(g),
    "contact_loss_gamma": lambda g, h: contact_loss_gamma(h),
    "branch_table": lambda g, h: branch_table(g, hinf_max=10 * h, n=20),
    "regime_map": lambda g, h: regime_map([g, 10 * g], [h, 2 * h]),
    "classify": lambda g, h: classify(g, h),
    "trapped_pocket_equilibria": lambda g, h: trapped_pocket_equilibria(g, h, h / 80, h / 80),
    "rigid_force": lambda g, h: ec.rigid_force(h),
    "growth_rate": lambda g, h: growth_rate(ec.equilibria(g / 100, h)[0], method="spectral"),
    "yank": lambda g, h: yank(g, h),
    "peel_then_yank": lambda g, h: peel_then_yank(g, h, g / 4),
    "optimal_detachment": lambda g, h: optimal_detachment(g, h, n_scan=6),
    "simulate": lambda g, h: ec.simulate(g, h, h / 5, mesh=30).force[-1],
    "simulate with physics": lambda g, h: ec.simulate(g, h, h / 5, mesh=30, physics=Physics(film=h / 5000)).force[-1],
    "dimple_prediction": lambda g, h: (
        ec.dimple_prediction(g, h).as_dict()
        if hasattr(ec.dimple_prediction(g, h), "as_dict")
        else vars(ec.dimple_prediction(g, h))
    ),
}


@pytest.mark.parametrize("name", list(CALLS))
def test_results_do_not_depend_on_the_numeric_type(name):
    call = CALLS[name]
    reference = _key(call(100.0, 5.0))
    for make, label in zip(TYPES, IDS):
        assert _key(call(make(100), make(5))) == reference, label


def test_simulate_with_a_numpy_gamma_refines_the_neck_like_a_float():
    """The regression itself: the default mesh of np.int64(100) is the float's (neck refined)."""
    a = ec.simulate(np.int64(100), 5, 1.0, mesh=30)
    b = ec.simulate(100.0, 5.0, 1.0, mesh=30)
    assert np.array_equal(a.mesh.nodes, b.mesh.nodes) and a.force[-1] == b.force[-1]


@pytest.mark.parametrize("bad", [True, np.bool_(False), "5", 1 + 0j, [5.0], np.array([5.0, 6.0]), None])
def test_non_numbers_are_refused_naming_the_parameter(bad):
    with pytest.raises(ValueError, match="`hinf`"):
        ec.equilibria(100.0, bad)
    with pytest.raises(ValueError, match="`gamma`"):
        ec.simulate(bad, 5.0, 1.0)
    with pytest.raises(ValueError, match="`adhesion`"):
        Physics(adhesion=bad)


def test_as_float_is_exact_and_names_the_parameter():
    assert as_float("x", Fraction(1, 3)) == 1 / 3
    assert as_float("x", np.float32(0.1)) == float(np.float32(0.1))
    assert as_float("x", 10**400) == float("inf")  # refused by the range check, not an OverflowError
    with pytest.raises(ValueError, match="`x` must be a real number"):
        as_float("x", "1")
