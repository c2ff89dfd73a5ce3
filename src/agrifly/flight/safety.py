"""The one owner of a mission's safety: the margin's parts, the hazards, and the end-point checks.

A :class:`Safety` holds what the safety margin adds to the aircraft's own clearance (the
DEM's vertical accuracy and the canopy, :mod:`agrifly.flight.margin`) and what the path must
keep clear of (:mod:`agrifly.flight.hazards`).  :meth:`Safety.for_site` derives it from the
terrain the way every command does (the file's stated accuracy or one for its cell size,
the cell maxima of a coarse DEM), and :meth:`Safety.check_endpoint` is the single place an
end point is judged before anything is planned.  The total clearance is not stored: it is
``aircraft.min_clearance_m + dem_accuracy_m + canopy_m`` (:meth:`Safety.margin`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import AgriflyInputError, as_floats, require_finite, require_type
from ..terrain.base import height_clamped, require_above_ground
from .aircraft import FixedWing
from .hazards import Hazards
from .margin import Margin, cell_maximum_surface, default_accuracy, is_coarse


@dataclass(frozen=True)
class Safety:
    """What the path keeps between itself and the world, beyond the aircraft's own clearance.

    Parameters
    ----------
    dem_accuracy_m : float
        Vertical error of the DEM at 90 % (m), added to the clearance.
    accuracy_source : str
        Where that figure comes from (reported).
    canopy_m : float
        Height of the crop or trees on the ground (m), added to the clearance.
    hazards : Hazards
        No-fly zones, wires, masts and the coarse cells' maxima, with the obstacle margin.
    """

    dem_accuracy_m: float = 0.0
    accuracy_source: str = "exact (analytic terrain)"
    canopy_m: float = 0.0
    hazards: Hazards = field(default_factory=Hazards)

    def __post_init__(self):
        for name in ("dem_accuracy_m", "canopy_m"):
            v = float(require_finite(name, getattr(self, name)))
            if v < 0:
                raise AgriflyInputError(f"{name.replace('_m', '').replace('_', ' ')} must be >= 0 m, got {v:g}")
        as_floats(self, "dem_accuracy_m", "canopy_m")
        require_type("hazards", self.hazards, Hazards)

    @staticmethod
    def obstacle_margin(aircraft: FixedWing, obstacle_margin_m: float | None = None) -> float:
        """The distance (m) kept outside no-fly zones and above wires and masts: ``obstacle_margin_m``
        when given, else the aircraft's own clearance."""
        return aircraft.min_clearance_m if obstacle_margin_m is None else obstacle_margin_m

    @classmethod
    def for_site(cls, terrain, aircraft: FixedWing, tags: dict | None = None, *, dem_accuracy_m: float | None = None,
                 canopy_m: float = 0.0, hazards: Hazards | None = None,
                 obstacle_margin_m: float | None = None, band_warning: bool = True) -> "Safety":
        """The safety of a mission over ``terrain`` (a DEM's ``tags`` may state its accuracy).

        The DEM accuracy is ``dem_accuracy_m`` when given, else what the file says, else a
        figure for its cell size (:func:`~agrifly.flight.margin.default_accuracy`); a coarse DEM's
        cell maxima are cleared too, within the aircraft's cross-track allowance of the track; the obstacle margin defaults to the aircraft's clearance.
        Refuses a margin that reaches the ceiling; warns when the spraying band lies below it
        (unless ``band_warning`` is False: a flight that only checks the margin).
        """
        if dem_accuracy_m is not None:
            accuracy, source = float(dem_accuracy_m), "given"
        else:
            accuracy, source = default_accuracy(terrain, tags)
        margin_m = cls.obstacle_margin(aircraft, obstacle_margin_m)
        if hazards is None:
            hazards = Hazards(margin_m=margin_m)
        high = cell_maximum_surface(terrain, aircraft.cross_track_m) if is_coarse(terrain, aircraft.swath_m) else None
        safety = cls(accuracy, source, canopy_m, replace(hazards, high_ground=high))
        margin = safety.margin(aircraft)
        if not margin.total_m < aircraft.max_agl_m:
            raise AgriflyInputError(f"the safety margin {margin.total_m:g} m ({margin.describe(source=False)}) reaches "
                                    f"the ceiling of {aircraft.max_agl_m:g} m above ground")
        warning = margin.band_warning(aircraft.spray_agl_min_m, aircraft.spray_agl_max_m) if band_warning else ""
        if warning:
            warnings.warn(warning, stacklevel=2)
        return safety

    def over(self, terrain) -> "Safety":
        """The same safety over another read of the same DEM (a wider one): the coarse cells' maxima
        of that read, everything else as it is (accuracy, canopy, zones, wires and masts)."""
        old = self.hazards.high_ground
        high = None if old is None else cell_maximum_surface(terrain, old.reach_m)
        return replace(self, hazards=replace(self.hazards, high_ground=high))

    def margin(self, aircraft: FixedWing) -> Margin:
        """The whole margin above the ground, in its parts, for ``aircraft``'s own clearance."""
        return Margin(aircraft.min_clearance_m, self.dem_accuracy_m, self.accuracy_source, self.canopy_m,
                      aircraft.tracking_m)

    def check_endpoint(self, label: str, point, terrain, aircraft: FixedWing) -> None:
        """Refuse an end point (start, end, home) the aircraft cannot begin or end at, one line each:
        not three finite numbers, off the terrain, under it, lower above it than the margin, lower
        above its coarse DEM cell's highest node than the margin, or inside a no-fly zone.

        ``aircraft`` is the aircraft as given (its own clearance, without the margin).
        """
        p = np.asarray(point, dtype=float).reshape(-1)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise AgriflyInputError(f"the {label} must be three finite numbers x, y, z")
        b = terrain.bounds
        if not bool(b.contains(p[0], p[1])):
            raise AgriflyInputError(f"the {label} ({p[0]:g}, {p[1]:g}) is outside the map "
                                    f"(x in [{b.xmin:g}, {b.xmax:g}], y in [{b.ymin:g}, {b.ymax:g}])")
        ground = float(terrain.height(p[0], p[1]))
        agl = p[2] - ground
        margin = self.margin(aircraft)
        require_above_ground(label, p, ground)
        if agl < margin.total_m:
            if margin.total_m > margin.min_clearance_m:  # more than the aircraft's own clearance
                raise AgriflyInputError(
                    f"the {label} is {agl:.1f} m above the ground, below the safety margin {margin.total_m:g} m "
                    f"({margin.describe()}); raise it" + (", or state the DEM's accuracy if it is better"
                                                          if self.dem_accuracy_m > 0 else ""))
            raise AgriflyInputError(f"the {label} ({p[0]:g}, {p[1]:g}, {p[2]:g}) is only {agl:.2f} m above the "
                                    f"terrain; the aircraft needs at least {margin.total_m:g} m (min clearance)")
        hz = self.hazards
        if hz.high_ground is not None:
            top = float(height_clamped(hz.high_ground, np.array([p[0]]), np.array([p[1]]))[0])
            short = margin.total_m - (p[2] - top)
            if short > 1e-9:
                raise AgriflyInputError(
                    f"the {label} is {p[2] - top:.1f} m above the highest node of its DEM cell "
                    f"(cells of {max(hz.high_ground.cells):.0f} m are coarse), below the safety margin "
                    f"{margin.total_m:g} m: raise it by {short:.1f} m")
        if hz.zones:
            from shapely.geometry import (
                Point,  # lazy: shapely, loaded when a mission has no-fly zones
            )

            for zone in hz.zones:
                if zone.geometry.covers(Point(float(p[0]), float(p[1]))):
                    raise AgriflyInputError(f"the {label} ({p[0]:g}, {p[1]:g}) lies inside the no-fly zone "
                                            f"{zone.name!r}")

    def to_dict(self, aircraft: FixedWing) -> dict:
        """The ``safety`` object of ``summary.json``: the margin's parts and the obstacles."""
        return {"margin": self.margin(aircraft).to_dict(), "obstacles": self.hazards.to_dict()}
