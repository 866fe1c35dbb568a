"""Fit fields of a :class:`~elastocap.lab.PhysicalSystem` to a measured force record.

:func:`fit` estimates some fields (an adhesion energy, a film thickness, a tension, ...) from a
record of force against time (:mod:`elastocap.lab.records`) taken under a protocol
(:mod:`elastocap.lab.files`): the forward model is the protocol's run through the dynamics
(:mod:`elastocap.lab.fit_model`), compared with the record by weighted least squares.

Method
------
The residuals are ``r_i = (F_i - F_model(t_i)) / s_i`` with ``s_i`` the record's ``sigma`` column
or, without one, the largest measured force (so that they are of order one).  They are
minimised over the scaled parameters ``z`` (logarithms, :mod:`.fit_model`) by
:func:`scipy.optimize.least_squares` (trust-region reflective, bounds from the accepted ranges).

* **Jacobian**: forward differences of the forward model with the step :data:`DIFF_STEP` in
  ``z`` (a relative change of 0.1 %).  The integrator (``rtol = 1e-6``) makes the force noisy at
  some level ``eps``; a forward difference is in error by about ``h/2 |F''| + eps/h``.
  ``benchmarks/fit.py noise`` measures the change of the force against the step: on the tests'
  retraction protocol it stays proportional to the step from 1e-6 to 1e-3 (0.31 of the peak
  force per unit relative change of tension or viscosity, to 3 digits), so ``eps`` lies below
  ~1e-9 of the peak and the step 1e-3 is far above it.  The columns
  are runs of their own, evaluated on ``jobs`` processes (:mod:`elastocap._parallel`).  At the
  optimum the Jacobian is computed again by central differences (error ``h^2``), which the
  covariance uses; ``checks["jacobian"]`` is the largest relative difference between the two.
* **Covariance**: ``C_z = s^2 (J^T J)^-1`` at the optimum, with ``s^2 = sum r^2 / (n - p)`` the
  residual variance (or ``s = 1`` when the record gives its own sigma: then ``chi2 = sum r^2``
  is reported against ``n - p``), computed from the singular values of ``J`` (a direction the
  record does not constrain has an infinite variance, not a number from round-off).  Standard
  errors in SI follow by the delta method (``value * SE_z`` for a logarithm); the 95 % intervals
  are ``z +- t SE_z`` mapped back (Student's t with ``n - p`` degrees of freedom, or the normal
  quantile with a given sigma), so they never reach zero.
* **Identifiability**: a parameter the record does not depend on, a pair whose correlation
  exceeds :data:`CORRELATION_FLAG` in absolute value (the record constrains a combination of
  the two, not each) and a standard error above the estimate are flagged in
  :attr:`FitResult.flags`; their intervals are reported but are not precise numbers.  What such
  a record does determine is a combination: ``checks["combinations"]`` lists the products of
  powers of the fields along the singular vectors of ``J``, best determined first, with the
  relative standard errors (:func:`_combinations`); the report prints them with the flags.
* **Checks of the forward model** at the estimate: the run on twice the cells and twice the
  samples (``checks["resolution"]``: its largest change of the force, against the noise) -- a
  fit is only as good as the model's numerical error is small against the measurement's.

An optional posterior by Markov chain Monte Carlo (:mod:`elastocap.lab.posterior`, ``emcee``)
samples the same likelihood.  :mod:`elastocap.lab.fit_report` writes the report, its figures
(data and fit, residuals, the posterior's pairs) and the JSON.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from .fit_model import FitParameter, ForwardModel, ModelFailure, parse_parameters, predict_task
from .records import ForceRecord, read_record

__all__ = ["fit", "synthetic_record", "FitResult", "DIFF_STEP", "CORRELATION_FLAG", "MAX_EVALUATIONS", "FIT_CELLS"]

#: forward-difference step of the Jacobian in the scaled parameters (a relative change of 0.1 %)
DIFF_STEP = 1e-3
#: |correlation| above which two fitted fields are flagged as not separately identifiable
CORRELATION_FLAG = 0.95
#: default limit of the optimiser's function evaluations (Jacobian runs not counted)
MAX_EVALUATIONS = 60
#: mesh cells of the forward model when neither the call nor the protocol's [run] gives them
FIT_CELLS = 80
#: a failed evaluation's residuals: this many times the starting residual's root mean square
FAILURE_PENALTY = 1e3
#: the optimiser's tolerances (relative change of the cost, of z; the gradient)
FTOL, XTOL, GTOL = 1e-10, 1e-7, 1e-10


@dataclass
class FitResult:
    """What :func:`fit` found: estimates, uncertainties, the residual and the checks.

    Attributes
    ----------
    names : tuple of str
        The fitted fields, in order.
    estimate, std_error : dict
        Field -> value and standard error [SI] (the error by the delta method, module docstring).
    interval : dict
        Field -> ``(low, high)`` 95 % interval [SI].
    correlation : ndarray
        Correlation matrix of the estimates (NaN for a field the record does not constrain).
    covariance_z : ndarray
        Covariance of the scaled parameters (logarithms).
    start : dict
        Field -> starting value [SI].
    record : ForceRecord
    model_force, model_gap : ndarray
        The forward model at the estimate, at the record's times [N], [m].
    residual : ndarray
        ``record.force - model_force`` [N].
    noise : float
        The force's standard deviation [N]: the residual's (``sqrt(sum r^2 / (n - p))``), or the
        record's sigma (root mean square) when it gives one.
    sigma_given : bool
    chi2, dof : float, int
        ``sum r^2`` (residuals in units of sigma when given, else of the noise) and ``n - p``.
    converged : bool
        The optimiser stopped by a tolerance (not by the evaluation limit or a failure).
    message : str
    evaluations, failed_evaluations : int
        Forward-model runs of the whole fit, and how many of them failed (:class:`ModelFailure`).
    seconds, seconds_per_evaluation : float
        CPU seconds of the fit in this process and per run (mean of the runs, any process).
    flags : list of str
        Identifiability problems (module docstring), one sentence each.
    warnings : list of str
        Everything else a reader must know (the forward model's resolution, a gap that departs
        from the protocol's, the model's validity).
    checks : dict
        ``jacobian`` (relative difference of forward and central differences),
        ``resolution`` (``max_change_N``, ``over_noise``, ``cells``, ``samples``) and, with two
        fields or more, ``combinations`` (:func:`_combinations`).
    system : PhysicalSystem
        The system at the estimate.
    run : ProtocolResult
        The protocol run at the estimate.
    posterior : object or None
        :class:`elastocap.lab.posterior.Posterior` when MCMC was asked for.
    """

    names: tuple
    estimate: dict
    std_error: dict
    interval: dict
    correlation: np.ndarray
    covariance_z: np.ndarray
    start: dict
    record: ForceRecord
    model_force: np.ndarray
    model_gap: np.ndarray
    residual: np.ndarray
    noise: float
    sigma_given: bool
    chi2: float
    dof: int
    converged: bool
    message: str
    evaluations: int
    failed_evaluations: int
    seconds: float
    seconds_per_evaluation: float
    flags: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    checks: dict = field(default_factory=dict)
    system: object = field(default=None, repr=False)
    run: object = field(default=None, repr=False)
    parameters: tuple = field(default=(), repr=False)
    z: np.ndarray = field(default=None, repr=False)
    model: object = field(default=None, repr=False)
    posterior: object = None

    @property
    def identifiable(self) -> dict:
        """Field -> False if a flag names it (module docstring)."""
        return {n: not any(f"`{n}`" in f for f in self.flags) for n in self.names}

    def to_dict(self) -> dict:
        """Everything as a JSON-ready dict (SI units; :func:`elastocap.lab.fit_report.as_dict`)."""
        from .fit_report import as_dict

        return as_dict(self)

    def __str__(self) -> str:
        from .fit_report import text

        return text(self)


class _Objective:
    """Residuals and Jacobian of the forward model, with a memo of the last evaluations."""

    def __init__(self, model: ForwardModel, scale: np.ndarray, jobs: int, diff_step: float):
        self.model, self.scale, self.jobs, self.h = model, scale, jobs, diff_step
        self.data = model.record.force
        self.memo: dict = {}
        self.runs = self.failures = 0
        self.run_seconds = 0.0
        self.penalty = None
        self.last_failure = ""
        self.lower, self.upper = (np.array(b) for b in zip(*(p.bounds() for p in model.parameters)))

    def predict_many(self, points):
        """Forward model at several points (on ``jobs`` processes); a failure is its message."""
        out, todo = {}, []
        for k, z in enumerate(points):
            key = np.asarray(z, float).tobytes()
            if key in self.memo:
                out[k] = self.memo[key]
            else:
                todo.append((k, key, np.asarray(z, float)))
        if self.jobs > 1 and len(todo) > 1:
            from .._parallel import Task, run_tasks

            done = run_tasks([Task(k, predict_task, (self.model, z)) for k, _, z in todo], jobs=self.jobs)
            values = {k: (o.value if o.error is None else o.error.splitlines()[0]) for k, o in done.items()}
        else:
            values = {k: predict_task(self.model, z) for k, _, z in todo}
        for k, key, _ in todo:
            v = values[k]
            self.runs += 1
            if isinstance(v, str):
                self.failures += 1
                self.last_failure = v
            else:
                self.run_seconds += v[2]
            self.memo[key] = out[k] = v
        if len(self.memo) > 64:  # keep the memo small: only the latest points are asked again
            for key in list(self.memo)[:-32]:
                del self.memo[key]
        return [out[k] for k in range(len(points))]

    def residual_of(self, value):
        if isinstance(value, str):
            return None
        return (self.data - value[0]) / self.scale

    def residual(self, z):
        r = self.residual_of(self.predict_many([z])[0])
        if r is None:
            return np.full(self.data.size, self.penalty)
        return r

    def jacobian(self, z, *, central: bool = False):
        """d r / d z by forward (or central) differences; a failed side uses the other one."""
        z = np.asarray(z, float)
        p = z.size
        h = self.h
        points = []
        for j in range(p):
            up = z.copy()
            up[j] += h if z[j] + h <= self.upper[j] else -h
            points.append(up)
            if central:
                down = z.copy()
                down[j] -= h if z[j] - h >= self.lower[j] else -h
                points.append(down)
        values = self.predict_many([z, *points])
        r0 = self.residual_of(values[0])
        jac = np.zeros((self.data.size, p))
        for j in range(p):
            if central:
                a, b = self.residual_of(values[1 + 2 * j]), self.residual_of(values[2 + 2 * j])
                za, zb = points[2 * j][j], points[2 * j + 1][j]
                pairs = [(a, b, za, zb), (a, r0, za, z[j]), (r0, b, z[j], zb)]
            else:
                a, za = self.residual_of(values[1 + j]), points[j][j]
                pairs = [(a, r0, za, z[j])]
                if a is None:  # the forward side failed: try the other side
                    back = z.copy()
                    back[j] -= h
                    b = self.residual_of(self.predict_many([back])[0])
                    pairs.append((r0, b, z[j], back[j]))
            for u, v, zu, zv in pairs:
                if u is not None and v is not None and zu != zv:
                    jac[:, j] = (u - v) / (zu - zv)
                    break
        return jac


def _covariance(jac: np.ndarray, s2: float):
    """``s2 (J^T J)^-1`` from the singular values of J; infinite along unconstrained directions."""
    p = jac.shape[1]
    _, sv, vt = np.linalg.svd(jac, full_matrices=False)
    tiny = sv.max(initial=0.0) * 1e-10 if sv.size else 0.0
    good = sv > tiny
    cov = (vt[good].T / sv[good] ** 2) @ vt[good] * s2
    null = vt[~good]
    var = np.diag(cov).copy()
    involved = np.any(np.abs(null) > 1e-8, axis=0) if null.size else np.zeros(p, bool)
    var[involved] = np.inf
    with np.errstate(invalid="ignore", divide="ignore"):
        sd = np.sqrt(np.diag(cov))
        corr = cov / np.outer(sd, sd)
    for a in range(p):
        for b in range(p):
            if involved[a] or involved[b]:
                shared = [v for v in null if abs(v[a]) > 1e-8 and abs(v[b]) > 1e-8]
                corr[a, b] = np.sign(shared[0][a] * shared[0][b]) if shared else np.nan
        corr[a, a] = 1.0 if np.isfinite(var[a]) or involved[a] else np.nan
    zero_column = np.linalg.norm(jac, axis=0) == 0.0
    corr[zero_column, :] = corr[:, zero_column] = np.nan
    return cov, var, corr, zero_column


def _combinations(params, jac: np.ndarray, s2: float) -> list[dict]:
    """The combinations of the fitted fields the record determines, best first (module docstring).

    The right singular vectors ``v`` of the Jacobian in ``z`` are the directions of independent
    uncertainty: ``sum_i v_i z_i`` has the standard error ``s / sigma``.  Each is reported as a
    product of powers of the fields (of ``tan`` for the contact angle), scaled so that its largest
    exponent is 1, with the standard error of its logarithm (a relative error); ``None`` (JSON
    ``null``) for a direction the record does not constrain.
    """
    _, sv, vt = np.linalg.svd(jac, full_matrices=False)
    tiny = sv.max(initial=0.0) * 1e-10
    out = []
    for sigma, v in zip(sv, vt):
        k = int(np.argmax(np.abs(v)))
        exponents = {q.name: float(v[i] / v[k]) for i, q in enumerate(params)}
        rel = math.sqrt(s2) / (sigma * abs(v[k])) if sigma > tiny else None
        out.append({"exponents": exponents, "relative_std_error": rel})
    return out


def combination_text(combo: dict) -> str:
    """``viscosity^1 * tension^-0.98`` for one entry of ``checks["combinations"]``."""
    terms = [(f"tan({n})" if n == "contact_angle" else n, e) for n, e in combo["exponents"].items() if abs(e) >= 0.005]
    return " * ".join(f"{n}^{e:.3g}" for n, e in sorted(terms, key=lambda t: -abs(t[1])))


def _flags(names, est, se, corr, zero_column) -> list[str]:
    flags = []
    for i, n in enumerate(names):
        if zero_column[i]:
            flags.append(
                f"`{n}` is not identifiable: the forward model's force does not change with it "
                "on this protocol and record"
            )
    for a in range(len(names)):
        for b in range(a + 1, len(names)):
            rho = corr[a, b]
            if np.isfinite(rho) and abs(rho) > CORRELATION_FLAG:
                flags.append(
                    f"`{names[a]}` and `{names[b]}` are not separately identifiable: correlation "
                    f"{rho:+.3f} (|rho| > {CORRELATION_FLAG}); the record constrains a combination of "
                    "them, and their intervals are not precise numbers"
                )
    for i, n in enumerate(names):
        if not zero_column[i] and not se[n] < abs(est[n]):
            flags.append(f"`{n}` is poorly determined: its standard error is not below its estimate")
    return flags


def _load_inputs(record, protocol, options):
    from .files import read_protocol
    from .protocol import Protocol

    if not isinstance(record, ForceRecord):
        record = read_record(record)
    if isinstance(protocol, Protocol):
        options = dict(options or {})
        source = "the protocol"
    else:
        source = f"protocol file {str(protocol)!r}"
        protocol, file_options = read_protocol(protocol)
        options = {**file_options, **(options or {})}
    return record, protocol, options, source


def fit(
    record,
    protocol,
    parameters,
    *,
    start=None,
    options=None,
    cells=None,
    jobs: int = 1,
    diff_step: float = DIFF_STEP,
    max_evaluations: int = MAX_EVALUATIONS,
    mcmc: int = 0,
    walkers: int | None = None,
    seed=None,
    check: bool = True,
) -> FitResult:
    """Estimate fields of the protocol's system from a measured force record (module docstring).

    Parameters
    ----------
    record : ForceRecord or path
        The measurement (:func:`elastocap.lab.records.read_record` reads a CSV file).
    protocol : Protocol or path
        The experiment; a TOML file (:func:`elastocap.lab.read_protocol`) brings its ``[run]``
        options.  Its system holds the starting values and every field not fitted.
    parameters : str or sequence of str
        Fields of :class:`~elastocap.lab.PhysicalSystem` to fit, e.g. ``"adhesion_energy,film_thickness"``.
    start : dict, optional
        Field -> starting value (``"1 mJ/m^2"``), instead of the system's.
    options : dict, optional
        Run options (``initial``, ``cells``, ``detach_gap``, ``rtol``, ``atol``), over the file's.
    cells : int, optional
        Mesh cells of the forward model (default: the options', else :data:`FIT_CELLS`).
    jobs : int
        Processes for the Jacobian's runs.
    diff_step : float
        Finite-difference step in the scaled parameters (default :data:`DIFF_STEP`).
    max_evaluations : int
        Limit of the optimiser's evaluations (Jacobian runs not counted).
    mcmc : int
        Steps of each walker of an MCMC posterior (0: none; needs ``emcee``).
    walkers, seed
        Walkers of the MCMC (default: four per fitted field, at least eight) and its seed.
    check : bool
        Run the resolution check at the estimate (module docstring).

    Returns
    -------
    FitResult
        ``converged`` False (with everything computed so far) when the optimiser stopped at the
        evaluation limit.

    Raises
    ------
    ValueError
        Bad input, naming the file, column or field: an unreadable record or protocol, unknown
        fields, a record longer than the protocol, a protocol that does not run at the start.
    """
    t_cpu = time.process_time()
    record, protocol, options, source = _load_inputs(record, protocol, options)
    _check_int("max_evaluations", max_evaluations, 1, 100_000)
    _check_int("jobs", jobs, 1, 256)
    _check_int("mcmc", mcmc, 0, 1_000_000)
    if not (isinstance(diff_step, (int, float)) and 1e-8 <= diff_step <= 0.1):
        raise ValueError(f"`diff_step` must be a number from 1e-08 to 0.1, got {diff_step!r}.")
    if cells is not None:
        _check_int("cells", cells, 10, 20_000)
        options["cells"] = cells
    options.setdefault("cells", FIT_CELLS)
    params = parse_parameters(parameters, protocol.system, start)
    length = protocol.compile(detach_gap=options.get("detach_gap")).t_end * protocol.system.time_scale
    if record.time[-1] > length * (1 + 1e-9):
        raise ValueError(
            f"{record.source}: the record lasts {record.time[-1]:.6g} s, longer than {source} "
            f"({length:.6g} s with its open-ended steps at their limits)."
        )
    model = ForwardModel.build(protocol, params, record, options)
    scale = record.sigma if record.sigma is not None else np.full(len(record), np.abs(record.force).max() or 1.0)
    obj = _Objective(model, scale, jobs, float(diff_step))
    z0 = np.zeros(len(params))
    first = obj.predict_many([z0])[0]
    if isinstance(first, str):
        raise ValueError(f"{source} does not run at the starting values: {first}.")
    obj.penalty = FAILURE_PENALTY * max(1.0, float(np.sqrt(np.mean(obj.residual_of(first) ** 2))))
    return _solve(obj, params, z0, max_evaluations, t_cpu, check=check, mcmc=mcmc, walkers=walkers, seed=seed)


def _check_int(name, value, lo, hi):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not lo <= value <= hi:
        raise ValueError(f"`{name}` must be an integer from {lo} to {hi}, got {value!r}.")


def _solve(obj: _Objective, params, z0, max_evaluations, t_cpu, *, check, mcmc, walkers, seed) -> FitResult:
    from scipy.optimize import least_squares

    lower, upper = obj.lower, obj.upper
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        sol = least_squares(
            obj.residual,
            z0,
            jac=obj.jacobian,
            bounds=(lower, upper),
            method="trf",
            x_scale=1.0,
            ftol=FTOL,
            xtol=XTOL,
            gtol=GTOL,
            max_nfev=max_evaluations,
        )
    z = sol.x
    converged = sol.status > 0
    message = sol.message
    best = obj.predict_many([z])[0]
    if isinstance(best, str):  # cannot happen for an accepted point, but say so if it does
        raise ModelFailure(f"the forward model fails at the optimiser's last point: {best}")
    jac_c = obj.jacobian(z, central=True)
    r = obj.residual_of(best)
    n, p = r.size, z.size
    dof = max(n - p, 1)
    sigma_given = obj.model.record.sigma is not None
    chi2_scaled = float(r @ r)
    s2 = 1.0 if sigma_given else chi2_scaled / dof
    cov, var, corr, zero_column = _covariance(jac_c, s2)
    quantile = _quantile(dof, sigma_given)
    names = tuple(q.name for q in params)
    est = {q.name: q.to_si(z[i]) for i, q in enumerate(params)}
    se = {q.name: abs(q.derivative(z[i])) * math.sqrt(var[i]) for i, q in enumerate(params)}
    interval = {}
    for i, q in enumerate(params):
        half = quantile * math.sqrt(var[i])
        lo_z, hi_z = (
            (max(z[i] - half, lower[i]), min(z[i] + half, upper[i])) if math.isfinite(half) else (lower[i], upper[i])
        )
        interval[q.name] = (q.to_si(lo_z), q.to_si(hi_z))
    record = obj.model.record
    residual = record.force - best[0]
    noise = float(np.sqrt(np.mean(record.sigma**2))) if sigma_given else float(np.sqrt(s2) * obj.scale[0])
    result = FitResult(
        names=names,
        estimate=est,
        std_error=se,
        interval=interval,
        correlation=corr,
        covariance_z=cov,
        start={q.name: q.start for q in params},
        record=record,
        model_force=best[0],
        model_gap=best[1],
        residual=residual,
        noise=noise,
        sigma_given=sigma_given,
        chi2=chi2_scaled if sigma_given else float(dof),
        dof=dof,
        converged=converged,
        message=message,
        evaluations=0,
        failed_evaluations=0,
        seconds=0.0,
        seconds_per_evaluation=0.0,
        flags=_flags(names, est, se, corr, zero_column),
        parameters=params,
        z=z,
        model=obj.model,
    )
    _finish(result, obj, sol, jac_c, s2, best, noise, t_cpu, check=check, mcmc=mcmc, walkers=walkers, seed=seed)
    return result


def _finish(result, obj, sol, jac_c, s2, best, noise, t_cpu, *, check, mcmc, walkers, seed) -> None:
    """The checks, the run at the estimate, the posterior and the counters of ``result`` (in place)."""
    params, z, converged, message = result.parameters, result.z, result.converged, result.message
    result.checks["jacobian"] = _jacobian_check(sol.jac, jac_c)
    if len(params) > 1:
        result.checks["combinations"] = _combinations(params, jac_c, s2)
    result.system = obj.model.system_at(z)
    result.run = obj.model.run(z)  # the whole record at the estimate, for the report (one more run)
    obj.runs += 1
    result.warnings.extend(_warnings(result, obj))
    if check:
        result.checks["resolution"] = _resolution_check(obj, z, best[0], noise)
        if result.checks["resolution"]["over_noise"] > 0.5:
            c = result.checks["resolution"]
            result.warnings.append(
                f"the forward model's numerical error is not small against the noise: on {c['cells']} cells and "
                f"{c['samples']} samples per step the force changes by up to {c['max_change_N'] * 1e3:.3g} mN, "
                f"{c['over_noise']:.2g} times the noise {noise * 1e3:.3g} mN; give more cells (--cells)"
            )
    if mcmc:
        from .posterior import sample_posterior

        result.posterior = sample_posterior(result, obj, steps=mcmc, walkers=walkers, seed=seed)
    result.evaluations, result.failed_evaluations = obj.runs, obj.failures
    ok_runs = obj.runs - obj.failures
    result.seconds_per_evaluation = obj.run_seconds / ok_runs if ok_runs else 0.0
    result.seconds = time.process_time() - t_cpu
    if not converged:
        result.warnings.insert(
            0,
            f"the fit did not converge: {message} (after {sol.nfev} evaluations; "
            "raise max_evaluations or start nearer)",
        )


def _quantile(dof: int, sigma_given: bool) -> float:
    from scipy import stats

    return float(stats.norm.ppf(0.975) if sigma_given else stats.t.ppf(0.975, dof))


def _jacobian_check(jac_f, jac_c) -> float:
    """Largest relative difference between the forward- and central-difference columns."""
    norms = np.linalg.norm(jac_c, axis=0)
    diffs = np.linalg.norm(np.asarray(jac_f) - jac_c, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.where(norms > 0, diffs / norms, 0.0)
    return float(rel.max(initial=0.0))


def _resolution_check(obj: _Objective, z, force, noise) -> dict:
    cells = 2 * int(obj.model.options.get("cells", FIT_CELLS))
    samples = 2 * obj.model.samples
    try:
        fine = obj.model.predict(z, cells=cells, samples=min(samples, 2 * 4000))
    except ModelFailure as exc:
        return {
            "cells": cells,
            "samples": samples,
            "max_change_N": math.inf,
            "over_noise": math.inf,
            "failed": str(exc),
        }
    change = float(np.abs(fine.force - force).max())
    return {
        "cells": cells,
        "samples": samples,
        "max_change_N": change,
        "over_noise": change / noise if noise > 0 else math.inf,
    }


def _warnings(result: FitResult, obj: _Objective) -> list[str]:
    out = []
    rec = result.record
    gap_off = np.abs(result.model_gap - rec.gap)
    if gap_off.max() > 0.01 * rec.gap.max():
        k = int(np.argmax(gap_off))
        out.append(
            f"the record's gap departs from the protocol's by {gap_off[k] * 1e3:.4g} mm at t = {rec.time[k]:.6g} s "
            "(more than 1 % of the largest gap): check the protocol's starting gap and speeds"
        )
    for i, step in enumerate(obj.model.protocol.steps):
        if step.until == "sharp_rise":
            out.append(
                f"steps[{i}] {step.text!r} ends when the model's force rises sharply: its length jumps with "
                "the parameters; write it as the experiment ran, with a fixed count ('... 10 times')"
            )
    if result.sigma_given and result.dof > 0:
        from scipy import stats

        p_value = float(stats.chi2.sf(result.chi2, result.dof))
        if p_value < 1e-3:
            out.append(
                f"chi2 = {result.chi2:.4g} for {result.dof} degrees of freedom (p = {p_value:.2g}): the residuals "
                "are larger than the record's sigma; the model or the sigma is off"
            )
    out.extend(result.system.validity(warn=False).violations())
    if obj.failures:
        out.append(
            f"{obj.failures} of {obj.runs} forward-model runs failed (rejected steps); the last: {obj.last_failure}"
        )
    return out


def synthetic_record(
    protocol,
    times,
    *,
    noise: float = 0.0,
    sigma: bool = False,
    options=None,
    cells=None,
    seed=None,
    source: str = "synthetic record",
) -> ForceRecord:
    """A record made by the forward model: the protocol's force at ``times`` [s] plus Gaussian noise.

    The model is the one :func:`fit` uses (the same samples and interpolation, ``cells`` or the
    options' or :data:`FIT_CELLS`), so that a fit of this record recovers the protocol's system
    within its reported uncertainty.  ``noise`` is the standard deviation [N]; ``sigma`` writes it
    as the record's sigma column.  ``seed`` seeds :func:`numpy.random.default_rng`.
    """

    record_stub = ForceRecord(np.asarray(times, float), np.ones(len(times)), np.zeros(len(times)), source=source)
    _, protocol, options, where = _load_inputs(record_stub, protocol, options)
    if cells is not None:
        options["cells"] = cells
    options.setdefault("cells", FIT_CELLS)
    if not (isinstance(noise, (int, float)) and math.isfinite(noise) and noise >= 0):
        raise ValueError(f"`noise` must be a finite force >= 0 [N], got {noise!r}.")
    model = ForwardModel.build(protocol, (FitParameter("tension", protocol.system.tension),), record_stub, options)
    try:
        pred = model.predict(np.zeros(1))
    except ModelFailure as exc:
        raise ValueError(f"{where} does not run: {exc}.") from None
    rng = np.random.default_rng(seed)
    force = pred.force + noise * rng.standard_normal(pred.force.size)
    return ForceRecord(
        record_stub.time, pred.gap, force, np.full(force.size, noise) if sigma and noise > 0 else None, source=source
    )
