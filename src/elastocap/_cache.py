"""One memo for the expensive computations of a reproduction run (figures and claims share them).

A computation is named by a :class:`Spec`: a module-level function and its arguments,
frozen and hashable, so that two figures (or a figure and a claim) asking for the same
run -- ``fig:DynamicEnergy`` a and b, and the claim on the rate dependence of the work,
all need ``dynamic_yank(100, 5, rate)`` -- get one result.  :class:`Memo` stores the
results (or the error a computation raised) in memory, for one ``elastocap paper``
invocation (:func:`using`); the parallel runner of :mod:`elastocap.paper` computes specs
in worker processes and stores their results here, and the figures then find them.

No disk cache: the results (simulation states, tables) are only valid for the code that
produced them, and a stale hit would silently change a figure.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

__all__ = ["Spec", "spec", "Memo", "ComputationError", "active", "using", "compute", "resolve"]


class ComputationError(RuntimeError):
    """A computation this result depends on raised; the message names it and its error."""


def _canonical(value):
    """A hashable, value-equal form of an argument (numpy scalars and sequences become tuples)."""
    if isinstance(value, (bool, str, type(None))):
        return value
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.floating, float)):
        return float(value)
    if isinstance(value, (list, tuple, np.ndarray)):
        return tuple(_canonical(v) for v in value)
    if isinstance(value, dict):
        return tuple(sorted((str(k), _canonical(v)) for k, v in value.items()))
    try:
        hash(value)
    except TypeError:
        raise ValueError(f"argument {value!r} of a cached computation must be hashable") from None
    return value


#: longest sequence argument spelled out in a label (longer ones are summarised)
LABEL_ITEMS = 6


def _short(value) -> str:
    """Compact text of an argument for labels: numbers with ``%g``, long sequences summarised."""
    if isinstance(value, float):
        return f"{value:g}" if math.isfinite(value) else str(value)
    if isinstance(value, (bool, int, type(None))):
        return str(value)
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, tuple):
        if len(value) > LABEL_ITEMS:
            return f"({len(value)} values {_short(value[0])}..{_short(value[-1])})"
        return "(" + ", ".join(_short(v) for v in value) + ")"
    return type(value).__name__


@dataclass(frozen=True)
class Spec:
    """A computation: ``func(*args, **dict(kwargs))``; equal specs have equal results."""

    func: object
    args: tuple = ()
    kwargs: tuple = ()

    @property
    def name(self) -> str:
        return getattr(self.func, "__qualname__", repr(self.func))

    @property
    def label(self) -> str:
        """``name(arg, ..., key=value)`` for progress lines and error messages."""
        parts = [_short(a) for a in self.args] + [f"{k}={_short(v)}" for k, v in self.kwargs]
        return f"{self.name}({', '.join(parts)})"

    def compute(self):
        return self.func(*self.args, **dict(self.kwargs))


def spec(func, *args, **kwargs) -> Spec:
    """The :class:`Spec` of ``func(*args, **kwargs)`` with canonical (hashable) arguments."""
    if not callable(func) or "<locals>" in getattr(func, "__qualname__", ""):
        raise ValueError(f"`func` must be a module-level function, got {func!r}")
    return Spec(func, tuple(_canonical(a) for a in args), tuple(sorted((k, _canonical(v)) for k, v in kwargs.items())))


class Memo:
    """Results of computed specs, with counters (``computed``, ``hits``) and timings.

    ``get`` computes a missing spec in this process; ``put`` stores a result computed
    elsewhere.  A spec whose computation raised keeps its error: asking for it again
    raises :class:`ComputationError` instead of computing it a second time.
    """

    def __init__(self):
        self._values: dict = {}
        self._errors: dict = {}
        self.seconds: dict = {}
        self.computed: Counter = Counter()
        self.hits: Counter = Counter()

    def __contains__(self, s: Spec) -> bool:
        return s in self._values or s in self._errors

    def __len__(self) -> int:
        return len(self._values) + len(self._errors)

    def get(self, s: Spec):
        if s in self._values:
            self.hits[s] += 1
            return self._values[s]
        if s in self._errors:
            self.hits[s] += 1
            raise ComputationError(f"{s.label} failed: {self._errors[s]}")
        t0 = time.perf_counter()
        self.computed[s] += 1
        try:
            value = s.compute()
        except Exception as exc:
            self.put(s, error=f"{type(exc).__name__}: {exc}", seconds=time.perf_counter() - t0)
            raise
        self.put(s, value, seconds=time.perf_counter() - t0)
        return value

    def put(self, s: Spec, value=None, *, error: str | None = None, seconds: float = 0.0) -> None:
        """Store ``value`` (or ``error``, the text of the exception) as the result of ``s``."""
        if error is None:
            self._values[s] = value
            self._errors.pop(s, None)
        else:
            self._errors[s] = error
            self._values.pop(s, None)
        self.seconds[s] = seconds

    def error(self, s: Spec) -> str | None:
        return self._errors.get(s)

    def entries(self, specs) -> dict:
        """``{spec: (value, error)}`` of the given stored specs (to hand to another process)."""
        return {s: (self._values.get(s), self._errors.get(s)) for s in specs if s in self}

    def load(self, entries: dict) -> None:
        """Store the output of :meth:`entries` (in a worker process)."""
        for s, (value, error) in entries.items():
            self.put(s, value, error=error)


_ACTIVE = Memo()


def active() -> Memo:
    """The memo computations are looked up in (one per process unless :func:`using` one)."""
    return _ACTIVE


@contextmanager
def using(memo: Memo):
    """Make ``memo`` the active memo inside the ``with`` block."""
    global _ACTIVE
    before, _ACTIVE = _ACTIVE, memo
    try:
        yield memo
    finally:
        _ACTIVE = before


def compute(func, *args, **kwargs):
    """``func(*args, **kwargs)`` through the active memo (computed at most once per memo)."""
    return _ACTIVE.get(spec(func, *args, **kwargs))


def resolve(specs):
    """The results of a dict (or list) of specs, through the active memo, same shape."""
    if isinstance(specs, dict):
        return {k: _ACTIVE.get(s) for k, s in specs.items()}
    return [_ACTIVE.get(s) for s in specs]
