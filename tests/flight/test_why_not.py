"""The one line that says why a path is not flyable."""

from types import SimpleNamespace

from agrifly import FixedWing
from agrifly.flight.feasibility import why_not


def _report(problems, ceiling_ok):
    return SimpleNamespace(problems=lambda geo=None: list(problems), ceiling_ok=ceiling_ok)


def test_the_limit_an_end_point_cannot_meet_leads_unless_the_ceiling_breaks():
    ac = FixedWing()
    dive = _report(["dive 30.0 deg > 15 deg at 900 m along the path (x 1.0, y 2.0)"], ceiling_ok=True)
    assert why_not(dive, ac, 0.0, 47.4, start="the start", end="the end", route="the best route found") == (
        "no profile within the 15 deg dive limit reaches the end over the best route found: the end would have to be "
        "47.4 m higher (dive 30.0 deg > 15 deg at 900 m along the path (x 1.0, y 2.0))")
    # a far home: the route breaks the ceiling, and a 1.4 m higher end would not help: the ceiling leads
    far = _report(["height above ground 179.9 m > ceiling 120 m at 0 m along the path (x 0.0, y 0.0)"], ceiling_ok=False)
    line = why_not(far, ac, 0.0, 1.4, start="home", end="the end point", route="this route")
    assert line.startswith("height above ground 179.9 m > ceiling 120 m") and line.endswith(
        "; and no profile within the 15 deg dive limit reaches the end point over this route: the end point would "
        "have to be 1.4 m higher")
    assert why_not(dive, ac, 0.0, 0.0, start="home", end="the end", route="r") == dive.problems()[0]
