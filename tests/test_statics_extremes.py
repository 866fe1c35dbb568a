"""Statics at extreme inputs: a correct answer (checked against asymptotics and 50-digit residuals)
or a ValueError naming the representable range; strict JSON on the command line."""

import json
import math
from decimal import Decimal, getcontext

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import elastocap as ec
from elastocap.cli import main
from elastocap.params import GAMMA_MAX, HINF_MAX, HINF_MIN


def small_drop_excess(gamma, hinf):
    """First order of F/F_rigid - 1 in Gamma: (Gamma / (pi H^3)) (1/4 + log(pi H)) (exact in the rigid limit)."""
    return gamma / math.pi / hinf / hinf / hinf * (0.25 + math.log(math.pi * hinf))


def residual(e):
    """Relative residual of the governing equations in 50 digits: volume and clamp height without
    contact (eq:RmTrans combines them, but is ill-conditioned for small drops), the generalised
    eq:ContactCondition-eq:ContactVol in contact."""
    getcontext().prec = 50
    g, h, r, hm, c = (Decimal(x) for x in (e.gamma, e.hinf, e.r_m, e.h_m, e.c))
    pi = Decimal(math.pi)
    if not e.contact:  # eq:VolND with the parabolic profile of eq:EqlEqn, and slope continuity at R_M
        vol = pi * r * r * hm - pi * g * r**4 / (4 * hm)
        grad = hm - g * r * r / hm * r.ln()
        return float(max(abs(1 - vol), abs((h - grad) / h)))
    sig = (2 * g * Decimal(e.adhesion)).sqrt()
    lc = (c / r).ln()
    cond = g / (2 * hm) * (r * r - c * c + 2 * c * c * lc) - sig * c * lc
    grad = hm - (g / hm * (r * r - c * c) + sig * c) * r.ln()
    vol = pi * g / hm * ((r**4 - c**4) / 4 + c * c * r * r * lc) + pi * sig * c * (-r * r * lc - (r * r - c * c) / 2)
    return float(max(abs((hm - cond) / hm), abs((h - grad) / h), abs(1 - vol)))


def check_answer(gamma, hinf, adhesion=0.0, tol=1e-10):
    eqs = ec.equilibria(gamma, hinf, adhesion=adhesion)
    f_rigid = ec.rigid_force(hinf)
    assert math.isfinite(f_rigid) and f_rigid > 0.0
    for e in eqs:
        for key in ("r_m", "h_m", "c", "force", "energy"):
            assert math.isfinite(getattr(e, key)), key
        assert 0.0 < e.r_m < 1.0 and 0.0 <= e.c < e.r_m and e.force > 0.0
        assert residual(e) < tol, e
    if eqs:
        assert any(e.stable for e in eqs)
    eps = small_drop_excess(gamma, hinf)
    if 0.0 < eps < 1e-3 and eqs:
        ratio = eqs[0].force / f_rigid
        assert abs(ratio - 1.0 - eps) <= 10.0 * eps * eps + 1e-13
    return eqs


@settings(max_examples=150, deadline=None)
@given(lg=st.floats(-8, 8), lh=st.floats(-3, 6))
def test_log_uniform_inputs_get_correct_answers(lg, lh):
    check_answer(10**lg, 10**lh)


@settings(max_examples=60, deadline=None)
@given(lg=st.floats(-8, 8), lh=st.floats(-3, 6), lw=st.floats(-8, 4))
def test_log_uniform_inputs_with_adhesion(lg, lh, lw):
    check_answer(10**lg, 10**lh, 10**lw)


@settings(max_examples=60, deadline=None)
@given(lg=st.floats(-150, math.log10(GAMMA_MAX)), lh=st.floats(6, 150))
def test_beyond_the_lab_range_the_rigid_and_small_drop_limits_hold(lg, lh):
    """Up to H_inf = 1e150: F/F_rigid = 1 + (Gamma/(pi H^3))(1/4 + log(pi H)) + O(eps^2) (v0.1 was wrong above 1e25)."""
    eqs = check_answer(10**lg, 10**lh)
    assert eqs and not eqs[0].contact


