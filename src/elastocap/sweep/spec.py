"""What a sweep computes: a task name and the parameter points it runs over.

A sweep is either a *grid* -- the cartesian product of named value lists, e.g.
Gamma log-spaced times H_inf (the axes of the regime map, ``eq:DimlessVars``) --
or an explicit *list* of parameter dicts.  Each point has a task id that depends
only on the task name and the point's parameters, so that a resumed sweep
recognises what already finished whatever order or batch size it runs in.

Command-line value syntax (:func:`parse_param`)::

    gamma=logspace:0:4:50     50 values 10**0 ... 10**4 (numpy.logspace)
    hinf=linspace:1:20:40     40 values 1 ... 20 (numpy.linspace)
    n=arange:0:10:2           0, 2, 4, 6, 8 (numpy.arange)
    gamma=1,10,100            an explicit list
    method=bdf                a single value (a one-point axis)

Numbers are parsed as ``int`` when written as integers, else ``float``; anything
else stays a string.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass, field
from numbers import Real

import numpy as np

from .limits import MAX_POINTS

__all__ = ["SweepSpec", "parse_param", "parse_value", "point_id"]

#: hex digits of the SHA-1 used as task id (64 bits: no collisions in practice)
ID_LENGTH = 16

_GENERATORS = ("linspace", "logspace", "geomspace", "arange")
_PARAM_EXAMPLES = "gamma=logspace:0:4:50, hinf=linspace:1:20:40, gamma=1,10,100"


def parse_value(text: str):
    """Parse one command-line value: ``int``, then ``float``, else the string."""
    text = text.strip()
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def parse_param(text: str) -> tuple[str, list]:
    """Parse ``NAME=SPEC`` into ``(name, values)``; see the module docstring.

    Raises
    ------
    ValueError
        If ``text`` is not of the form ``NAME=SPEC`` or a generator is malformed.
    """
    name, sep, spec = text.partition("=")
    name = name.strip()
    if not sep or not name.isidentifier() or not spec.strip():
        raise ValueError(f"`--param` must look like NAME=SPEC (e.g. {_PARAM_EXAMPLES}), got {text!r}.")
    head, _, rest = spec.partition(":")
    if head in _GENERATORS:
        args = rest.split(":")
        try:
            nums = [float(a) for a in args]
        except ValueError:
            nums = None
        if nums is not None and not all(math.isfinite(x) for x in nums):
            raise ValueError(f"`--param {name}`: {head} needs finite numbers, got {spec!r}.")
        if head == "arange":
            if nums is None or len(nums) not in (2, 3) or (len(nums) == 3 and nums[2] == 0):
                raise ValueError(f"`--param {name}`: arange needs START:STOP[:STEP] with STEP != 0, got {spec!r}.")
            start, stop, step = (*nums, 1.0) if len(nums) == 2 else nums
            count = max(0, math.ceil((stop - start) / step))
        else:
            if nums is None or len(nums) != 3 or not float(nums[2]).is_integer() or nums[2] < 1:
                raise ValueError(
                    f"`--param {name}`: {head} needs START:STOP:NUM with integer NUM >= 1, got {spec!r}."
                )
            if head == "geomspace" and nums[0] * nums[1] <= 0:
                raise ValueError(f"`--param {name}`: geomspace needs START and STOP of the same sign, "
                                 f"not zero, got {spec!r}.")
            count = int(nums[2])
        if count > MAX_POINTS:  # refused before numpy allocates it
            raise ValueError(f"`--param {name}`: {spec!r} has {count:.4g} values; a sweep may hold at most "
                             f"{MAX_POINTS} points.")
        if head == "arange":
            values = np.arange(start, stop, step).tolist()
        else:
            with np.errstate(over="ignore"):
                values = getattr(np, head)(nums[0], nums[1], count).tolist()
        if not values:
            raise ValueError(f"`--param {name}`: {spec!r} gives no values.")
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"`--param {name}`: {spec!r} gives values that overflow to infinity.")
        return name, values
    return name, [parse_value(v) for v in spec.split(",") if v.strip()]


def _canonical(name: str, value):
    """Return ``value`` as a JSON-able scalar, or raise ``ValueError``."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, (bool, str)):
        return value
    if isinstance(value, Real):
        if isinstance(value, int):
            return int(value)
        x = float(value)
        if not math.isfinite(x):
            raise ValueError(f"parameter `{name}` must be finite, got {value!r}.")
        return x
    raise ValueError(f"parameter `{name}` must be a number, bool or string, got {value!r}.")


