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
import re
from dataclasses import dataclass, field
from numbers import Real

import numpy as np

from .limits import MAX_POINTS

__all__ = ["SweepSpec", "parse_param", "parse_value", "point_id", "id_strings", "id_integers", "id_text"]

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
                raise ValueError(f"`--param {name}`: {head} needs START:STOP:NUM with integer NUM >= 1, got {spec!r}.")
            if head == "geomspace" and nums[0] * nums[1] <= 0:
                raise ValueError(
                    f"`--param {name}`: geomspace needs START and STOP of the same sign, not zero, got {spec!r}."
                )
            count = int(nums[2])
        if count > MAX_POINTS:  # refused before numpy allocates it
            raise ValueError(
                f"`--param {name}`: {spec!r} has {count:.4g} values; a sweep may hold at most {MAX_POINTS} points."
            )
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


def _payload(function: str, params: dict, fixed: dict | None) -> str:
    body = {"f": function, "p": params}
    if fixed:
        body["fixed"] = fixed
    return json.dumps(body, sort_keys=True, separators=(",", ":"))


def point_id(function: str, params: dict, fixed: dict | None = None) -> str:
    """Deterministic task id of one point: a hash of the task name, its parameters and the fixed arguments.

    Two points share an id only if they call the same function with the same arguments, so a
    result is never taken for another sweep's (``--set y=1000`` never reuses a point computed
    with ``y=10``).  Floats enter through their shortest round-trip ``repr`` (exact); the
    order of the keys does not matter; without fixed arguments the id is the one elastocap
    0.1-0.2 gave.
    """
    return hashlib.sha1(_payload(function, params, fixed).encode()).hexdigest()[:ID_LENGTH]


def _json_piece(name: str, value) -> str:
    return f"{json.dumps(name)}:{json.dumps(value)}"


def _grid_id_rows(function: str, axes: dict, fixed: dict | None):
    """:func:`point_id` of every grid point in C order, one ``uint64`` array per innermost row.

    The same bytes as :func:`point_id` are hashed, but the SHA-1 state of everything before
    the innermost axis's value is computed once per row (about 0.6 us per point, not 3).
    """
    names = list(axes)
    inner, outer = names[-1], names[:-1]
    ordered = sorted(names)  # the payload's key order
    j = ordered.index(inner)
    head = _payload(function, {}, fixed)[:-3] + "{"  # '{"f":...,"p":{' without the closing '}}'
    inner_pieces = [_json_piece(inner, v).encode() for v in axes[inner]]
    pieces = {k: [_json_piece(k, v) for v in axes[k]] for k in outer}
    for combo in itertools.product(*(pieces[name] for name in outer)):
        by_name = dict(zip(outer, combo))
        before = "".join(by_name[name] + "," for name in ordered[:j])
        after = "".join("," + by_name[name] for name in ordered[j + 1 :])
        start = hashlib.sha1((head + before).encode()).copy
        tail = (after + "}}").encode()
        buf = bytearray()
        for piece in inner_pieces:
            h = start()
            h.update(piece)
            h.update(tail)
            buf += h.digest()[:8]
        yield np.frombuffer(bytes(buf), dtype=">u8").astype(np.uint64)


def id_strings(ids) -> list[str]:
    """Task ids as the hex strings :func:`point_id` gives, from :meth:`SweepSpec.id_array` integers."""
    text = np.asarray(ids, dtype=np.uint64).astype(">u8").tobytes().hex()
    return [text[i : i + ID_LENGTH] for i in range(0, len(text), ID_LENGTH)]


def id_text(ids, sep: str = ",", quote: str = "") -> str:
    """``sep.join(quote + h + quote for h in id_strings(ids))`` without a Python string per id
    (a million ids in ~20 ms, not ~0.5 s: the manifest line and the batch names of large sweeps)."""
    ids = np.asarray(ids, dtype=np.uint64)
    hexes = np.frombuffer(ids.astype(">u8").tobytes().hex().encode("ascii"), dtype=np.uint8)
    q, s = (np.frombuffer(x.encode("ascii"), dtype=np.uint8) for x in (quote, sep))
    rows = np.empty((len(ids), 2 * len(q) + ID_LENGTH + len(s)), dtype=np.uint8)
    rows[:, : len(q)] = q
    rows[:, len(q) : len(q) + ID_LENGTH] = hexes.reshape(-1, ID_LENGTH)
    rows[:, len(q) + ID_LENGTH : 2 * len(q) + ID_LENGTH] = q
    rows[:, 2 * len(q) + ID_LENGTH :] = s
    data = rows.tobytes()
    return data[: max(0, len(data) - len(s))].decode("ascii")


