"""Measure the aircraft presets' performance in JSBSim and the planning limits it gives.

    python benchmarks/aircraft_performance.py

Prints, per preset, the figures of :func:`agrifly.simulation.performance.measure` (trim,
full-throttle climb, idle sink, bank held, stall speed) and its cruise draw (fuel flow and the
endurance it gives, or the electric power) beside those the preset stores, and
the limits :func:`agrifly.simulation.presets.limits_from` derives.  When a model or JSBSim
changes, copy the new figures into ``agrifly/simulation/presets.py``.
"""

from __future__ import annotations

import json
import sys
import time

from agrifly.flight.presets import aircraft_names, get_aircraft, limits_from
from agrifly.simulation.performance import cruise_draw, measure


def main() -> int:
    for name in aircraft_names():
        p = get_aircraft(name)
        began = time.perf_counter()
        m = measure(p)
        print(f"{name} ({p.model}), measured in {time.perf_counter() - began:.1f} s:")
        print("  measured now:", json.dumps(m))
        supply = 44.4 if p.own_model else None  # the aerosonde motor file's 12-cell battery
        print("  cruise draw :", json.dumps(cruise_draw(p, supply_v=supply)), f"(stored tank {p.tank_l} L, "
              f"endurance {p.endurance_s} s)")
        print("  stored      :", json.dumps(p.measured))
        print("  limits      :", json.dumps(limits_from(m, p.roll_limit_deg)),
              f"(R_min {p.aircraft.r_min_m:.1f} m at the stored bank)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
