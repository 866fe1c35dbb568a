"""A physical membrane-droplet system in SI units and its dimensionless groups.

The paper works with the dimensionless variables of ``eq:NonDim``: lengths in
the plane are scaled by the clamp radius ``L``, heights by ``V/L^2``, pressures
by ``gamma_s L^2 cos(theta)/V``, forces by ``gamma_s L^4 cos(theta)/V`` and time by
``t* = 12 mu L^4 / (gamma_s V cos(theta))`` (section 'Dynamics').  The static
problem is controlled by (``eq:DimlessVars``)

    Gamma = gamma_s L^6 cos(theta) / (T V^2),     H_inf = L^2 h_inf / V.

:class:`PhysicalSystem` holds the SI parameters, computes these groups and
scales, converts results both ways, and reports on the model's assumptions
(section 'Model'): ``h_inf/L << 1``, ``gamma_s/T << 1``, ``T >> E tau (h_inf/L)^2``,
``T >> E tau^3/L^2`` and ``T/(E tau) << 1``.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass

import numpy as np

from .units import format_si, to_si

__all__ = ["PhysicalSystem", "Assumption", "ValidityReport", "EquilibriumSI", "ValidityWarning"]

#: a ratio at or below this satisfies "<<" (one order of magnitude)
MUCH_LESS = 0.1
#: a ratio above MUCH_LESS but at or below this is reported "marginal" (no warning);
#: above it the assumption is "violated" and a ValidityWarning is issued
MARGINAL = 0.5

_FIELDS = {  # field -> (kind, required)
    "surface_tension": ("surface_tension", True),
    "contact_angle": ("angle", True),
    "tension": ("tension", True),
    "volume": ("volume", True),
    "radius": ("length", True),
    "gap": ("length", False),
    "viscosity": ("viscosity", False),
    "youngs_modulus": ("modulus", False),
    "thickness": ("length", False),
}


class ValidityWarning(UserWarning):
    """An assumption of the model (section 'Model') is violated for this system."""


@dataclass(frozen=True)
class Assumption:
    """One assumption of the model, its measured ratio and the verdict.

    ``ratio`` is the left side over the right side of ``<<`` (e.g. ``h_inf/L``, or
    ``E tau^3 / (L^2 T)`` for ``T >> E tau^3/L^2``); ``None`` when a needed
    parameter is missing.  ``verdict`` is ``"satisfied"`` (ratio <= MUCH_LESS),
    ``"marginal"`` (<= MARGINAL), ``"violated"`` or ``"unknown"``.
    """

    name: str
    condition: str
    ratio: float | None
    verdict: str
    needs: str = ""

    @property
    def ok(self) -> bool:
        """True unless the assumption is violated (unknown counts as ok)."""
        return self.verdict != "violated"


@dataclass(frozen=True)
class ValidityReport:
    """The model's assumptions evaluated for one :class:`PhysicalSystem`."""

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
        return {a.name: {"condition": a.condition, "ratio": a.ratio, "verdict": a.verdict}
                for a in self.assumptions}

    def __str__(self) -> str:
        lines = [f"{'assumption':<16} {'condition':<24} {'ratio':>10}  verdict"]
        for a in self.assumptions:
            r = "-" if a.ratio is None else f"{a.ratio:.3g}"
            extra = f" (needs {a.needs})" if a.verdict == "unknown" else ""
            lines.append(f"{a.name:<16} {a.condition:<24} {r:>10}  {a.verdict}{extra}")
        return "\n".join(lines)


@dataclass(frozen=True)
class EquilibriumSI:
    """A static equilibrium in SI units (from ``eq:AdhesForce`` and the branches).

    Attributes are ``force`` [N], ``r_m`` (meniscus radius) [m], ``h_m``
    (meniscus height) [m], ``c`` (contact radius, 0 if none) [m], ``contact``,
    ``stable`` and ``dimensionless`` (the underlying dimensionless equilibrium).
    """

    force: float
    r_m: float
    h_m: float
    c: float
    contact: bool
    stable: bool
    dimensionless: object = dataclasses.field(repr=False, compare=False)


def _verdict(ratio):
    if ratio is None:
        return "unknown"
    if ratio <= MUCH_LESS:
        return "satisfied"
    if ratio <= MARGINAL:
        return "marginal"
    return "violated"


