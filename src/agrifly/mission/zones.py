"""The field cut at the no-fly zones, before any lane is laid (Fields2Cover's headland stage)."""

from __future__ import annotations

from ..errors import AgriflyInputError
from ..spray.target import Field


def cut_at_zones(field_: Field, hazards, radius_m: float, lead_m: float) -> tuple[Field, float]:
    """The field cut at the no-fly zones, and the area cut away (m^2).

    Zones are grown by the obstacle margin, the lanes' lead and two turn radii (``radius_m``): a lane
    ending at the cut then has room for its lead and a turn outside the margin (a U-turn
    reaches one radius past the lane's end, a bulb turn between lanes closer than two radii
    nearly two).  With ``radius_m`` and ``lead_m`` 0, the field but for the zones and their margin: what
    may be sprayed at all (the area cut away: ``excluded_by_zones_m2``; the band between the two has no
    lanes and counts as not covered: ``no_lanes_near_zones_m2``).
    """
    import shapely  # lazy: shapely, loaded by the field and zone geometry only
    from shapely.geometry import MultiPolygon, Polygon  # lazy: shapely

    if not hazards.zones:
        return field_, 0.0
    grow = hazards.margin_m + lead_m + 2.0 * radius_m
    keep_out = shapely.union_all([z.geometry.buffer(grow) for z in hazards.zones])
    left = field_.geometry.difference(keep_out)
    if isinstance(left, Polygon):
        left = MultiPolygon([left]) if not left.is_empty else MultiPolygon()
    elif not isinstance(left, MultiPolygon):
        left = MultiPolygon([g for g in getattr(left, "geoms", []) if isinstance(g, Polygon)])
    if left.is_empty or left.area < 1.0:
        room = f" and the {grow - hazards.margin_m:.0f} m the lanes' ends and turns need round them" if grow > hazards.margin_m else ""
        raise AgriflyInputError(f"the no-fly zones (with their {hazards.margin_m:g} m margin{room}) cover the whole field")
    return Field(left, field_.source), field_.area_m2 - float(left.area)
