"""Tests of :func:`elastocap.lab.fit`: estimates, standard errors, identifiability flags.

Every record is made by the forward model (:func:`elastocap.lab.synthetic_record`) with known
fields and noise, on the coarse protocols of ``tests/fit_cases.py``; the 20-seed coverage test of
the 95 % intervals is ``tests/test_fit_coverage.py`` (slow).
"""

import math

import numpy as np
import pytest
from fit_cases import (
    RETRACT,
    RETRACT_NOISE,
    RETRACT_START,
    RETRACT_TIMES,
    RETRACT_TRUTH,
    SHORT_HOLD,
    SHORT_HOLD_TIMES,
    protocol_file,
)

from elastocap.lab import fit, read_protocol, synthetic_record
from elastocap.lab.protocol import Protocol

TENSION = 4.9  # N/m, the experiment-1 preset


@pytest.fixture(scope="module")
def hold(tmp_path_factory):
    return protocol_file(tmp_path_factory.mktemp("fit"), SHORT_HOLD)


@pytest.fixture(scope="module")
def slope(hold):
    """dF/dT [N per N/m] at the record's times, by central differences of noise-free records
    (independent of the fit's Jacobian, covariance and SVD)."""
    protocol, options = read_protocol(hold)

    def force(tension):
        p = Protocol(protocol.steps, protocol.system.with_(tension=tension))
        return synthetic_record(p, SHORT_HOLD_TIMES, options=options).force

    h = 1e-3 * TENSION
    return (force(TENSION + h) - force(TENSION - h)) / (2 * h)


def _expected_se(slope, noise):
    """Linear least squares with a known sigma: SE = sigma / sqrt(sum (dF/dT)^2)."""
    return noise / math.sqrt(float(slope @ slope))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_one_field_within_three_standard_errors_and_se_as_linear_theory(hold, slope, seed):
    noise = 5e-6  # N, about 1 % of the 0.42 mN the hold reaches
    rec = synthetic_record(hold, SHORT_HOLD_TIMES, noise=noise, sigma=True, seed=seed)
    res = fit(rec, hold, "tension", start={"tension": "6 N/m"}, check=False)
    assert res.converged and not res.flags
    se = res.std_error["tension"]
    assert se == pytest.approx(_expected_se(slope, noise), rel=0.05)
    assert abs(res.estimate["tension"] - TENSION) < 3 * se
    lo, hi = res.interval["tension"]
    assert lo < res.estimate["tension"] < hi
    # the interval is estimate * exp(+-1.96 SE_z), SE_z = SE / estimate (module docstring of fitting)
    assert math.log(hi / lo) == pytest.approx(2 * 1.959964 * se / res.estimate["tension"], rel=1e-6)


def test_standard_error_grows_with_the_noise_and_shrinks_as_one_over_sqrt_n(hold, slope):
    def se(noise, times, seed=3):
        rec = synthetic_record(hold, times, noise=noise, seed=seed)  # no sigma: estimated from the residual
        return fit(rec, hold, "tension", check=False).std_error["tension"]

    base = se(5e-6, SHORT_HOLD_TIMES)
    louder = se(2e-5, SHORT_HOLD_TIMES)
    # the noise is estimated from 20 residuals: each SE is within ~30 % of sigma-known theory
    assert base == pytest.approx(_expected_se(slope, 5e-6), rel=0.35)
    assert louder / base == pytest.approx(4.0, rel=0.35)
    denser = se(5e-6, np.linspace(0.0, 4.0, 81))  # 4x the samples of the same curve
    assert base / denser == pytest.approx(2.0, rel=0.35)


