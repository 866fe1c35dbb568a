"""Measured force records: CSV files with units in the header, read strictly, never evaluated.

A record is what a force balance and a linear stage write during a protocol: the time since the
protocol started, the clamp height and the adhesive force, optionally with the standard
uncertainty of each force.  The file is UTF-8 text::

    # experiment 1, balance XS205 (lines starting with '#' are comments)
    time [s], gap [mm], force [mN], sigma [mN]
    0, 0.55, 0.0, 0.1
    5, 0.55, 30.2, 0.1
    ...

* the header names every column as ``NAME [UNIT]``; the names are ``time``, ``gap``, ``force``
  (all three required) and ``sigma`` (optional: the standard uncertainty of the force, which
  makes the fit's weights and standard errors absolute, see :func:`elastocap.lab.fit`);
* units are read by :func:`elastocap.lab.units.parse_unit` (names, prefixes, powers: the
  package's strict grammar, never evaluated) and must be a time, a length, a force and a force;
* every value is a finite decimal number (``1.5``, ``-2e-3``; no ``nan``, ``inf``, ``1_0`` or
  hexadecimal), the times increase strictly from >= 0, the gaps are > 0 and the sigmas > 0.

Every mistake is a ``ValueError`` naming the file and the line or column, e.g.
``record file 'data.csv': line 7, column 'force': 'abc' is not a number.``
:func:`write_record` writes the same format (atomically, :mod:`elastocap.safe_write`).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .units import KINDS, parse_unit, ureg

__all__ = ["ForceRecord", "read_record", "write_record", "COLUMNS", "MAX_RECORD_BYTES", "MAX_ROWS"]

#: column name -> (kind of :data:`elastocap.lab.units.KINDS`, required, what it is)
COLUMNS = {
    "time": ("time", True, "the time since the protocol started"),
    "gap": ("length", True, "the clamp height h_inf"),
    "force": ("force", True, "the adhesive force"),
    "sigma": ("force", False, "the standard uncertainty of the force"),
}
#: largest record file read (bytes): a day at 100 samples per second fits
MAX_RECORD_BYTES = 200_000_000
#: most data rows read
MAX_ROWS = 5_000_000
#: fewest data rows (a fit of one parameter needs more than one point)
MIN_ROWS = 3

_LABEL = re.compile(r"^\s*([A-Za-z_]+)\s*\[\s*([^\]]*?)\s*\]\s*$")
_NUMBER = re.compile(r"^\s*[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?\s*$")


class RecordError(ValueError):
    """A record file that cannot be read (the message names the file and the line or column)."""


@dataclass(frozen=True)
class ForceRecord:
    """A measured force record in SI units.

    Attributes
    ----------
    time : ndarray
        Seconds since the protocol started (strictly increasing, >= 0).
    gap : ndarray
        Clamp height [m].
    force : ndarray
        Adhesive force [N].
    sigma : ndarray or None
        Standard uncertainty of each force [N], if the record gives it.
    source : str
        Where it came from (the file name, or a description).
    units : dict
        The unit each column was given in (for writing it back, and for plots).
    """

    time: np.ndarray
    gap: np.ndarray
    force: np.ndarray
    sigma: np.ndarray | None = None
    source: str = "record"
    units: dict | None = None

    def __post_init__(self):
        n = np.asarray(self.time).size
        for name in ("time", "gap", "force", "sigma"):
            value = getattr(self, name)
            if value is None:
                continue
            arr = np.asarray(value, dtype=float)
            if arr.ndim != 1 or arr.size != n:
                raise ValueError(
                    f"{self.source}: `{name}` must be a 1-D array as long as `time` ({n}), got shape {arr.shape}."
                )
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{self.source}: `{name}` holds a value that is not finite.")
            object.__setattr__(self, name, arr)
        _check_values(self, lambda i, col, why: ValueError(f"{self.source}: `{col}`[{i}] {why}."))

    def __len__(self) -> int:
        return self.time.size


def _check_values(rec: ForceRecord, fail) -> None:
    if rec.time.size < MIN_ROWS:
        raise fail(0, "time", f"has {rec.time.size} rows; a fit needs at least {MIN_ROWS}")
    if rec.time[0] < 0:
        raise fail(0, "time", f"is {rec.time[0]:g} s < 0: times count from the start of the protocol")
    steps = np.diff(rec.time)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0)) + 1
        raise fail(
            i,
            "time",
            f"is {rec.time[i]:g} s, not after the previous {rec.time[i - 1]:g} s (times must increase strictly)",
        )
    for name, arr in (("gap", rec.gap), ("sigma", rec.sigma)):
        if arr is not None and np.any(arr <= 0):
            i = int(np.argmax(arr <= 0))
            raise fail(i, name, f"is {arr[i]:g} (SI), not > 0")


def _header(line: str, fail) -> tuple[list[str], dict]:
    names, units = [], {}
    for k, label in enumerate(line.split(",")):
        m = _LABEL.match(label)
        if m is None:
            raise fail(
                f"header column {k + 1} {label.strip()!r} must be a name and its unit in brackets, "
                "such as 'time [s]', 'gap [mm]' or 'force [mN]'"
            )
        name, unit_text = m.group(1).lower(), m.group(2)
        if name not in COLUMNS:
            raise fail(
                f"unknown column {name!r}; allowed: {', '.join(COLUMNS)} "
                f"({'; '.join(f'{n}: {w[2]}' for n, w in COLUMNS.items())})"
            )
        if name in units:
            raise fail(f"column {name!r} appears twice")
        kind = COLUMNS[name][0]
        try:
            unit = parse_unit(unit_text, name=f"the unit of column {name!r}")
        except ValueError as exc:
            raise fail(str(exc).rstrip(".")) from None
        if not ureg.Quantity(1.0, unit).check(KINDS[kind][0]):
            raise fail(
                f"column {name!r} is {COLUMNS[name][2]}, which must be {KINDS[kind][2]}; its unit {unit_text!r} is not"
            )
        names.append(name)
        units[name] = unit
    missing = [n for n, (_, required, _) in COLUMNS.items() if required and n not in units]
    if missing:
        raise fail(
            f"missing column(s) {', '.join(map(repr, missing))}; the header must name "
            "'time [UNIT]', 'gap [UNIT]' and 'force [UNIT]' (and optionally 'sigma [UNIT]')"
        )
    return names, units


def _read_text(path: Path, fail) -> str:
    try:
        size = path.stat().st_size
        if size > MAX_RECORD_BYTES:
            raise fail(f"is {size} bytes, more than the {MAX_RECORD_BYTES} read")
        raw = path.read_bytes()
    except FileNotFoundError:
        raise fail("does not exist") from None
    except IsADirectoryError:
        raise fail("is a directory, not a CSV file") from None
    except OSError as exc:
        raise fail(f"cannot be read ({exc.strerror or exc})") from None
    try:
        return raw.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError as exc:
        raise fail(f"is not UTF-8 text (byte {exc.start})") from None


def read_record(path) -> ForceRecord:
    """Read a force record (the format of the module docstring) into SI units.

    Raises
    ------
    ValueError
        Naming the file and the line or column: a missing, unreadable or non-UTF-8 file, a header
        without units or with unknown or missing columns, units of the wrong dimension, a field
        that is not a finite number, times that do not increase, gaps or sigmas <= 0.
    """
    if not isinstance(path, (str, os.PathLike)) or not str(path).strip():
        raise RecordError(f"record file: give the name of a CSV file, got {path!r}.")
    path = Path(path)

    def fail(why):
        return RecordError(f"record file {str(path)!r}: {why}.")

    lines = _read_text(path, fail).splitlines()
    body = [(i + 1, ln) for i, ln in enumerate(lines) if ln.strip() and not ln.lstrip().startswith("#")]
    if not body:
        raise fail("holds no header (e.g. 'time [s], gap [mm], force [mN]')")
    names, units = _header(body[0][1], fail)
    rows = body[1:]
    if len(rows) > MAX_ROWS:
        raise fail(f"has {len(rows)} data rows, more than the {MAX_ROWS} read")
    data = np.empty((len(rows), len(names)))
    for r, (lineno, line) in enumerate(rows):
        fields = line.split(",")
        if len(fields) != len(names):
            raise fail(f"line {lineno} has {len(fields)} fields, the header {len(names)}")
        for c, text in enumerate(fields):
            if not _NUMBER.match(text):
                raise fail(f"line {lineno}, column {names[c]!r}: {text.strip()!r} is not a finite decimal number")
            data[r, c] = float(text)
    with np.errstate(over="ignore", invalid="ignore"):
        cols = {
            n: ureg.Quantity(data[:, k], units[n]).to(KINDS[COLUMNS[n][0]][1]).magnitude for k, n in enumerate(names)
        }
    for n, arr in cols.items():
        if not np.all(np.isfinite(arr)):
            lineno = rows[int(np.argmax(~np.isfinite(arr)))][0]
            raise fail(f"line {lineno}, column {n!r}: the value is beyond the floating-point range in SI units")

    def value_error(i, col, why):
        where = f"line {rows[i][0]}, " if rows else ""
        return fail(f"{where}column {col!r} {why}")

    from types import SimpleNamespace

    _check_values(SimpleNamespace(time=cols["time"], gap=cols["gap"], sigma=cols.get("sigma")), value_error)
    rec = ForceRecord(
        cols["time"],
        cols["gap"],
        cols["force"],
        cols.get("sigma"),
        source=str(path),
        units={n: f"{u:~}" for n, u in units.items()},
    )
    return rec


#: units :func:`write_record` uses by default
DEFAULT_UNITS = {"time": "s", "gap": "mm", "force": "mN", "sigma": "mN"}


def write_record(path, record: ForceRecord, *, units: dict | None = None, comment: str = "") -> None:
    """Write ``record`` as a CSV file of the module's format (atomically).

    ``units`` maps a column to the unit to write it in (default :data:`DEFAULT_UNITS`); every
    ``comment`` line is written first, prefixed with ``#``.
    """
    from ..safe_write import write_text

    units = {**DEFAULT_UNITS, **(units or {})}
    cols = ["time", "gap", "force"] + (["sigma"] if record.sigma is not None else [])
    values = []
    for name in cols:
        parse_unit(units[name], name=f"units[{name!r}]")
        si = KINDS[COLUMNS[name][0]][1]
        values.append(ureg.Quantity(getattr(record, name), si).to(units[name]).magnitude)
    lines = [f"# {c}" for c in comment.splitlines()] if comment else []
    lines.append(", ".join(f"{n} [{units[n]}]" for n in cols))
    lines += [", ".join(f"{v:.12g}" for v in row) for row in zip(*values)]
    write_text(path, "\n".join(lines) + "\n")
