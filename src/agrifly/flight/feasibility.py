"""Hard checks of a finished path: is it safe and flyable by the aircraft?"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from ..errors import AgriflyInputError, require_finite, require_type
from ..terrain.base import Terrain, height_clamped, require_terrain
from .aircraft import FixedWing, degrees_text, over_ground_text
from .geometry import Segments, distinct, sortie_cuts
from .hazards import Hazards, problems, where_text

_TOL = 1e-9


def _shown(value: float, limit: float) -> str:
    """``value`` to 0.1, or to as many more decimals (up to 6) as show it beyond ``limit``: "dive 15.0053
    deg > 15 deg", not "15.0 deg > 15 deg"."""
    for decimals in range(1, 7):
        if round(value, decimals) != round(limit, decimals):
            return f"{value:.{decimals}f}"
    return f"{value:.6f}"


@dataclass(frozen=True)
class FeasibilityReport:
    """Safety and flyability of one sampled path.

    ``feasible`` is True when the path stays inside the map, never comes closer to
    the terrain than ``min_clearance_limit_m`` nor rises above the ceiling
    ``max_agl_limit_m``, needs no turn tighter than ``r_min_m``
    and never climbs or dives more steeply than the limits.  The spraying band
    figures are quality figures and do not affect ``feasible``.

    Attributes (lengths in m, angles in degrees, times in s)
    ----------
    min_turn_radius_m : float or None
        Radius of the tightest turn the path needs (fillet model of
        :func:`agrifly.flight.geometry.turn_radii`); None for a straight path.
    where : dict
        For each failed check (``inside_map``, ``clearance``, ``ceiling``, ``turn``,
        ``climb``, ``dive``): where along the path it fails worst,
        ``{"sample", "along_m", "x", "y"}`` (``along_m`` horizontal distance from the start).
    """

    feasible: bool
    inside_map: bool
    clearance_ok: bool
    ceiling_ok: bool
    turn_ok: bool
    climb_ok: bool
    dive_ok: bool
    min_clearance_m: float
    min_clearance_limit_m: float
    max_agl_m: float
    max_agl_limit_m: float
    min_turn_radius_m: float | None
    r_min_m: float
    max_climb_deg: float
    max_climb_limit_deg: float
    max_dive_deg: float
    max_dive_limit_deg: float
    length_m: float
    flight_time_s: float
    distance_outside_spray_band_m: float
    time_outside_spray_band_s: float
    fraction_outside_spray_band: float
    spray_band_m: tuple[float, float]
    where: dict = field(default_factory=dict)
    hazards_ok: bool = True
    hazards: list = field(default_factory=list)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["spray_band_m"] = list(self.spray_band_m)
        return d

    def _at(self, check: str, geo=None) -> str:
        w = self.where.get(check)
        if not w:
            return ""
        return f" at {w['along_m']:.0f} m along the path {where_text(w['x'], w['y'], geo)}"

    def problems(self, geo=None) -> list[str]:
        """Human-readable reasons the path is infeasible (empty when feasible); with the terrain's
        georeference ``geo`` each place is given in latitude and longitude too."""
        out = []
        if not self.inside_map:
            out.append("leaves the map" + self._at("inside_map", geo))
        if not self.clearance_ok:
            out.append(f"clearance {_shown(self.min_clearance_m, self.min_clearance_limit_m)} m < {self.min_clearance_limit_m:g} m"
                       + self._at("clearance", geo))
        if not self.ceiling_ok:
            out.append(f"height above ground {_shown(self.max_agl_m, self.max_agl_limit_m)} m > ceiling {self.max_agl_limit_m:g} m"
                       + self._at("ceiling", geo))
        if not self.turn_ok:
            out.append(f"turn radius {_shown(self.min_turn_radius_m, self.r_min_m)} m < R_min {self.r_min_m:.1f} m" + self._at("turn", geo))
        if not self.climb_ok:
            out.append(f"climb {_shown(self.max_climb_deg, self.max_climb_limit_deg)} deg > {degrees_text(self.max_climb_limit_deg)} deg"
                       + self._at("climb", geo))
        if not self.dive_ok:
            out.append(f"dive {_shown(self.max_dive_deg, self.max_dive_limit_deg)} deg > {degrees_text(self.max_dive_limit_deg)} deg"
                       + self._at("dive", geo))
        if not self.hazards_ok:
            out.extend(problems(self.hazards, geo))
        return out