def point_id(function: str, params: dict) -> str:
    """Deterministic task id of one point: a hash of the task name and parameters.

    Floats enter through their shortest round-trip ``repr`` (exact); the order
    of the keys does not matter.
    """
    payload = json.dumps({"f": function, "p": params}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha1(payload.encode()).hexdigest()[:ID_LENGTH]


@dataclass(frozen=True)
class SweepSpec:
    """A task name over a grid or an explicit list of points.

    Parameters
    ----------
    function : str
        Task name (see :mod:`elastocap.sweep.tasks`) or ``"module:function"``.
    axes : dict of str to list, optional
        Grid axes, in order; the sweep is their cartesian product.
    points : list of dict, optional
        Explicit points (exactly one of ``axes`` and ``points``).
    fixed : dict, optional
        Keyword arguments passed unchanged to every call (e.g. ``t_end``).
    """

    function: str
    axes: dict | None = None
    points: list | None = None
    fixed: dict = field(default_factory=dict)

    def __post_init__(self):
        if not isinstance(self.function, str) or not self.function:
            raise ValueError(f"`function` must be a task name, got {self.function!r}.")
        if (self.axes is None) == (self.points is None):
            raise ValueError("give exactly one of `grid` (dict of value lists) and `points` (list of dicts).")
        fixed = {str(k): _canonical(k, v) for k, v in dict(self.fixed or {}).items()}
        object.__setattr__(self, "fixed", fixed)
        if self.axes is not None:
            if not isinstance(self.axes, dict) or not self.axes:
                raise ValueError("`grid` must be a non-empty dict of parameter name -> list of values.")
            axes = {}
            for name, values in self.axes.items():
                if np.ndim(values) == 0:
                    values = [values]
                values = [_canonical(name, v) for v in values]
                if not values:
                    raise ValueError(f"grid axis `{name}` is empty.")
                if len(set(values)) != len(values):
                    raise ValueError(f"grid axis `{name}` has repeated values.")
                if name in fixed:
                    raise ValueError(f"`{name}` is both a grid axis and a fixed argument.")
                axes[str(name)] = values
            object.__setattr__(self, "axes", axes)
            size = math.prod(len(v) for v in axes.values())
        else:
            if not isinstance(self.points, (list, tuple)) or not self.points:
                raise ValueError("`points` must be a non-empty list of parameter dicts.")
            pts = []
            for p in self.points:
                if not isinstance(p, dict):
                    raise ValueError(f"each entry of `points` must be a dict, got {p!r}.")
                both = sorted(set(map(str, p)) & set(fixed))
                if both:
                    raise ValueError(f"`{both[0]}` is both a parameter of a point and a fixed argument.")
                pts.append({str(k): _canonical(k, v) for k, v in p.items()})
            object.__setattr__(self, "points", pts)
            size = len(pts)
        if size > MAX_POINTS:
            raise ValueError(f"a sweep may hold at most {MAX_POINTS} points, this one has {size}.")
        ids = [point_id(self.function, p) for p in self.iter_points()]
        object.__setattr__(self, "_ids", ids)  # computed once: hashing 1e6 points takes seconds
        if len(set(ids)) != len(ids):
            raise ValueError("`points` contains the same parameters more than once.")

    @property
    def kind(self) -> str:
        """``"grid"`` or ``"list"``."""
        return "grid" if self.axes is not None else "list"

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape (axis lengths), or ``(n_points,)`` for a list."""
        if self.axes is not None:
            return tuple(len(v) for v in self.axes.values())
        return (len(self.points),)

    def iter_points(self):
        """Yield the parameter dict of every point, in C order for a grid."""
        if self.axes is not None:
            names = list(self.axes)
            for combo in itertools.product(*self.axes.values()):
                yield dict(zip(names, combo))
        else:
            yield from (dict(p) for p in self.points)

    def ids(self) -> list[str]:
        """Task ids of all points, in :meth:`iter_points` order."""
        return list(self._ids)

    def to_json(self) -> dict:
        """JSON-able description (axes as an ordered list of pairs)."""
        out = {"function": self.function, "kind": self.kind, "fixed": self.fixed}
        if self.axes is not None:
            out["axes"] = [[k, v] for k, v in self.axes.items()]
        else:
            out["points"] = self.points
        return out

    @classmethod
    def from_json(cls, data: dict) -> SweepSpec:
        """Inverse of :meth:`to_json`."""
        axes = dict((k, v) for k, v in data["axes"]) if data.get("axes") is not None else None
        return cls(data["function"], axes=axes, points=data.get("points"), fixed=data.get("fixed", {}))
