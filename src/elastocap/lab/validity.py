"""The model's assumptions for one system (section 'Model'), and the sheet's bending length.

Each assumption ``A << B`` of the paper is measured by the ratio ``A/B`` and judged
"satisfied" (ratio <= :data:`MUCH_LESS`, one order of magnitude), "marginal" (<= :data:`MARGINAL`)
or "violated"; a missing parameter gives "unknown".  The paper lists (section 'Experiments')
``h_inf/L << 1``, ``gamma_s/T << 1``, ``T >> E tau (h_inf/L)^2`` and ``T >> E tau^3/L^2``; we add
``V/L^3 << 1`` and ``T/(E tau) << 1`` (the strain of the pre-tension).

Bending is not an assumption to pass or fail but a length to state.  The sheet's bending stiffness
``B = E tau^3 / (12 (1 - nu^2))`` gives ``beta = B / (T L^2)`` (``docs/bending.md``) and the bending
length ``l_b = sqrt(B/T) = sqrt(beta) L``, the width of the layers at the clamp and at the edge of
contact that a membrane does not have.  The report states ``B``, ``beta`` and ``l_b`` (absolute and
relative to ``L``).  With the membrane model (``sheet_model="membrane"``, the paper's ``beta = 0``)
the row ``bending`` judges ``l_b/L << 1`` like the other assumptions (the paper's
``T >> E tau^3/L^2`` is ``12 (1 - nu^2) beta << 1``, a much weaker statement about the same
number); with ``sheet_model="bending"`` the sheet's stiffness is in the model and the row's
verdict is "modelled".
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

__all__ = ["Assumption", "ValidityReport", "ValidityWarning", "MUCH_LESS", "MARGINAL", "evaluate"]

#: a ratio at or below this satisfies "<<" (one order of magnitude)
MUCH_LESS = 0.1
#: a ratio above MUCH_LESS but at or below this is reported "marginal" (no warning);
#: above it the assumption is "violated" and a ValidityWarning is issued
MARGINAL = 0.5


class ValidityWarning(UserWarning):
    """An assumption of the model (section 'Model') is violated for this system."""


@dataclass(frozen=True)
class Assumption:
    """One assumption of the model, its measured ratio and the verdict.

    ``ratio`` is the left side over the right side of ``<<`` (e.g. ``h_inf/L``); ``None`` when a
    needed parameter is missing.  ``verdict`` is ``"satisfied"`` (ratio <= MUCH_LESS),
    ``"marginal"`` (<= MARGINAL), ``"violated"``, ``"unknown"`` or, for the sheet's bending in the
    bending model, ``"modelled"``.  ``details`` holds further numbers (the sheet's ``B``, ``beta``
    and bending length for the row ``bending``).
    """

    name: str
    condition: str
    ratio: float | None
    verdict: str
    needs: str = ""
    details: dict = field(default_factory=dict, compare=False, hash=False)

    @property
    def ok(self) -> bool:
        """True unless the assumption is violated (unknown counts as ok)."""
        return self.verdict != "violated"


@dataclass(frozen=True)
class ValidityReport:
    """The model's assumptions evaluated for one :class:`~elastocap.lab.PhysicalSystem`."""

    assumptions: tuple[Assumption, ...]

    @property
    def ok(self) -> bool:
        """True if no assumption is violated."""
        return all(a.ok for a in self.assumptions)

    def __getitem__(self, name: str) -> Assumption:
        for a in self.assumptions:
            if a.name == name:
                return a
        raise KeyError(name)

    def __iter__(self):
        return iter(self.assumptions)

    def to_dict(self) -> dict:
        """``{name: {"condition", "ratio", "verdict", **details}}`` (JSON-ready)."""
        return {
            a.name: {"condition": a.condition, "ratio": a.ratio, "verdict": a.verdict, **a.details}
            for a in self.assumptions
        }

    def violations(self) -> list[str]:
        """One sentence per violated assumption (the text of its :class:`ValidityWarning`)."""
        out = []
        for a in self.assumptions:
            if a.verdict == "violated":
                hint = " (sheet_model='bending' includes the sheet's bending stiffness)" if a.name == "bending" else ""
                out.append(f"model assumption {a.condition} is violated: ratio {a.ratio:.3g} > {MARGINAL}{hint}")
        return out

    def sheet_line(self) -> str | None:
        """The sheet's bending stiffness, ``beta`` and bending length in one sentence (None without a sheet)."""
        d = self["bending"].details
        if "beta" not in d:
            return None
        model = (
            "in the model (sheet_model='bending')"
            if d["sheet_model"] == "bending"
            else "not in the model: membrane, beta = 0 as in the paper (sheet_model='bending' includes it)"
        )
        return (
            f"sheet: B = E tau^3/(12 (1 - nu^2)) = {d['bending_stiffness_Nm']:.3g} N m (nu = {d['poisson_ratio']:g}), "
            f"beta = B/(T L^2) = {d['beta']:.3g}, bending length sqrt(B/T) = {d['bending_length_m'] * 1e3:.3g} mm "
            f"= {d['bending_length_over_L']:.3g} L; bending {model}"
        )

    def __str__(self) -> str:
        lines = [f"{'assumption':<16} {'condition':<30} {'ratio':>10}  verdict"]
        for a in self.assumptions:
            r = "-" if a.ratio is None else f"{a.ratio:.3g}"
            extra = f" (needs {a.needs})" if a.verdict == "unknown" else ""
            lines.append(f"{a.name:<16} {a.condition:<30} {r:>10}  {a.verdict}{extra}")
        sheet = self.sheet_line()
        if sheet:
            lines.append(sheet)
        return "\n".join(lines)


