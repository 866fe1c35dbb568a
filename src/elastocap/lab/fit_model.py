"""The forward model of a fit: parameters in scaled coordinates -> the force at the record's times.

:func:`elastocap.lab.fit` varies some fields of a :class:`~elastocap.lab.PhysicalSystem`
and compares the force of a protocol run (:meth:`elastocap.lab.Protocol.run`, the dynamics of
``eq:PDE``-``eq:BCmeniscus`` with the film and adhesion of the system) with a measured record.

Scaled parameters
-----------------
Every fitted field is positive, so the optimiser works in ``z = log(value / start)``: one unit
of ``z`` is a factor e, whatever the field's magnitude, and a step can never make a tension or a
film negative.  The contact angle, which lives in ``(0, 90)`` degrees, uses
``z = log(tan(theta) / tan(theta_start))``.  Bounds on ``z`` are the accepted ranges of
:data:`elastocap.lab.parameters.ACCEPTED_SI` (values a protocol refuses inside them are failed
evaluations, below).

The prediction at the record's times
------------------------------------
A run samples every step at :attr:`ForwardModel.samples` times (linearly spaced in the step,
at least four per record sample of that step) and the force is interpolated linearly onto the
record's times.  After a detachment (status ``detached``: the force fell below 0.3 % of its peak,
:mod:`elastocap.lab.conditions`) the bridge holds nothing: the prediction is 0 N and the gap is the
last one.  A run that stops before the record ends for any other reason, or a system a protocol
refuses (a film outside the dynamics' range, Gamma above the statics'), is a failed evaluation
(:class:`ModelFailure`): the optimiser's step is rejected.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .parameters import ACCEPTED_SI, FIELDS
from .protocol import Protocol
from .records import ForceRecord

__all__ = [
    "FitParameter",
    "ForwardModel",
    "ModelFailure",
    "Prediction",
    "parse_parameters",
    "MIN_SAMPLES",
    "MAX_SAMPLES_PER_STEP",
    "SAMPLES_PER_RECORD_SAMPLE",
]

#: fewest output samples per step of a run (the protocols' default)
MIN_SAMPLES = 40
#: most output samples per step a fit asks of a run
MAX_SAMPLES_PER_STEP = 4000
#: output samples per record sample within a step (linear interpolation between them)
SAMPLES_PER_RECORD_SAMPLE = 4
#: the contact angle's bounds stay this far [rad] from 0 and from 90 degrees (FitParameter.bounds)
ANGLE_MARGIN = 1e-6
#: errors of a run that make an evaluation fail rather than the fit
_RUN_ERRORS = (ValueError, ArithmeticError, FloatingPointError, np.linalg.LinAlgError)


class ModelFailure(Exception):
    """The forward model has no prediction at these parameters (the message says why)."""


@dataclass(frozen=True)
class FitParameter:
    """One fitted field: its name, kind, starting value [SI] and the scaled coordinate ``z``."""

    name: str
    start: float

    @property
    def kind(self) -> str:
        return FIELDS[self.name][0]

    @property
    def angle(self) -> bool:
        return self.kind == "angle"

    def to_si(self, z: float) -> float:
        """The field's value [SI] at scaled coordinate ``z``."""
        if self.angle:
            return math.atan(math.tan(self.start) * math.exp(z))
        return self.start * math.exp(z)

    def to_z(self, value: float) -> float:
        """The scaled coordinate of ``value`` [SI]."""
        if self.angle:
            return math.log(math.tan(value) / math.tan(self.start))
        return math.log(value / self.start)

    def derivative(self, z: float) -> float:
        """``d value / d z`` [SI]: the factor from a standard error in ``z`` to one in SI."""
        v = self.to_si(z)
        return math.sin(v) * math.cos(v) if self.angle else v

    def bounds(self) -> tuple[float, float]:
        """Bounds of ``z``: the field's accepted range (:data:`ACCEPTED_SI`), else 1e-6..1e6 times the start.

        The contact angle's are finite too, from 1e-6 rad to 1e-6 rad below 90 degrees (``tan``
        of ``ANGLE_MARGIN`` and of its complement), so that an interval or a walker that reaches a
        bound maps back to an angle.
        """
        if self.angle:
            t0 = math.tan(self.start)
            return math.log(math.tan(ANGLE_MARGIN) / t0), math.log(math.tan(math.pi / 2 - ANGLE_MARGIN) / t0)
        lo, hi = ACCEPTED_SI.get(self.name, (0.0, math.inf))[:2]
        lo = max(lo, self.start * 1e-6)
        hi = min(hi, self.start * 1e6)
        return math.log(lo / self.start), math.log(hi / self.start)