@dataclass(frozen=True)
class PhysicalSystem:
    """A droplet between a tense clamped membrane and a rigid plate, in SI units.

    Every parameter accepts a pint quantity, a string with units (``"4.9 N/m"``)
    or a float in SI units (radians for the angle); they are stored as SI floats.

    Parameters
    ----------
    surface_tension : gamma_s [N/m]
    contact_angle : theta, in [0, pi/2) so that ``cos(theta) > 0``
    tension : membrane tension T [N/m]
    volume : droplet volume V [m^3]
    radius : clamp radius L [m]
    gap : clamp height h_inf above the plate [m], optional
    viscosity : liquid viscosity mu [Pa s], optional (needed for ``time_scale``)
    youngs_modulus, thickness : E [Pa] and tau [m] of the sheet, optional (validity)

    Notes
    -----
    Dimensionless groups ``eq:DimlessVars``; scales ``eq:NonDim`` and t* of
    section 'Dynamics'.
    """

    from .._html import repr_html as _repr_html_  # Jupyter: table and profile plot
    surface_tension: float
    contact_angle: float
    tension: float
    volume: float
    radius: float
    gap: float | None = None
    viscosity: float | None = None
    youngs_modulus: float | None = None
    thickness: float | None = None

    def __post_init__(self):
        for name, (kind, required) in _FIELDS.items():
            value = getattr(self, name)
            if value is None:
                if required:
                    raise ValueError(f"`{name}` is required.")
                continue
            si = to_si(name, value, kind, positive=(kind != "angle"))
            if not isinstance(si, float):
                raise ValueError(f"`{name}` must be a single value, got an array.")
            object.__setattr__(self, name, si)
        if not 0.0 <= self.contact_angle < math.pi / 2:
            raise ValueError(
                f"`contact_angle` must be in [0, 90) degrees (a wetting liquid, cos > 0), "
                f"got {math.degrees(self.contact_angle):.4g} deg."
            )

    # ----------------------------------------------------------------- groups
    def with_(self, **changes) -> "PhysicalSystem":
        """A copy with some parameters changed (same units rules as the constructor)."""
        unknown = set(changes) - set(_FIELDS)
        if unknown:
            raise ValueError(f"unknown parameter(s) {sorted(unknown)}; allowed: {', '.join(_FIELDS)}.")
        return dataclasses.replace(self, **changes)

    @property
    def wetting_tension(self) -> float:
        """``gamma_s cos(theta)`` [N/m], the combination the model depends on."""
        return self.surface_tension * math.cos(self.contact_angle)

    @property
    def gamma(self) -> float:
        """Deformability Gamma = gamma_s L^6 cos(theta) / (T V^2) (``eq:DimlessVars``)."""
        return self.gamma_from_tension(self.tension)

    @property
    def hinf(self) -> float:
        """Dimensionless gap H_inf = L^2 h_inf / V (``eq:DimlessVars``)."""
        return self.gap_to_hinf(self._need("gap"))

    @property
    def horizontal_scale(self) -> float:
        """Radial length scale L [m] (``eq:NonDim``)."""
        return self.radius

    @property
    def vertical_scale(self) -> float:
        """Vertical length scale V/L^2 [m] (``eq:NonDim``)."""
        return self.volume / self.radius**2

    @property
    def pressure_scale(self) -> float:
        """Pressure scale gamma_s L^2 cos(theta)/V [Pa] (``eq:NonDim``)."""
        return self.wetting_tension * self.radius**2 / self.volume

    @property
    def force_scale(self) -> float:
        """Force scale gamma_s L^4 cos(theta)/V [N] (``eq:NonDim``)."""
        return self.wetting_tension * self.radius**4 / self.volume

    @property
    def time_scale(self) -> float:
        """t* = 12 mu L^4 / (gamma_s V cos(theta)) [s] (section 'Dynamics')."""
        return 12.0 * self._need("viscosity") * self.radius**4 / (self.wetting_tension * self.volume)

    def _need(self, name):
        value = getattr(self, name)
        if value is None:
            raise ValueError(f"`{name}` is not set for this system; use .with_({name}=...).")
        return value

    # ------------------------------------------------------------ conversions
    def force_to_si(self, force):
        """Dimensionless force F (``eq:AdhesForce``) -> newtons."""
        return np.asarray(force, dtype=float)[()] * self.force_scale

    def force_from_si(self, force):
        """Force (N, or quantity) -> dimensionless F."""
        return to_si("force", force, "force") / self.force_scale

    def pressure_to_si(self, pressure):
        """Dimensionless P -> pascals."""
        return np.asarray(pressure, dtype=float)[()] * self.pressure_scale

    def pressure_from_si(self, pressure):
        """Pressure (Pa, or quantity) -> dimensionless P."""
        return to_si("pressure", pressure, "pressure") / self.pressure_scale

    def gap_to_hinf(self, gap):
        """Clamp height h_inf (m, or quantity) -> H_inf = L^2 h_inf / V."""
        return to_si("gap", gap, "length") / self.vertical_scale

    def hinf_to_gap(self, hinf):
        """H_inf -> clamp height h_inf [m]."""
        return np.asarray(hinf, dtype=float)[()] * self.vertical_scale

    height_to_si = hinf_to_gap

    def height_from_si(self, height):
        """Membrane height h (m, or quantity) -> H = L^2 h / V."""
        return to_si("height", height, "length") / self.vertical_scale

    def radius_to_si(self, r):
        """Dimensionless radius R (e.g. R_M, C) -> metres."""
        return np.asarray(r, dtype=float)[()] * self.radius

    def radius_from_si(self, r):
        """Radius (m, or quantity) -> R = r / L."""
        return to_si("radius", r, "length") / self.radius

    def time_to_si(self, t):
        """Dimensionless time -> seconds (needs ``viscosity``)."""
        return np.asarray(t, dtype=float)[()] * self.time_scale

    def time_from_si(self, t):
        """Time (s, or quantity) -> dimensionless t = time / t*."""
        return to_si("time", t, "time") / self.time_scale

    def gamma_from_tension(self, tension):
        """Tension T (N/m, or quantity) -> Gamma at this system's V, L, gamma_s, theta."""
        t = to_si("tension", tension, "tension")
        return self.wetting_tension * self.radius**6 / (t * self.volume**2)

    def tension_from_gamma(self, gamma):
        """Gamma -> tension T [N/m] (inverse of :meth:`gamma_from_tension`)."""
        g = np.asarray(gamma, dtype=float)[()]
        return self.wetting_tension * self.radius**6 / (g * self.volume**2)

    # ---------------------------------------------------------------- validity
    def validity(self, *, warn: bool = True) -> ValidityReport:
        """Check the model's assumptions (section 'Model').

        Each assumption ``A << B`` is measured by the ratio ``A/B`` and judged
        "satisfied" if ``ratio <= MUCH_LESS`` (0.1, one order of magnitude),
        "marginal" if ``<= MARGINAL`` (0.5) and "violated" otherwise; a
        :class:`ValidityWarning` is issued for every violated assumption when
        ``warn``.  Missing parameters give "unknown".
        """
        T, L = self.tension, self.radius
        h, E, tau = self.gap, self.youngs_modulus, self.thickness
        have_sheet = E is not None and tau is not None
        rows = [
            ("aspect_ratio", "h_inf/L << 1", None if h is None else h / L, "gap"),
            ("surface_tension", "gamma_s/T << 1", self.surface_tension / T, ""),
            ("stretching", "T >> E tau (h_inf/L)^2",
             E * tau * (h / L) ** 2 / T if have_sheet and h is not None else None,
             "gap, youngs_modulus, thickness"),
            ("bending", "T >> E tau^3/L^2",
             E * tau**3 / L**2 / T if have_sheet else None, "youngs_modulus, thickness"),
            ("hookean", "T/(E tau) << 1", T / (E * tau) if have_sheet else None,
             "youngs_modulus, thickness"),
        ]
        report = ValidityReport(tuple(Assumption(n, c, r, _verdict(r), needs)
                                      for n, c, r, needs in rows))
        if warn:
            for a in report:
                if a.verdict == "violated":
                    warnings.warn(f"model assumption {a.condition} is violated: ratio "
                                  f"{a.ratio:.3g} > {MARGINAL}", ValidityWarning, stacklevel=2)
        return report

    # -------------------------------------------------------------- equilibria
    def equilibria(self) -> list[EquilibriumSI]:
        """Static equilibria at this system's tension and gap, in SI units.

        Uses :func:`elastocap.statics.equilibria` (``eq:RmTrans``,
        ``eq:ContactCondition``-``eq:ContactVol``, ``eq:AdhesForce``).  Sorted by
        meniscus radius.
        """
        from elastocap.statics import equilibria

        return [self._to_si_eq(e.force, e.r_m, e.h_m, e.c, e.contact, e.stable, e)
                for e in equilibria(self.gamma, self.hinf)]

    def _to_si_eq(self, force, r_m, h_m, c, contact, stable, raw) -> EquilibriumSI:
        return EquilibriumSI(float(self.force_to_si(force)), float(self.radius_to_si(r_m)),
                             float(self.hinf_to_gap(h_m)), float(self.radius_to_si(c)),
                             bool(contact), bool(stable), raw)

    def branch_table(self, gap_max=None, n: int = 400):
        """The equilibrium curve at this tension in SI units, as a :class:`pandas.DataFrame`.

        Columns ``gap`` [m], ``force`` [N], ``r_m``, ``c``, ``h_m`` [m], ``contact``,
        ``stable`` and the dimensionless ``hinf``, ``F``; ordered along the curve from
        ``gap_max`` (default ``0.15 L``) down to flooding, from
        :func:`elastocap.statics.branch_table`.
        """
        import pandas as pd

        gmax = 0.15 * self.radius if gap_max is None else to_si("gap_max", gap_max, "length",
                                                                  positive=True)
        hmax = float(self.gap_to_hinf(gmax))
        from elastocap.statics import branch_table

        df = branch_table(self.gamma, hinf_max=hmax, n=n)
        tab = {k: df[k].to_numpy() for k in ("hinf", "force", "r_m", "c", "h_m", "contact", "stable")}
        return pd.DataFrame({
            "gap": self.hinf_to_gap(tab["hinf"]), "force": self.force_to_si(tab["force"]),
            "r_m": self.radius_to_si(tab["r_m"]), "c": self.radius_to_si(tab["c"]),
            "h_m": self.hinf_to_gap(tab["h_m"]), "contact": tab["contact"].astype(bool),
            "stable": tab["stable"].astype(bool), "hinf": tab["hinf"], "F": tab["force"],
        })

    # ----------------------------------------------------------------- summary
    def summary(self) -> dict:
        """Parameters, dimensionless groups and scales as a JSON-ready dict (SI)."""
        d = {name: getattr(self, name) for name in _FIELDS}
        d["contact_angle_deg"] = math.degrees(self.contact_angle)
        d["gamma"] = self.gamma
        d["hinf"] = self.hinf if self.gap is not None else None
        d["scales"] = {
            "horizontal_m": self.horizontal_scale,
            "vertical_m": self.vertical_scale,
            "pressure_Pa": self.pressure_scale,
            "force_N": self.force_scale,
            "time_s": self.time_scale if self.viscosity is not None else None,
        }
        return d

    def report(self) -> dict:
        """Everything about the system as a JSON-ready dict (SI units).

        Keys: ``system`` (:meth:`summary`), ``validity``
        (:meth:`ValidityReport.to_dict`) and ``equilibria`` (list of dicts with
        ``force_N, r_m_m, h_m_m, c_m, contact, stable``; empty without ``gap``).
        """
        eqs = self.equilibria() if self.gap is not None else []
        return {
            "system": self.summary(),
            "validity": self.validity(warn=False).to_dict(),
            "equilibria": [{"force_N": e.force, "r_m_m": e.r_m, "h_m_m": e.h_m, "c_m": e.c,
                            "contact": e.contact, "stable": e.stable} for e in eqs],
        }

    def describe(self) -> str:
        """A short human-readable table of the parameters."""
        rows = [("gamma_s", format_si(self.surface_tension, "tension", "mN/m")),
                ("theta", f"{math.degrees(self.contact_angle):.4g} deg"),
                ("T", format_si(self.tension, "tension")),
                ("V", format_si(self.volume, "volume", "uL")),
                ("L", format_si(self.radius, "length", "mm"))]
        for label, name, kind, unit in [("h_inf", "gap", "length", "mm"),
                                        ("mu", "viscosity", "viscosity", "Pa*s"),
                                        ("E", "youngs_modulus", "modulus", "kPa"),
                                        ("tau", "thickness", "length", "um")]:
            v = getattr(self, name)
            if v is not None:
                rows.append((label, format_si(v, kind, unit)))
        return "\n".join(f"{k:<8} {v}" for k, v in rows)
