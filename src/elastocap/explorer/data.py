"""Everything the explorer page needs, computed once and packed as JSON.

* :func:`landscape_payload` -- a :class:`~.landscape.Landscape` as JSON with its arrays as
  little-endian float32 in base64 (``log Gamma`` stays float64: segment breaks are 1e-9 apart);
  :func:`landscape_from_payload` decodes it again, so that Python can run the page's lookup on
  exactly the numbers the page has.
* :func:`regime_payload` -- the regime map (`fig:Multiple Solns`) drawn from the same tables:
  columns cut at the piece end heights, plus the fold, onset and flooding lines (a corner fold,
  with adhesion, is on both the fold and the onset line).
* :func:`preset_payload` -- the SI scales of the paper's systems (``elastocap.lab`` presets).
* :func:`dynamic_runs` -- lubrication runs (``elastocap.simulate``) as animation frames.
"""

from __future__ import annotations

import base64
import math

import numpy as np

from .landscape import Landscape, Segment
from .lookup import regime_columns, row_at
from .rows import FLOOD, FOLD, HINF_RANGE, JUNCTION, PieceKind

__all__ = [
    "landscape_payload",
    "landscape_from_payload",
    "regime_payload",
    "preset_payload",
    "dynamic_runs",
    "dynamic_run",
    "run_spec",
    "encode",
    "decode",
    "DEFAULT_RUNS",
    "MAP_COLUMNS",
]

#: columns of the regime map (equally spaced in log Gamma)
MAP_COLUMNS = 280
#: (label, gamma, hinf at the start, clamp lowering rate or None, lowest clamp height) of the
#: precomputed runs: the flat start of fig:DimpleFormation and a quasi-static lowering through
#: the lower fold at Gamma = 100 (the non-contacting state jumps into contact)
DEFAULT_RUNS = (
    ("flat start, Γ = 100, H∞ = 5", 100.0, 5.0, None, None),
    ("lowering the clamp, Γ = 100, H∞ = 10 → 6", 100.0, 10.0, -1e-3, 6.0),
)


def encode(a) -> str:
    """Base64 of the little-endian float32 bytes of ``a`` (flattened, C order)."""
    return base64.b64encode(np.ascontiguousarray(a, dtype="<f4").tobytes()).decode("ascii")


def decode(text: str, shape) -> np.ndarray:
    """Inverse of :func:`encode` (as float64)."""
    return np.frombuffer(base64.b64decode(text), dtype="<f4").astype(float).reshape(shape)


def landscape_payload(land: Landscape) -> dict:
    """The landscape as a JSON-ready dict (what ``explorer.js`` reads)."""
    segs = []
    for s in land.segments:
        segs.append(
            {
                "kinds": [
                    {
                        "contact": k.contact,
                        "stable": k.stable,
                        "start": k.start,
                        "end": k.end,
                        "linear_height": k.linear_height,
                    }
                    for k in s.kinds
                ],
                "log_gamma": [float(v) for v in s.log_gamma],
                "sqrt_start": s.sqrt_start,
                "origin": float(s.origin),
                "log_scaled": s.log_scaled.astype(int).tolist(),
                "heights": encode(s.heights),
                "table": encode(s.table),
            }
        )
        if s.profiles is not None:  # a sheet with bending: its heights at the node radii
            segs[-1]["profiles"] = encode(s.profiles)
    out = {
        "adhesion": land.adhesion,
        "nodes": land.nodes,
        "hinf_max": land.hinf_max,
        "gamma_range": list(land.gamma_range),
        "segments": segs,
        "bending": land.bending,
    }
    if land.segments and land.segments[0].profiles is not None:
        out["profile_points"] = int(land.segments[0].profiles.shape[2]) // 2
    return out


def landscape_from_payload(payload: dict) -> Landscape:
    """A :class:`Landscape` holding exactly the (float32-rounded) numbers of the payload."""
    m = payload["nodes"]
    segs = []
    for s in payload["segments"]:
        kinds = tuple(PieceKind(**k) for k in s["kinds"])
        rows, pieces = len(s["log_gamma"]), len(kinds)
        heights = decode(s["heights"], (rows, pieces, m))
        table = decode(s["table"], (rows, pieces, 4, m))
        scaled = np.array(s["log_scaled"], dtype=bool)
        values = np.where(scaled[None, :, :, None], np.exp(table), table)
        profiles = None
        if "profiles" in s:
            profiles = decode(s["profiles"], (rows, pieces, 2 * payload["profile_points"], m))
        seg = Segment(kinds, np.array(s["log_gamma"]), heights, values, profiles)
        seg.table, seg.log_scaled = table, scaled  # exactly the page's numbers
        seg.sqrt_start, seg.origin = bool(s["sqrt_start"]), float(s["origin"])
        segs.append(seg)
    return Landscape(
        float(payload["adhesion"]), m, float(payload["hinf_max"]), segs, float(payload.get("bending", 0.0))
    )


