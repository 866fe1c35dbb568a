"""Measurements on runs with a thin film: the regularised steady state, events and timescales.

The dynamics with a film (``elastocap.simulate(..., film=eps, adhesion=W)``, disjoining pressure
of :mod:`elastocap.contact`) run through touchdown; this module measures what they do, for the
comparisons with the asymptotics of :mod:`.film` (``benchmarks/film.py`` prints the tables,
``docs/film.md`` explains them):

* :func:`regularised_steady_state` -- the ``t -> infinity`` state of a regularised run, computed
  directly: Newton's method on the discrete steady-state equations (uniform pressure ``-2/H_M``,
  volume 1; :func:`elastocap.dynamics.discrete_equilibrium`) from the sharp statics' contacting
  profile floored at the film thickness, or from the last state of a run;
* event times, each the first crossing of a level by an output series, interpolated in
  ``log t``: :func:`seal_time` (the meniscus comes down onto the film: the gap at the meniscus
  ``<= 3 eps``), :func:`reopen_time` (it lifts off again, ``>= 10 eps``), :func:`contact_time`
  (the dimple neck reaches the film, ``H_min <= 2 h_f``) and :func:`drain_time` (the dimple has drained,
  ``H(0) <= 1.5 h_f``), with ``h_f`` the flat film under the equilibrium meniscus suction
  ``2/H_M^inf`` of the statics;
* :func:`meniscus_ring` -- the ring of film next to a sealed meniscus (width, meniscus speed), for
  the ring law ``U l = Q l / H_M`` of :func:`.film.ring_flux`;
* :func:`max_relative_deviation` and :func:`local_exponents` for convergence tables in ``eps``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..physics import Physics

__all__ = [
    "SteadyState",
    "regularised_steady_state",
    "richardson",
    "crossing_time",
    "equilibrium_suction",
    "meniscus_gap",
    "seal_time",
    "reopen_time",
    "contact_time",
    "drain_time",
    "MeniscusRing",
    "meniscus_ring",
    "max_relative_deviation",
    "local_exponents",
    "SEAL_FACTOR",
    "REOPEN_FACTOR",
    "CONTACT_THETA",
    "DRAIN_FACTOR",
]

#: the meniscus is sealed while ``H_M <= SEAL_FACTOR eps`` (a sealed meniscus sits at ~1.15 eps)
SEAL_FACTOR = 3.0
#: ... and has reopened once ``H_M >= REOPEN_FACTOR eps`` after the seal
REOPEN_FACTOR = 10.0
#: the neck has reached the film when ``H_min <= CONTACT_THETA h_f`` (repulsion < theta^-9 there)
CONTACT_THETA = 2.0
#: the dimple has drained when ``H(0) <= DRAIN_FACTOR h_f``
DRAIN_FACTOR = 1.5


def _physics(physics) -> Physics:
    if isinstance(physics, Physics):
        return physics
    raise ValueError(f"`physics` must be an elastocap.Physics, got {physics!r}.")


# --------------------------------------------------------------------------- steady state
@dataclass(frozen=True)
class SteadyState:
    """Discrete regularised steady state (uniform pressure ``-2/H_M``, volume 1).

    Attributes
    ----------
    gamma, hinf : float
        Parameters.
    physics : Physics
        Film and adhesion.
    force, r_m, h_m, h_center, h_min : float
        Force (``eq:AdhesForce``), meniscus radius and height, central and smallest gap.
    film_thickness : float
        ``h_f`` of the flat film under the suction ``2/H_M``.
    cells : int
        Number of cells.
    start : str
        ``"run"`` (Newton from a run's last state), ``"statics"`` (from the floored statics
        profile) or ``"statics after run"`` (a run's last state, still holding a dimple, was too
        far; the statics profile on the run's last mesh was used).
    state : numpy.ndarray
        The discrete state ``(d, S)`` on ``mesh``.
    mesh : elastocap.dynamics.Mesh
        The mesh.
    """

    gamma: float
    hinf: float
    physics: Physics
    force: float
    r_m: float
    h_m: float
    h_center: float
    h_min: float
    film_thickness: float
    cells: int
    start: str
    state: np.ndarray
    mesh: object

    def _replace_start(self, how: str) -> "SteadyState":
        from dataclasses import replace

        return replace(self, start=how)


def regularised_steady_state(gamma: float, hinf: float, physics: Physics, mesh=None, *, start=None) -> SteadyState:
    """Steady state of the regularised dynamics on a mesh (module docstring).

    Parameters
    ----------
    gamma, hinf : float
        Deformability and clamp height.
    physics : Physics
        Film (``eps > 0``) and adhesion.
    mesh : Mesh or int, optional
        Mesh or number of cells (default: the dynamics' default mesh for these parameters,
        refined at the contact edge).  Must be omitted with a Result as ``start``.
    start : None, Equilibrium or Result, optional
        Initial guess of Newton's method: the statics' stable contacting equilibrium at the
        same adhesion (default) or a given equilibrium, its profile floored at ``h_f`` and scaled
        to volume 1; or the last state of a run, on its last mesh.  Without adhesion a run that
        still holds a dimple is no Newton start (no steady state with a pocket exists, and the
        iteration diverges); then the statics profile on the run's last mesh is used instead.

    Raises
    ------
    ValueError
        Bad input, a sharp contact model, or no equilibrium to start from.
    RuntimeError
        If Newton's method does not converge.
    """
    from ..dynamics import Mesh, Result, default_mesh
    from ..dynamics.discretization import ControlValues, Discretization
    from ..params import check_positive

    gamma = check_positive("gamma", gamma)
    hinf = check_positive("hinf", hinf)
    model = _physics(physics)
    if model.sharp:
        raise ValueError(
            "`physics` must have a film (film > 0): the sharp discrete model has no "
            "contacting steady state (use elastocap.equilibria)."
        )
    at = ControlValues(gamma, hinf)
    if isinstance(start, Result):
        if mesh is not None:
            raise ValueError("`mesh` must be omitted when starting from a Result (its last mesh).")
        msh = Mesh(start.nodes[-1], start.faces[-1])
        disc = Discretization(msh, gamma_ref=gamma, physics=model)
        y0 = disc.state(at, deflection=start.deflection_at(-1), hinf=float(start.hinf[-1]))
        try:
            return _steady(disc, at, y0, model, "run")  # R_M follows from the volume: exactly 1
        except RuntimeError:
            steady = regularised_steady_state(gamma, hinf, model, msh)
            return steady._replace_start("statics after run")
    if isinstance(mesh, Mesh):
        msh = mesh
    elif mesh is None or (isinstance(mesh, (int, np.integer)) and not isinstance(mesh, bool)):
        msh = default_mesh(gamma, hinf, **({} if mesh is None else {"n": int(mesh)}), physics=model)
    else:
        raise ValueError(f"`mesh` must be a Mesh, a number of cells or None, got {mesh!r}.")
    eq = start
    if eq is None:
        from ..statics import equilibria

        eqs = [e for e in equilibria(gamma, hinf, physics=model) if e.contact and e.stable]
        if not eqs:
            raise ValueError(
                f"no stable contacting equilibrium at gamma={gamma:g}, "
                f"hinf={hinf:g}, adhesion={model.adhesion:g} to start from."
            )
        eq = eqs[-1]
    if not (hasattr(eq, "profile") and hasattr(eq, "r_m") and hasattr(eq, "h_m")):
        raise ValueError("`start` must be None, an Equilibrium or a Result.")
    disc = Discretization(msh, gamma_ref=gamma, physics=model)
    floor = model.contact.film_thickness(2.0 / eq.h_m)
    return _steady(disc, at, disc.state_from_profile(eq.r_m, eq.profile, at, floor=floor), model, "statics")


def _steady(disc, at, y0, model, how) -> SteadyState:
    from ..dynamics import discrete_equilibrium

    y = discrete_equilibrium(disc, at, y0)
    d = disc.diagnostics(y, at)
    return SteadyState(
        at.gamma,
        at.control,
        model,
        d["force"],
        d["r_m"],
        d["h_m"],
        d["h_center"],
        d["h_min"],
        model.contact.film_thickness(2.0 / d["h_m"]),
        disc.n,
        how,
        y,
        disc.mesh,
    )


def richardson(coarse: float, fine: float, order: float = 2.0, ratio: float = 2.0) -> float:
    """Richardson extrapolation ``fine + (fine - coarse)/(ratio^order - 1)`` (second order, h/2)."""
    return fine + (fine - coarse) / (ratio**order - 1.0)


# --------------------------------------------------------------------------- events
def crossing_time(t, y, level: float, *, after: float = 0.0, falling: bool = False) -> float:
    """First time ``> after`` at which the series ``y(t)`` reaches ``level`` (from below, or from
    above when ``falling``), interpolated linearly in ``(log t, log y)`` for positive data
    (linearly otherwise); ``nan`` if it never does."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.shape != y.shape or t.ndim != 1:
        raise ValueError("`t` and `y` must be 1-D arrays of the same length.")
    sign = -1.0 if falling else 1.0
    hit = np.nonzero((t > after) & (sign * (y - level) >= 0.0))[0]
    if not hit.size:
        return math.nan
    k = int(hit[0])
    if k == 0 or not np.isfinite(y[k - 1]) or sign * (y[k - 1] - level) >= 0.0:
        return float(t[k])  # already there at the first sample after `after`
    t0, t1, y0, y1 = t[k - 1], t[k], y[k - 1], y[k]
    if min(t0, y0, y1, level) > 0.0:
        lt0, lt1 = math.log(t0), math.log(t1)
        ly0, ly1, lev = math.log(y0), math.log(y1), math.log(level)
        cross = math.exp(lt0 + (lev - ly0) / (ly1 - ly0) * (lt1 - lt0))
    else:
        cross = t0 + (level - y0) / (y1 - y0) * (t1 - t0)
    return float(min(max(cross, after, t0), t1))


def _film_of(result) -> Physics:
    physics = result.physics
    if physics.sharp:
        raise ValueError("the run must have a film (film > 0): a sharp run has no film events.")
    return physics


def equilibrium_suction(result) -> float:
    """``2/H_M^inf`` of the statics' stable contacting equilibrium at the run's parameters."""
    from ..statics import equilibria

    gamma, hinf = result.params.get("gamma"), result.params.get("hinf")
    if not all(isinstance(v, (int, float)) for v in (gamma, hinf)):
        raise ValueError("the run's gamma and hinf must be numbers to find its equilibrium.")
    eqs = [e for e in equilibria(float(gamma), float(hinf), physics=result.physics) if e.contact and e.stable]
    if not eqs:
        raise ValueError(f"no stable contacting equilibrium at gamma={gamma:g}, hinf={hinf:g}.")
    return 2.0 / eqs[-1].h_m


def meniscus_gap(result) -> np.ndarray:
    """Gap at the meniscus as the mesh sees it: ``min(H_M, H of the last cell)`` per output.

    A sealed meniscus has an edge layer ``~H_M/|H'(R_M)|`` wide (about ``1e-4 eps``-units of
    ``R`` at Gamma = 1000); on a mesh whose last cell is wider, the ghost-node ``H_M`` of
    ``eq:BCmeniscus`` overestimates the sealed height (7 eps instead of 1.15 eps on the default
    320 cells), while the last cell lies on the film either way.
    """
    return np.minimum(np.asarray(result.h_m), np.asarray(result.h)[:, -1])


def seal_time(result, factor: float = SEAL_FACTOR) -> float:
    """First time at which the meniscus is on the film, :func:`meniscus_gap` ``<= factor eps``
    (``nan``: never)."""
    eps = _film_of(result).film
    return crossing_time(result.t, meniscus_gap(result), factor * eps, falling=True)


def reopen_time(result, factor: float = REOPEN_FACTOR, seal_factor: float = SEAL_FACTOR) -> float:
    """First time after :func:`seal_time` at which :func:`meniscus_gap` ``>= factor eps``
    (``nan``: not sealed, or not reopened)."""
    eps = _film_of(result).film
    t_seal = seal_time(result, seal_factor)
    if math.isnan(t_seal):
        return math.nan
    return crossing_time(result.t, meniscus_gap(result), factor * eps, after=t_seal)


def contact_time(result, theta: float = CONTACT_THETA, suction: float | None = None, after: float = 0.0) -> float:
    """First time ``> after`` at which ``H_min <= theta h_f`` (``h_f`` under ``suction``, default
    the equilibrium meniscus suction :func:`equilibrium_suction`).  For a run whose meniscus
    sealed, pass ``after=reopen_time(result)``: the sealed meniscus itself is on the film."""
    model = _film_of(result)
    ps = equilibrium_suction(result) if suction is None else suction
    return crossing_time(result.t, result.h_min, theta * model.contact.film_thickness(ps), falling=True, after=after)


def drain_time(result, factor: float = DRAIN_FACTOR, suction: float | None = None) -> float:
    """First time at which the centre is on the film, ``H(0) <= factor h_f`` (dimple gone)."""
    model = _film_of(result)
    ps = equilibrium_suction(result) if suction is None else suction
    return crossing_time(result.t, result.h_center, factor * model.contact.film_thickness(ps), falling=True)


@dataclass(frozen=True)
class MeniscusRing:
    """The ring of film next to the meniscus at one output.

    Attributes
    ----------
    t, r_m, h_m : float
        Time, meniscus radius and height.
    inner : float
        Radius where the ring begins: ``H = factor eps``, interpolated in ``log H`` between the
        last node off the film and the first on it; ``r_m`` if the last cell is off the film.
    width : float
        ``r_m - inner``.
    speed : float
        ``dR_M/dt`` (central difference of the outputs).
    """

    t: float
    r_m: float
    h_m: float
    inner: float
    width: float
    speed: float


def meniscus_ring(result, k: int = -1, factor: float = SEAL_FACTOR) -> MeniscusRing:
    """The contiguous cells with ``H <= factor eps`` that end at the meniscus, at output ``k``."""
    eps = _film_of(result).film
    nt = len(result.t)
    k = k % nt
    h = result.h[k]
    x = result.nodes[k] * result.r_m[k]
    level = factor * eps
    j = h.size
    while j > 0 and h[j - 1] <= level:
        j -= 1
    if j == h.size:
        inner = float(result.r_m[k])
    elif j == 0:
        inner = 0.0
    else:  # the ring's edge between nodes j-1 (off the film) and j (on it), linear in log H
        f = math.log(h[j - 1] / level) / math.log(h[j - 1] / h[j])
        inner = float(x[j - 1] + f * (x[j] - x[j - 1]))
    speed = float(np.gradient(result.r_m, result.t)[k]) if nt > 2 else math.nan
    return MeniscusRing(
        float(result.t[k]), float(result.r_m[k]), float(result.h_m[k]), inner, float(result.r_m[k]) - inner, speed
    )


# --------------------------------------------------------------------------- convergence
def max_relative_deviation(result, reference, quantity: str = "force", t_min: float = 0.0) -> float:
    """``max |q/q_ref - 1|`` over the output times ``t > t_min`` (the runs must share them)."""
    t, t_ref = np.asarray(result.t), np.asarray(reference.t)
    if t.shape != t_ref.shape or not np.allclose(t, t_ref, rtol=1e-12, atol=0.0):
        raise ValueError("`result` and `reference` must have the same output times.")
    q, q_ref = np.asarray(getattr(result, quantity)), np.asarray(getattr(reference, quantity))
    sel = (t > t_min) & (q_ref != 0.0)
    return float(np.max(np.abs(q[sel] / q_ref[sel] - 1.0)))


def local_exponents(x, y) -> np.ndarray:
    """``d log|y| / d log x`` between successive points (observed orders of a table)."""
    x, y = np.abs(np.asarray(x, dtype=float)), np.abs(np.asarray(y, dtype=float))
    if x.shape != y.shape or x.size < 2:
        raise ValueError("`x` and `y` must have the same length >= 2.")
    return np.diff(np.log(y)) / np.diff(np.log(x))
