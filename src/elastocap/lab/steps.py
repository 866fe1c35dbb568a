"""Readable experiment steps, parsed once into hashable :class:`Step` objects.

In the spirit of PyBaMM's ``Experiment``: a protocol is a list of sentences such
as the loading protocol of section 'Experiments' ('Loading protocol'),

    "lower 5 um every 100 s until the force rises sharply"
    "hold for 10 minutes"
    "retract at 5 um/s until detached"

Each sentence is parsed by :func:`parse_step` into a frozen :class:`Step` that
keeps its text, its kind, its quantities (pint, from :data:`elastocap.lab.ureg`)
and its stop condition.  The grammar (case-insensitive; ``um`` is a micrometre,
any unit pint understands may be used)::

    hold|rest|wait [at GAP] (for TIME | until COND [or TIME])
    lower|raise|retract STEP every TIME [for TIME | N times | until COND [or TIME]]
    lower|raise|retract at SPEED (for TIME | to GAP | until COND [or TIME])
    lower|raise|retract to GAP (at SPEED | over TIME)
    ramp|change tension to TENSION over TIME
    set tension to TENSION
    lift|hang a (MASS | FORCE) load [for TIME | until COND [or TIME]]

with COND one of ``detached``, ``the force rises sharply`` (see
:func:`elastocap.lab.conditions.sharp_rise`).  Anything else raises a
``ValueError`` that names the step and lists valid examples.

Quantities are read by :func:`elastocap.lab.units.parse_quantity` (a number and a unit, never
evaluated) and must lie in the ranges of :data:`STEP_RANGES`; a step is at most
:data:`MAX_STEP_LENGTH` characters long.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import pint

from .units import KINDS, Q_, parse_quantity

__all__ = [
    "Step",
    "parse_step",
    "EXAMPLES",
    "CONDITIONS",
    "STEP_RANGES",
    "MAX_STEP_LENGTH",
    "MIN_DURATION",
    "MAX_DURATION",
]

#: longest step sentence accepted, in characters (the examples need up to 50)
MAX_STEP_LENGTH = 200
#: seconds; shortest duration, period or limit a step may give: a microsecond, nine orders of
#: magnitude below the time scale t* ~ 400 s of the paper's experiments
MIN_DURATION = 1e-6
#: seconds; longest duration, period or limit a step may give (and any step may last): 1e8 s,
#: about three years, beyond any bench-top protocol (the paper's longest step is 10 minutes)
MAX_DURATION = 1e8
#: SI range of every quantity a step may give: (low, high, why)
STEP_RANGES = {
    "gap": (1e-10, 1e3, "from the size of an atom to a kilometre"),
    "distance": (1e-10, 1e3, "from the size of an atom to a kilometre"),
    "period": (MIN_DURATION, MAX_DURATION, "a microsecond to 1e8 s, about three years"),
    "duration": (MIN_DURATION, MAX_DURATION, "a microsecond to 1e8 s, about three years"),
    "limit": (MIN_DURATION, MAX_DURATION, "a microsecond to 1e8 s, about three years"),
    "speed": (1e-12, 1e3, "from a nanometre in 17 minutes to a kilometre per second"),
    "tension": (1e-7, 1e8, "the tensions a PhysicalSystem accepts"),
    "load_mass": (1e-12, 1e6, "a nanogram to a thousand tonnes"),
    "load_force": (1e-11, 1e7, "the weights of those masses"),
}

#: valid example steps (quoted in error messages)
EXAMPLES = (
    "hold for 10 minutes",
    "hold at 0.3 mm for 15 s",
    "lower 5 um every 100 s until the force rises sharply",
    "retract at 5 um/s until detached",
    "lower to 0.6 mm at 2 um/s",
    "ramp tension to 7.1 N/m over 10 s",
    "lift a 2.7 g load until detached or 1 hour",
)

#: stop-condition phrase -> canonical name
CONDITIONS = {
    "detached": "detached",
    "detachment": "detached",
    "the force rises sharply": "sharp_rise",
    "force rises sharply": "sharp_rise",
}

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:e[-+]?\d+)?"
_UNIT = r"[a-zµμ°][\wµμ°]*(?:\s*(?:/|\*|\^|\*\*)\s*[\wµμ°]+)*"
_Q = rf"{_NUM}(?:\s*{_UNIT})?"
_COND = rf"(?:\s+until\s+(?P<until>.+?)(?:\s+or\s+(?P<limit>{_Q}))?)?"

_MOVE = r"(?P<verb>lower|raise|retract)"


def _re(pattern):
    return re.compile(pattern, re.IGNORECASE)


_PATTERNS = [
    (
        "hold",
        _re(
            rf"^(?:hold|rest|wait)(?:\s+at\s+(?P<gap>{_Q}))?"
            rf"(?:\s+for\s+(?P<duration>{_Q}))?{_COND}$"
        ),
    ),
    (
        "stairs",
        _re(
            rf"^{_MOVE}\s+(?:by\s+)?(?P<distance>{_Q})\s+every\s+"
            rf"(?P<period>{_Q})(?:\s+for\s+(?P<duration>{_Q})|"
            rf"\s+(?P<count>\d+)\s+times)?{_COND}$"
        ),
    ),
    (
        "move",
        _re(
            rf"^{_MOVE}\s+at\s+(?P<speed>{_Q})(?:\s+for\s+(?P<duration>{_Q})|"
            rf"\s+to\s+(?P<gap>{_Q}))?{_COND}$"
        ),
    ),
    (
        "move",
        _re(
            rf"^{_MOVE}\s+to\s+(?P<gap>{_Q})\s+(?:at\s+(?P<speed>{_Q})|"
            rf"over\s+(?P<duration>{_Q}))$"
        ),
    ),
    (
        "tension",
        _re(
            rf"^(?:ramp|change|increase|decrease)\s+(?:the\s+)?tension\s+to\s+"
            rf"(?P<tension>{_Q})\s+over\s+(?P<duration>{_Q})$"
        ),
    ),
    ("tension", _re(rf"^set\s+(?:the\s+)?tension\s+to\s+(?P<tension>{_Q})$")),
    (
        "load",
        _re(
            rf"^(?:lift|hang|apply)\s+(?:a\s+|an\s+)?(?P<load>{_Q})\s+load"
            rf"(?:\s+for\s+(?P<duration>{_Q}))?{_COND}$"
        ),
    ),
]

_FIELD_KINDS = {
    "gap": "length",
    "distance": "length",
    "period": "time",
    "duration": "time",
    "limit": "time",
    "speed": "speed",
    "tension": "tension",
}


@dataclass(frozen=True)
class Step:
    """One parsed protocol step (immutable, hashable, keeps its ``text``).

    Attributes
    ----------
    text : str
        The sentence as given.
    kind : str
        ``"hold"``, ``"stairs"`` (move by ``distance`` every ``period``), ``"move"``
        (constant ``speed`` or to a ``gap``), ``"tension"`` (ramp or set) or
        ``"load"`` (force control, a hanging ``load``).
    direction : int
        -1 to lower the clamp (smaller gap), +1 to raise/retract it, 0 otherwise.
    gap, distance, period, speed, tension, load, duration : pint.Quantity or None
        The step's quantities as written (``load`` is a mass or a force);
        ``duration`` is the fixed duration, or the upper limit for an ``until``
        step ("... or 1 hour").
    count : int or None
        Number of stairs ("5 times").
    until : str or None
        Stop condition: ``"detached"`` or ``"sharp_rise"``.
    """

    text: str
    kind: str
    direction: int = 0
    gap: pint.Quantity | None = None
    distance: pint.Quantity | None = None
    period: pint.Quantity | None = None
    speed: pint.Quantity | None = None
    tension: pint.Quantity | None = None
    load: pint.Quantity | None = None
    duration: pint.Quantity | None = None
    count: int | None = None
    until: str | None = None

    def __str__(self) -> str:
        return self.text

    def si(self, name: str) -> float | None:
        """Quantity ``name`` in SI units (m, s, m/s, N/m; load in N or kg), or None."""
        q = getattr(self, name)
        if q is None:
            return None
        if name == "load":
            return q.to("N").magnitude if q.check("[force]") else q.to("kg").magnitude
        return float(q.to(KINDS[_FIELD_KINDS[name]][1]).magnitude)

    @property
    def load_is_mass(self) -> bool:
        return self.load is not None and self.load.check("[mass]")

    @property
    def open_ended(self) -> bool:
        """True if the step's length is decided by its stop condition (no fixed length)."""
        if self.kind == "stairs":
            return self.count is None and (self.until is not None or self.duration is None)
        if self.kind == "move":
            return self.gap is None and (self.until is not None or self.duration is None)
        return self.until is not None