def test_the_regression_cases_of_version_0_1():
    for hinf in (1e25, 1e30, 1e60, 1e100, 1e150):
        e = ec.equilibria(1.0, hinf)[0]
        assert e.force / ec.rigid_force(hinf) == pytest.approx(1.0, rel=1e-14)
        assert e.r_m == pytest.approx(1 / math.sqrt(math.pi * hinf), rel=1e-14)
    assert ec.equilibria(1.0, 1e-150) == [] and ec.rigid_force(1e-150) == pytest.approx(2e300, rel=1e-15)
    assert check_answer(1e-300, 3.0)[0].force == pytest.approx(2 / 9, rel=1e-14)


@pytest.mark.parametrize(
    "gamma,hinf,name",
    [(2e9, 1.0, "gamma"), (1e300, 5.0, "gamma"), (1.0, 1e151, "hinf"), (1.0, 1e-151, "hinf"), (1.0, 5e-324, "hinf")],
)
def test_outside_the_representable_range_is_refused_by_name(gamma, hinf, name):
    with pytest.raises(ValueError, match=rf"`{name}` must .*representable range"):
        ec.equilibria(gamma, hinf)
    with pytest.raises(ValueError, match="representable range"):
        ec.rigid_force(hinf) if name == "hinf" else ec.fold_points(gamma)


def test_edges_of_the_range_are_answered():
    assert (GAMMA_MAX, HINF_MIN, HINF_MAX) == (1e9, 1e-150, 1e150)
    for hinf in (124.0, 200.0, 1e3, 1e4):
        check_answer(GAMMA_MAX, hinf, tol=2e-10)
        check_answer(GAMMA_MAX, hinf, adhesion=1e4, tol=2e-10)
    assert ec.flooding_height(GAMMA_MAX) == pytest.approx(122.9, rel=1e-3)  # ~ Gamma^(1/4)


def _strict_loads(text):
    def bad_constant(name):
        raise ValueError(f"non-standard JSON token {name}")

    return json.loads(text, parse_constant=bad_constant)


@pytest.mark.parametrize(
    "args",
    [
        ["--gamma", "1e-8", "--hinf", "1e150"],
        ["--gamma", "1e9", "--hinf", "1e-150"],
        ["--gamma", "100", "--hinf", "8.25", "--adhesion", "0.01"],
    ],
)
def test_cli_json_is_strict(args, capsys):
    assert main(["equilibria", *args, "--json"]) == 0
    out = _strict_loads(capsys.readouterr().out)
    assert out["adhesion"] == (0.01 if "--adhesion" in args else 0.0)
    assert all(math.isfinite(e["force"]) for e in out["equilibria"])


@pytest.mark.parametrize(
    "args,fragment",
    [
        (["--gamma", "1", "--hinf", "1e-200"], "representable range"),
        (["--gamma", "1e20", "--hinf", "5"], "representable range"),
        (["--gamma", "1", "--hinf", "5", "--adhesion", "-1"], "--adhesion must be a finite number >= 0"),
        (["--gamma", "1", "--hinf", "5", "--adhesion", "inf"], "--adhesion must be a finite number >= 0"),
    ],
)
def test_cli_refuses_with_one_line(args, fragment, capsys):
    assert main(["equilibria", *args]) == 2
    err = capsys.readouterr().err
    assert fragment in err and len(err.strip().splitlines()) == 1


def test_print_json_maps_non_finite_values_to_null(capsys):
    import numpy as np

    from elastocap.cli._common import print_json

    print_json({"a": math.inf, "b": [np.float64(math.nan), 1.5], "c": np.int64(3)})
    assert _strict_loads(capsys.readouterr().out) == {"a": None, "b": [None, 1.5], "c": 3}


def test_huge_adhesion_is_refused_without_floating_point_warnings():
    """W = 1e308 overflows the adhesive grid: a clear refusal, and no numpy warning on the way
    (found by the CLI fuzz test: 'invalid value encountered in divide' leaked first)."""
    import warnings

    from elastocap import equilibria

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match=r"`adhesion` .* <= 1e\+300, got 1e\+308"):
            equilibria(1.0, 1.0, adhesion=1e308)  # refused by the range of Physics
        with pytest.raises(ValueError, match="representable range"):
            equilibria(1e9, 1.0, adhesion=1e300)  # inside it, but Gamma W overflows the grid
