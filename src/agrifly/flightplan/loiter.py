"""The RTL's loiter circle, wherever it is flown (round home, round a rally point): its radius, the
altitudes that keep it between the margin and the ceiling, the ``RTL_ALTITUDE`` step, and the disc
ArduPlane may sweep capturing it from near its centre.  The one rule :mod:`.returns` and :mod:`.rally`
hold every loiter circle to."""

from __future__ import annotations

import math

import numpy as np

from ..flight.vertical import margin_floor
from ..terrain.base import height_beyond
from .ends import CHECK_STEP_M, RTL_LOITER_RADIUS_M


def rtl_radius(aircraft) -> float:
    """The RTL loiter circle's radius (m): ArduPlane's default 60 m, or a quarter more than the
    aircraft's least turn radius rounded up to 5 m, whichever is larger."""
    return max(RTL_LOITER_RADIUS_M, 5.0 * math.ceil(1.25 * aircraft.r_min_m / 5.0))


#: Where the return begins within this many loiter radii of the circle's centre, ArduPlane captures the circle
#: from near or inside it and may swing out to CAPTURE_SWEEP radii (a J-3 Cub flight from 210 m inside its 250 m
#: circle swung out to 351 m, 2026-12-24): the whole disc is checked then; round a rally point always (its place
#: is chosen where the circle fits: a Cub arriving from 515 m swung out to 1.24 radii over a slope there, and
#: flew into it, 2026-12-24).
CAPTURE_RADII = 2.0
CAPTURE_SWEEP = 1.5


def capture_discs(spec, centres, radius: float, step_m: float = CHECK_STEP_M):
    """The discs of :data:`CAPTURE_SWEEP` radii round ``centres`` ``(N, 2+)`` ArduPlane may sweep capturing
    their loiter circles, sampled on a grid of ``step_m``: the lowest altitude (m) that keeps the margin over
    each, the highest that keeps the ceiling, and whether each lies on the terrain read; each ``(N,)``."""
    centres = np.asarray(centres, float).reshape(-1, np.shape(centres)[-1])
    reach = CAPTURE_SWEEP * radius
    g = np.arange(-reach, reach + 1e-9, step_m)
    gx, gy = np.meshgrid(g, g)
    inside = np.hypot(gx, gy) <= reach
    x, y = centres[:, :1] + gx[inside][None, :], centres[:, 1:2] + gy[inside][None, :]
    ground, known = height_beyond(spec.site.terrain, x, y)
    need = margin_floor(x, y, ground, spec.clearance_m, spec.safety.hazards).max(axis=1)
    return need, ground.min(axis=1) + spec.flight_aircraft.max_agl_m, known.all(axis=1)


def capture_refused(disc, d: float, z_from: float, z_to: float) -> str | None:
    """Why a return begun ``d`` m from the centre of a loiter circle whose capture disc is ``disc`` (one
    :func:`capture_discs` row: need, top, known) fails: every altitude between ``z_from`` and ``z_to`` must keep
    the margin and the ceiling over it; None when it does."""
    need, top, known = (float(disc[0]), float(disc[1]), bool(disc[2]))
    if known and need <= min(z_from, z_to) + 1e-9 and max(z_from, z_to) <= top + 1e-9:
        return None
    return (f"it begins {d:.0f} m from the loiter circle's centre, and ArduPlane may swing out to "
            f"{CAPTURE_SWEEP:g} radii capturing it: between {min(z_from, z_to):.0f} and {max(z_from, z_to):.0f} m "
            f"that disc needs {need:.0f} to {top:.0f} m" + ("" if known else " and leaves the terrain read"))


def capture_disc(spec, centre, radius: float) -> tuple[float, float, bool]:
    """:func:`capture_discs` of the one disc round ``centre``, as numbers."""
    need, top, known = capture_discs(spec, centre, radius)
    return float(need[0]), float(top[0]), bool(known[0])


def loiter_circles(spec, centres, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """RTL loiter circles of ``radius`` round ``centres`` ``(N, 3)`` (``z`` the ground at each: home, or a
    rally point's place), each sampled every 2 deg: the lowest altitude (m) that keeps the margin on it,
    the highest that keeps it under the ceiling (over the lowest ground under it and over its centre),
    whether it lies on the terrain read and whether it reaches a no-fly zone's margin; each ``(N,)``.
    The one rule both the return home and the rally points' places are held to."""
    centres = np.asarray(centres, float).reshape(-1, 3)
    a = np.linspace(0.0, 2 * math.pi, 181)
    cx = centres[:, :1] + radius * np.cos(a)[None, :]
    cy = centres[:, 1:2] + radius * np.sin(a)[None, :]
    hz = spec.safety.hazards
    ground, known = height_beyond(spec.site.terrain, cx, cy)
    need = margin_floor(cx, cy, ground, spec.clearance_m, hz).max(axis=1)
    top = np.minimum(ground.min(axis=1), centres[:, 2]) + spec.flight_aircraft.max_agl_m
    zone = np.max(hz.zone_depth(cx, cy), axis=1) > 0 if hz.zones else np.zeros(len(centres), bool)
    return need, top, known.all(axis=1), zone


def home_circle(spec, home, radius: float) -> tuple[float, float, bool, bool]:
    """:func:`loiter_circles` of the one circle round ``home``, as numbers."""
    need, top, known, zone = loiter_circles(spec, home, radius)
    return float(need[0]), float(top[0]), bool(known[0]), bool(zone[0])


def circle_refused(spec, home, radius: float, need_m: float, top_m: float, in_zone: bool, ref_z: float,
                    at: str = "at home") -> str | None:
    """Why no ``RTL_ALTITUDE`` (a multiple of 5 m above ``ref_z``, home's ground) can circle ``home``
    (:func:`home_circle`) whatever the path: the circle reaches a no-fly zone's margin, or no such
    altitude lies between ``need_m`` and ``top_m``; or None when one can."""
    if in_zone:
        return f"the {radius:g} m loiter circle {at} reaches a no-fly zone's margin: no return to launch can circle there"
    step = rtl_step(need_m, ref_z, rally=at != "at home")
    if ref_z + step <= top_m + 1e-9:
        return None
    return (f"the {radius:g} m loiter circle {at} needs {above_home(step)} to keep the "
            f"margin, but the ceiling ({spec.flight_aircraft.max_agl_m:g} m above the ground under it and above "
            f"{'home' if at == 'at home' else 'its centre'}) leaves {top_m - ref_z:.0f} m: no return to launch can "
            "circle there")


def above_home(alt_m: float) -> str:
    """``"45 m above home"``, or for a rally point's negative altitude ``"195 m below home"``."""
    return f"{alt_m:g} m above home" if alt_m >= 0 else f"{-alt_m:g} m below home"


def rtl_step(need_m, ref_z: float, rally: bool = False):
    """The least ``RTL_ALTITUDE`` (m above home's ground ``ref_z``: a multiple of 5 m, at least 5 m) at or above
    the altitude ``need_m`` (a number, or an array of them); for a rally point (``rally``) any multiple of 5 m,
    below home too (``RallyLocation.alt`` is a signed int16, metres above home: a rally point in the valley below
    a mountainside home circles below it)."""
    step = 5.0 * np.ceil((np.asarray(need_m, float) - ref_z) / 5.0)
    step = step if rally else np.maximum(step, 5.0)
    return float(step) if step.ndim == 0 else step
