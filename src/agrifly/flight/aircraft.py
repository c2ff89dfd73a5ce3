"""Fixed-wing aircraft parameters and the limits derived from them."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import AgriflyInputError, require_finite, require_positive

#: Standard gravity (m/s^2).
G = 9.80665


@dataclass(frozen=True)
class FixedWing:
    """A small agricultural fixed-wing UAV.

    Parameters
    ----------
    airspeed_mps : float
        Cruise airspeed V (m/s). Default 15 m/s (54 km/h), a slow spraying cruise of
        a 2-4 m span agricultural fixed-wing.
    max_bank_deg : float
        Largest bank angle in a coordinated turn (degrees, 0 < bank < 90). Default 35.
    max_climb_deg : float
        Largest flight-path climb angle (degrees). Default 15.
    max_dive_deg : float
        Largest flight-path descent angle, as a positive number (degrees). Default 15.
    min_clearance_m : float
        Safety floor: the path must stay at least this high above the terrain (m).
        Default 5.
    spray_agl_min_m, spray_agl_max_m : float
        Height-above-ground band in which spraying is effective (m). Defaults 8 and 30.
        Leaving the band is a quality figure, not a safety one.
    swath_m : float
        Effective spray swath width across the flight direction (m). Default 20, the
        width the paper's coverage figures imply (docs/design.md, item 13).
    max_agl_m : float
        Ceiling: the highest the path may fly above the ground (m). Default 120 m
        (400 ft), the usual regulatory limit for small unmanned aircraft.
    tracking_m : float
        The height the autopilot may lose against the planned path, its flight technical
        error (m): paths keep it on top of the safety margin, and a simulated flight may use
        it (:class:`~agrifly.flight.margin.Margin`).  Default 0 (an aircraft without a flight
        model); the presets' is measured in JSBSim (:mod:`agrifly.flight.presets`).
    cross_track_m : float
        How far (m) the autopilot may fly beside the planned track, its lateral flight
        technical error: a coarse DEM's cell maxima are taken this far round every track
        (:class:`~agrifly.flight.margin.CellMaxima`'s reach), since beside a cell edge a few
        metres of it can put the aircraft over a cell whose highest node is tens of metres
        higher.  Default 0; the presets' is measured in JSBSim with ``tracking_m``.
    strip_fall_pct : float, optional
        The steepest fall of the ground beyond a landing's land point (percent, a line from it) over
        which the aircraft still touches down within the strip its landing check allows: ground
        falling away under the flare lengthens the float.  Default None: the flare's sink
        (ArduPlane's ``TECS_LAND_SINK``) over the approach speed
        (:func:`~agrifly.flightplan.ends.strip_fall_limit`); the presets' is measured in JSBSim
        (``benchmarks/landing_float.py``) at their cruise: another airspeed is not measured, and
        ``--airspeed`` (:meth:`overridden`) sets it to 0 (no fall beyond the land point allowed).

    Notes
    -----
    The minimum turning radius of a coordinated level turn is
    ``R_min = V^2 / (g tan(bank_max))``; with the defaults about 32.7 m.
    """

    airspeed_mps: float = 15.0
    max_bank_deg: float = 35.0
    max_climb_deg: float = 15.0
    max_dive_deg: float = 15.0
    min_clearance_m: float = 5.0
    spray_agl_min_m: float = 8.0
    spray_agl_max_m: float = 30.0
    swath_m: float = 20.0
    max_agl_m: float = 120.0
    tracking_m: float = 0.0
    cross_track_m: float = 0.0
    strip_fall_pct: float | None = None

    def __post_init__(self):
        require_positive("airspeed_mps", self.airspeed_mps)
        require_positive("swath_m", self.swath_m)
        for name in ("max_bank_deg", "max_climb_deg", "max_dive_deg"):
            value = float(require_finite(name, getattr(self, name)))
            if not 0.0 < value < 90.0:
                raise AgriflyInputError(f"{name} must lie in (0, 90) degrees, got {value:g}")
        for name in ("min_clearance_m", "spray_agl_min_m", "spray_agl_max_m", "tracking_m", "cross_track_m"):
            value = float(require_finite(name, getattr(self, name)))
            if value < 0:
                raise AgriflyInputError(f"{name} must be >= 0, got {value:g}")
        if self.strip_fall_pct is not None and not float(require_finite("strip_fall_pct", self.strip_fall_pct)) >= 0:
            raise AgriflyInputError(f"strip_fall_pct must be >= 0, got {self.strip_fall_pct:g}")
        if not float(require_finite("max_agl_m", self.max_agl_m)) > self.min_clearance_m:
            raise AgriflyInputError(
                f"max_agl_m ({self.max_agl_m:g}) must exceed min_clearance_m ({self.min_clearance_m:g})"
            )
        if not self.spray_agl_max_m > self.spray_agl_min_m:
            raise AgriflyInputError(
                f"spray_agl_max_m ({self.spray_agl_max_m:g}) must exceed "
                f"spray_agl_min_m ({self.spray_agl_min_m:g})"
            )

    def overridden(self, **given) -> "FixedWing":
        """This aircraft with the fields ``given`` that are not None in place of its own.  A measured
        :attr:`strip_fall_pct` holds at the airspeed it was measured at only: at another it becomes 0, no
        fall allowed (a faster approach floats farther; the flare's-sink rule that stood in until 2026-12-24
        is not a bound: the J-3 Cub floated past its strip over falls below it)."""
        out = replace(self, **{k: v for k, v in given.items() if v is not None})
        if out.airspeed_mps == self.airspeed_mps or self.strip_fall_pct is None:
            return out
        return replace(out, strip_fall_pct=0.0)

    def in_spray_band(self, agl) -> np.ndarray:
        """Which heights above ground (m) lie in the spraying band (its edges included, to 1e-9 m):
        the one rule for where the sprayer may be open."""
        agl = np.asarray(agl, dtype=float)
        return (agl >= self.spray_agl_min_m - 1e-9) & (agl <= self.spray_agl_max_m + 1e-9)

    @property
    def r_min_m(self) -> float:
        """Minimum turning radius ``V^2 / (g tan(bank_max))`` in metres."""
        return self.airspeed_mps**2 / (G * math.tan(math.radians(self.max_bank_deg)))

    @property
    def max_climb_rad(self) -> float:
        return math.radians(self.max_climb_deg)

    @property
    def max_dive_rad(self) -> float:
        return math.radians(self.max_dive_deg)

    def to_dict(self) -> dict:
        """The ``aircraft`` object of ``summary.json``."""
        return {"airspeed_mps": self.airspeed_mps, "max_bank_deg": self.max_bank_deg,
                "max_climb_deg": self.max_climb_deg, "max_dive_deg": self.max_dive_deg,
                "min_clearance_m": self.min_clearance_m,
                "spray_agl_band_m": [self.spray_agl_min_m, self.spray_agl_max_m], "swath_m": self.swath_m,
                "r_min_m": self.r_min_m, "max_agl_m": self.max_agl_m, "tracking_m": self.tracking_m,
                "cross_track_m": self.cross_track_m,
                **({} if self.strip_fall_pct is None else {"strip_fall_pct": self.strip_fall_pct})}

    @classmethod
    def from_dict(cls, d: dict) -> "FixedWing":
        """The aircraft of a :meth:`to_dict` record (missing entries take the defaults)."""
        keys = ("airspeed_mps", "max_bank_deg", "max_climb_deg", "max_dive_deg", "min_clearance_m", "swath_m",
                "max_agl_m", "tracking_m", "cross_track_m", "strip_fall_pct")
        given = {k: float(d[k]) for k in keys if d.get(k) is not None}
        if d.get("spray_agl_band_m"):
            given["spray_agl_min_m"], given["spray_agl_max_m"] = (float(v) for v in d["spray_agl_band_m"])
        return cls(**given)
