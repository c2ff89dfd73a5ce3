"""Fixed-wing aircraft parameters and the limits derived from them."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from ..errors import MAX_ALTITUDE_M, AgriflyInputError, as_floats, require_finite, require_positive

#: Standard gravity (m/s^2).
G = 9.80665


def over_ground_rad(gamma: float, airspeed_mps: float, tailwind: float) -> float:
    """The slope over the ground (rad) of a climb or glide flown at ``gamma`` to the air at ``airspeed_mps``
    with ``tailwind`` (m/s) from behind: ``atan(V sin(gamma) / (V cos(gamma) + w))``.

    ArduPlane's TECS climbs and sinks relative to the air, within ``TECS_CLMB_MAX`` and ``TECS_SINK_MAX``
    (``mission.param``: the climb and dive limits at the planned airspeed; ``AP_TECS::_update_height_demand``
    moves its height demand no faster), while a tailwind carries the aircraft faster over the ground: a
    line drawn at ``gamma`` over the ground asks for more climb or sink than the limits give, and is flown
    late (JSBSim: a J-3 Cub landing at 4 deg from 60 m with 4 m/s from behind touched down 245 m past the
    land point, beyond its 216 m strip, ``docs/landing-float.md``; an aerosonde climbing 1.5 km at 5.5 deg
    with 6 m/s from behind fell 14 m under it, ``docs/from-plan-to-aircraft.md``).  A headwind, which
    steepens the line, is not counted on.
    """
    w = max(0.0, tailwind)
    return math.atan2(airspeed_mps * math.sin(gamma), airspeed_mps * math.cos(gamma) + w)


def segment_times_s(path, airspeed_mps: float, wind_velocity=None) -> np.ndarray:
    """Time (s) to fly each segment of ``path`` ``(N, 3)`` (m) at ``airspeed_mps`` to the air in a uniform wind
    ``wind_velocity`` ``(2,)`` (m/s, east and north; None: still air): ``(N - 1,)``.

    The wind triangle along the track: a segment of horizontal length ``h`` and length ``l`` is flown at the
    horizontal airspeed ``Vh = V h / l`` its slope leaves, its ground speed ``g = w.u + sqrt(Vh^2 - (w x u)^2)``
    (``u`` its unit direction), so its time is ``h / g``; in still air ``l / V``.  Infinite where the wind
    across the track outruns ``Vh`` or the ground speed is not positive (no such flight exists).
    """
    d = np.diff(np.asarray(path, dtype=float), axis=0)
    length = np.linalg.norm(d, axis=1)
    if wind_velocity is None or not np.any(wind_velocity):
        return length / airspeed_mps
    h = np.hypot(d[:, 0], d[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        u = d[:, :2] / h[:, None]
        vh = airspeed_mps * h / length
        w = np.asarray(wind_velocity, dtype=float)
        along, across = u @ w, u[:, 0] * w[1] - u[:, 1] * w[0]
        g = along + np.sqrt(vh * vh - across * across)
        t = np.where(g > 0, h / g, np.inf)
    return np.where(h > 1e-12, t, length / airspeed_mps)  # a vertical segment (or none) at the airspeed


#: The widest swath (m) accepted: far wider than any aerial sprayer's (agricultural aircraft spray 15-40 m);
#: the deposit of one a kilometre wide over 1 m cells outgrows memory (``--swath 1e12`` had crashed).
MAX_SWATH_M = 500.0


#: The fastest airspeed (m/s) and the widest least turn radius (m) accepted: beyond any spraying aircraft's (an
#: agricultural aeroplane sprays at 50-70 m/s); ``--airspeed 1e5`` had asked for 20 GB before it was killed.
MAX_AIRSPEED_MPS, MAX_TURN_RADIUS_M = 150.0, 5000.0


def require_swath(name: str, value: float) -> float:
    """``value`` (m), refused unless a finite number in (0, :data:`MAX_SWATH_M`]."""
    require_positive(name, value)
    if value > MAX_SWATH_M:
        raise AgriflyInputError(f"{name} must be at most {MAX_SWATH_M:g} m (no sprayer is wider), got {value:g}")
    return float(value)


def degrees_text(x: float) -> str:
    """A limit in degrees as given (``4.5``, ``12.345``), or to 0.01 deg where it was derived (``4.88``)."""
    return f"{x:g}" if abs(x - round(x, 4)) < 1e-9 else f"{x:.2f}"


def over_ground_text(tailwind_mps: float) -> str:
    """`` over the ground (the 3 m/s wind taken from behind)`` for limits :meth:`FixedWing.in_tailwind` made,
    "" in still air."""
    return f" over the ground (the {tailwind_mps:g} m/s wind taken from behind)" if tailwind_mps else ""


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
    tailwind_mps : float
        The wind (m/s) its climb and dive limits and its least turn radius are over the ground for, from
        behind on every heading (:meth:`in_tailwind`); 0: in still air, the limits as flown to the air.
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
    ``R_min = V^2 / (g tan(bank_max))``; with the defaults 32.77 m.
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
    tailwind_mps: float = 0.0

    def __post_init__(self):
        if require_positive("airspeed_mps", self.airspeed_mps) > MAX_AIRSPEED_MPS:
            raise AgriflyInputError(f"airspeed_mps must be at most {MAX_AIRSPEED_MPS:g} m/s (no sprayer flies faster), "
                                    f"got {self.airspeed_mps:g}")
        require_swath("swath_m", self.swath_m)
        for name in ("max_bank_deg", "max_climb_deg", "max_dive_deg"):
            value = float(require_finite(name, getattr(self, name)))
            if not 0.0 < value < 90.0:
                raise AgriflyInputError(f"{name} must lie in (0, 90) degrees, got {value:g}")
        for name in ("min_clearance_m", "spray_agl_min_m", "spray_agl_max_m", "tracking_m", "cross_track_m",
                     "tailwind_mps"):
            value = float(require_finite(name, getattr(self, name)))
            if value < 0:
                raise AgriflyInputError(f"{name} must be >= 0, got {value:g}")
            if name.endswith("_m") and value > MAX_ALTITUDE_M:  # a height or distance no aircraft flies: a mistake
                raise AgriflyInputError(f"{name} must be at most {MAX_ALTITUDE_M:g} m, got {value:g}")
        if self.strip_fall_pct is not None and not float(require_finite("strip_fall_pct", self.strip_fall_pct)) >= 0:
            raise AgriflyInputError(f"strip_fall_pct must be >= 0, got {self.strip_fall_pct:g}")
        if float(require_finite("max_agl_m", self.max_agl_m)) > MAX_ALTITUDE_M:
            raise AgriflyInputError(f"max_agl_m must be at most {MAX_ALTITUDE_M:g} m, got {self.max_agl_m:g}")
        if not self.max_agl_m > self.min_clearance_m:
            raise AgriflyInputError(
                f"max_agl_m ({self.max_agl_m:g}) must exceed min_clearance_m ({self.min_clearance_m:g})"
            )
        if not self.spray_agl_max_m > self.spray_agl_min_m:
            raise AgriflyInputError(
                f"spray_agl_max_m ({self.spray_agl_max_m:g}) must exceed "
                f"spray_agl_min_m ({self.spray_agl_min_m:g})"
            )
        as_floats(self, *(f.name for f in fields(self)))
        if self.r_min_m > MAX_TURN_RADIUS_M:  # a bank of a hundredth of a degree: no mission can turn
            raise AgriflyInputError(f"the least turn radius {self.r_min_m:.3g} m (airspeed {self.airspeed_mps:g} m/s, "
                                    f"bank {self.max_bank_deg:g} deg) exceeds {MAX_TURN_RADIUS_M:g} m: raise the bank limit")

    def overridden(self, **given) -> "FixedWing":
        """This aircraft with the fields ``given`` that are not None in place of its own.  A measured
        :attr:`strip_fall_pct` holds at the airspeed it was measured at only: at another it becomes 0, no
        fall allowed (a faster approach floats farther; the flare's-sink rule that stood in until 2026-12-24
        is not a bound: the J-3 Cub floated past its strip over falls below it)."""
        out = replace(self, **{k: v for k, v in given.items() if v is not None})
        if out.airspeed_mps == self.airspeed_mps or self.strip_fall_pct is None:
            return out
        return replace(out, strip_fall_pct=0.0)

    def in_tailwind(self, wind_mps: float) -> "FixedWing":
        """This aircraft's limits over the ground with ``wind_mps`` from behind, for the paths it flies in a
        steady wind, the wind taken from behind on every heading (a path's headings are not known before it
        is searched; a turn meets them all).  In still air, itself.

        * The climb and dive limits: as shallow as its climb and sink rates at the cruise make them over the
          ground (:func:`over_ground_rad`).
        * The least turn radius (:attr:`r_min_m`): ``(V + w)^2 / (g tan(bank))``, the ground-track circle it
          flies at its bank downwind, where a circle over the ground needs the most bank (there the ground
          speed is ``V + w`` and the heading turns at ``(V + w) / R``)."""
        w = float(require_finite("wind_mps", wind_mps))
        if w < 0:
            raise AgriflyInputError(f"wind_mps must be >= 0, got {w:g}")
        if w == 0.0:
            return self
        if self.tailwind_mps:
            raise ValueError("the limits are over the ground for a tailwind already")
        v = self.airspeed_mps
        return replace(self, max_climb_deg=math.degrees(over_ground_rad(self.max_climb_rad, v, w)),
                       max_dive_deg=math.degrees(over_ground_rad(self.max_dive_rad, v, w)), tailwind_mps=w)

    def climb_dive_text(self) -> str:
        """``15/15 deg climb/dive limits``, and over the ground for which wind where :meth:`in_tailwind` made them."""
        return (f"{degrees_text(self.max_climb_deg)}/{degrees_text(self.max_dive_deg)} deg climb/dive limits"
                + over_ground_text(self.tailwind_mps))

    def in_spray_band(self, agl) -> np.ndarray:
        """Which heights above ground (m) lie in the spraying band (its edges included, to 1e-9 m):
        the one rule for where the sprayer may be open."""
        agl = np.asarray(agl, dtype=float)
        return (agl >= self.spray_agl_min_m - 1e-9) & (agl <= self.spray_agl_max_m + 1e-9)

    @property
    def r_min_m(self) -> float:
        """Minimum turning radius ``V^2 / (g tan(bank_max))`` in metres; over the ground in a tailwind
        (:meth:`in_tailwind`) ``(V + w)^2 / (g tan(bank_max))``."""
        return (self.airspeed_mps + self.tailwind_mps)**2 / (G * math.tan(math.radians(self.max_bank_deg)))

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
                **({} if self.strip_fall_pct is None else {"strip_fall_pct": self.strip_fall_pct}),
                **({"tailwind_mps": self.tailwind_mps} if self.tailwind_mps else {})}

    @classmethod
    def from_dict(cls, d: dict) -> "FixedWing":
        """The aircraft of a :meth:`to_dict` record (missing entries take the defaults)."""
        keys = ("airspeed_mps", "max_bank_deg", "max_climb_deg", "max_dive_deg", "min_clearance_m", "swath_m",
                "max_agl_m", "tracking_m", "cross_track_m", "strip_fall_pct", "tailwind_mps")
        given = {k: float(d[k]) for k in keys if d.get(k) is not None}
        if d.get("spray_agl_band_m"):
            given["spray_agl_min_m"], given["spray_agl_max_m"] = (float(v) for v in d["spray_agl_band_m"])
        return cls(**given)
