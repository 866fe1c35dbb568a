"""The posterior of a fit by Markov chain Monte Carlo (``emcee``, the optional extra ``[fit]``).

:func:`sample_posterior` samples the likelihood of :func:`elastocap.lab.fit` with the affine-
invariant ensemble sampler of ``emcee`` (Goodman & Weare) in the scaled parameters ``z``
(logarithms, :mod:`elastocap.lab.fit_model`), with a flat prior on ``z`` inside the accepted
ranges (log-uniform in SI units):

* with the record's sigma, ``log L = -chi2 / 2``;
* without it, the noise is unknown and integrated out with Jeffreys' prior ``1/s``:
  ``log L = -(n/2) log(sum r^2)`` (the marginal likelihood, Student-t shaped).

The walkers start in a small ball (a tenth of the least-squares standard errors) around the
least-squares estimate; the first quarter of every chain is discarded as burn-in.  Every step
costs one forward-model run per walker: ``steps * walkers`` runs in all.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .fit_model import ModelFailure

__all__ = ["Posterior", "sample_posterior", "BURN_IN"]

#: fraction of every chain discarded as burn-in
BURN_IN = 0.25


@dataclass
class Posterior:
    """MCMC samples of the fitted fields [SI] and the sampler's diagnostics."""

    names: tuple
    samples: np.ndarray
    acceptance: float
    autocorrelation: list
    walkers: int
    steps: int
    evaluations: int
    seconds: float

    def summary(self) -> dict:
        """Field -> mean, median, standard deviation and 95 % credible interval [SI]."""
        out = {}
        for i, n in enumerate(self.names):
            x = self.samples[:, i]
            lo, med, hi = np.percentile(x, [2.5, 50.0, 97.5])
            out[n] = {
                "mean": float(x.mean()),
                "median": float(med),
                "std": float(x.std(ddof=1)),
                "interval_95": [float(lo), float(hi)],
            }
        return out

    def as_dict(self) -> dict:
        tau = [float(t) if math.isfinite(t) else None for t in self.autocorrelation]
        return {
            "fields": self.summary(),
            "acceptance": self.acceptance,
            "autocorrelation_steps": tau,
            "walkers": self.walkers,
            "steps": self.steps,
            "burn_in": BURN_IN,
            "samples": int(self.samples.shape[0]),
            "evaluations": self.evaluations,
            "cpu_s": self.seconds,
        }

    def text(self, shown, unit) -> str:
        lines = [
            f"posterior (emcee: {self.walkers} walkers x {self.steps} steps, first {BURN_IN:.0%} discarded; "
            f"acceptance {self.acceptance:.2f})",
            f"{'field':<18} {'median':>11} {'std':>11}  95 % credible interval",
        ]
        for n, s in self.summary().items():
            lo, hi = s["interval_95"]
            lines.append(
                f"{n:<18} {shown(n, s['median']):>11.5g} {shown(n, s['std']):>11.3g}  "
                f"[{shown(n, lo):.5g}, {shown(n, hi):.5g}] {unit(n)}"
            )
        short = [n for n, t in zip(self.names, self.autocorrelation) if not t * 50 < self.steps]
        if short:
            lines.append(
                f"warning: the chains are shorter than 50 autocorrelation times for {', '.join(short)}: "
                "the intervals are rough; give more steps (--mcmc)"
            )
        return "\n".join(lines)

    def csv(self, shown, unit) -> str:
        head = ", ".join(f"{n} [{unit(n)}]" for n in self.names)
        rows = (", ".join(f"{shown(n, v):.10g}" for n, v in zip(self.names, row)) for row in self.samples)
        return head + "\n" + "\n".join(rows) + "\n"


class _LogPosterior:
    """``log p(z | record)`` up to a constant (module docstring); -inf outside the bounds or on failure."""

    def __init__(self, model, scale, lower, upper, sigma_given: bool):
        self.model, self.scale, self.lower, self.upper = model, scale, lower, upper
        self.sigma_given = sigma_given

    def __call__(self, z):
        if np.any(z < self.lower) or np.any(z > self.upper):
            return -np.inf
        try:
            force = self.model.predict(z).force
        except ModelFailure:
            return -np.inf
        r = (self.model.record.force - force) / self.scale
        rss = float(r @ r)
        return -0.5 * rss if self.sigma_given else -0.5 * r.size * math.log(max(rss, 1e-300))


def sample_posterior(result, objective, *, steps: int, walkers: int | None = None, seed=None) -> Posterior:
    """Sample the posterior around ``result`` (a :class:`~elastocap.lab.FitResult`).

    Raises
    ------
    ValueError
        ``emcee`` is not installed (``pip install 'elastocap[fit]'``), or ``walkers`` is not an
        even integer of at least twice the fitted fields.
    """
    try:
        import emcee
    except ImportError:
        raise ValueError(
            "the MCMC posterior needs emcee: pip install 'elastocap[fit]' (or pip install emcee)."
        ) from None
    p = len(result.names)
    walkers = max(8, 4 * p) if walkers is None else walkers
    if isinstance(walkers, bool) or not isinstance(walkers, int) or walkers < 2 * p or walkers % 2:
        raise ValueError(
            f"`walkers` must be an even integer of at least {2 * p} (twice the fitted fields), got {walkers!r}."
        )
    t0 = time.process_time()
    rng = np.random.default_rng(seed)
    sd = np.sqrt(np.clip(np.diag(result.covariance_z), 0.0, None))
    sd = np.where(np.isfinite(sd) & (sd > 0), sd, 1e-2)
    lower, upper = objective.lower, objective.upper
    start = result.z + 0.1 * sd * rng.standard_normal((walkers, p))
    start = np.clip(start, lower + 1e-12, upper - 1e-12)
    log_prob = _LogPosterior(objective.model, objective.scale, lower, upper, result.sigma_given)
    pool = _pool(objective.jobs)
    try:
        sampler = emcee.EnsembleSampler(walkers, p, log_prob, pool=pool)
        sampler.random_state = np.random.RandomState(int(rng.integers(2**31))).get_state()  # reproducible
        sampler.run_mcmc(start, steps, progress=False)
    finally:
        if pool is not None:
            pool.close()
            pool.join()
    burn = int(BURN_IN * steps)
    chain = sampler.get_chain(discard=burn, flat=True)
    if chain.shape[0] == 0:
        chain = sampler.get_chain(flat=True)
    params = result.parameters
    samples = np.column_stack([[params[i].to_si(v) for v in chain[:, i]] for i in range(p)])
    try:
        tau = list(sampler.get_autocorr_time(discard=burn, quiet=True, tol=0))
    except Exception:  # noqa: BLE001 - a chain too short to estimate it
        tau = [math.inf] * p
    return Posterior(
        result.names,
        samples,
        float(np.mean(sampler.acceptance_fraction)),
        [float(t) for t in tau],
        walkers,
        steps,
        walkers * steps,
        time.process_time() - t0,
    )


def _pool(jobs: int):
    if jobs <= 1:
        return None
    import multiprocessing

    return multiprocessing.get_context("fork").Pool(jobs)
