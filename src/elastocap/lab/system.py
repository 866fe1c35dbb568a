"""A physical membrane-droplet system in SI units and its dimensionless groups.

The paper works with the dimensionless variables of ``eq:NonDim``: lengths in
the plane are scaled by the clamp radius ``L``, heights by ``V/L^2``, pressures
by ``gamma_s L^2 cos(theta)/V``, forces by ``gamma_s L^4 cos(theta)/V`` and time by
``t* = 12 mu L^4 / (gamma_s V cos(theta))`` (section 'Dynamics').  The static
problem is controlled by (``eq:DimlessVars``)

    Gamma = gamma_s L^6 cos(theta) / (T V^2),     H_inf = L^2 h_inf / V.

:class:`PhysicalSystem` holds the SI parameters, computes these groups and
scales, converts results both ways, and reports on the model's assumptions
(section 'Model', :mod:`elastocap.lab.validity`): ``h_inf/L << 1``, ``V/L^3 << 1``,
``gamma_s/T << 1``, ``T >> E tau (h_inf/L)^2``, ``T/(E tau) << 1``, and the sheet's bending length.

Units of the inputs
-------------------
Every dimensional parameter takes a pint quantity (``Q_(7.8, "uL")``), a string with units
(``"7.8 uL"``) or a bare number in SI units, checked by
:func:`elastocap.lab.parameters.check_parameter` (plausible and accepted ranges, the units
warning).  Each may carry its standard uncertainty (``"32.1 +- 0.2 mN/m"`` or a pair
``(value, sigma)``; :mod:`elastocap.lab.parameters`), kept in :attr:`PhysicalSystem.uncertainties`
and propagated by :mod:`elastocap.lab.uncertainty`.

The physics of the solvers
--------------------------
:attr:`PhysicalSystem.physics` is the one :class:`elastocap.physics.Physics` every computation of
the laboratory passes to the solvers (``physics=``): the film, the adhesion, the sheet's bending
stiffness and the support of its edge, below.

Solid-solid adhesion
    ``adhesion_energy`` is the work of adhesion ``w`` of membrane and plate across the liquid
    [J/m^2]; the statics use ``W = w / (gamma_s cos theta)`` (:attr:`PhysicalSystem.adhesion`):
    the membrane leaves the plate at the slope ``sqrt(2 w / T)``.
Thin film
    ``film_thickness`` is the thickness ``h_f`` of the liquid film that the sheet keeps on the
    plate in the dynamics (surface roughness or a precursor film, :mod:`elastocap.contact`); the
    dynamics use ``eps = h_f L^2 / V`` (:attr:`PhysicalSystem.film`, heights in units of the
    vertical scale ``V/L^2``).  Not given, it is the default film
    :data:`elastocap.contact.DEFAULT_FILM` (``eps = 1e-3``) in SI: 34.7 nm for ``experiment-1``
    (V = 7.8 uL, L = 15 mm), 36.4 nm for ``experiment-2``, 44.0 nm for ``experiment-3``, 34.7 nm
    for ``tension-change`` and 44.4 nm for ``load-test``
    (:attr:`PhysicalSystem.film_thickness_used`).  ``film_thickness = 0`` is the paper's sharp
    model, which seals the meniscus and stops at touchdown for Gamma >~ 200.  The statics do not
    depend on it.
The sheet
    ``youngs_modulus`` E, ``thickness`` tau and ``poisson_ratio`` nu (default 0.5, an
    incompressible elastomer) give the bending stiffness ``B = E tau^3 / (12 (1 - nu^2))``
    [N m] and ``beta = B / (T L^2)`` (:attr:`PhysicalSystem.bending`, ``docs/bending.md``).
    Whether the solvers use it is a stated choice, ``sheet_model``: ``"membrane"`` (default:
    ``beta = 0``, the paper's model, in which every theory figure of the paper is drawn) or
    ``"bending"`` (the sheet's own ``beta``; it needs ``youngs_modulus`` and ``thickness``).
    ``edge`` is the support at the clamp, ``"clamped"`` (default) or ``"pinned"``.  The paper's
    PVS sheet (E = 200 kPa, tau = 100 um) at T = 2 N/m has B = 2.2e-8 N m, beta = 4.9e-5 and a
    bending length sqrt(B/T) = 0.105 mm = 0.007 L.  Statics, dynamics and the protocols of
    :mod:`elastocap.lab.protocol` all take the sheet through :attr:`physics`.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass

import numpy as np

from .parameters import (  # noqa: F401
    ACCEPTED_SI,
    OPTIONS,
    PLAUSIBLE_SI,
    SYSTEM_KEYS,
    UnitsWarning,
    check_option,
    check_parameter,
    check_sigma,
    split_uncertainty,
)
from .parameters import FIELDS as _FIELDS
from .units import Q_, format_si, si_unit, to_si
from .validity import MARGINAL, MUCH_LESS, Assumption, ValidityReport, ValidityWarning, evaluate  # noqa: F401

__all__ = [
    "PhysicalSystem",
    "Assumption",
    "ValidityReport",
    "EquilibriumSI",
    "ValidityWarning",
    "UnitsWarning",
    "AdhesiveCapacitySI",
    "PLAUSIBLE_SI",
    "ACCEPTED_SI",
    "check_parameter",
]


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


@dataclass(frozen=True)
class AdhesiveCapacitySI:
    """The largest static adhesive force of a system in SI units (:meth:`PhysicalSystem.adhesive_capacity`).

    ``force`` [N], ``gap`` [m], ``attained`` (False: the flooding limit, approached but not
    reached), ``where`` ("flood", "fold" or "interior") and ``dimensionless``.
    """

    force: float
    gap: float
    attained: bool
    where: str
    dimensionless: object = dataclasses.field(repr=False, compare=False)


@dataclass(frozen=True)
class PhysicalSystem:
    """A droplet between a tense clamped sheet and a rigid plate, in SI units.

    Every quantity accepts a pint quantity, a string with units (``"4.9 N/m"``)
    or a float in SI units (radians for the angle; implausible bare numbers warn, see the
    module docstring); they are stored as SI floats.  Each may carry its standard uncertainty
    (``"32.1 +- 0.2 mN/m"`` or ``(value, sigma)``).

    Parameters
    ----------
    surface_tension : gamma_s [N/m]
    contact_angle : theta, in [0, pi/2) so that ``cos(theta) > 0``
    tension : membrane tension T [N/m]
    volume : droplet volume V [m^3]
    radius : clamp radius L [m]
    gap : clamp height h_inf above the plate [m], optional
    viscosity : liquid viscosity mu [Pa s], optional (needed for ``time_scale``)
    youngs_modulus, thickness : E [Pa] and tau [m] of the sheet, optional (validity; the
        bending stiffness of ``sheet_model="bending"``)
    adhesion_energy : work of adhesion w of sheet and plate in the liquid [J/m^2], optional
        (0 if not given: the paper's model)
    film_thickness : thickness h_f of the liquid film the sheet keeps on the plate in the
        dynamics [m], optional (default: :data:`elastocap.contact.DEFAULT_FILM` in units of
        ``V/L^2``; 0 is the paper's sharp model); see :attr:`film`
    poisson_ratio : nu of the sheet, in (-1, 0.5] (default 0.5, an incompressible elastomer)
    edge : "clamped" (default) or "pinned", the support of the sheet at ``L``
    sheet_model : "membrane" (default, the paper's beta = 0) or "bending" (the sheet's beta)
    uncertainties : dict, optional
        ``{name: sigma}``, standard uncertainties of quantities (quantities, strings or SI
        numbers), besides those given with the values; stored as sorted ``(name, sigma_SI)`` pairs
        (:attr:`sigmas` is the dict).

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
    adhesion_energy: float | None = None
    film_thickness: float | None = None
    poisson_ratio: float = OPTIONS["poisson_ratio"]
    edge: str = OPTIONS["edge"]
    sheet_model: str = OPTIONS["sheet_model"]
    uncertainties: tuple = ()

    def __post_init__(self):
        sigmas = self._given_sigmas()
        for name, (_kind, required) in _FIELDS.items():
            value = getattr(self, name)
            if value is None:
                if required:
                    raise ValueError(f"`{name}` is required.")
                if name in sigmas:
                    raise ValueError(f"`{name}` has an uncertainty but no value.")
                continue
            value, sigma = split_uncertainty(name, value)
            if sigma is not None:
                if name in sigmas:
                    raise ValueError(f"`{name}`: give its uncertainty with the value or in `uncertainties`, not both.")
                sigmas[name] = sigma
            object.__setattr__(self, name, check_parameter(name, value, stacklevel=4))
        for name in OPTIONS:
            object.__setattr__(self, name, check_option(name, getattr(self, name)))
        object.__setattr__(self, "uncertainties", tuple(sorted((k, v) for k, v in sigmas.items() if v > 0.0)))
        self._check_sheet()

    def _given_sigmas(self) -> dict:
        """The ``uncertainties`` argument as ``{name: sigma_SI}`` (a dict or ``(name, sigma)`` pairs)."""
        given = self.uncertainties
        try:
            items = dict(given).items()
        except (TypeError, ValueError):
            raise ValueError(f"`uncertainties` must be a dict {{name: sigma}}, got {given!r}.") from None
        out = {}
        for name, sigma in items:
            if name not in _FIELDS:
                raise ValueError(f"`uncertainties`: unknown quantity {name!r}; allowed: {', '.join(_FIELDS)}.")
            out[name] = check_sigma(name, sigma, bare_value=True)
        return out

    def _check_sheet(self) -> None:
        """Refuse a bending model without a sheet, or with a beta the statics do not answer."""
        if self.sheet_model != "bending":
            return
        if self.bending is None:
            raise ValueError(
                "`sheet_model` = 'bending' needs the sheet's `youngs_modulus` and `thickness` "
                "(its bending stiffness B = E tau^3/(12 (1 - nu^2)))."
            )
        from elastocap.physics import BENDING_RANGE

        lo, hi = BENDING_RANGE
        if not lo <= self.bending <= hi:
            raise ValueError(
                f"`sheet_model` = 'bending': the sheet gives beta = B/(T L^2) = {self.bending:.3g}, "
                f"outside {lo:g} to {hi:g}, the range the solvers answer; use sheet_model='membrane' "
                "or another sheet."
            )

    # ----------------------------------------------------------------- groups
    def with_(self, **changes) -> "PhysicalSystem":
        """A copy with some parameters changed (same units rules as the constructor).

        A changed quantity keeps no uncertainty of the old value unless it carries one
        (``"32.1 +- 0.2 mN/m"``); ``uncertainties=`` replaces them all.
        """
        unknown = set(changes) - set(SYSTEM_KEYS) - {"uncertainties"}
        if unknown:
            raise ValueError(f"unknown parameter(s) {sorted(unknown)}; allowed: {', '.join(SYSTEM_KEYS)}.")
        kept = {
            name: (None if getattr(self, name) is None else Q_(getattr(self, name), si_unit(kind)))
            for name, (kind, _) in _FIELDS.items()
            if name not in changes
        }
        kept.update({name: getattr(self, name) for name in OPTIONS if name not in changes})
        if "uncertainties" not in changes:
            kept["uncertainties"] = {
                n: Q_(v, si_unit(_FIELDS[n][0])) for n, v in self.uncertainties if n not in changes
            }
        return PhysicalSystem(**kept, **changes)

    @property
    def sigmas(self) -> dict:
        """``{name: standard uncertainty in SI units}`` of the quantities that carry one."""
        return dict(self.uncertainties)

    def nominal(self) -> "PhysicalSystem":
        """The same system without uncertainties."""
        return self.with_(uncertainties={}) if self.uncertainties else self

    @property
    def wetting_tension(self) -> float:
        """``gamma_s cos(theta)`` [N/m], the combination the model depends on."""
        return self.surface_tension * math.cos(self.contact_angle)

    @property
    def gamma(self) -> float:
        """Deformability Gamma = gamma_s L^6 cos(theta) / (T V^2) (``eq:DimlessVars``)."""
        return self.gamma_from_tension(self.tension)

    def model_gamma(self, tension=None, *, what: str = "`tension`") -> float:
        """Gamma at ``tension`` (default: the system's), refused outside what the statics answer.

        Raises
        ------
        ValueError
            If Gamma exceeds :data:`elastocap.params.GAMMA_MAX`, naming ``what`` and the tension.
        """
        from elastocap.params import GAMMA_MAX

        t = self.tension if tension is None else to_si("tension", tension, "tension", positive=True)
        g = self.gamma_from_tension(t)
        if not (math.isfinite(g) and 0.0 < g <= GAMMA_MAX):
            raise ValueError(
                f"{what} = {t:.4g} N/m gives Gamma = gamma_s L^6 cos(theta)/(T V^2) = {g:.3g} "
                f"(eq:DimlessVars), above {GAMMA_MAX:g}, the largest the statics answer: "
                "give a larger tension or volume, or a smaller radius."
            )
        return g

    @property
    def adhesion(self) -> float:
        """Dimensionless work of adhesion ``W = w / (gamma_s cos theta)`` (0 without ``adhesion_energy``)."""
        return 0.0 if self.adhesion_energy is None else self.adhesion_energy / self.wetting_tension

    @property
    def contact_model(self):
        """Deprecated: :attr:`physics` (``.contact`` is its film law); this is
        ``ContactModel(adhesion=W)``, the sharp contact with this system's adhesion."""
        from elastocap.contact import ContactModel

        warnings.warn(
            "PhysicalSystem.contact_model is deprecated; use PhysicalSystem.physics", DeprecationWarning, stacklevel=2
        )
        return ContactModel(adhesion=self.adhesion)

    # ------------------------------------------------------------------ the sheet
    @property
    def bending_stiffness(self) -> float | None:
        """``B = E tau^3 / (12 (1 - nu^2))`` [N m] of the sheet (None without E and tau)."""
        if self.youngs_modulus is None or self.thickness is None:
            return None
        return self.youngs_modulus * self.thickness**3 / (12.0 * (1.0 - self.poisson_ratio**2))

    @property
    def bending(self) -> float | None:
        """The sheet's ``beta = B / (T L^2)`` (``docs/bending.md``), None without a sheet.

        Whether the solvers use it is :attr:`sheet_model`'s choice (:attr:`physics`).
        """
        b = self.bending_stiffness
        return None if b is None else b / (self.tension * self.radius**2)

    @property
    def bending_length(self) -> float | None:
        """``sqrt(B/T)`` [m]: the width of the sheet's bending layers (``sqrt(beta) L``)."""
        b = self.bending_stiffness
        return None if b is None else math.sqrt(b / self.tension)

    @property
    def physics(self):
        """The :class:`elastocap.physics.Physics` of every computation of the laboratory.

        Film :attr:`film`, adhesion :attr:`adhesion`, bending :attr:`bending` with
        ``sheet_model="bending"`` (0 for the membrane), :attr:`edge` and :attr:`poisson_ratio`.
        """
        from elastocap.physics import Physics

        beta = self.bending if self.sheet_model == "bending" else 0.0
        return Physics(
            film=self.film, adhesion=self.adhesion, bending=beta, edge=self.edge, poisson_ratio=self.poisson_ratio
        )

    @property
    def film(self) -> float:
        """Dimensionless film thickness ``eps = h_f L^2 / V`` of the dynamics (module docstring).

        :data:`elastocap.contact.DEFAULT_FILM` when ``film_thickness`` is not given; 0 is the
        paper's sharp model.
        """
        if self.film_thickness is None:
            from elastocap.contact import DEFAULT_FILM

            return float(DEFAULT_FILM)
        return self.film_thickness / self.vertical_scale

    @property
    def film_thickness_used(self) -> float:
        """The film thickness [m] the dynamics use: ``film_thickness``, or the default film in SI."""
        return self.film * self.vertical_scale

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
        """Check the model's assumptions (section 'Model') and state the sheet's bending length.

        Each assumption ``A << B`` is measured by the ratio ``A/B`` and judged
        "satisfied" if ``ratio <= MUCH_LESS`` (0.1, one order of magnitude),
        "marginal" if ``<= MARGINAL`` (0.5) and "violated" otherwise; a
        :class:`ValidityWarning` is issued for every violated assumption when
        ``warn``.  Missing parameters give "unknown".  The row ``bending`` states ``B``,
        ``beta`` and the bending length ``sqrt(B/T)`` (:mod:`elastocap.lab.validity`).
        """
        return evaluate(self, warn=warn)

    # -------------------------------------------------------------- equilibria
    def equilibria(self) -> list[EquilibriumSI]:
        """Static equilibria at this system's tension and gap, in SI units.

        Uses :func:`elastocap.statics.equilibria` (``eq:RmTrans``,
        ``eq:ContactCondition``-``eq:ContactVol``, ``eq:AdhesForce``) with this system's
        :attr:`physics` (adhesion, and the sheet's bending with ``sheet_model="bending"``).
        Sorted by meniscus radius.
        """
        from elastocap.statics import equilibria

        return [
            self._to_si_eq(e.force, e.r_m, e.h_m, e.c, e.contact, e.stable, e)
            for e in equilibria(self.gamma, self.hinf, physics=self.physics)
        ]

    def _to_si_eq(self, force, r_m, h_m, c, contact, stable, raw) -> EquilibriumSI:
        return EquilibriumSI(
            float(self.force_to_si(force)),
            float(self.radius_to_si(r_m)),
            float(self.hinf_to_gap(h_m)),
            float(self.radius_to_si(c)),
            bool(contact),
            bool(stable),
            raw,
        )

    def branch_table(self, gap_max=None, n: int = 400):
        """The equilibrium curve at this tension in SI units, as a :class:`pandas.DataFrame`.

        Columns ``gap`` [m], ``force`` [N], ``r_m``, ``c``, ``h_m`` [m], ``contact``,
        ``stable`` and the dimensionless ``hinf``, ``F``; ordered along the curve from
        ``gap_max`` (default ``0.15 L``) down to flooding, from
        :func:`elastocap.statics.branch_table`.
        """
        import pandas as pd

        gmax = 0.15 * self.radius if gap_max is None else to_si("gap_max", gap_max, "length", positive=True)
        hmax = float(self.gap_to_hinf(gmax))
        from elastocap.statics import branch_table

        df = branch_table(self.gamma, hinf_max=hmax, n=n, physics=self.physics)
        tab = {k: df[k].to_numpy() for k in ("hinf", "force", "r_m", "c", "h_m", "contact", "stable")}
        return pd.DataFrame(
            {
                "gap": self.hinf_to_gap(tab["hinf"]),
                "force": self.force_to_si(tab["force"]),
                "r_m": self.radius_to_si(tab["r_m"]),
                "c": self.radius_to_si(tab["c"]),
                "h_m": self.hinf_to_gap(tab["h_m"]),
                "contact": tab["contact"].astype(bool),
                "stable": tab["stable"].astype(bool),
                "hinf": tab["hinf"],
                "F": tab["force"],
            }
        )

    # -------------------------------------------------------------- thresholds
    def contact_onset_gap(self) -> float | None:
        """Gap [m] at which the non-contacting membrane touches the plate at this tension, or None.

        :func:`elastocap.statics.contact_onset_height` in SI; None when the drop floods first.
        """
        from elastocap.statics import contact_onset_height

        h = contact_onset_height(self.gamma, physics=self.physics)
        return None if h is None else float(self.hinf_to_gap(h))

    def flooding_gap(self) -> float:
        """Gap [m] at which the last branch floods at this tension (:func:`elastocap.statics.flooding_height`)."""
        from elastocap.statics import flooding_height

        return float(self.hinf_to_gap(flooding_height(self.gamma, physics=self.physics)))

    def contact_loss_tension(self) -> float:
        """Tension [N/m] above which the stable contacting state at this gap is lost (peeling).

        :func:`elastocap.statics.contact_loss_gamma` at this system's ``H_inf``, started from the
        most deformable state that does not flood, converted with :meth:`tension_from_gamma`.
        With ``sheet_model="bending"`` beta is held at this system's value while the tension
        rises (the sheet's own beta falls as 1/T: the threshold is that of a sheet whose B grows
        with T).
        """
        from elastocap.statics import contact_loss_gamma

        return float(self.tension_from_gamma(contact_loss_gamma(self.hinf, physics=self.physics).gamma))

    def adhesive_capacity(self) -> "AdhesiveCapacitySI":
        """The largest static adhesive force [N] at this tension over all gaps (stable states only).

        :func:`elastocap.statics.adhesive_capacity` in SI: ``force`` [N], ``gap`` [m] where it is
        reached, ``attained`` (False for the flooding limit, approached as the gap closes).
        """
        from elastocap.statics import adhesive_capacity

        cap = adhesive_capacity(self.gamma, physics=self.physics)
        return AdhesiveCapacitySI(
            float(self.force_to_si(cap.force)), float(self.hinf_to_gap(cap.hinf)), cap.attained, cap.where, cap
        )

    # ----------------------------------------------------------------- summary
    def summary(self) -> dict:
        """Parameters, dimensionless groups and scales as a JSON-ready dict (SI)."""
        d = {name: getattr(self, name) for name in SYSTEM_KEYS}
        d["uncertainties"] = self.sigmas
        d["contact_angle_deg"] = math.degrees(self.contact_angle)
        d["gamma"] = self.gamma
        d["adhesion"] = self.adhesion
        d["film"] = self.film
        d["film_thickness_used_m"] = self.film_thickness_used
        d["bending_stiffness_Nm"] = self.bending_stiffness
        d["bending"] = self.bending
        d["bending_length_m"] = self.bending_length
        d["physics"] = self.physics.as_dict()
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
            "equilibria": [
                {
                    "force_N": e.force,
                    "r_m_m": e.r_m,
                    "h_m_m": e.h_m,
                    "c_m": e.c,
                    "contact": e.contact,
                    "stable": e.stable,
                }
                for e in eqs
            ],
        }

    def describe(self) -> str:
        """A short human-readable table of the parameters (with their uncertainties)."""
        sig = self.sigmas
        rows = []
        for label, name, kind, unit in [
            ("gamma_s", "surface_tension", "tension", "mN/m"),
            ("theta", "contact_angle", "angle", "deg"),
            ("T", "tension", "tension", "N/m"),
            ("V", "volume", "volume", "uL"),
            ("L", "radius", "length", "mm"),
            ("h_inf", "gap", "length", "mm"),
            ("mu", "viscosity", "viscosity", "Pa*s"),
            ("E", "youngs_modulus", "modulus", "kPa"),
            ("tau", "thickness", "length", "um"),
            ("w", "adhesion_energy", "energy_per_area", "mJ/m**2"),
            ("h_film", "film_thickness", "length", "nm"),
        ]:
            v = getattr(self, name)
            if v is None:
                continue
            text = format_si(v, kind, unit)
            if name in sig:
                number, u = text.rsplit(" ", 1)
                text = f"{number} +- {Q_(sig[name], si_unit(kind)).to(unit).magnitude:.3g} {u}"
            rows.append((label, text))
        if self.bending_stiffness is not None:
            rows.append(("nu", f"{self.poisson_ratio:g}"))
        rows.append(("sheet", f"{self.sheet_model}, {self.edge} edge"))
        return "\n".join(f"{k:<8} {v}" for k, v in rows)