def _verdict(ratio):
    if ratio is None:
        return "unknown"
    if ratio <= MUCH_LESS:
        return "satisfied"
    if ratio <= MARGINAL:
        return "marginal"
    return "violated"


def _bending_row(system) -> Assumption:
    """The row ``bending``: the sheet's bending length against ``L`` (module docstring)."""
    membrane = system.sheet_model == "membrane"
    condition = "sqrt(B/T)/L << 1 (membrane)" if membrane else "sqrt(B/T)/L (modelled)"
    if system.bending is None:
        needs = ", ".join(n for n in ("youngs_modulus", "thickness") if getattr(system, n) is None)
        return Assumption("bending", condition, None, "unknown", needs)
    ratio = system.bending_length / system.radius
    details = {
        "sheet_model": system.sheet_model,
        "bending_stiffness_Nm": system.bending_stiffness,
        "poisson_ratio": system.poisson_ratio,
        "beta": system.bending,
        "bending_length_m": system.bending_length,
        "bending_length_over_L": ratio,
    }
    return Assumption("bending", condition, ratio, _verdict(ratio) if membrane else "modelled", details=details)


def evaluate(system, *, warn: bool = True) -> ValidityReport:
    """The :class:`ValidityReport` of ``system`` (module docstring); a :class:`ValidityWarning` for
    every violated assumption when ``warn``."""
    T, L = system.tension, system.radius
    h, E, tau = system.gap, system.youngs_modulus, system.thickness
    have_sheet = E is not None and tau is not None
    rows = [
        ("aspect_ratio", "h_inf/L << 1", None if h is None else h / L, "gap"),
        ("drop_aspect", "V/L^3 << 1", system.volume / L**3, ""),
        ("surface_tension", "gamma_s/T << 1", system.surface_tension / T, ""),
        (
            "stretching",
            "T >> E tau (h_inf/L)^2",
            E * tau * (h / L) ** 2 / T if have_sheet and h is not None else None,
            "gap, youngs_modulus, thickness",
        ),
    ]
    missing = [n for n in ("gap", "youngs_modulus", "thickness") if getattr(system, n) is None]
    assumptions = [
        Assumption(n, c, r, _verdict(r), ", ".join(m for m in missing if m in needs)) for n, c, r, needs in rows
    ]
    assumptions.append(_bending_row(system))
    hooke = T / (E * tau) if have_sheet else None
    assumptions.append(
        Assumption("hookean", "T/(E tau) << 1", hooke, _verdict(hooke), ", ".join(m for m in missing if m != "gap"))
    )
    report = ValidityReport(tuple(assumptions))
    if warn:
        for text in report.violations():
            warnings.warn(text, ValidityWarning, stacklevel=3)
    return report