def parse_parameters(names, system, start=None) -> tuple[FitParameter, ...]:
    """The fitted fields of ``names`` (a list, or a comma-separated string) with their start values.

    ``start`` maps a name to its starting value (a quantity string, a pint quantity or an SI
    number); the others start at the system's value.

    Raises
    ------
    ValueError
        Naming the field: unknown, given twice, without a value to start from, or a start of 0
        (the scaled coordinate is logarithmic) or of 0 degrees for the contact angle.
    """
    from .parameters import check_parameter

    if isinstance(names, str):
        names = [n.strip() for n in names.split(",")]
    names = list(names)
    if not names or any(not isinstance(n, str) or not n for n in names):
        raise ValueError(
            f"`parameters` must name at least one field to fit, e.g. 'adhesion_energy,film_thickness'; "
            f"allowed: {', '.join(FIELDS)}; got {names!r}."
        )
    start = dict(start or {})
    unknown = [n for n in [*names, *start] if n not in FIELDS]
    if unknown:
        raise ValueError(f"unknown field(s) {', '.join(map(repr, unknown))} to fit; allowed: {', '.join(FIELDS)}.")
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(f"field(s) {', '.join(map(repr, twice))} given twice in `parameters`.")
    extra = sorted(set(start) - set(names))
    if extra:
        raise ValueError(
            f"`start` gives {', '.join(map(repr, extra))}, which is not fitted (add it to the fitted fields)."
        )
    out = []
    for n in names:
        value = check_parameter(n, start[n]) if n in start else getattr(system, n)
        if value is None:
            raise ValueError(
                f"`{n}` is not set in the protocol's system: give a starting value "
                f"(--fit {n}=VALUE, or start={{'{n}': ...}})."
            )
        if not value > 0:
            what = "0 degrees" if FIELDS[n][0] == "angle" else "0"
            raise ValueError(
                f"`{n}` starts at {what}; a fitted field must start above it (the fit works in "
                f"its logarithm): give a starting value > 0 (--fit {n}=VALUE)."
            )
        out.append(FitParameter(n, float(value)))
    return tuple(out)


@dataclass(frozen=True)
class Prediction:
    """The forward model at one point: force and gap at the record's times, and the run."""

    force: np.ndarray
    gap: np.ndarray
    result: object = field(repr=False)
    seconds: float = 0.0


@dataclass(frozen=True)
class ForwardModel:
    """A protocol run of the system with some fields changed, sampled at a record's times.

    Parameters
    ----------
    protocol : Protocol
        The experiment; its system holds the values of every field not fitted.
    parameters : tuple of FitParameter
    record : ForceRecord
    options : dict
        Run options (:func:`elastocap.lab.files.read_protocol`'s ``[run]``: ``initial``, ``cells``,
        ``detach_gap``, ``rtol``, ``atol``; ``samples`` is chosen here).
    """

    protocol: Protocol
    parameters: tuple
    record: ForceRecord
    options: dict
    samples: int = MIN_SAMPLES

    @classmethod
    def build(cls, protocol: Protocol, parameters, record: ForceRecord, options: dict) -> "ForwardModel":
        """The model with :attr:`samples` chosen for the record (module docstring); refuses load steps."""
        for i, step in enumerate(protocol.steps):
            if step.kind == "load":
                raise ValueError(
                    f"steps[{i}] {step.text!r} hangs a load (force control): the force is imposed "
                    "and the gap is what it measures; fit fits force records under gap and tension "
                    "control only."
                )
        compiled = protocol.compile(detach_gap=options.get("detach_gap"))
        bounds = compiled.boundaries * protocol.system.time_scale
        counts = np.histogram(record.time, bins=np.maximum.accumulate(bounds))[0] if bounds.size > 1 else [len(record)]
        most = int(max(counts, default=0))
        samples = int(min(MAX_SAMPLES_PER_STEP, max(MIN_SAMPLES, SAMPLES_PER_RECORD_SAMPLE * most)))
        return cls(protocol, tuple(parameters), record, dict(options), samples)

    def system_at(self, z):
        """The system with the fitted fields at scaled coordinates ``z`` (a ValueError if refused)."""
        changes = {p.name: p.to_si(float(zi)) for p, zi in zip(self.parameters, z)}
        return self.protocol.system.with_(**changes)

    def run(self, z, *, cells: int | None = None, samples: int | None = None):
        """The :class:`ProtocolResult` at ``z`` (``cells``/``samples`` override the model's)."""
        import warnings

        from .compilation import StepError

        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # validity and units warnings: reported once, by the fit
                system = self.system_at(z)
                protocol = Protocol(self.protocol.steps, system)
                kwargs = {k: self.options[k] for k in ("rtol", "atol") if k in self.options}
                mesh = cells if cells is not None else self.options.get("cells")
                if mesh is not None:
                    kwargs["mesh"] = mesh
                return protocol.run(
                    initial=self.options.get("initial", "flat"),
                    detach_gap=self.options.get("detach_gap"),
                    samples=samples or self.samples,
                    **kwargs,
                )
        except StepError as exc:
            raise ModelFailure(str(exc).rstrip(".")) from None
        except _RUN_ERRORS as exc:
            raise ModelFailure(f"{type(exc).__name__}: {str(exc).rstrip('.')}") from None

    def predict(self, z, **run_kwargs) -> Prediction:
        """Force [N] and gap [m] at the record's times (module docstring), or :class:`ModelFailure`."""
        t0 = time.process_time()
        res = self.run(z, **run_kwargs)
        t = res.time_s
        if t.size < 2:
            raise ModelFailure(f"the run stopped at the start with status {res.status} ({res.message})")
        end = self.record.time[-1]
        after = self.record.time > t[-1] * (1 + 1e-12)
        if after.any() and res.status != "detached":
            raise ModelFailure(
                f"the run stopped at t = {t[-1]:.6g} s with status {res.status} "
                f"({res.message}), before the record ends at {end:.6g} s"
            )
        force = np.interp(self.record.time, t, res.force_N)
        force[after] = 0.0  # the bridge let go (module docstring)
        gap = np.interp(self.record.time, t, res.gap_m)
        if not np.all(np.isfinite(force)):
            raise ModelFailure("the run's force is not finite")
        return Prediction(force, gap, res, time.process_time() - t0)


def predict_task(model: ForwardModel, z):
    """A task of :func:`elastocap._parallel.run_tasks`: ``(force, gap, seconds)`` or the failure text."""
    try:
        p = model.predict(z)
    except ModelFailure as exc:
        return str(exc)
    return p.force, p.gap, p.seconds