def regime_payload(land: Landscape, hinf_range=HINF_RANGE, columns: int = MAP_COLUMNS) -> dict:
    """Quads of constant counts and the boundary lines of the regime map, from the landscape."""
    g_lo, g_hi = land.gamma_range
    edges = np.geomspace(g_lo, g_hi, columns + 1)
    centres = np.sqrt(edges[:-1] * edges[1:])
    runs = regime_columns(land, centres, hinf_range)
    index = {float(g): k for k, g in enumerate(centres)}
    quads = {"left": [], "right": [], "bottom": [], "top": [], "label": []}
    for r in runs:
        k = index[r["gamma"]]
        quads["left"].append(_round(edges[k]))
        quads["right"].append(_round(edges[k + 1]))
        quads["bottom"].append(_round(r["bottom"]))
        quads["top"].append(_round(r["top"]))
        quads["label"].append(regime_label(r["n_noncontact"], r["n_contact"]))
    lines = {"fold": [], "onset": [], "flood": []}
    for g in np.geomspace(g_lo, g_hi, 2 * columns):
        seg, heights, _ = row_at(land, float(g))
        for j, kind in enumerate(seg.kinds):
            for end, h, other in ((kind.start, heights[j, 0], j - 1), (kind.end, heights[j, -1], j + 1)):
                name = {FOLD: "fold", JUNCTION: "onset", FLOOD: "flood"}.get(end)
                if name:
                    lines[name].append((float(g), float(math.exp(h)), j))
                if end == FOLD and 0 <= other < len(seg.kinds) and seg.kinds[other].contact != kind.contact:
                    lines["onset"].append((float(g), float(math.exp(h)), j))  # a corner fold at onset
    return {"quads": quads, "lines": _polylines(lines)}


#: largest jump of ln H_inf between neighbouring columns that still continues a boundary line
#: (the folds move like the square root of the distance to a cusp: a few per cent per column)
LINK_LOG_HINF = 0.35


def _polylines(points: dict) -> dict:
    """Points ``(gamma, hinf, piece)`` of each boundary joined into lines (NaN between lines).

    A boundary may cross a column of the map at several heights (the two folds, two onset
    points), and one fold is the end of a piece and the start of the next.  So each line is
    followed from column to column: a point continues the line whose last point, in the column
    before, is nearest in ``ln H_inf`` (each line and point used once, within
    :data:`LINK_LOG_HINF`); any other point starts a line.  (Joining the points of a piece in
    order of ``Gamma`` instead drew a vertical stroke per column between the two folds of a piece
    bounded by folds at both ends: a solid black band at W > 0.)
    """
    out = {}
    for name, pts in points.items():
        columns: dict = {}
        for g, h, _ in pts:
            columns.setdefault(_round(g), set()).add(_round(h))
        lines: list[list] = []
        open_lines: list[int] = []
        for g in sorted(columns):
            heights = sorted(columns[g])
            pairs = sorted((abs(math.log(h / lines[k][-1][1])), k, h) for k in open_lines for h in heights)
            continued, used = [], set()
            for dist, k, h in pairs:
                if dist <= LINK_LOG_HINF and k not in continued and h not in used:
                    lines[k].append((g, h))
                    continued.append(k)
                    used.add(h)
            for h in heights:
                if h not in used:
                    lines.append([(g, h)])
                    continued.append(len(lines) - 1)
            open_lines = continued
        xs, ys = [], []
        for line in lines:
            if xs:  # a break (JSON null, NaN on the page)
                xs.append(None)
                ys.append(None)
            xs += [g for g, _ in line]
            ys += [h for _, h in line]
        out[name] = {"gamma": xs, "hinf": ys}
    return out


def _round(v: float, digits: int = 6) -> float:
    """``v`` to ``digits`` significant digits (the map is drawn, not read off)."""
    return float(f"{float(v):.{digits}g}")


def regime_label(n_noncontact: int, n_contact: int) -> str:
    """Label of a region of the map, as in `fig:Multiple Solns` (``elastocap.statics.regime``)."""
    from ..statics.regime import label

    return label(n_noncontact, n_contact)