def why_not(report: "FeasibilityReport", aircraft: FixedWing, up_start: float, up_end: float, *, start: str,
            end: str, route: str, geo=None) -> str:
    """One line saying why a path is not flyable: its failing checks, led by the end point the
    climb or dive limit cannot leave or reach when that is what fails (``up_start``/``up_end``:
    how much higher it would have to be, m).  When the path also breaks the ceiling, the ceiling
    leads: raising an end point would not help it.  ``start``/``end`` name the end points
    ("the start", "home"), ``route`` the route ("the best route found")."""
    text = "; ".join(report.problems(geo))
    for up, limit, deg, point, verb in ((up_start, "climb", aircraft.max_climb_deg, start, "leaves"),
                                        (up_end, "dive", aircraft.max_dive_deg, end, "reaches")):
        if up > 0.01:
            why = (f"no profile within the {degrees_text(deg)} deg {limit} limit{over_ground_text(aircraft.tailwind_mps)} "
                   f"{verb} {point} over {route}: {point} would have to be {up:.1f} m higher")
            return f"{text}; and {why}" if not report.ceiling_ok else f"{why} ({text})"
    return text


def check_path(path, terrain: Terrain, aircraft: FixedWing, hazards=None) -> FeasibilityReport:
    """Feasibility report of one sampled path.

    Parameters
    ----------
    path : array_like, shape (M, 3)
        Samples ``(x, y, z)`` in metres, z above the terrain datum.
    terrain : Terrain
    aircraft : FixedWing
    hazards : agrifly.flight.hazards.Hazards, optional
        No-fly zones, wires, masts and coarse cells' maxima to keep clear of; each is
        reported in ``hazards`` (which, how close) and any failure makes the path infeasible.
    """
    require_terrain(terrain)
    require_type("aircraft", aircraft, FixedWing)
    path = require_finite("the path", path)  # NaN had given a report of NaN climbs and lengths
    if path.ndim != 2 or path.shape[1] != 3 or path.shape[0] < 2:
        raise AgriflyInputError(f"a path is an (M >= 2, 3) array of x, y, z (m), got shape {path.shape}")
    kept = distinct(path)
    if len(kept) < 2:  # one point repeated had been reported feasible, 0 m long
        raise AgriflyInputError("a path needs at least two distinct samples")
    x, y, z = path.T
    inside = bool(np.all(terrain.bounds.contains(x, y)))
    agl = z - height_clamped(terrain, x, y)
    segs = Segments.of(path)
    # the turns between distinct samples: a sample repeated at a hairpin's apex makes each of its two vertices
    # look straight (a zero-length segment), and so would hide the hairpin
    radii = Segments.of(path[kept]).turn_radii()
    min_radius = float(np.min(radii)) if radii.size else math.inf
    gamma = segs.climb_angles()
    max_climb = float(np.degrees(max(np.max(gamma), 0.0)))
    max_dive = float(np.degrees(max(-np.min(gamma), 0.0)))
    seg = segs.length
    # a segment is outside the band where its mean height above ground is
    agl_mid = 0.5 * (agl[1:] + agl[:-1])
    outside = (agl_mid < aircraft.spray_agl_min_m) | (agl_mid > aircraft.spray_agl_max_m)
    length = float(np.sum(seg))
    dist_out = float(np.sum(seg[outside]))
    clearance_ok = bool(np.min(agl) >= aircraft.min_clearance_m - _TOL)
    ceiling_ok = bool(np.max(agl) <= aircraft.max_agl_m + _TOL)
    turn_ok = bool(min_radius >= aircraft.r_min_m - _TOL)
    climb_ok = bool(max_climb <= aircraft.max_climb_deg + _TOL)
    dive_ok = bool(max_dive <= aircraft.max_dive_deg + _TOL)
    along = np.concatenate([[0.0], np.cumsum(segs.horizontal)])
    worst = {  # sample index of the worst place of each failed check
        "inside_map": (not inside, lambda: int(np.argmax(terrain.bounds.distance_outside(x, y)))),
        "clearance": (not clearance_ok, lambda: int(np.argmin(agl))),
        "ceiling": (not ceiling_ok, lambda: int(np.argmax(agl))),
        "turn": (not turn_ok, lambda: int(kept[np.argmin(radii) + 1])),  # vertex i joins segments i, i+1
        "climb": (not climb_ok, lambda: int(np.argmax(gamma))),  # a segment: its first sample
        "dive": (not dive_ok, lambda: int(np.argmin(gamma))),
    }
    where = {}
    for check, (failed, index) in worst.items():
        if failed:
            i = index()
            where[check] = {"sample": i, "along_m": float(along[i]), "x": float(x[i]), "y": float(y[i])}
    hazard_report = [] if hazards is None or hazards.empty else hazards.report(path, aircraft.min_clearance_m)
    hazards_ok = all(e["ok"] for e in hazard_report)
    return FeasibilityReport(
        feasible=inside and clearance_ok and ceiling_ok and turn_ok and climb_ok and dive_ok and hazards_ok,
        inside_map=inside,
        clearance_ok=clearance_ok,
        ceiling_ok=ceiling_ok,
        turn_ok=turn_ok,
        climb_ok=climb_ok,
        dive_ok=dive_ok,
        min_clearance_m=float(np.min(agl)),
        min_clearance_limit_m=aircraft.min_clearance_m,
        max_agl_m=float(np.max(agl)),
        max_agl_limit_m=aircraft.max_agl_m,
        min_turn_radius_m=None if math.isinf(min_radius) else min_radius,
        r_min_m=aircraft.r_min_m,
        max_climb_deg=max_climb,
        max_climb_limit_deg=aircraft.max_climb_deg,
        max_dive_deg=max_dive,
        max_dive_limit_deg=aircraft.max_dive_deg,
        length_m=length,
        flight_time_s=length / aircraft.airspeed_mps,
        distance_outside_spray_band_m=dist_out,
        time_outside_spray_band_s=dist_out / aircraft.airspeed_mps,
        fraction_outside_spray_band=dist_out / length if length > 0 else 0.0,
        spray_band_m=(aircraft.spray_agl_min_m, aircraft.spray_agl_max_m),
        where=where,
        hazards_ok=hazards_ok,
        hazards=hazard_report,
    )


