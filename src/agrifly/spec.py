"""The mission spec: everything a plan or a cover mission is made from, built once and checked there.

A :class:`MissionSpec` holds the site (terrain, georeference, source file), the aircraft as given, the safety
(margin parts and hazards), the weather, the end points, the search and evaluation settings and, for ``cover``,
the field and the spraying settings.  :func:`agrifly.plan` and :func:`agrifly.cover` take it and their results
hold it; the command line builds it from its arguments (``agrifly.cli.spec``), a library caller directly.  It is
validated when built (``__post_init__``): a spec that exists can be planned.  It sits above the models it is made
of (terrain, flight, spray, optimizers) and below the stages that use it (planning, mission, simulation).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from .errors import (AgriflyInputError, as_floats, require_bool, require_finite, require_int_at_least, require_on_earth,
                     require_positive, require_range, require_type)
from .flight.aircraft import FixedWing
from .flight.margin import Margin
from .flight.safety import Safety
from .flight.vertical import CLEARANCE_MARGIN_M
from .optimizers import Algorithm, get_algorithm
from .optimizers.base import require_pop
from .spray.drift import Weather
from .spray.evaluate import IrrigationSettings
from .spray.target import Field
from .terrain.presets import PRESET_END, PRESET_START
from .terrain.site import Site

#: The paper's final weights for F1..F4 (length, altitude, turning, pitch).
DEFAULT_WEIGHTS = (0.3, 0.3, 0.65, 1.0)
#: The formulations the planner offers: the derived, flyable path (default) and the paper's
#: spline through the nodes.
FORMULATIONS = ("terrain-following", "paper")
#: When a terrain-following path may circle to climb or descend (:mod:`agrifly.planning.helix`):
#: only when the search without circles finds no flyable path (default), never, or always.
HELICES = ("auto", "never", "always")
#: Defaults of the search (``agrifly plan``); ``benchmarks/flyable.py`` measures them.
DEFAULT_ALGORITHM = "dbo"
DEFAULT_POP = 100
DEFAULT_ITERS = 25
DEFAULT_RESTARTS = 4
DEFAULT_PATIENCE = 10
DEFAULT_POLISH = 600
DEFAULT_GIVE_UP = 16
#: Default control nodes (decision dimension twice this) and samples of a planned path.
DEFAULT_NODES = 5
DEFAULT_SAMPLES = 100
#: Height above ground flown on a cover mission's lanes (m).
DEFAULT_SPRAY_AGL_M = 15.0
#: The CV of overlapped passes that defines the effective swath (the lane spacing).
DEFAULT_CV_LIMIT = 0.25
#: Share of a field the deposit must cover for a cover mission to be done (its coverage rate).
DEFAULT_MIN_COVERAGE = 0.95
#: Headland turns are flown on circles of this many R_min: a margin for the vertical curvature
#: the terrain adds in a turn (with a vertical radius of 2 R_min the 3D radius stays >= 1.03 R_min),
#: and the smallest at which both presets' lanes are flown within 3-6 m after the turns in JSBSim
#: (``benchmarks/turn_margin.py``, ``docs/turn-margin.md``).
DEFAULT_TURN_RADIUS_FACTOR = 1.2
#: Share of the endurance kept in reserve: no sortie is planned to fly longer than the rest.  20 %
#: is a common operator's rule for small UAVs (a fifth of the battery or fuel left on landing).
DEFAULT_RESERVE = 0.2


@dataclass(frozen=True)
class Weights:
    """Weights ``w1..w4`` of Eq. 6, each finite and >= 0, not all zero."""

    w1: float = DEFAULT_WEIGHTS[0]
    w2: float = DEFAULT_WEIGHTS[1]
    w3: float = DEFAULT_WEIGHTS[2]
    w4: float = DEFAULT_WEIGHTS[3]

    def __post_init__(self):
        for i, w in enumerate(self.as_tuple(), start=1):
            if isinstance(w, bool) or np.asarray(w).dtype.kind not in "iuf" or not np.isfinite(w):  # "1", None too
                raise AgriflyInputError(f"weight w{i} must be a finite number, got {w!r}")
            if not 0 <= w <= 1e6:  # only the ratios matter; 1e308 had made F infinite
                raise AgriflyInputError(f"weight w{i} must lie in [0, 1e6], got {w:g}")
        as_floats(self, "w1", "w2", "w3", "w4")
        if not any(w > 0 for w in self.as_tuple()):
            raise AgriflyInputError("at least one weight must be > 0")

    @classmethod
    def parse(cls, values) -> "Weights":
        """From a sequence of four numbers or a ``"w1,w2,w3,w4"`` string."""
        if isinstance(values, Weights):
            return values
        parts = values.split(",") if isinstance(values, str) else values
        try:
            parts = [float(p) for p in parts]
        except (TypeError, ValueError):  # not numbers, or not a sequence (weights=5)
            raise AgriflyInputError(f"weights must be four numbers W1,W2,W3,W4, got {values!r}") from None
        if len(parts) != 4:
            raise AgriflyInputError(f"weights must be four numbers W1,W2,W3,W4, got {len(parts)}")
        return cls(*parts)

    def as_tuple(self) -> tuple[float, float, float, float]:
        return (self.w1, self.w2, self.w3, self.w4)


@dataclass(frozen=True)
class Penalty:
    """How constraint violations enter the cost.

    An infeasible path costs ``F + constant + per_unit * violation``, where the
    violation (always >= 0) adds

    * safety: the clearance deficit ``sum_i max(0, min_clearance - agl_i)`` (m) over
      samples, the excess over the ceiling ``sum_i max(0, agl_i - max_agl)`` (m), plus
      ``sum_i`` of the horizontal distance of samples outside the map (m), plus
      :meth:`agrifly.flight.hazards.Hazards.violation` (no-fly zones, wires, masts) when given;
    * the formulation's own violation (m): for the terrain-following formulation, how
      far its end points would have to rise for the climb and dive limits to hold
      (:class:`agrifly.planning.encoding.TerrainFollowingEncoding`);
    * kinematic (if enabled): ``sum_v max(0, R_min - r_v) / R_min`` over vertices
      (turn radius shortfall as a fraction of R_min) and the excess of each segment's
      climb or dive angle over its limit (rad).

    ``constant`` (default 1e4) exceeds the objective of any reasonable path, so a
    feasible path beats an infeasible one; ``per_unit`` (default 1e3) keeps ranking
    infeasible paths by how infeasible they are.

    With ``feasibility_first`` (Deb 2000, "An efficient constraint handling method
    for genetic algorithms", CMAME 186: feasible beats infeasible, infeasible ones
    compare by violation alone, feasible ones by objective) an infeasible path costs
    ``FEASIBILITY_FIRST_BASE + per_unit * violation`` whatever its objective; every
    optimiser that compares costs then follows Deb's rules.  The terrain-following
    formulation uses it.
    """

    constant: float = 1.0e4
    per_unit: float = 1.0e3
    feasibility_first: bool = False

    def __post_init__(self):
        for name in ("constant", "per_unit"):
            v = float(require_finite(name, getattr(self, name)))
            if v < 0:
                raise AgriflyInputError(f"penalty {name} must be >= 0, got {v:g}")
        require_bool("feasibility_first", self.feasibility_first)


@dataclass(frozen=True)
class SearchSettings:
    """How a path is searched for (:func:`agrifly.plan`; a cover mission's transits too).

    Parameters
    ----------
    algorithm : str or Algorithm
        A registered optimiser (:func:`agrifly.algorithm_names`) or a configured one.
    pop, iters : int
        Population (>= 2) and iterations per attempt (>= 1).
    seed : int
        Seed of the run's generator (>= 0).
    formulation : {"terrain-following", "paper"}
    restarts : int
        Further attempts while the best path is not flyable (>= 0).
    patience : int or None
        Stop once flyable and not improving for this many iterations (None: never).
    give_up : int or None
        Restart an attempt that has found nothing flyable by this iteration (None: never).
    time_limit_s : float or None
        Wall-clock limit on the search, restarts included.
    polish : int
        Evaluations of the final compass-search polish (0: none).
    weights : Weights
        Eq. 6 weights.
    band_weight : float
        Added cost per second flown outside the spraying band.
    kinematic_penalty : bool
        Penalise turns tighter than R_min and climbs/dives beyond the limits.
    n_nodes, n_samples : int
        Control nodes and path samples.
    height_bounds : (float, float) or None
        Range of node heights above ground (default: the aircraft's spraying band).
    penalty : Penalty or None
        Size of the constraint penalties (default: Deb's rules for the terrain-following
        formulation, additive penalties for the paper's).
    helices : {"auto", "never", "always"}
        Whether the terrain-following path may circle at its nodes to climb or descend
        (:class:`~agrifly.planning.helix.HelicalEncoding`): ``auto`` only when the search
        without circles finds no flyable path (:func:`agrifly.planning.plan.plan_batch`).
    """

    algorithm: object = DEFAULT_ALGORITHM
    pop: int = DEFAULT_POP
    iters: int = DEFAULT_ITERS
    seed: int = 0
    formulation: str = "terrain-following"
    restarts: int = DEFAULT_RESTARTS
    patience: int | None = DEFAULT_PATIENCE
    give_up: int | None = DEFAULT_GIVE_UP
    time_limit_s: float | None = None
    polish: int = DEFAULT_POLISH
    weights: Weights = field(default_factory=Weights)
    band_weight: float = 0.0
    kinematic_penalty: bool = True
    n_nodes: int = DEFAULT_NODES
    n_samples: int = DEFAULT_SAMPLES
    height_bounds: tuple | None = None
    penalty: Penalty | None = None
    helices: str = "auto"

    def __post_init__(self):
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731 (frozen dataclass)
        if self.helices not in HELICES:
            raise AgriflyInputError(f"helices must be one of {', '.join(HELICES)}, got {self.helices!r}")
        if self.formulation == "paper" and self.helices == "always":  # nothing the user gave is silently ignored
            raise AgriflyInputError("helices apply to the terrain-following formulation; the paper's spline has none")
        if not isinstance(self.algorithm, Algorithm):  # an Algorithm, or a name: an unknown one (or none) refused here
            get_algorithm(self.algorithm)
        set_("pop", require_pop(self.pop))  # at most MAX_POP: its paths are held in memory at once
        set_("iters", require_int_at_least("iters (iterations)", self.iters, 1))
        set_("seed", require_int_at_least("seed", self.seed, 0))
        set_("restarts", require_int_at_least("restarts", self.restarts, 0))
        set_("polish", require_int_at_least("polish", self.polish, 0))
        for name in ("patience", "give_up"):
            if getattr(self, name) is not None:
                set_(name, require_int_at_least(name.replace("_", " "), getattr(self, name), 1))
        if self.time_limit_s is not None and not float(require_finite("time limit", self.time_limit_s)) > 0:
            raise AgriflyInputError(f"the time limit must be > 0 seconds, got {self.time_limit_s:g}")
        if self.formulation not in FORMULATIONS:
            raise AgriflyInputError(f"formulation must be one of {', '.join(FORMULATIONS)}, got {self.formulation!r}")
        set_("weights", Weights.parse(self.weights))
        w = float(require_finite("band_weight", self.band_weight))
        if not 0 <= w <= 1e6:
            raise AgriflyInputError(f"band_weight must lie in [0, 1e6] per second, got {w:g}")
        set_("n_nodes", require_int_at_least("n_nodes", self.n_nodes, 1))
        set_("n_samples", require_int_at_least("n_samples", self.n_samples, 3))
        if self.height_bounds is not None:  # a copy: a list changed after the spec was built had changed later plans
            set_("height_bounds", require_range("height_bounds (m above ground)", self.height_bounds, 0.0))
        require_bool("kinematic_penalty", self.kinematic_penalty)
        require_type("penalty", self.penalty, (Penalty, type(None)))

    @property
    def searches_routes(self) -> bool:
        """Whether a path not flyable along the offset routes may be searched further (a route that winds and
        circles, helices, a wider read, a way home): not under the paper's formulation, nor ``helices="never"``."""
        return self.formulation != "paper" and self.helices != "never"

    @property
    def problem_penalty(self) -> Penalty:
        """The penalty the problem uses (:attr:`penalty`, or the formulation's default)."""
        return self.penalty or Penalty(feasibility_first=self.formulation != "paper")


@dataclass(frozen=True)
class CoverSettings:
    """What a whole-field mission sprays and how (``agrifly cover``).

    Parameters
    ----------
    field : Field
        The area to spray, local metres.
    spray_agl_m : float
        Height above ground flown on the lanes (m), inside the spraying band.
    lane_spacing_m : float or None
        Fixed lane spacing; None: the effective swath at ``cv_limit``.
    angle_deg : float or None
        Lane direction (degrees clockwise from north); None: chosen for the terrain.
    tank_l : float or None
        Tank volume (L): the mission is split into sorties; None: one sortie.
    cv_limit : float
        CV of overlapped passes that defines the effective swath, in (0, 1).
    min_coverage : float
        Share of the field the deposit must cover (the coverage rate, Eq. 7) for the job to be
        done, in [0, 1] (default :data:`DEFAULT_MIN_COVERAGE`): a flyable mission that sprays
        less is reported incomplete.
    turn_radius_factor : float
        Headland turns are flown on circles of this many R_min, >= 1 (default
        :data:`DEFAULT_TURN_RADIUS_FACTOR`; ``docs/cover.md`` says why).
    endurance_s : float or None
        Flight time at cruise on a full battery or tank of fuel (s); None: not checked.
    reserve : float
        Share of ``endurance_s`` kept in reserve, in [0, 1) (default :data:`DEFAULT_RESERVE`): each
        sortie flies at most ``(1 - reserve) endurance_s``; a field no sortie can reach and return from is refused.
    ends_s : float or None
        Of that, the seconds a sortie's take-off climb and landing glide and float fly, outside its path (home to
        home), >= 0; None: :func:`~agrifly.flightplan.replan.cover_mission` measures them on the terrain, 0 for
        :func:`~agrifly.mission.cover.cover` alone.
    rate_lpha : float or None
        Application rate (L/ha): sets the boom flow ``Q = rate x spacing x V x 60 / 10^4``
        (L/min) over the lane spacing (given, else the effective swath) at the airspeed V,
        in place of the evaluation's ``flow_lpm``.
    max_flow_lpm : float or None
        The pump's largest flow (L/min): a rate or flow beyond it is refused; None: not checked.
    take_off_heading_deg, landing_heading_deg : float or None
        The heading (degrees clockwise from north) every sortie leaves home on, and arrives at its
        landing place on (home, or the end point after the last): the transit's first or last piece is
        then a straight line on it (a take-off or landing strip's direction); None: free.  Set by
        :func:`~agrifly.flightplan.replan.cover_mission` where the take-off or landing fails on the
        heading the transits chose.

    The boom flow and the deposit profile are the evaluation's (:class:`IrrigationSettings`).
    """

    field: Field
    spray_agl_m: float = DEFAULT_SPRAY_AGL_M
    lane_spacing_m: float | None = None
    angle_deg: float | None = None
    tank_l: float | None = None
    cv_limit: float = DEFAULT_CV_LIMIT
    min_coverage: float = DEFAULT_MIN_COVERAGE
    turn_radius_factor: float = DEFAULT_TURN_RADIUS_FACTOR
    endurance_s: float | None = None
    reserve: float = DEFAULT_RESERVE
    ends_s: float | None = None
    rate_lpha: float | None = None
    max_flow_lpm: float | None = None
    take_off_heading_deg: float | None = None
    landing_heading_deg: float | None = None

    def __post_init__(self):
        for name, what in (("endurance_s", "endurance"), ("rate_lpha", "application rate"), ("max_flow_lpm",
                           "largest pump flow"), ("lane_spacing_m", "lane spacing"), ("tank_l", "tank volume")):
            if getattr(self, name) is not None:
                require_positive(what, getattr(self, name))
        if not 0 <= float(require_finite("reserve", self.reserve)) < 1:
            raise AgriflyInputError(f"the reserve is a share of the endurance in [0, 1), got {self.reserve:g}")
        if self.ends_s is not None and not float(require_finite("take-off and landing time", self.ends_s)) >= 0:
            raise AgriflyInputError(f"the take-off and landing time must be >= 0 s, got {self.ends_s:g}")
        if not isinstance(self.field, Field):
            raise AgriflyInputError("a cover mission needs a Field (agrifly.io.geofiles.read_field reads one)")
        require_finite("spray height", self.spray_agl_m)
        for name, what in (("angle_deg", "the lane angle (deg, or None: auto)"), ("take_off_heading_deg",
                           "take-off heading"), ("landing_heading_deg", "landing heading")):
            if getattr(self, name) is not None:
                require_finite(what, getattr(self, name))
        if not 0 < float(require_finite("CV limit", self.cv_limit)) < 1:
            raise AgriflyInputError(f"the CV limit must lie in (0, 1), got {self.cv_limit:g}")
        if not 0 <= float(require_finite("minimum coverage", self.min_coverage)) <= 1:
            raise AgriflyInputError(f"the minimum coverage must lie in [0, 1], got {self.min_coverage:g}")
        if not 1 <= float(require_finite("turn radius factor", self.turn_radius_factor)) <= 10:  # 1e308 had overflowed
            raise AgriflyInputError(f"the turn radius factor must lie in [1, 10] (turns no tighter than R_min), "
                                    f"got {self.turn_radius_factor:g}")

    @property
    def usable_s(self) -> float:
        """The longest a sortie may fly (s): the endurance less the reserve (infinite without one)."""
        return math.inf if self.endurance_s is None else (1.0 - self.reserve) * self.endurance_s


AUTOPILOTS = ("ardupilot", "px4")
#: A pump servo's PWM on and off (us).
DEFAULT_PUMP_PWM = (1900, 1100)
LAUNCHES = ("ground", "air")
FINISHES = ("land", "rtl", "none")
ALTITUDE_FRAMES = ("amsl", "relative", "terrain")


@dataclass(frozen=True)
class FlightPlanSettings:
    """How the planned path becomes the mission an autopilot flies (:mod:`agrifly.flightplan`).

    Parameters
    ----------
    autopilot : {"ardupilot", "px4"}
        The firmware the mission files are for (ArduPlane or PX4 fixed wing).
    launch : {"ground", "air"}
        ``ground``: the mission begins with a take-off from home; ``air``: it begins airborne
        at the path's first sample.
    finish : {"land", "rtl", "none"}
        ``land`` (default): a landing sequence straight ahead of the path's last sample;
        ``rtl``: return to launch at an altitude that keeps the margin on the way home, after a
        climb on a circle beside the end where the way home cannot climb on its own (over
        mountains often neither does: the check then fails); ``none``: the mission ends at its last
        waypoint.
    altitude_frame : {"amsl", "relative", "terrain"}
        The altitudes written: above sea level (the ones agrifly checked), above home, or above
        the terrain (the autopilot's terrain data then decides; ArduPilot only).
    waypoint_tolerance_m : float
        Waypoints thinned from the path stay within this distance of it (m).
    acceptance_m : float
        The acceptance radius written on every waypoint (m): small, so that ArduPlane switches
        legs at each waypoint's finish line, as the plan assumes; whole metres for ArduPilot.
    pump_servo, pump_relay, pump_actuator : int or None
        The pump's output: an ArduPilot servo output (``DO_SET_SERVO``, ``SERVOn_FUNCTION`` 0),
        an ArduPilot relay (``DO_SET_RELAY``, ``RELAYn``), or a PX4 actuator set
        (``DO_SET_ACTUATOR``, output functions "Peripheral via Actuator Set 1-6").
    pump_pwm : (int, int)
        PWM (us) of the pump servo output on and off.
    """

    autopilot: str = "ardupilot"
    launch: str = "ground"
    finish: str = "land"
    altitude_frame: str = "amsl"
    waypoint_tolerance_m: float = 1.0
    acceptance_m: float = 2.0
    pump_servo: int | None = None
    pump_relay: int | None = None
    pump_actuator: int | None = None
    pump_pwm: tuple = DEFAULT_PUMP_PWM

    def __post_init__(self):
        for name, allowed in (("autopilot", AUTOPILOTS), ("launch", LAUNCHES), ("finish", FINISHES),
                              ("altitude_frame", ALTITUDE_FRAMES)):
            if getattr(self, name) not in allowed:
                raise AgriflyInputError(f"{name.replace('_', ' ')} must be one of {', '.join(allowed)}, "
                                        f"got {getattr(self, name)!r}")
        require_positive("waypoint tolerance", self.waypoint_tolerance_m)
        a = float(require_finite("acceptance radius", self.acceptance_m))
        whole = self.autopilot != "ardupilot" or a == int(a)  # AP_Mission: uint16
        if not 0 < a <= 255 or not whole:
            raise AgriflyInputError(f"the acceptance radius must lie in (0, 255] m{', whole metres for ArduPilot' * (not whole)}"
                                    f", got {self.acceptance_m:g}")
        outputs = [k for k in ("pump_servo", "pump_relay", "pump_actuator") if getattr(self, k) is not None]
        if len(outputs) > 1:
            raise AgriflyInputError("give one pump output: a servo, a relay or an actuator, not several")
        if self.autopilot == "px4":
            if self.altitude_frame == "terrain":
                raise AgriflyInputError("PX4 refuses terrain-frame mission items (MAV_FRAME_GLOBAL_TERRAIN_ALT); "
                                        "write amsl or relative altitudes")
            if outputs and outputs[0] != "pump_actuator":
                raise AgriflyInputError("PX4 missions drive a pump by DO_SET_ACTUATOR only (DO_SET_SERVO and "
                                        "DO_SET_RELAY are refused by PX4): give a pump actuator")
        elif self.pump_actuator is not None:
            raise AgriflyInputError("ArduPilot missions drive a pump by a servo output or a relay, not a PX4 actuator")
        for name, (lo, hi) in {"pump_servo": (1, 32), "pump_relay": (1, 16), "pump_actuator": (1, 4)}.items():
            v = getattr(self, name)
            if v is not None and not (isinstance(v, int) and not isinstance(v, bool) and lo <= v <= hi):
                raise AgriflyInputError(f"the {name.replace('_', ' ')} must be an output number {lo}..{hi}, got {v!r}")
        pwm = tuple(self.pump_pwm) if isinstance(self.pump_pwm, (tuple, list)) else (self.pump_pwm,)
        if len(pwm) != 2 or not all(isinstance(v, (int, float)) and 800 <= v <= 2200 and float(v).is_integer() for v in pwm):
            shown = f"on {pwm[0]!r}, off {pwm[1]!r}" if len(pwm) == 2 else f"{self.pump_pwm!r}, not (on, off)"
            raise AgriflyInputError(f"pump PWM must be whole microseconds in 800..2200, got {shown}")
        on, off = pwm
        if on == off:  # the pump would never switch
            raise AgriflyInputError(f"pump PWM on and off must differ, got {on:g} for both")
        object.__setattr__(self, "pump_pwm", (int(on), int(off)))
        if self.pump[0] != "servo" and self.pump_pwm != DEFAULT_PUMP_PWM:
            warnings.warn(f"a pump on a {self.pump[0]} is switched on and off, not by PWM: the pump PWM "
                          f"{on:g},{off:g} does nothing")

    @property
    def pump(self) -> tuple[str, int]:
        """``(kind, number)`` of the pump output; ArduPilot's default is servo output 9, PX4's actuator set 1."""
        for kind in ("servo", "relay", "actuator"):
            v = getattr(self, f"pump_{kind}")
            if v is not None:
                return kind, v
        return ("actuator", 1) if self.autopilot == "px4" else ("servo", 9)


@dataclass(frozen=True)
class MissionSpec:
    """A mission, as planned: built once, checked when built (module docstring).

    Parameters
    ----------
    site : Site
        The terrain, its georeference and source (:class:`~agrifly.terrain.site.Site`; a preset
        name or a Terrain is turned into one).
    aircraft : FixedWing
        The aircraft as given: its own clearance, without the safety margin's other parts.
    safety : Safety
        DEM accuracy, canopy and hazards (:class:`~agrifly.flight.safety.Safety`).
    weather : Weather
        Wind, droplets, the wind limit.
    start, end : (x, y, z) or None
        Plan: start and end (default on a preset map: the paper's, ``(0, 0, 10)`` and
        ``(200, 200, 30)``).  Cover: home (the take-off and refill point; default on a preset
        map ``(0, 0, 10)``) and where the mission ends (default home).
    search : SearchSettings
    evaluation : IrrigationSettings
        How the spray is scored (cell, counting, flow, deposit profile, ...).
    cover : CoverSettings or None
        The field and the spraying settings of a whole-field mission; None for a plan.
    flight_plan : FlightPlanSettings
        How the path becomes the mission files an autopilot flies (take-off, return, frames,
        the pump's output).
    check_site : Site or None
        A wider read of the same DEM that the mission files' checks (and a flight of them) read,
        where the take-off or landing line reaches beyond the terrain searched
        (:func:`~agrifly.flightplan.ends.room_for_ends`); None: ``site``.  The plan does not see
        it: a wider search area would change the plan, not only its checks.
    wider_site : Site or None
        A wider read of the same DEM that :func:`~agrifly.planning.plan.plan` searches again where no
        path over ``site`` is flyable (:data:`~agrifly.planning.route.WIDER_READ_FACTOR`); None: none.
        Its obstacles are those of ``safety``: read over the widest read (``agrifly plan`` does so).
    """

    site: Site
    aircraft: FixedWing = field(default_factory=FixedWing)
    safety: Safety = field(default_factory=Safety)
    weather: Weather = field(default_factory=Weather)
    start: tuple | None = None
    end: tuple | None = None
    search: SearchSettings = field(default_factory=SearchSettings)
    evaluation: IrrigationSettings = field(default_factory=IrrigationSettings)
    cover: CoverSettings | None = None
    flight_plan: FlightPlanSettings = field(default_factory=FlightPlanSettings)
    check_site: Site | None = None
    wider_site: Site | None = None

    def __post_init__(self):
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731 (frozen dataclass)
        set_("site", Site.of(self.site))
        for name, kind in {"aircraft": FixedWing, "safety": Safety, "weather": Weather, "search": SearchSettings,
                           "evaluation": IrrigationSettings, "flight_plan": FlightPlanSettings,
                           "cover": (CoverSettings, type(None))}.items():
            require_type(name, getattr(self, name), kind)
        terrain = self.site.terrain
        if self.start is None:
            if not self.site.preset:
                raise AgriflyInputError(f"give the {'home' if self.cover else 'start'} point on this terrain")
            set_("start", PRESET_START)
        if self.end is None:
            if self.cover is not None:
                set_("end", self.start)
            elif not self.site.preset:
                raise AgriflyInputError("give the end point on this terrain")
            else:
                set_("end", PRESET_END)
        set_("start", require_on_earth("the start", self.start))
        set_("end", require_on_earth("the end", self.end))
        self.evaluation.check_resolves(self.aircraft.swath_m)
        labels = ("home", "end point") if self.cover is not None else ("start", "end")
        for label, p in zip(labels, (self.start, self.end)):
            self.safety.check_endpoint(label, p, terrain, self.aircraft)
        if self.cover is not None:
            c, ac = self.cover, self.aircraft
            c.field.check_on(terrain, ac.swath_m, self.site.geo)
            if not ac.spray_agl_min_m <= c.spray_agl_m <= ac.spray_agl_max_m:
                raise AgriflyInputError(f"the spray height {c.spray_agl_m:g} m lies outside the spraying band "
                                        f"{ac.spray_agl_min_m:g}-{ac.spray_agl_max_m:g} m")
            margin = self.margin
            if c.spray_agl_m < margin.total_m + CLEARANCE_MARGIN_M:
                raise AgriflyInputError(f"the spray height {c.spray_agl_m:g} m is below the safety margin "
                                        f"{margin.total_m:g} m plus {CLEARANCE_MARGIN_M:g} m ({margin.describe()})")

    @classmethod
    def over_reads(cls, reads, **fields) -> "MissionSpec":
        """A spec over the reads ``(search, check, wider)`` of :func:`~agrifly.flightplan.ends.read_for_mission`:
        ``site``, ``check_site`` where it differs, ``wider_site``."""
        search, check, wider = reads
        return cls(site=search, check_site=None if check is search else check, wider_site=wider, **fields)

    def for_files(self) -> "MissionSpec":
        """The spec the files are built, checked and flown with: over ``check_site`` (:meth:`_over`) if any; made once."""
        return self._for_files

    @cached_property
    def _for_files(self) -> "MissionSpec":  # the wider read's cell maxima are computed once per spec
        return self if self.check_site is None else self._over(self.check_site, check_site=None)

    def widened(self) -> "MissionSpec":
        """The spec over ``wider_site`` (with the safety over it): the checks read ``check_site`` still where
        it holds the wider read, else the wider read itself."""
        wide = self.wider_site
        if wide is None:
            raise ValueError("this spec has no wider read")
        check = self.check_site
        keep = check is not None and all(check.bounds.contains(x, y) for x, y in (
            (wide.bounds.xmin, wide.bounds.ymin), (wide.bounds.xmax, wide.bounds.ymax)))
        return self._over(wide, check_site=check if keep else None)

    def _over(self, site: Site, check_site: Site | None) -> "MissionSpec":
        """This spec over another read of its DEM: the safety over it (:meth:`~agrifly.flight.safety.Safety.over`),
        no wider read to search."""
        return replace(self, site=site, safety=self.safety.over(site.terrain), check_site=check_site, wider_site=None)

    @property
    def margin(self) -> Margin:
        """The whole height kept above the ground, in its parts."""
        return self.safety.margin(self.aircraft)

    @property
    def clearance_m(self) -> float:
        """The safety margin (m): the clearance every path keeps above the ground."""
        return self.margin.total_m

    @property
    def air_aircraft(self) -> FixedWing:
        """The aircraft as its autopilot is set up: its limits to the air (what ``mission.param`` writes, and
        what the take-off and landing lines and a return's climbs start from, each over the ground with the
        tailwind on its own heading), its clearance the whole margin (the tracking allowance is in it, so it
        is not kept beside it a second time)."""
        return replace(self.aircraft, min_clearance_m=self.clearance_m, tracking_m=0.0)

    @property
    def flight_aircraft(self) -> FixedWing:
        """The aircraft the paths are built and checked for: :attr:`air_aircraft` with its climb and dive
        limits and its least turn radius over the ground in the spec's wind, from behind on every heading
        (:meth:`~agrifly.flight.aircraft.FixedWing.in_tailwind`; in still air the same)."""
        wind = self.weather.wind
        return self.air_aircraft.in_tailwind(0.0 if wind is None else wind.speed_mps)

    home = property(lambda self: np.asarray(self.start, dtype=float))

    def with_route(self, start, end, *, seed: int | None = None, aircraft: FixedWing | None = None) -> "MissionSpec":
        """The spec of one point-to-point plan of this mission (a cover mission's transit)."""
        search = self.search if seed is None else replace(self.search, seed=int(seed))
        return replace(self, start=tuple(start), end=tuple(end), search=search, cover=None, wider_site=None,
                       aircraft=self.aircraft if aircraft is None else aircraft)  # a transit keeps to the field's read
