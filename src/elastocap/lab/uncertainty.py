"""Uncertainty propagation: from the uncertain fields of a system to its forces, capacity and folds.

A :class:`~elastocap.lab.PhysicalSystem` may carry standard uncertainties ``sigma_i`` of its
quantities (``"32.1 +- 0.2 mN/m"``; :attr:`~elastocap.lab.PhysicalSystem.sigmas`).  For an output
``y(x)`` of the model (a force, a gap) :func:`linearised` gives, for independent inputs,

    sigma_y^2 = sum_i (dy/dx_i sigma_i)^2,

the derivatives by central differences with the step ``STEP * sigma_i`` (:data:`STEP` = 1e-2:
the truncation error is ``O(STEP^2)`` of the curvature over one sigma, and the outputs are exact
to about 1e-10, so the difference keeps about six digits for inputs known to 1e-4).  The
linearisation holds while ``y`` is smooth over a few sigma: next to a fold an equilibrium may not
exist within the uncertainty, and its output is reported with sigma NaN ("not differentiable
here").  :func:`sampled` draws the inputs from independent normal distributions (seeded) and gives
the mean and standard deviation of each output, the check of the linearisation
(``tests/test_lab_uncertainty.py``).

The outputs of :func:`system_outputs` are those ``elastocap lab`` prints: the force of each
equilibrium at the gap (``force[k]``, k = 1, 2, ... by meniscus radius, matched to the nominal
equilibria by their kind), the static capacity at the tension (``capacity``) and the gaps of the
folds, of contact onset and of flooding.  :func:`branch_bands` gives the bands of the force and
meniscus radius along the equilibrium curve (figure ``6-uncertainty``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Propagation",
    "linearised",
    "sampled",
    "system_outputs",
    "propagate",
    "branch_bands",
    "STEP",
    "uncertainty_figure",
    "save_uncertainty_figure",
    "OUTPUT_UNITS",
]

#: central-difference step in units of each input's sigma (module docstring)
STEP = 1e-2
#: the SI unit of each output of :func:`system_outputs` (by the name's prefix)
OUTPUT_UNITS = {"force": "N", "capacity": "N", "gap": "m"}


@dataclass(frozen=True)
class Propagation:
    """Outputs of a system with their linearised standard uncertainties.

    ``values`` and ``sigmas`` map output names to floats (sigma NaN where an output is not
    differentiable within the uncertainty); ``parts[name][field]`` is the contribution
    ``|dy/dx_i| sigma_i`` of each uncertain field.
    """

    values: dict
    sigmas: dict
    parts: dict

    def as_dict(self) -> dict:
        return {
            name: {"value": self.values[name], "sigma": self.sigmas[name], "parts": self.parts[name]}
            for name in self.values
        }


def _shifted(system, name: str, delta: float):
    from .parameters import FIELDS
    from .units import Q_, si_unit

    return system.with_(**{name: Q_(getattr(system, name) + delta, si_unit(FIELDS[name][0]))})


def linearised(system, outputs) -> Propagation:
    """Linearised propagation of ``system``'s uncertainties to ``outputs(system) -> {name: float}``.

    Outputs missing in a shifted system (an equilibrium that ceased to exist) count as NaN.
    """
    base = outputs(system)
    sig = system.sigmas
    parts = {k: {} for k in base}
    for name, s in sig.items():
        h = STEP * s
        up, down = outputs(_shifted(system, name, h)), outputs(_shifted(system, name, -h))
        for k in base:
            a, b = up.get(k, math.nan), down.get(k, math.nan)
            parts[k][name] = abs(a - b) / (2.0 * h) * s
    sigmas = {k: math.sqrt(sum(v * v for v in parts[k].values())) if parts[k] else 0.0 for k in base}
    return Propagation(base, sigmas, parts)


def sampled(system, outputs, n: int = 400, seed: int = 0) -> tuple[dict, dict]:
    """Mean and standard deviation of ``outputs`` over ``n`` systems drawn from independent normal
    distributions of the uncertain fields (``numpy.random.default_rng(seed)``); NaN samples (an
    equilibrium that does not exist) are left out."""
    rng = np.random.default_rng(seed)
    sig = system.sigmas
    base = outputs(system)
    draws = {k: [] for k in base}
    nominal = system.nominal()
    for _ in range(int(n)):
        from .parameters import FIELDS
        from .units import Q_, si_unit

        changes = {
            name: Q_(getattr(system, name) + s * rng.standard_normal(), si_unit(FIELDS[name][0]))
            for name, s in sig.items()
        }
        out = outputs(nominal.with_(**changes))
        for k in base:
            draws[k].append(out.get(k, math.nan))
    mean = {k: float(np.nanmean(v)) for k, v in draws.items()}
    std = {k: float(np.nanstd(v, ddof=1)) for k, v in draws.items()}
    return mean, std


def _fold_names(folds) -> list[str]:
    names, seen = [], {}
    for f in folds:
        seen[f.kind] = seen.get(f.kind, 0) + 1
        names.append(f"gap_{f.kind}_fold" + ("" if seen[f.kind] == 1 else f"_{seen[f.kind]}"))
    return names


def system_outputs(system, *, kinds=None) -> dict:
    """The outputs ``elastocap lab`` prints, in SI units (module docstring).

    ``force[k]`` are the equilibria at the gap (with ``gap`` set), kept only while their kinds
    (contact, stable) are ``kinds`` (default: the system's own); ``capacity``, ``gap_lower_fold``,
    ``gap_upper_fold`` (``_2`` for a second fold of a kind), ``gap_contact_onset``, ``gap_flooding``.
    """
    from elastocap.statics import fold_points

    out = {}
    if system.gap is not None:
        eqs = system.equilibria()
        got = [(e.contact, e.stable) for e in eqs]
        if kinds is None or got == list(kinds):
            out.update({f"force[{k}]": e.force for k, e in enumerate(eqs, 1)})
    out["capacity"] = system.adhesive_capacity().force
    folds = fold_points(system.gamma, physics=system.physics)
    out.update({name: float(system.hinf_to_gap(f.hinf)) for name, f in zip(_fold_names(folds), folds)})
    onset = system.contact_onset_gap()
    if onset is not None:
        out["gap_contact_onset"] = onset
    out["gap_flooding"] = system.flooding_gap()
    return out


def propagate(system) -> Propagation:
    """:func:`linearised` of :func:`system_outputs` (the equilibria matched by kind)."""
    kinds = None
    if system.gap is not None:
        kinds = [(e.contact, e.stable) for e in system.equilibria()]
    return linearised(system, lambda s: system_outputs(s, kinds=kinds))


# --------------------------------------------------------------------- bands along the curve
def _matched(system, table, hinf):
    """Force [N] and meniscus radius [m] of ``system`` at the dimensionless gaps ``hinf`` on the
    branches of ``table`` (same contact and stability, nearest ``R_M``); NaN where there is none."""
    from elastocap.statics import equilibria_grid

    ds = equilibria_grid(np.full(hinf.shape, system.gamma), hinf, physics=system.physics, dims=("point",))
    r = ds.r_m.values
    same = (ds.contact.values == table["contact"][:, None]) & (ds.stable.values == table["stable"][:, None])
    dist = np.where(same & np.isfinite(r), np.abs(r - table["r_m"][:, None]), np.inf)
    j = np.argmin(dist, axis=1)
    ok = np.isfinite(dist[np.arange(len(j)), j])
    f = np.where(ok, ds.force.values[np.arange(len(j)), j], np.nan)
    rm = np.where(ok, r[np.arange(len(j)), j], np.nan)
    return system.force_to_si(f), system.radius_to_si(rm)


def branch_bands(system, gap_max=None, n: int = 200):
    """The equilibrium curve of ``system`` (:meth:`~elastocap.lab.PhysicalSystem.branch_table`) with
    the linearised standard uncertainty of the force and the meniscus radius at each gap.

    Returns the table with columns ``sigma_force`` [N] and ``sigma_r_m`` [m] added (NaN next to
    folds, where a branch does not exist within the uncertainty).  Each gap is held fixed: the
    band is the spread of the force that a system of uncertain parameters exerts at that gap.
    """
    df = system.branch_table(gap_max, n=n)
    inner = df.iloc[:-1]  # the last row floods (R_M = 1): no equilibrium to perturb
    table = {
        "contact": inner.contact.to_numpy(),
        "stable": inner.stable.to_numpy(),
        "r_m": inner.r_m.to_numpy() / system.radius,
    }
    hinf = inner.hinf.to_numpy()

    def outputs(s):
        f, r = _matched(s, table, hinf)
        return {**{("f", k): v for k, v in enumerate(f)}, **{("r", k): v for k, v in enumerate(r)}}

    prop = linearised(system, outputs)
    sf = np.array([prop.sigmas[("f", k)] for k in range(len(inner))] + [np.nan])
    sr = np.array([prop.sigmas[("r", k)] for k in range(len(inner))] + [np.nan])
    return df.assign(sigma_force=sf, sigma_r_m=sr)


# --------------------------------------------------------------------- figure 6 with bands
def uncertainty_figure(system, gap_max=None, n: int = 150):
    """Figure 6 (`fig:Experiment`) of one system with its uncertainty bands.

    Force [mN] and meniscus radius [mm] against the gap [mm] along the equilibrium curve at the
    system's tension (:func:`branch_bands`), styled as `fig:EqlForce` (thick: contact, thin: no
    contact, dashed: unstable), each stable branch shaded over ``+- 1`` linearised standard
    deviation (none next to the folds, where a branch does not exist within the uncertainty), and
    the relative uncertainties of the stable states' force and meniscus radius; the system's gap,
    if set, as a vertical line.
    """
    from matplotlib.lines import Line2D

    from elastocap.figures.style import new_figure, segments, style_for, style_legend

    df = branch_bands(system, gap_max, n=n)
    df = df.assign(
        gap_mm=df.gap * 1e3,
        force_mN=df.force * 1e3,
        r_mm=df.r_m * 1e3,
        sf_mN=df.sigma_force * 1e3,
        sr_mm=df.sigma_r_m * 1e3,
    )
    fig, (ax_f, ax_r, ax_u) = new_figure(1, 3, size=(13.0, 3.8))
    for contact, stable, seg in segments(df):
        kw = style_for(contact, stable)
        for ax, y, s in ((ax_f, seg.force_mN, seg.sf_mN), (ax_r, seg.r_mm, seg.sr_mm)):
            ax.plot(seg.gap_mm, y, color="C0", **kw)
            if stable:
                ax.fill_between(seg.gap_mm, y - s, y + s, color="C0", alpha=0.3, lw=0)
        if stable:
            ax_u.plot(seg.gap_mm, 100.0 * seg.sf_mN / seg.force_mN, color="C0", **kw)
            ax_u.plot(seg.gap_mm, 100.0 * seg.sr_mm / seg.r_mm, color="C1", **kw)
    units = {"angle": "deg", "length": "mm", "volume": "uL", "tension": "mN/m", "surface_tension": "mN/m"}
    from .parameters import FIELDS
    from .units import Q_, si_unit

    sig = ", ".join(
        f"{name.replace('_', ' ')} +- "
        f"{Q_(v, si_unit(FIELDS[name][0])).to(units.get(FIELDS[name][0], si_unit(FIELDS[name][0]))):.3g~P}"
        for name, v in system.sigmas.items()
    )
    for ax in (ax_f, ax_r, ax_u):
        ax.set_xlabel(r"clamp height $h_\infty$ (mm)")
        if system.gap is not None:
            ax.axvline(system.gap * 1e3, color="0.5", lw=0.8, ls=":")
    ax_f.set_yscale("log")
    ax_f.set_ylabel(r"adhesive force $f$ (mN)")
    ax_r.set_ylabel(r"meniscus radius $r_M$ (mm)")
    ax_u.set_ylabel(r"relative standard uncertainty (%)")
    ax_u.set_ylim(0.0, 25.0)  # the linearisation diverges at the folds (module docstring)
    ax_u.legend(
        handles=[Line2D([], [], color="C0", label="force"), Line2D([], [], color="C1", label="meniscus radius")],
        loc="upper left",
        frameon=False,
        fontsize=7,
    )
    ax_r.legend(handles=style_legend(ax_r), loc="upper right", frameon=False, fontsize=7)
    ax_f.set_title(
        rf"(a) force, $\pm 1\sigma$ band (T = {system.tension:.3g} N/m, V = {system.volume * 1e9:.3g} $\mu$L)",
        fontsize=9,
    )
    ax_r.set_title(r"(b) meniscus radius, $\pm 1\sigma$ band", fontsize=9)
    ax_u.set_title("(c) stable states; " + (sig or "no uncertainties"), fontsize=8)
    return fig


def save_uncertainty_figure(system, path, *, gap_max=None, n: int = 150, dpi: int = 160) -> str:
    """Write :func:`uncertainty_figure` to ``path`` (.png, .pdf, .svg) under a temporary name,
    renamed when complete (:func:`elastocap.safe_write.atomic_path`)."""
    import os

    from elastocap.safe_write import atomic_path

    fmt = os.path.splitext(str(path))[1].lower().lstrip(".")
    if fmt not in ("png", "pdf", "svg"):
        raise ValueError(f"`path` must end in .png, .pdf or .svg, got {str(path)!r}.")
    fig = uncertainty_figure(system, gap_max, n)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=dpi, bbox_inches="tight")
    return str(path)