def combine_reports(reports: list[FeasibilityReport], offsets: list[float]) -> FeasibilityReport:
    """One report over several sorties: worst figures, sums of lengths and times."""
    if len(reports) == 1:
        return reports[0]
    base = reports[0]
    worst = {}
    for r, off in zip(reports, offsets):
        for k, w in r.where.items():
            if k not in worst:
                worst[k] = {**w, "along_m": w["along_m"] + off}
    radii = [r.min_turn_radius_m for r in reports if r.min_turn_radius_m is not None]
    length = sum(r.length_m for r in reports)
    dist = sum(r.distance_outside_spray_band_m for r in reports)
    return replace(
        base, feasible=all(r.feasible for r in reports), inside_map=all(r.inside_map for r in reports),
        clearance_ok=all(r.clearance_ok for r in reports), ceiling_ok=all(r.ceiling_ok for r in reports),
        turn_ok=all(r.turn_ok for r in reports), climb_ok=all(r.climb_ok for r in reports),
        dive_ok=all(r.dive_ok for r in reports), min_clearance_m=min(r.min_clearance_m for r in reports),
        max_agl_m=max(r.max_agl_m for r in reports), min_turn_radius_m=min(radii) if radii else None,
        max_climb_deg=max(r.max_climb_deg for r in reports), max_dive_deg=max(r.max_dive_deg for r in reports),
        length_m=length, flight_time_s=sum(r.flight_time_s for r in reports),
        distance_outside_spray_band_m=dist, time_outside_spray_band_s=sum(r.time_outside_spray_band_s for r in reports),
        fraction_outside_spray_band=dist / length if length > 0 else 0.0, where=worst,
        hazards_ok=all(r.hazards_ok for r in reports), hazards=Hazards.worst([r.hazards for r in reports]))


def check_sorties(path, sortie, terrain: Terrain, aircraft: FixedWing, hazards=None) -> FeasibilityReport:
    """:func:`check_path` of each sortie of a path (``sortie``: a per-sample column, a run of equal numbers one
    sortie; None: one), combined by :func:`combine_reports`: a sortie ends at home and the next leaves it, so the
    reversal between them is no turn."""
    path = np.asarray(path, dtype=float)
    parts = np.split(path, sortie_cuts(sortie))
    offsets = np.concatenate([[0.0], np.cumsum([float(Segments.of(p).horizontal.sum()) for p in parts[:-1]])])
    return combine_reports([check_path(p, terrain, aircraft, hazards) for p in parts], list(offsets))