def test_ratio_only_record_is_flagged_not_reported_as_precise(hold):
    """On the short hold the force depends mostly on viscosity / tension (eq:PDE): correlation > 0.95."""
    rec = synthetic_record(hold, SHORT_HOLD_TIMES, noise=5e-6, seed=4)
    res = fit(
        rec,
        hold,
        "tension,viscosity",
        start={"tension": "6 N/m", "viscosity": "600 Pa*s"},
        check=False,
        max_evaluations=10,
    )
    assert res.correlation[0, 1] > 0.95
    assert res.identifiable == {"tension": False, "viscosity": False}
    assert any("not separately identifiable" in f and "`tension`" in f and "`viscosity`" in f for f in res.flags)
    d = res.to_dict()
    assert d["fields"]["tension"]["identifiable"] is False
    assert "flag: `tension` and `viscosity` are not separately identifiable" in str(res)
    # what the record does determine: about tension / viscosity (the tension term of eq:PDE sets a
    # time proportional to viscosity / tension), to a fraction of a per cent; the other direction not
    best, worst = res.checks["combinations"]
    assert best["exponents"]["tension"] == 1.0 and best["exponents"]["viscosity"] == pytest.approx(-1.0, abs=0.1)
    assert best["relative_std_error"] < 0.02 and worst["relative_std_error"] > 0.5
    assert d["checks"]["combinations"][0]["exponents"] == best["exponents"]


def test_field_the_force_does_not_depend_on_is_unidentifiable(hold):
    """The membrane model's force ignores Young's modulus (it enters only the validity report)."""
    rec = synthetic_record(hold, SHORT_HOLD_TIMES[:8], noise=5e-6, seed=5)
    res = fit(rec, hold, "youngs_modulus", check=False, max_evaluations=3)
    assert math.isinf(res.std_error["youngs_modulus"])
    assert res.identifiable == {"youngs_modulus": False}
    assert "does not change with it" in res.flags[0]
    d = res.to_dict()["fields"]["youngs_modulus"]
    assert d["std_error"] is None and d["identifiable"] is False


def test_two_fields_of_the_retraction_record(tmp_path):
    path = protocol_file(tmp_path, RETRACT)
    rec = synthetic_record(path, RETRACT_TIMES, noise=RETRACT_NOISE, seed=11)
    res = fit(rec, path, list(RETRACT_TRUTH), start=RETRACT_START)
    assert res.converged and not res.flags and not res.warnings
    for n, truth in RETRACT_TRUTH.items():
        assert abs(res.estimate[n] - truth) < 3 * res.std_error[n]
        assert res.std_error[n] < 0.05 * truth
    c = res.correlation
    assert np.allclose(c, c.T) and np.allclose(np.diag(c), 1.0) and abs(c[0, 1]) < 0.95
    assert res.noise == pytest.approx(RETRACT_NOISE, rel=0.3)
    assert res.checks["resolution"]["over_noise"] < 0.5  # 40 cells agree with 20 within the noise
    assert res.checks["jacobian"] < 1e-2


@pytest.mark.parametrize(
    "kwargs, msg",
    [
        ({"parameters": "nope"}, "unknown field(s) 'nope'"),
        ({"parameters": "tension,tension"}, "given twice"),
        ({"parameters": ""}, "must name at least one field"),
        ({"parameters": "tension", "start": {"viscosity": "1 Pa*s"}}, "not fitted"),
        ({"parameters": "adhesion_energy"}, "`adhesion_energy` is not set"),
        ({"parameters": "tension", "max_evaluations": 0}, "`max_evaluations` must be an integer"),
        ({"parameters": "tension", "cells": 5}, "`cells` must be an integer"),
    ],
)
def test_bad_arguments_name_the_parameter(hold, kwargs, msg):
    rec = synthetic_record(hold, SHORT_HOLD_TIMES[:4])
    with pytest.raises(ValueError) as exc:
        fit(rec, hold, **kwargs)
    assert msg in str(exc.value)


def test_record_longer_than_the_protocol_is_refused(hold):
    rec = synthetic_record(hold, SHORT_HOLD_TIMES[:4])
    from elastocap.lab import ForceRecord

    long = ForceRecord(np.array([0.0, 2.0, 9.0]), np.full(3, 7e-4), np.zeros(3), source="long.csv")
    with pytest.raises(ValueError, match=r"long.csv: the record lasts 9 s, longer than protocol file"):
        fit(long, hold, "tension")
    assert len(rec) == 4
