"""Coverage of the fit's 95 % intervals on synthetic records (slow: 20 fits of two fields).

Records made by the forward model itself (:func:`elastocap.lab.synthetic_record`) with known
fields and Gaussian noise of known size: over 20 seeds the truth must lie inside the reported 95 %
interval at least 18 times per fitted field (the expected count is 19; 17 or fewer has a
probability of about 7.5 % for exact intervals, so the bound tolerates the linearisation but not a
standard error off by a factor).
"""

import numpy as np
import pytest

from fit_cases import RETRACT, RETRACT_NOISE, RETRACT_START, RETRACT_TIMES, RETRACT_TRUTH, protocol_file

SEEDS = range(20)


@pytest.mark.slow
def test_truth_inside_the_95_percent_interval_in_18_of_20_seeds(tmp_path):
    from elastocap.lab import fit, synthetic_record

    path = protocol_file(tmp_path, RETRACT)
    inside = {n: 0 for n in RETRACT_TRUTH}
    for seed in SEEDS:
        rec = synthetic_record(path, RETRACT_TIMES, noise=RETRACT_NOISE, seed=seed)
        res = fit(rec, path, list(RETRACT_TRUTH), start=RETRACT_START, check=False)
        assert res.converged, res.message
        assert not res.flags, res.flags
        for n, truth in RETRACT_TRUTH.items():
            lo, hi = res.interval[n]
            inside[n] += lo <= truth <= hi
    print("coverage over", len(SEEDS), "seeds:", inside)
    assert all(k >= 18 for k in inside.values()), inside