def _error(text, why):
    examples = "; ".join(f'"{e}"' for e in EXAMPLES)
    return ValueError(f"cannot parse protocol step {text!r}: {why}. Valid examples: {examples}.")


def _quantity(text, field, raw):
    kind = _FIELD_KINDS.get(field)
    try:
        mag, unit = parse_quantity(field, raw)
    except ValueError as exc:
        raise _error(text, str(exc).rstrip(".")) from None
    if unit is None:
        raise _error(text, f"{raw!r} has no units")
    q = Q_(mag, unit)
    if q.dimensionless:
        raise _error(text, f"{raw!r} has no units")
    if field == "load":
        if not (q.check("[mass]") or q.check("[force]")):
            raise _error(text, f"the load {raw!r} must be a mass or a force")
        kind, key = ("mass", "load_mass") if q.check("[mass]") else ("force", "load_force")
    elif not q.check(KINDS[kind][0]):
        raise _error(text, f"{raw!r} must be {KINDS[kind][2]} (for '{field}')")
    else:
        key = field
    if mag < 0 or (mag == 0 and field not in ("gap",)):
        raise _error(text, f"{raw!r} must be positive")
    si = float(q.to(KINDS[kind][1]).magnitude)
    lo, hi, why = STEP_RANGES[key]
    if not math.isfinite(si) or not lo <= si <= hi:
        raise _error(text, f"{raw!r} must be from {lo:g} to {hi:g} {KINDS[kind][1]} for '{field}' ({why})")
    return q


