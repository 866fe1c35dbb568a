"""Coverage of the fit's 95 % intervals on synthetic records (slow: 60 fits of two fields).

Records made by the forward model itself (:func:`elastocap.lab.synthetic_record`) with known
fields and Gaussian noise of known size (``tests/fit_cases.py``: tension and viscosity from a hold
and a retraction, noise 1 % of the peak force).  The truth must lie inside the reported 95 %
interval in at least 90 % of the seeds per fitted field -- the rate of "18 of 20" -- counted over
60 seeds: for exact intervals the count is binomial(60, 0.95), mean 57, and 53 or fewer has a
probability of 3.0 % (17 or fewer of a single block of 20 has 7.5 %: seeds 0-19 alone gave the
viscosity 17).  The count of every block of 20 is printed.
"""

import numpy as np
import pytest
from fit_cases import RETRACT, RETRACT_NOISE, RETRACT_START, RETRACT_TIMES, RETRACT_TRUTH, protocol_file

SEEDS = range(60)
#: the least count of seeds whose interval holds the truth, per field (90 %)
LEAST = 54


@pytest.mark.slow
def test_truth_inside_the_95_percent_interval_in_90_percent_of_seeds(tmp_path):
    from elastocap.lab import fit, synthetic_record

    path = protocol_file(tmp_path, RETRACT)
    inside = {n: [] for n in RETRACT_TRUTH}
    for seed in SEEDS:
        rec = synthetic_record(path, RETRACT_TIMES, noise=RETRACT_NOISE, seed=seed)
        res = fit(rec, path, list(RETRACT_TRUTH), start=RETRACT_START, check=False)
        assert res.converged, res.message
        assert not res.flags, res.flags
        for n, truth in RETRACT_TRUTH.items():
            lo, hi = res.interval[n]
            inside[n].append(lo <= truth <= hi)
    blocks = {n: [int(np.sum(v[k : k + 20])) for k in range(0, len(v), 20)] for n, v in inside.items()}
    counts = {n: int(np.sum(v)) for n, v in inside.items()}
    print(f"coverage over {len(SEEDS)} seeds: {counts}; per block of 20: {blocks}")
    assert all(k >= LEAST for k in counts.values()), (counts, blocks)