def preset_payload() -> list[dict]:
    """SI scales of the lab presets: force, radial and vertical lengths, time, and the tension
    ``T = k / Gamma`` at fixed liquid, volume and clamp radius (``eq:DimlessVars``)."""
    from ..lab.presets import PRESETS

    out = []
    for name, p in PRESETS.items():
        s = p.system
        out.append(
            {
                "name": name,
                "description": p.description,
                "gamma": s.gamma,
                "hinf": s.hinf if s.gap is not None else None,
                "force_N": s.force_scale,
                "radial_m": s.horizontal_scale,
                "vertical_m": s.vertical_scale,
                "time_s": s.time_scale if s.viscosity is not None else None,
                "tension_coefficient": s.tension * s.gamma,
            }
        )
    return out


def dynamic_runs(
    runs=DEFAULT_RUNS, *, cells: int = 100, t_end: float = 1e6, frames: int = 90, progress=None
) -> list[dict]:
    """Precomputed lubrication runs (``eq:PDE``) as animation frames.

    Each run is ``elastocap.simulate`` on a coarse mesh of ``cells`` cells: from the flat start,
    or from the stable non-contacting equilibrium at the starting clamp height with the clamp
    lowered at a constant rate (:class:`elastocap.dynamics.Ramp`) to the lowest height and then
    held there.  Frames are log-spaced in time; each holds the whole membrane ``H(R)`` (wetted
    part on the run's mesh, the dry annulus from ``Result.profile``).  Each run is read through
    the active memo (:func:`run_spec`), so ``elastocap paper`` can compute them as separate tasks.
    """
    from .._cache import active

    out = []
    for run in runs:
        out.append(active().get(run_spec(run, cells=cells, t_end=t_end, frames=frames)))
        if progress is not None:
            progress(run[0])
    return out


def run_spec(run, *, cells: int = 100, t_end: float = 1e6, frames: int = 90):
    """The :class:`~elastocap._cache.Spec` of one run ``(label, gamma, hinf, rate, h_low)`` of
    :func:`dynamic_runs`."""
    from .._cache import spec

    label, gamma, hinf, rate, h_low = run
    return spec(
        dynamic_run,
        str(label),
        float(gamma),
        float(hinf),
        None if rate is None else float(rate),
        None if h_low is None else float(h_low),
        cells=int(cells),
        t_end=float(t_end),
        frames=int(frames),
    )


def dynamic_run(label, gamma, hinf, rate, h_low, *, cells: int = 100, t_end: float = 1e6, frames: int = 90) -> dict:
    """One run of :func:`dynamic_runs` as its animation frames."""
    from ..dynamics import Ramp, simulate
    from ..statics import equilibria

    times = np.geomspace(1e-6, t_end, frames - 1)
    if rate is None:
        parts = [simulate(gamma, hinf, t_end, mesh=cells, times=times)]
    else:
        start = next(e for e in equilibria(gamma, hinf) if e.stable and not e.contact)
        t_ramp = (h_low - hinf) / rate
        ramp_times = np.linspace(t_ramp / 40, t_ramp, 40)
        first = simulate(gamma, Ramp(hinf, rate), t_ramp, initial=start, mesh=cells, times=ramp_times)
        parts = [first]
        if first.success:
            t0 = float(first.t[-1])  # a continued run counts time from the end of the first
            hold = np.geomspace(t0 * 1.01, t0 + t_end, frames - 40)
            parts.append(simulate(gamma, h_low, t_end, initial=first, times=hold))
    return _frames(label, gamma, parts)


def _frames(label: str, gamma: float, parts) -> dict:
    t, force, r_m, h_m, hinf, rs, hs = [], [], [], [], [], [], []
    status, message = "completed", ""
    for k, res in enumerate(parts):
        for i in range(len(res.t)):
            if k > 0 and i == 0:
                continue  # the continued run starts where the previous one stopped
            r, h = res.profile(i)
            t.append(float(res.t[i]))
            force.append(float(res.force[i]))
            r_m.append(float(res.r_m[i]))
            h_m.append(float(res.h_m[i]))
            hinf.append(float(res.hinf[i]))
            rs.append(r)
            hs.append(h)
        status, message = res.status, res.message
    lengths = [len(r) for r in rs]
    return {
        "label": label,
        "gamma": gamma,
        "status": status,
        "message": message,
        "t": t,
        "force": force,
        "r_m": r_m,
        "h_m": h_m,
        "hinf": hinf,
        "lengths": lengths,
        "r": encode(np.concatenate(rs)),
        "h": encode(np.concatenate(hs)),
    }