def parse_step(text) -> Step:
    """Parse one protocol sentence into a :class:`Step` (see the module grammar).

    A :class:`Step` passes through unchanged.

    Raises
    ------
    ValueError
        Unknown words, missing parts or inconsistent units; the message names the
        step and lists valid examples.
    """
    if isinstance(text, Step):
        return text
    if not isinstance(text, str):
        raise _error(text, "a step must be a string")
    if len(text) > MAX_STEP_LENGTH:
        raise ValueError(
            f"cannot parse protocol step {text[:40] + '...'!r}: a step has at most "
            f"{MAX_STEP_LENGTH} characters, this one {len(text)}."
        )
    norm = re.sub(r"\s+", " ", text.strip()).rstrip(".")
    norm = re.sub(r"\s*/\s*", "/", norm)
    for kind, pattern in _PATTERNS:  # noqa: B007 - the matching kind is used after the loop
        m = pattern.match(norm)  # keywords case-insensitive, units keep their case
        if m:
            break
    else:
        raise _error(text, "unknown wording")
    g = {k: v for k, v in m.groupdict().items() if v is not None}
    fields = {}
    for name in ("gap", "distance", "period", "speed", "tension", "load", "duration"):
        if name in g:
            fields[name] = _quantity(text, name, g[name])
    if "limit" in g:
        if "duration" in fields:
            raise _error(text, "give either 'for TIME' or 'until ... or TIME', not both")
        fields["duration"] = _quantity(text, "limit", g["limit"])
    until = None
    if "until" in g:
        until = CONDITIONS.get(g["until"].strip().lower())
        if until is None:
            raise _error(
                text, f"unknown stop condition {g['until']!r} (allowed: {', '.join(repr(c) for c in CONDITIONS)})"
            )
    count = int(g["count"]) if "count" in g else None
    if count == 0:
        raise _error(text, "the number of stairs must be positive")
    verb = g.get("verb", "").lower()
    direction = {"lower": -1, "raise": 1, "retract": 1}.get(verb, 0)
    if kind == "hold" and until is None and "duration" not in fields:
        raise _error(text, "a hold needs 'for TIME' or 'until CONDITION'")
    if kind == "move" and "speed" in fields and "gap" not in fields and "duration" not in fields and until is None:
        raise _error(text, "a move at constant speed needs 'for TIME', 'to GAP' or 'until ...'")
    if until == "sharp_rise" and kind != "stairs":
        raise _error(
            text,
            "'until the force rises sharply' applies to stepwise lowering "
            "('lower 5 um every 100 s until the force rises sharply')",
        )
    return Step(text=text, kind=kind, direction=direction, count=count, until=until, **fields)
