"""The text report says the margin the plan keeps."""

from agrifly.io.report import margin_line


def test_the_margin_line_counts_the_tracking_allowance_the_plan_keeps():
    m = {"min_clearance_m": 5.0, "dem_accuracy_m": 3.0, "dem_accuracy_source": "given", "canopy_m": 0.0,
         "tracking_m": 9.5, "floor_m": 8.0, "total_m": 17.5}
    assert margin_line({"margin": m}).startswith(
        "safety margin 17.5 m = 5 m clearance + 3 m DEM accuracy (given) + 0 m canopy + 9.5 m for the autopilot's tracking")
    without = {k: v for k, v in m.items() if k not in ("tracking_m", "floor_m")}  # a plan without --aircraft
    assert margin_line({"margin": without}).startswith("safety margin 8 m = 5 m clearance")


def test_the_route_line_says_which_heading_was_asked():
    from agrifly.io.report import route_line

    base = {"found": True, "length_m": 7020.0, "turning_deg": 1314.0, "net_turns": 0.15, "curve_radius_m": 165.6,
            "seconds": 0.2}
    assert route_line(base) == ("flown along a searched route: 7.02 km, 1314 deg of turns (+0.15 turns net) on a "
                                "166 m radius, found in 0.20 s")
    assert route_line({**base, "end_heading_deg": 165.0}).endswith("found in 0.20 s, arriving on 165 deg as asked")
    assert route_line({**base, "start_heading_deg": 340.0}).endswith("found in 0.20 s, leaving on 340 deg as asked")
    assert route_line({"found": False, "why": "the search gave up"}) == "a route was searched, none found: the search gave up"
    assert route_line(None) == ""
