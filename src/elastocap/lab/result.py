"""The record of a protocol run (:class:`ProtocolResult`): SI series, the dataset and its files."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .system import PhysicalSystem

if TYPE_CHECKING:
    from .protocol import Protocol

__all__ = ["ProtocolResult"]


@dataclass
class ProtocolResult:
    """Output of :meth:`Protocol.run`: one continuous record, SI and dimensionless.

    ``t`` and the series are dimensionless (``eq:NonDim``); ``step`` is the index of
    the step that produced each sample.  ``segments`` are the underlying
    :class:`elastocap.dynamics.Result` objects (a detachment ends the record at its first sample
    below the threshold; the last segment may run on).  ``status`` is one of
    :data:`~elastocap.lab.conditions.STATUSES` and ``message`` says why
    (:mod:`elastocap.lab.conditions`); ``events`` are what happened on the way, ``notes`` what a
    reader needs to interpret the record (a force above the static capacity, explained).
    ``detachment`` is, for a bridge detached under gap control, where its force crossed the
    threshold (interpolated between the samples around it): ``{"time_s", "gap_m", "force_N",
    "peak_force_N"}``; None otherwise.
    """

    protocol: "Protocol"
    t: np.ndarray
    step: np.ndarray
    force: np.ndarray
    r_m: np.ndarray
    h_m: np.ndarray
    hinf: np.ndarray
    gamma: np.ndarray
    status: str
    message: str
    segments: list = field(default_factory=list, repr=False)
    events: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    detachment: dict | None = None

    @property
    def system(self) -> PhysicalSystem:
        return self.protocol.system

    @property
    def time_s(self):
        return self.system.time_to_si(self.t)

    @property
    def force_N(self):
        return self.system.force_to_si(self.force)

    @property
    def gap_m(self):
        return self.system.hinf_to_gap(self.hinf)

    @property
    def radius_m(self):
        return self.system.radius_to_si(self.r_m)

    @property
    def tension_N_per_m(self):
        return self.system.tension_from_gamma(self.gamma)

    def to_dataset(self):
        """An :class:`xarray.Dataset` with SI variables (units in attrs) and the inputs."""
        import xarray as xr

        s = self.system
        data = {
            "force": (self.force_N, "N", "adhesion force (eq:AdhesForce)"),
            "meniscus_radius": (self.radius_m, "m", "meniscus radius r_M"),
            "meniscus_height": (s.hinf_to_gap(self.h_m), "m", "meniscus height h_M"),
            "gap": (self.gap_m, "m", "clamp height h_inf"),
            "tension": (self.tension_N_per_m, "N/m", "membrane tension T"),
            "F": (self.force, "1", "dimensionless force F"),
            "Gamma": (self.gamma, "1", "deformability Gamma (eq:DimlessVars)"),
            "H_inf": (self.hinf, "1", "dimensionless clamp height H_inf"),
            "t_dimensionless": (self.t, "1", "time / t*"),
            "step": (self.step.astype("int32"), "1", "index of the protocol step"),
        }
        ds = xr.Dataset(
            {k: ("time", np.asarray(v), {"units": u, "long_name": n}) for k, (v, u, n) in data.items()},
            coords={"time": ("time", self.time_s, {"units": "s", "long_name": "time"})},
        )
        ds.attrs.update(
            {
                "status": self.status,
                "message": self.message,
                "steps": "\n".join(st.text for st in self.protocol.steps),
                "events": "\n".join(self.events),
                "notes": "\n".join(self.notes),
                "time_scale_s": s.time_scale,
            }
        )
        for k, v in s.summary().items():
            if not isinstance(v, dict):
                ds.attrs[f"system_{k}"] = "None" if v is None else v
        # the contact model the runs used (``Protocol.run(film=..., adhesion=...)`` may override
        # the system's): eps in units of V/L^2 and W
        film, adhesion = self.contact_used
        ds.attrs.update(
            {
                "dynamics_film": film,
                "dynamics_adhesion": adhesion,
                "dynamics_bending": self.physics_used.bending,
                "dynamics_edge": self.physics_used.edge,
            }
        )
        return ds

    @property
    def physics_used(self):
        """The :class:`~elastocap.physics.Physics` of the runs (the system's if none ran)."""
        for seg in self.segments:
            if "film" in getattr(seg, "params", {}):
                return seg.physics
        return self.system.physics

    @property
    def contact_used(self) -> tuple[float, float]:
        """``(eps, W)`` of the runs (their ``film``/``adhesion``; the system's if none ran)."""
        for seg in self.segments:
            params = getattr(seg, "params", {})
            if "film" in params:
                return float(params["film"]), float(params.get("adhesion", 0.0))
        return float(self.system.film), float(self.system.adhesion)

    def to_netcdf(self, path) -> None:
        """Write :meth:`to_dataset` to a NetCDF file, atomically (temporary file, fsync, rename;
        :func:`elastocap.safe_write.write_bytes`).

        The file is serialised in memory first, so that the NetCDF library never writes to a file
        system that may fail under it: a full disk is a :class:`~elastocap.safe_write.NoSpaceError`
        (an ``OSError``) naming ``path``, with nothing written there.
        """
        from elastocap.safe_write import write_bytes

        write_bytes(path, bytes(self.to_dataset().to_netcdf()))

    def to_dataframe(self):
        """The time series of :meth:`to_dataset` as a :class:`pandas.DataFrame` (SI columns)."""
        return self.to_dataset().to_dataframe()
