"""The text report says the margin the plan keeps."""

from agrifly.io.report import margin_line


def test_the_margin_line_counts_the_tracking_allowance_the_plan_keeps():
    m = {"min_clearance_m": 5.0, "dem_accuracy_m": 3.0, "dem_accuracy_source": "given", "canopy_m": 0.0,
         "tracking_m": 9.5, "floor_m": 8.0, "total_m": 17.5}
    assert margin_line({"margin": m}).startswith(
        "safety margin 17.5 m = 5 m clearance + 3 m DEM accuracy (given) + 0 m canopy + 9.5 m for the autopilot's tracking")
    without = {k: v for k, v in m.items() if k not in ("tracking_m", "floor_m")}  # a plan without --aircraft
    assert margin_line({"margin": without}).startswith("safety margin 8 m = 5 m clearance")
