"""The result of a dynamic simulation and its lossless NetCDF form.

A :class:`Result` holds the time series of the run (force ``eq:AdhesForce``, meniscus radius and
height, central and smallest gap, volume error) and the discrete state (cell values of
``alpha = R_M^2 H`` on the mesh, appendix ``Ap:Numerics``) at every output time, so that the
membrane profile ``H(R, t)`` is available and a run can be continued from its last state.
Each output variable is declared once in :data:`VARIABLES` (dims, long name, units) and these
descriptions are copied into the Dataset attributes; the file carries its own inputs (``param_*``)
and solver statistics (``stat_*``) and the version of elastocap that wrote it (``elastocap_version``).

A file handed over is untrusted input: :func:`load` (and :meth:`Result.from_dataset`) check it
completely before anything is computed from it (:func:`validate`: every variable and attribute
present with its dims, finite values, increasing times, consistent shapes and state, a version not
newer than this package) and refuse it with a ``ValueError`` naming the field.  Continuing a run
(``simulate(initial=result)``) checks the Result the same way, whether loaded or built in memory.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from .._version import __version__
from .mesh import Mesh

__all__ = ["Result", "load", "validate", "STATUSES", "VARIABLES", "COORDINATES", "VERSION_ATTR", "REQUIRED_PARAMS"]

#: allowed values of :attr:`Result.status`
STATUSES = ("completed", "flooded", "detached", "failed")

#: name -> (dims, long_name, units); every quantity is dimensionless (``eq:NonDim``)
VARIABLES = {
    "force": (("time",), "adhesion force F = (2 pi/Gamma)(H_M - H_inf)/log R_M", "1"),
    "r_m": (("time",), "meniscus radius R_M", "1"),
    "h_m": (("time",), "meniscus height H_M = H(R_M)", "1"),
    "h_center": (("time",), "central gap H(0)", "1"),
    "h_min": (("time",), "smallest gap min H over the wetted disc", "1"),
    "volume_error": (("time",), "drop volume minus 1 (eq:VolND)", "1"),
    "gamma": (("time",), "deformability Gamma(t)", "1"),
    "hinf": (("time",), "clamp height H_inf(t)", "1"),
    "alpha": (("time", "xi"), "cell values of alpha = R_M^2 H (the conserved gap variable)", "1"),
    "deflection": (("time", "xi"), "cell deflections H_inf - H, carried exactly by the solver", "1"),
    "h": (("time", "xi"), "membrane height H at R = R_M xi", "1"),
    "nodes": (("time", "xi"), "node positions xi of the mesh of each output (adaptive)", "1"),
    "faces": (("time", "xi_face"), "cell faces in xi of the mesh of each output", "1"),
}
#: coordinate name -> attributes; time is in units of t* = 12 mu L^4/(gamma_s V cos theta)
COORDINATES = {
    "time": {"long_name": "time t (units of t* = 12 mu L^4/(gamma_s V cos theta), section 'Dynamics')", "units": "1"},
    "xi": {"long_name": "node position xi = R/R_M", "units": "1"},
    "xi_face": {"long_name": "cell faces in xi", "units": "1"},
}
_SERIES = ("force", "r_m", "h_m", "h_center", "h_min", "volume_error", "gamma", "hinf")
#: attribute holding the version of elastocap that wrote a file (every file written carries it)
VERSION_ATTR = "elastocap_version"
#: inputs a Result must record: a continuation inherits its contact model from them
REQUIRED_PARAMS = ("film", "adhesion", "bending", "edge", "poisson_ratio")
#: keys of the mesh specification (``mesh_*`` attributes; :meth:`Mesh.graded`'s arguments)
_MESH_SPEC = ("refinement", "width", "neck", "smooth", "edge")
#: relative agreement of the stored deflection with ``H_inf - H`` (written to ~4e-16, measured)
_DEFLECTION_RTOL = 1e-12
#: longest attribute text parsed as a tuple (a mesh spec needs a few dozen characters)
_TUPLE_TEXT_MAX = 1000
#: most values one variable of a result file may hold (outputs x cell faces; 800 MB of floats)
MAX_VALUES = 10**8


@dataclass
class Result:
    """Outcome of :func:`elastocap.dynamics.simulate`.

    Attributes
    ----------
    t : ndarray (nt,)
        Output times; the last one is where the run stopped.
    force, r_m, h_m, h_center, h_min, volume_error, gamma, hinf : ndarray (nt,)
        Time series (see :data:`VARIABLES`).
    alpha : ndarray (nt, n)
        Discrete state at the output times.
    mesh : Mesh
        The mesh in ``xi`` the state lives on.
    status : str
        One of :data:`STATUSES`; ``message`` says why the run stopped.
    params, stats : dict
        Inputs of the run; solver counters (``nfev, njev, nlu, nsteps``) and timings:
        ``stats["wall_time"]`` [s] is the integration loop only; ``stats["wall_time_total"]``
        [s] the whole :func:`~elastocap.dynamics.simulate` call (default mesh, initial
        state, loop, result).  The first call in a fresh process also pays for importing
        the solvers (``benchmarks/cli.py`` measures both).
    """

    from .._html import repr_html as _repr_html_  # Jupyter: table and profile plot

    t: np.ndarray
    force: np.ndarray
    r_m: np.ndarray
    h_m: np.ndarray
    h_center: np.ndarray
    h_min: np.ndarray
    volume_error: np.ndarray
    gamma: np.ndarray
    hinf: np.ndarray
    alpha: np.ndarray
    mesh: Mesh
    status: str = "completed"
    message: str = ""
    params: dict = field(default_factory=dict)
    stats: dict = field(default_factory=dict)
    nodes: np.ndarray | None = None
    faces: np.ndarray | None = None
    deflection: np.ndarray | None = None

    def __post_init__(self):
        if self.status not in STATUSES:
            raise ValueError(f"`status` must be one of {STATUSES}, got {self.status!r}.")
        nt = len(self.t)
        if self.nodes is None:
            self.nodes = np.broadcast_to(self.mesh.nodes, (nt, self.mesh.n)).copy()
        if self.faces is None:
            self.faces = np.broadcast_to(self.mesh.faces, (nt, self.mesh.n + 1)).copy()
        if self.deflection is None:
            self.deflection = self.hinf[:, None] - self.alpha / self.r_m[:, None] ** 2

    # ------------------------------------------------------------------ access
    @property
    def success(self) -> bool:
        """True unless the integrator failed."""
        return self.status != "failed"

    @property
    def xi(self) -> np.ndarray:
        """Node positions ``xi = R / R_M`` of the final mesh (``nodes[k]`` for output k)."""
        return self.mesh.nodes

    @property
    def h(self) -> np.ndarray:
        """Membrane heights ``H = alpha / R_M^2`` at the nodes, shape (nt, n)."""
        return self.alpha / self.r_m[:, None] ** 2

    @property
    def physics(self):
        """The :class:`~elastocap.physics.Physics` the run used (from :attr:`params`)."""
        from ..physics import Physics

        if "film" not in self.params:
            raise ValueError(
                "this Result does not record its film (`params['film']`, the NetCDF "
                "attribute `param_film`): its physics is unknown."
            )
        names = Physics.__dataclass_fields__
        return Physics.from_dict({k: v for k, v in self.params.items() if k in names})

    def radii(self) -> np.ndarray:
        """Node radii ``R = R_M xi`` at every output time, shape (nt, n)."""
        return self.r_m[:, None] * self.nodes

    def deflection_at(self, k: int = -1) -> np.ndarray:
        """Cell deflections ``H_inf - H`` at output ``k`` (every digit of a small deflection)."""
        return self.deflection[k]

    def profile(self, k: int = -1):
        """``(R, H)`` on the whole membrane ``0 <= R <= 1`` at output index ``k``.

        The wetted part is the node values plus the meniscus point; the dry part
        ``R_M < R <= 1`` is the quasi-static log profile of ``eq:PDE``'s outer solution, or for a
        sheet with bending the dry bending sheet with the run's ``H_M - H_inf`` and force
        (:meth:`~.sheet.DryAnnulus.profile`).
        """
        rm, hm, hi = self.r_m[k], self.h_m[k], self.hinf[k]
        r_in = np.concatenate([self.nodes[k] * rm, [rm]])
        h_in = np.concatenate([self.h[k], [hm]])
        bending = float(self.params.get("bending", 0.0) or 0.0)
        if bending > 0.0:  # clustered at both ends, where the meniscus and clamp layers sit
            r_out = rm + (1.0 - rm) * 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, 121)))
            from .sheet import DryAnnulus

            dry = DryAnnulus(bending, self.params.get("edge", "clamped"), self.params.get("poisson_ratio", 0.5))
            b = self.gamma[k] * self.force[k] / (2.0 * np.pi)  # F = 2 pi b / Gamma
            h_out = hi + dry.profile(r_out, rm, hm - hi, b)
        else:
            r_out = np.linspace(rm, 1.0, 60)
            h_out = hi + (hm - hi) * np.log(r_out) / np.log(rm)
        return np.concatenate([r_in, r_out[1:]]), np.concatenate([h_in, h_out[1:]])

    def __repr__(self) -> str:
        return (
            f"Result(status={self.status!r}, t_end={self.t[-1]:.4g}, "
            f"force={self.force[-1]:.6g}, r_m={self.r_m[-1]:.6g}, n={self.mesh.n}, "
            f"steps={self.stats.get('nsteps')})"
        )

    # ------------------------------------------------------------------ I/O
    def to_dataset(self):
        """Lossless :class:`xarray.Dataset` (``elastocap.dynamics.load`` inverts it)."""
        import xarray as xr

        data = {name: getattr(self, name) for name in VARIABLES}
        ds = xr.Dataset(
            {
                name: (
                    VARIABLES[name][0],
                    np.asarray(data[name], dtype=float),
                    {"long_name": VARIABLES[name][1], "units": VARIABLES[name][2]},
                )
                for name in VARIABLES
            },
            coords={
                "time": ("time", np.asarray(self.t, dtype=float), COORDINATES["time"]),
                "xi": ("xi", self.mesh.nodes, COORDINATES["xi"]),
                "xi_face": ("xi_face", self.mesh.faces, COORDINATES["xi_face"]),
            },
        )
        ds.attrs["status"] = self.status
        ds.attrs["message"] = self.message
        ds.attrs["model"] = "elastocap lubrication dynamics (Butler et al. 2019, eq:PDE)"
        ds.attrs[VERSION_ATTR] = __version__
        for key, val in self.params.items():
            ds.attrs[f"param_{key}"] = _attr(val)
        for key, val in self.stats.items():
            ds.attrs[f"stat_{key}"] = _attr(val)
        if self.mesh.spec is not None:
            for key, val in self.mesh.spec.items():
                ds.attrs[f"mesh_{key}"] = _attr(val)
        return ds

    def to_netcdf(self, path) -> None:
        """Write :meth:`to_dataset` to a NetCDF file, atomically.

        The file is serialised in memory first and the bytes written under a temporary name in
        the same directory, fsynced and renamed (:func:`elastocap.safe_write.write_bytes`):
        ``path`` never holds a partial file, and a full disk is an ``OSError`` (``ENOSPC``) with
        nothing at ``path`` -- the NetCDF library never writes to a file system that may fail
        under it (HDF5 crashed the process when its close hit a full disk).
        """
        from ..safe_write import write_bytes

        write_bytes(path, netcdf_bytes(self.to_dataset()))

    @classmethod
    def from_dataset(cls, ds, source: str = "dataset") -> "Result":
        """Rebuild a :class:`Result` from :meth:`to_dataset` output, checked by :func:`validate`.

        ``source`` names the data in messages (the file name for :func:`load`).
        """
        _check_dataset(ds, source)
        spec = {k[5:]: _unattr(v) for k, v in ds.attrs.items() if k.startswith("mesh_")}
        try:
            mesh = Mesh(ds["xi"].values.copy(), ds["xi_face"].values.copy(), spec or None)
        except ValueError as exc:
            raise ValueError(f"{source}: coordinates `xi`, `xi_face` are not a mesh ({exc})") from None
        kwargs = {name: ds[name].values.astype(float) for name in (*_SERIES, "alpha", "nodes", "faces", "deflection")}
        res = cls(
            t=ds["time"].values.astype(float),
            mesh=mesh,
            status=str(ds.attrs["status"]),
            message=str(ds.attrs["message"]),
            params={k[6:]: _unattr(v) for k, v in ds.attrs.items() if k.startswith("param_")},
            stats={k[5:]: _unattr(v) for k, v in ds.attrs.items() if k.startswith("stat_")},
            **kwargs,
        )
        validate(res, source=source, file=True)
        h = ds["h"].values.astype(float)  # the file's copy of a derived variable
        h_off = ~(np.abs(h - res.h) <= _DEFLECTION_RTOL * np.abs(res.h))
        if h_off.any():
            raise ValueError(
                f"{source}: `h` must equal alpha/r_m^2 (to {_DEFLECTION_RTOL:g} relative), "
                f"differs at index {tuple(int(i) for i in np.argwhere(h_off)[0])}."
            )
        return res


def _attr(val):
    if val is None:
        return "None"
    if isinstance(val, (bool, np.bool_)):
        return str(bool(val))
    if isinstance(val, (int, float, str, np.integer, np.floating)):
        return val
    return repr(val)


def _unattr(val):
    if isinstance(val, np.generic):
        val = val.item()
    if val == "None":
        return None
    if val in ("True", "False"):
        return val == "True"
    if isinstance(val, str) and val.startswith("(") and val.endswith(")") and len(val) <= _TUPLE_TEXT_MAX:
        import ast

        try:  # parsed as a literal, never evaluated
            return ast.literal_eval(val)
        except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError):
            return val
    return val


def netcdf_bytes(ds) -> bytes:
    """The NetCDF file of ``ds`` as bytes, serialised in memory (nothing touches the disk)."""
    return bytes(ds.to_netcdf())


def load(path) -> Result:
    """Read a :class:`Result` written by :meth:`Result.to_netcdf`, checked by :func:`validate`.

    Raises
    ------
    ValueError
        ``path`` is not a regular file, not a NetCDF file, or not a complete and consistent result
        of this version (the message names the file and the field).  A file that records no
        ``elastocap_version`` (written before the version was recorded, or edited) is refused: its
        contact model and meaning are not known.
    """
    import os

    import xarray as xr

    source = os.fspath(path) if isinstance(path, (str, os.PathLike)) else path
    if not isinstance(source, str) or not os.path.isfile(source):  # a FIFO would block the read
        raise ValueError(f"result file {source!r}: not a regular file.")
    unreadable = (OSError, ValueError, TypeError, KeyError, RuntimeError)
    try:
        ds = xr.open_dataset(source)  # lazy: nothing but the metadata is read yet
    except unreadable as exc:
        raise ValueError(f"result file {source!r}: cannot be read as NetCDF ({type(exc).__name__}: {exc}).") from None
    with ds:
        largest = max((math.prod(v.shape) for v in ds.variables.values()), default=0)
        if largest > MAX_VALUES:  # a small compressed file can expand to any size
            raise ValueError(
                f"result file {source!r}: a variable of {largest} values is larger than "
                f"any result (at most {MAX_VALUES})."
            )
        try:
            ds.load()
        except unreadable as exc:
            raise ValueError(
                f"result file {source!r}: cannot be read as NetCDF ({type(exc).__name__}: {exc})."
            ) from None
    return Result.from_dataset(ds, source=f"result file {source!r}")


# ------------------------------------------------------------------ validation
def validate(result: Result, *, source: str = "Result", file: bool = False) -> Result:
    """Check that ``result`` is complete and consistent; return it unchanged.

    Checked: the times are finite, strictly increasing and within ``+-MAX_TIME`` (a Result may be
    shifted to negative times, as the dynamic detachment's settling is); every series has one
    finite value per time; ``Gamma``, ``H_inf``, ``R_M`` are positive (``R_M <= 1``); ``alpha``,
    ``deflection``, ``nodes`` and ``faces`` have one row per time on meshes of the Result's
    number of cells, each a valid mesh, the last one the Result's mesh; the deflection equals
    ``H_inf - H`` to ``1e-12 H_inf`` (they are written from the same state); ``params`` records
    the contact model (``film``, ``adhesion``: numbers >= 0); the last state, which a continued
    run starts from, has positive gaps.

    Parameters
    ----------
    result : Result
    source : str
        How the data are named in messages (a file name).
    file : bool
        Name the fields as a file's variables and attributes (``param_film``) instead of the
        Result's attributes (``params['film']``).

    Raises
    ------
    ValueError
        Naming the field and what is wrong with it.
    """
    if not isinstance(result, Result):
        raise ValueError(f"{source} must be a Result, got {type(result).__name__}.")

    def fail(field, what):
        raise ValueError(f"{source}: `{field}` {what}.")

    t = _float_array(result.t, "time" if file else "t", fail)
    if t.ndim != 1 or t.size < 1:
        fail("time" if file else "t", "must hold at least one time")
    nt = t.size
    _check_times(t, "time" if file else "t", fail)
    for name in _SERIES:
        _check_finite(_float_array(getattr(result, name), name, fail), name, (nt,), fail)
    for name in ("gamma", "hinf", "r_m"):
        if not np.all(getattr(result, name) > 0):
            fail(name, "must be positive")
    if not np.all(result.r_m <= 1.0):
        fail("r_m", "must be at most 1 (the meniscus radius is within the clamp)")
    n = result.mesh.n
    for name, width in (("alpha", n), ("deflection", n), ("nodes", n), ("faces", n + 1)):
        _check_finite(_float_array(getattr(result, name), name, fail), name, (nt, width), fail)
    _check_meshes(result, fail)
    _check_deflection(result, fail)
    _check_params(result, file, fail)
    _check_last_state(result, file, fail)
    return result


def _float_array(value, field, fail):
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiu" or arr.dtype == bool:
        fail(field, f"must hold real numbers, got {arr.dtype} values")
    return arr.astype(float)


def _check_finite(arr, field, shape, fail):
    if arr.shape != shape:
        fail(field, f"must have shape {shape}, got {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        where = np.argwhere(bad)[0]
        fail(field, f"must be finite, got {arr[tuple(where)]} at index {tuple(int(i) for i in where)}")


def _check_times(t, field, fail):
    _check_finite(t, field, t.shape, fail)
    from .start import MAX_TIME

    if t[0] < -MAX_TIME:  # times may be negative: a run is shifted to start a protocol at t = 0
        fail(field, f"must start at t >= {-MAX_TIME:g}, got {float(t[0])!r}")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        k = int(np.argmin(np.diff(t) > 0))
        fail(field, f"must increase strictly, got {t[k]!r} then {t[k + 1]!r} at index {k + 1}")


def _check_meshes(result, fail):
    nodes, faces = np.asarray(result.nodes, dtype=float), np.asarray(result.faces, dtype=float)
    ok = (
        np.all(faces[:, 0] == 0.0)
        and np.all(faces[:, -1] == 1.0)
        and np.all(nodes[:, 0] == 0.0)
        and np.all(np.diff(faces, axis=1) > 0)
        and np.all(faces[:, 1:-1] > nodes[:, :-1])
        and np.all(faces[:, 1:-1] < nodes[:, 1:])
    )
    if not ok:
        fail("nodes/faces", "must be meshes of [0, 1]: faces from 0 to 1 interleaving the nodes strictly")
    # identity: the last output's mesh is written from the Result's mesh itself
    if not (np.array_equal(nodes[-1], result.mesh.nodes) and np.array_equal(faces[-1], result.mesh.faces)):
        fail("nodes/faces", "must end with the Result's mesh (coordinates `xi`, `xi_face`)")
    spec = result.mesh.spec or {}
    unknown = sorted(set(spec) - set(_MESH_SPEC))
    if unknown:
        fail(f"mesh_{unknown[0]}", f"is not a mesh parameter (allowed: {', '.join(_MESH_SPEC)})")
    if not isinstance(spec.get("smooth", False), bool):
        fail("mesh_smooth", f"must be True or False, got {spec['smooth']!r}")
    try:
        if spec:
            Mesh.graded(3, **spec)  # the arguments a remesh rebuilds the mesh from
    except (ValueError, TypeError) as exc:
        fail("mesh_*", f"must be arguments of Mesh.graded ({exc})")


def _check_deflection(result, fail):
    h = np.asarray(result.alpha, dtype=float) / np.asarray(result.r_m, dtype=float)[:, None] ** 2
    hinf = np.asarray(result.hinf, dtype=float)[:, None]
    with np.errstate(over="ignore", invalid="ignore"):
        off = np.abs(hinf - h - result.deflection) > _DEFLECTION_RTOL * (hinf + np.abs(h))
    if off.any():
        k, i = (int(v) for v in np.argwhere(off)[0])
        fail(
            "deflection",
            f"must equal H_inf - H = H_inf - alpha/r_m^2 (to {_DEFLECTION_RTOL:g} "
            f"relative), differs at time index {k}, cell {i}",
        )


def _check_params(result, file, fail):
    if not isinstance(result.params, dict):
        fail("params", "must be a dict")
    from ..physics import EDGES, Physics

    for key in REQUIRED_PARAMS:
        field = f"param_{key}" if file else f"params[{key!r}]"
        if key not in result.params:
            fail(field, "is missing (the physics of the run is not recorded)")
        val = result.params[key]
        if key == "edge":
            if val not in EDGES:
                fail(field, f"must be one of {', '.join(EDGES)}, got {val!r}")
        elif isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(val):
            fail(field, f"must be a finite number, got {val!r}")
        elif key != "poisson_ratio" and val < 0:
            fail(field, f"must be a finite number >= 0, got {val!r}")
    try:  # the ranges of the physics object, named by its field
        Physics.from_dict({k: result.params[k] for k in REQUIRED_PARAMS})
    except ValueError as exc:
        fail("param_*" if file else "params", f"must be a valid physics ({exc})")


def _check_last_state(result, file, fail):
    from .start import MAX_TIME

    if not np.all(result.h[-1] > 0.0):
        fail("alpha", "must give positive gaps H = alpha/r_m^2 in the last state")
    if result.t[-1] > MAX_TIME:
        fail(
            "time" if file else "t",
            f"must end at most at {MAX_TIME:g} (where every run ends), got {float(result.t[-1])!r}",
        )


def _check_dataset(ds, source):
    """The file-level part of :func:`validate`: version, attributes, variables and their dims."""

    def fail(field, what):
        raise ValueError(f"{source}: `{field}` {what}.")

    _check_version(ds.attrs.get(VERSION_ATTR), fail)
    for key in ("status", "message"):
        if key not in ds.attrs:
            fail(key, "attribute is missing")
    for key, val in ds.attrs.items():
        if isinstance(val, np.ndarray) and val.size != 1:
            fail(key, f"attribute must be one value, got an array of shape {val.shape}")
    if str(ds.attrs["status"]) not in STATUSES:
        fail("status", f"must be one of {', '.join(STATUSES)}, got {str(ds.attrs['status'])[:80]!r}")
    for key in REQUIRED_PARAMS:
        if f"param_{key}" not in ds.attrs:
            fail(f"param_{key}", "attribute is missing (the physics of the run is not recorded)")
    dims = {"time": ("time",), "xi": ("xi",), "xi_face": ("xi_face",)}
    dims.update({name: spec[0] for name, spec in VARIABLES.items()})
    for name, want in dims.items():
        if name not in ds.variables:
            fail(name, "variable is missing")
        if tuple(ds[name].dims) != tuple(want):
            fail(name, f"must have dims {want}, got {tuple(ds[name].dims)}")
        if ds[name].dtype.kind not in "fiu":
            fail(name, f"must hold real numbers, got {ds[name].dtype} values")


_VERSION = re.compile(r"(\d+)\.(\d+)(?:\.\d+)?(?:[.+-]?[0-9A-Za-z.+-]*)?")


def _check_version(value, fail):
    if value is None:
        fail(
            VERSION_ATTR,
            "attribute is missing: the file was written before elastocap recorded its "
            "version in result files (or was edited), so what it holds is not known; "
            "run it again",
        )
    text = str(value.item() if isinstance(value, np.generic) else value)
    mine, theirs = _VERSION.fullmatch(__version__), _VERSION.fullmatch(text)
    if theirs is None:
        fail(VERSION_ATTR, f"must be a version such as {__version__!r}, got {text[:80]!r}")
    if (int(theirs[1]), int(theirs[2])) > (int(mine[1]), int(mine[2])):
        fail(
            VERSION_ATTR,
            f"is {text}: the file was written by a newer elastocap than this {__version__}; read it with that version",
        )