def id_integers(ids) -> np.ndarray:
    """Inverse of :func:`id_strings` (``ValueError`` unless every id is 16 lower-case hex digits)."""
    ids = list(ids)
    if not all(isinstance(s, str) and len(s) == ID_LENGTH for s in ids) or not _HEX.fullmatch("".join(ids)):
        raise ValueError("task ids must be 16 lower-case hexadecimal digits")
    return np.frombuffer(bytes.fromhex("".join(ids)), dtype=">u8").astype(np.uint64)


_HEX = re.compile(r"[0-9a-f]*")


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
    legacy_ids : bool
        Task ids without the fixed arguments, as stores of format ``elastocap-sweep/1``
        (elastocap 0.1-0.2) recorded them; never set for a new sweep.
    """

    function: str
    axes: dict | None = None
    points: list | None = None
    fixed: dict = field(default_factory=dict)
    legacy_ids: bool = field(default=False, compare=False)

    def __post_init__(self):
        if not isinstance(self.function, str) or not self.function:
            raise ValueError(f"`function` must be a task name, got {self.function!r}.")
        if (self.axes is None) == (self.points is None):
            raise ValueError("give exactly one of `grid` (dict of value lists) and `points` (list of dicts).")
        if not isinstance(self.fixed or {}, dict):
            raise ValueError(f"`fixed` must be a dict of argument name -> value, got {self.fixed!r}.")
        fixed = {_name(k): _canonical(k, v) for k, v in dict(self.fixed or {}).items()}
        object.__setattr__(self, "fixed", fixed)
        if self.axes is not None:
            self._set_axes(fixed)
        else:
            self._set_points(fixed)
        if self.size > MAX_POINTS:
            raise ValueError(f"a sweep may hold at most {MAX_POINTS} points, this one has {self.size}.")

    def _set_axes(self, fixed: dict) -> None:
        if not isinstance(self.axes, dict) or not self.axes:
            raise ValueError("`grid` must be a non-empty dict of parameter name -> list of values.")
        axes = {}
        for name, values in self.axes.items():
            name = _name(name)
            if np.ndim(values) == 0:
                values = [values]
            if isinstance(values, (str, bytes, dict)) or np.ndim(values) != 1:
                raise ValueError(f"grid axis `{name}` must be a list of values, got {values!r:.80}.")
            values = [_canonical(name, v) for v in values]
            if not values:
                raise ValueError(f"grid axis `{name}` is empty.")
            if len(set(map(_key, values))) != len(values):
                raise ValueError(f"grid axis `{name}` has repeated values.")
            if name in fixed:
                raise ValueError(f"`{name}` is both a grid axis and a fixed argument.")
            axes[name] = values
        object.__setattr__(self, "axes", axes)

    def _set_points(self, fixed: dict) -> None:
        if not isinstance(self.points, (list, tuple)) or not self.points:
            raise ValueError("`points` must be a non-empty list of parameter dicts.")
        if len(self.points) > MAX_POINTS:
            raise ValueError(f"a sweep may hold at most {MAX_POINTS} points, this one has {len(self.points)}.")
        pts, seen = [], set()
        for p in self.points:
            if not isinstance(p, dict):
                raise ValueError(f"each entry of `points` must be a dict, got {p!r:.80}.")
            both = sorted(set(map(str, p)) & set(fixed))
            if both:
                raise ValueError(f"`{both[0]}` is both a parameter of a point and a fixed argument.")
            point = {_name(k): _canonical(k, v) for k, v in p.items()}
            key = tuple(sorted((k, _key(v)) for k, v in point.items()))
            if key in seen:
                raise ValueError("`points` contains the same parameters more than once.")
            seen.add(key)
            pts.append(point)
        object.__setattr__(self, "points", pts)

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

    @property
    def size(self) -> int:
        """Number of points."""
        return math.prod(self.shape)

    def parameter_names(self) -> list[str]:
        """Every argument name a call receives: the axes (or the points' keys), then the fixed ones."""
        names = list(self.axes) if self.axes is not None else []
        for p in self.points or ():
            names += [k for k in p if k not in names]
        return names + [k for k in self.fixed if k not in names]

    def iter_points(self):
        """Yield the parameter dict of every point, in C order for a grid."""
        if self.axes is not None:
            names = list(self.axes)
            for combo in itertools.product(*self.axes.values()):
                yield dict(zip(names, combo))
        else:
            yield from (dict(p) for p in self.points)

    def points_at(self, indices) -> list[dict]:
        """The parameter dicts of the points at flat ``indices`` (C order for a grid)."""
        indices = np.asarray(indices, dtype=np.int64)
        if self.axes is None:
            return [dict(self.points[i]) for i in indices.tolist()]
        names = list(self.axes)
        subs = np.unravel_index(indices, self.shape)
        columns = [[self.axes[name][k] for k in sub.tolist()] for name, sub in zip(names, subs)]
        return [dict(zip(names, row)) for row in zip(*columns)]

    def iter_id_chunks(self, size: int = 65536):
        """Yield ``(start, ids)``: the task ids (``uint64``) of the points from flat index ``start`` on,
        about ``size`` at a time, in :meth:`iter_points` order -- without holding them all."""
        cached = self.__dict__.get("_id_array")
        if cached is not None:
            for start in range(0, len(cached), size):
                yield start, cached[start : start + size]
            return
        fixed = None if self.legacy_ids else self.fixed
        if self.axes is None:
            for start in range(0, len(self.points), size):
                yield start, id_integers([point_id(self.function, p, fixed) for p in self.points[start : start + size]])
            return
        start, rows, n = 0, [], 0
        for row in _grid_id_rows(self.function, self.axes, fixed):
            rows.append(row)
            n += len(row)
            if n >= size:
                yield start, np.concatenate(rows)
                start, rows, n = start + n, [], 0
        if rows:
            yield start, np.concatenate(rows)

    def columns_at(self, indices, defaults: dict | None = None) -> dict:
        """Each parameter as an array over the points at flat ``indices`` (for batched tasks).

        Numbers give int or float arrays, anything else an object array of the values.  A point
        of a list that lacks a parameter another point gives takes its value from ``defaults``
        (the task's defaults: what a point-by-point call would use); ``ValueError`` if
        ``defaults`` has none for it.
        """
        indices = np.asarray(indices, dtype=np.int64)
        if self.axes is None:
            pts = [self.points[i] for i in indices.tolist()]
            names = list(dict.fromkeys(k for p in pts for k in p))
            lacking = [k for k in names if any(k not in p for p in pts) and k not in (defaults or {})]
            if lacking:
                raise ValueError(
                    f"a batched task needs the same parameters at every point of the list "
                    f"(`{lacking[0]}` is missing at some point and has no default)"
                )
            return {k: _array([p.get(k, (defaults or {}).get(k)) for p in pts]) for k in names}
        subs = np.unravel_index(indices, self.shape)
        return {name: _array(self.axes[name])[sub] for name, sub in zip(self.axes, subs)}

    def id_array(self) -> np.ndarray:
        """Task ids of all points as unsigned 64-bit integers, in :meth:`iter_points` order.

        Computed once (about 0.6 us per grid point) and kept: 8 bytes per point.
        """
        cached = self.__dict__.get("_id_array")
        if cached is None:
            chunks = [ids for _, ids in self.iter_id_chunks()]
            cached = np.concatenate(chunks) if chunks else np.empty(0, dtype=np.uint64)
            cached.setflags(write=False)
            object.__setattr__(self, "_id_array", cached)
        return cached

    def ids(self) -> list[str]:
        """Task ids of all points (hex strings, :func:`point_id`), in :meth:`iter_points` order."""
        return id_strings(self.id_array())

    def to_json(self) -> dict:
        """JSON-able description (axes as an ordered list of pairs)."""
        out = {"function": self.function, "kind": self.kind, "fixed": self.fixed}
        if self.axes is not None:
            out["axes"] = [[k, v] for k, v in self.axes.items()]
        else:
            out["points"] = self.points
        return out

    def digest(self) -> str:
        """SHA-256 of :meth:`to_json` (keys sorted): what a store records with every batch."""
        text = json.dumps(self.to_json(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    @classmethod
    def from_json(cls, data: dict, *, legacy_ids: bool = False) -> SweepSpec:
        """Inverse of :meth:`to_json` (``ValueError`` or ``TypeError`` for anything else)."""
        if not isinstance(data, dict):
            raise ValueError(f"a sweep spec must be a JSON object, got {type(data).__name__}.")
        axes = data.get("axes")
        if axes is not None:
            if not isinstance(axes, list) or not all(isinstance(a, list) and len(a) == 2 for a in axes):
                raise ValueError("`axes` must be a list of [name, values] pairs.")
            names = [a[0] for a in axes]
            if len(set(map(str, names))) != len(names):
                raise ValueError("`axes` names an axis twice.")
            axes = dict((k, v) for k, v in axes)
        return cls(
            data["function"], axes=axes, points=data.get("points"), fixed=data.get("fixed", {}), legacy_ids=legacy_ids
        )


def _array(values: list) -> np.ndarray:
    """``values`` as an int or float array if they are all numbers (not bools), else as objects."""
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return np.asarray(values)
    return np.asarray(values, dtype=object)


def _name(name) -> str:
    """A parameter name: a Python identifier (``ValueError`` otherwise)."""
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"parameter names must be identifiers, got {name!r:.80}.")
    return name


def _key(value):
    """Hashable key that tells 1, 1.0 and True apart (they are different arguments)."""
    return type(value).__name__, value
