"""The autopilot that flies a planned path in the flight dynamics model.

Three layers, each a documented law with its parameters in :class:`Gains`:

* **Lateral guidance**: the L1 law of Park, Deyst & How (2004, "A new nonlinear guidance
  logic for trajectory tracking", AIAA GNC) as ArduPilot Plane implements it
  (``AP_L1_Control``): the reference point lies on the path at distance
  ``L1 = damping * period * V_g / pi`` ahead of the aircraft, the lateral acceleration
  demand is ``a = K V_g^2 sin(eta) / L1`` with ``K = 4 damping^2`` and ``eta`` the angle from
  the ground velocity to the reference point, and the bank demand is ``atan(a / g)``.
  ArduPilot's defaults are used: period 17 s, damping 0.75.  On a straight segment this is
  ArduPilot's ``Nu = Nu2 + asin(xtrack / L1)`` exactly; ArduPilot limits ``asin``'s argument
  to 1/sqrt(2) (a 45 degree intercept) and so does this code.  On a curve the reference point
  on the path itself supplies the centripetal term (Park et al.'s circle result).
* **Height and speed**: a total-energy controller after ArduPilot's ``AP_TECS`` (Lambregts'
  TECS): the throttle answers the error in specific total energy ``g h + V^2 / 2`` and its
  rate, with a feed-forward of the demanded energy rate scaled by the aircraft's energy-rate
  range (full throttle climb to idle sink); the pitch answers the error in the energy
  balance ``g h - V^2 / 2`` and its rate, divided by ``V g T``.  The height demand is the
  path's height where the aircraft is, with the path's slope as a climb-rate feed-forward.
* **Inner loops**: proportional-derivative(-integral) loops from bank and pitch demand to
  aileron and elevator, a sideslip-to-rudder loop, all at the control rate.

Everything here is plain Python on floats: one control step costs a few microseconds, which
is what lets a 10-minute mission run in about a second (numpy's per-call overhead would
dominate on scalars).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import AgriflyInputError
from ..flight.aircraft import G
from ..flight.geometry import along_track
from ..flightplan.params import L1_DAMPING, L1_PERIOD_S
from .l1 import INTERCEPT_CAP, XTRACK_I


@dataclass
class Demand:
    """What the guide asks of the autopilot for one control step."""

    phi: float  # bank (rad, right positive)
    z: float  # height (m, local datum)
    climb_ff: float  # the demanded height's change over the next second (m)
    airspeed: float  # m/s
    throttle_max: bool = False  # take-off: full throttle
    pitch_min: float | None = None  # take-off: the least pitch (rad)
    flare: bool = False  # landing flare: idle, sink at sink_mps
    sink_mps: float = 0.0




@dataclass(frozen=True)
class Gains:
    """Autopilot parameters of one aircraft.

    Parameters
    ----------
    l1_period_s, l1_damping : float
        L1 guidance period (s) and damping ratio (ArduPilot NAVL1_PERIOD 17, NAVL1_DAMPING 0.75).
    roll_limit_deg : float
        Largest bank the guidance may demand (ArduPilot ROLL_LIMIT_DEG).
    pitch_min_deg, pitch_max_deg : float
        Pitch demand limits.
    tecs_time_const_s : float
        TECS time constant T (s) (ArduPilot TECS_TIME_CONST, default 5).
    tecs_thr_damp, tecs_ptch_damp, tecs_integ : float
        TECS throttle damping, pitch damping and integrator gain.
    climb_max_mps, sink_min_mps, sink_max_mps : float
        Climb rate at full throttle and sink rate at idle at the planned airspeed (m/s),
        the energy-rate range of the throttle feed-forward; the largest sink demanded.
    climb_limit_mps : float, optional
        The largest climb demanded (m/s), ArduPilot's ``TECS_CLMB_MAX`` (``AP_TECS::_update_height_demand``
        limits the height demand's rate to it, ``_update_pitch`` the energy balance's); None: ``climb_max_mps``,
        a ``TECS_CLMB_MAX`` tuned to the full-throttle climb as ArduPilot's documentation asks.
    throttle_trim : float
        Throttle of level flight at the planned airspeed (0..1).
    pitch_trim_deg : float
        Pitch of level flight at the planned airspeed (deg), added to TECS's demand.
    elevator_trim : float
        Normalised elevator (JSBSim's pitch-trim command) of level flight at the planned airspeed.
    k_roll, k_roll_rate, k_pitch, k_pitch_rate, k_pitch_int, k_beta, k_roll_int : float
        Inner-loop gains: aileron per radian of bank error and per rad/s of roll rate,
        elevator per radian of pitch error, per rad/s of pitch rate and per radian-second of
        integrated pitch error, rudder per radian of sideslip, aileron per radian-second of
        integrated bank error (normalised commands).
    xtrack_i : float
        L1 cross-track integrator gain (ArduPilot NAVL1_XTRACK_I, default 0.02): integrates the
        intercept angle while within 5 degrees of the track, up to 0.1 rad.
    underspeed_mps : float
        TECS's underspeed protection (``AP_TECS::_detect_underspeed``): below this airspeed at
        full throttle the pitch answers the airspeed alone (the height is let go) until the
        aircraft is back above its height demand or this airspeed; 0 turns it off.
    """

    l1_period_s: float = L1_PERIOD_S
    l1_damping: float = L1_DAMPING
    roll_limit_deg: float = 45.0
    pitch_min_deg: float = -20.0
    pitch_max_deg: float = 20.0
    tecs_time_const_s: float = 5.0
    tecs_thr_damp: float = 0.5
    tecs_ptch_damp: float = 0.3
    tecs_integ: float = 0.1
    climb_max_mps: float = 3.0
    sink_min_mps: float = 2.0
    sink_max_mps: float = 5.0
    climb_limit_mps: float | None = None
    throttle_trim: float = 0.5
    pitch_trim_deg: float = 0.0
    elevator_trim: float = 0.0
    k_roll: float = 1.0
    k_roll_rate: float = 0.1
    k_pitch: float = 1.5
    k_pitch_rate: float = 0.2
    k_pitch_int: float = 0.3
    k_beta: float = 1.0
    k_roll_int: float = 0.2
    xtrack_i: float = XTRACK_I
    underspeed_mps: float = 0.0

    def __post_init__(self):
        check_l1(self.l1_period_s, self.l1_damping)


def check_l1(period_s: float | None = None, damping: float | None = None, source: str = "") -> None:
    """Refuse an L1 period (s) that is not a finite number > 0, or a damping outside [0.1, 2] (the
    guidance this simulation flies; ``None``: not given); ``source`` names where they came from."""
    if period_s is not None and not (math.isfinite(period_s) and period_s > 0):
        raise AgriflyInputError(f"the L1 period{source} must be a number > 0 s, got {period_s:g}")
    if damping is not None and not 0.1 <= damping <= 2.0:
        raise AgriflyInputError(f"the L1 damping{source} must lie in [0.1, 2], got {damping:g}")


def check_xtrack_limit(limit_m: float) -> None:
    """Refuse a cross-track limit (m) that is not a finite number > 0: a NaN had judged every flight
    within it."""
    if not (math.isfinite(limit_m) and limit_m > 0):
        raise AgriflyInputError(f"the cross-track limit must be a number > 0 m, got {limit_m:g}")


@dataclass
class Track:
    """The planned path as a polyline with arc length, and where along it the aircraft is.

    Parameters
    ----------
    path : ndarray, shape (M, 3)
        Planned samples ``x, y, z`` (m); consecutive duplicates are dropped.
    """

    path: np.ndarray
    s: np.ndarray = field(init=False)
    index: int = field(init=False, default=0)

    def __post_init__(self):
        p = np.asarray(self.path, dtype=float)
        keep = np.ones(len(p), dtype=bool)
        keep[1:] = np.hypot(np.diff(p[:, 0]), np.diff(p[:, 1])) > 1e-6
        p = p[keep]
        if len(p) < 2:
                raise AgriflyInputError("the path needs at least two horizontally distinct samples to be flown")
        self.path = p
        self.s = along_track(p)
        self._x = p[:, 0].tolist()
        self._y = p[:, 1].tolist()
        self._z = p[:, 2].tolist()
        self._sl = self.s.tolist()
        self.length = float(self.s[-1])

    def locate(self, x: float, y: float, reach: float) -> tuple[float, float, float, float, float]:
        """Project ``(x, y)`` onto the path near the current progress and advance it.

        Only segments from the current one to ``reach`` metres of arc further are searched, so
        the aircraft's progress never jumps to another part of a path that passes close to
        itself (parallel spray lanes, a transit crossing a lane).

        Returns
        -------
        s, cross, px, py, heading
            Arc length of the projection (m; negative before the first sample), signed
            cross-track distance (m, positive left of the path), the projection point and the
            path's heading there (rad, from east counter-clockwise).
        """
        xs, ys, sl = self._x, self._y, self._sl
        n = len(xs) - 1
        best = None
        i = self.index
        limit = sl[i] + reach
        while i < n:
            ax, ay = xs[i], ys[i]
            dx, dy = xs[i + 1] - ax, ys[i + 1] - ay
            seg = sl[i + 1] - sl[i]
            t = ((x - ax) * dx + (y - ay) * dy) / (seg * seg)
            if i == 0 and t < 0.0:
                tc = t  # before the first sample: the path's first tangent extended backwards
            else:
                tc = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
            px, py = ax + tc * dx, ay + tc * dy
            d2 = (x - px) ** 2 + (y - py) ** 2
            if best is None or d2 < best[0]:
                best = (d2, i, tc, px, py, dx / seg, dy / seg)
            if sl[i + 1] > limit:
                break
            i += 1
        _, i, tc, px, py, tx, ty = best
        self.index = i
        cross = tx * (y - py) - ty * (x - px)
        return sl[i] + tc * (sl[i + 1] - sl[i]), cross, px, py, math.atan2(ty, tx)

    def point_at(self, s: float) -> tuple[float, float, float]:
        """``(x, y, z)`` at arc length ``s`` (clamped to the path; linear between samples)."""
        sl = self._sl
        if s <= 0.0:
            return self._x[0], self._y[0], self._z[0]
        if s >= sl[-1]:
            return self._x[-1], self._y[-1], self._z[-1]
        i = bisect.bisect_right(sl, s, self.index) - 1
        f = (s - sl[i]) / (sl[i + 1] - sl[i])
        return (self._x[i] + f * (self._x[i + 1] - self._x[i]), self._y[i] + f * (self._y[i + 1] - self._y[i]),
                self._z[i] + f * (self._z[i + 1] - self._z[i]))

    def aim_point(self, x: float, y: float, s0: float, l1: float) -> tuple[float, float]:
        """The first point of the path beyond arc length ``s0`` at distance ``l1`` from ``(x, y)``.

        Walks forward in steps of a tenth of ``l1`` and then bisects; past the end the aim is
        the path's last tangent extended.
        """
        step = 0.1 * l1
        s_prev, s = s0, s0
        while True:
            s = s + step
            if s >= self.length:
                # beyond the end: extend the last segment so the aircraft keeps its line
                x1, y1 = self._x[-1], self._y[-1]
                dx, dy = x1 - self._x[-2], y1 - self._y[-2]
                norm = math.hypot(dx, dy)
                ex, ey = x - x1, y - y1
                along = (ex * dx + ey * dy) / norm
                cross2 = ex * ex + ey * ey - along * along
                ahead = along + math.sqrt(max(l1 * l1 - cross2, 0.0))
                ahead = max(ahead, along + 0.5 * l1)
                return x1 + dx / norm * ahead, y1 + dy / norm * ahead
            px, py, _ = self.point_at(s)
            if (px - x) ** 2 + (py - y) ** 2 >= l1 * l1:
                break
            s_prev = s
        lo, hi = s_prev, s
        for _ in range(8):
            mid = 0.5 * (lo + hi)
            px, py, _ = self.point_at(mid)
            if (px - x) ** 2 + (py - y) ** 2 >= l1 * l1:
                hi = mid
            else:
                lo = mid
        px, py, _ = self.point_at(hi)
        return px, py


@dataclass
class State:
    """What the autopilot reads from the aircraft (SI units, local frame x east, y north)."""

    x: float
    y: float
    z: float
    vn: float
    ve: float
    vd: float
    airspeed: float
    phi: float
    theta: float
    p: float
    q: float
    beta: float


class PathGuide:
    """The planned path as the autopilot's guide: L1 towards a point on the path, the path's height.

    The lateral law is the module docstring's (a reference point on the path ``L1`` ahead);
    the height demand is the path's height where the aircraft is, with the path's climb over
    the next second as a feed-forward.
    """

    def __init__(self, track: Track, airspeed_mps: float, gains: Gains):
        self.track, self.v_dem, self.g = track, float(airspeed_mps), gains
        self.roll_limit = math.radians(gains.roll_limit_deg)
        self.k_l1 = 4.0 * gains.l1_damping ** 2
        self.integ_xtrack = 0.0
        self.s = 0.0
        self.cross = 0.0
        self.z_dem = 0.0

    @property
    def scored(self) -> bool:
        """Past the lead-in: at or beyond the path's first sample."""
        return self.s >= 0.0

    @property
    def done(self) -> bool:
        return self.s >= self.track.length - 1e-6

    def step(self, st: State, vg_safe: float, dt: float):
        g = self.g
        l1 = g.l1_damping * g.l1_period_s * vg_safe / math.pi
        s, cross, px, py, heading = self.track.locate(st.x, st.y, reach=2.0 * l1 + 4.0 * vg_safe * dt + 5.0)
        # ArduPilot caps the intercept: the aim point is never further off the line than 45 deg
        if abs(cross) > INTERCEPT_CAP * l1:
            back = INTERCEPT_CAP * l1
            ax = px + back * math.cos(heading)
            ay = py + back * math.sin(heading)
        else:
            ax, ay = self.track.aim_point(st.x, st.y, s, l1)
        bearing = math.atan2(ay - st.y, ax - st.x)
        course = math.atan2(st.vn, st.ve)
        nu1 = math.asin(max(-INTERCEPT_CAP, min(INTERCEPT_CAP, cross / l1)))  # the intercept part of eta
        if abs(nu1) < math.radians(5.0):
            self.integ_xtrack = max(-0.1, min(0.1, self.integ_xtrack + nu1 * g.xtrack_i * dt))
        eta = (bearing - course - self.integ_xtrack + math.pi) % (2.0 * math.pi) - math.pi
        eta = max(-0.5 * math.pi, min(0.5 * math.pi, eta))
        lat_acc = self.k_l1 * vg_safe * vg_safe * math.sin(eta) / l1  # positive: turn left (CCW)
        phi_dem = max(-self.roll_limit, min(self.roll_limit, -math.atan(lat_acc / G)))  # bank right positive
        _, _, z_dem = self.track.point_at(s)
        look = s + vg_safe  # one second ahead: the path's climb rate as a feed-forward
        slope_rate = self.track.point_at(look)[2] - z_dem if look <= self.track.length else 0.0
        self.s, self.cross, self.z_dem = s, cross, z_dem
        return Demand(phi_dem, z_dem, slope_rate, self.v_dem)


class Autopilot:
    """TECS and inner loops under a guide; call :meth:`step` at the control rate.

    Parameters
    ----------
    guide : PathGuide or MissionGuide, or a Track
        What to fly: its ``step(state, groundspeed, dt)`` gives each step's :class:`Demand`
        (a :class:`Track` is flown by a :class:`PathGuide`).
    airspeed_mps : float
        The airspeed to hold (m/s) when the guide is a Track.
    gains : Gains
        The aircraft's autopilot parameters.
    dt : float
        Control period (s).
    """

    def __init__(self, guide, airspeed_mps: float, gains: Gains, dt: float):
        if isinstance(guide, Track):
            guide = PathGuide(guide, airspeed_mps, gains)
        self.guide, self.g, self.dt = guide, gains, float(dt)
        self.pitch_lo, self.pitch_hi = math.radians(gains.pitch_min_deg), math.radians(gains.pitch_max_deg)
        # energy-rate range of the throttle: full-throttle climb to idle sink (ArduPilot STEdot_max/min)
        self.ste_span = G * (gains.climb_max_mps + gains.sink_min_mps)
        self.k_ste2thr = 1.0 / (gains.tecs_time_const_s * self.ste_span)
        self.integ_thr = 0.0
        self.integ_seb = 0.0
        self.inner = InnerLoops(gains, dt)
        self.v_prev = None
        self.vdot = 0.0
        self.underspeed = False
        self.throttle_prev = gains.throttle_trim
        self.z_limited = None  # the height demand moved at the climb and sink limits (AP_TECS's _hgt_dem_rate_ltd)
        self.climb_limit = gains.climb_max_mps if gains.climb_limit_mps is None else gains.climb_limit_mps

    @property
    def s(self) -> float:
        return self.guide.s

    @property
    def cross(self) -> float:
        return self.guide.cross

    @property
    def z_dem(self) -> float:
        return self.guide.z_dem

    def step(self, st: State) -> tuple[float, float, float, float]:
        """Commands ``(aileron, elevator, rudder, throttle)``: normalised, JSBSim's pilot signs."""
        g = self.g
        vg_safe = max(math.hypot(st.vn, st.ve), 1.0)
        d = self.guide.step(st, vg_safe, self.dt)
        # --- longitudinal: TECS ---
        v = max(st.airspeed, 1.0)
        if self.v_prev is None:
            self.v_prev = v
        # a first-order filter on the airspeed rate (time constant 0.5 s)
        a = self.dt / (0.5 + self.dt)
        self.vdot += a * ((v - self.v_prev) / self.dt - self.vdot)
        self.v_prev = v
        z_dem, slope_rate, v_dem = d.z, d.climb_ff, d.airspeed
        T = g.tecs_time_const_s
        hdot = -st.vd
        if d.flare:  # ArduPlane's flare: idle, the pitch holds the sink rate
            self.z_limited = st.z  # as AP_TECS sets its height filters to the height while flaring
            hdot_err = -d.sink_mps - hdot
            theta_dem = max(self.pitch_lo, min(self.pitch_hi, math.radians(g.pitch_trim_deg) + 0.5 * hdot_err / v))
            return (*self.inner.step(d.phi, theta_dem, st.phi, st.theta, st.p, st.q, st.beta), 0.0)
        climb = self.climb_limit
        # ArduPlane's TECS moves its height demand at most at TECS_CLMB_MAX up and TECS_SINK_MAX down
        # (AP_TECS::_update_height_demand): a path climbing faster is followed late, not by pitching up
        # after it; a take-off's climb is not limited (its pitch answers the airspeed)
        if self.z_limited is None or d.throttle_max:
            self.z_limited = z_dem
        else:
            self.z_limited += max(-g.sink_max_mps * self.dt, min(climb * self.dt, z_dem - self.z_limited))
        z_dem = self.z_limited
        hdot_dem = slope_rate + (z_dem - st.z) / T
        hdot_dem = max(-g.sink_max_mps, min(climb, hdot_dem))
        vdot_dem = (v_dem - v) / T
        vdot_dem = max(-0.1 * G, min(0.1 * G, vdot_dem))
        # specific energies (per unit mass) and rates
        spe_err = G * (z_dem - st.z)
        ske_err = 0.5 * (v_dem ** 2 - v * v)
        ste_err = spe_err + ske_err
        ste_rate_dem = G * hdot_dem + v * vdot_dem
        ste_rate = G * hdot + v * self.vdot
        k_ste2thr = self.k_ste2thr
        ff = g.throttle_trim + ste_rate_dem / self.ste_span
        thr_unc = (ste_err + (ste_rate_dem - ste_rate) * g.tecs_thr_damp) * k_ste2thr + ff
        if 0.0 < thr_unc + self.integ_thr < 1.0:  # no wind-up against the stops
            self.integ_thr += ste_err * g.tecs_integ * self.dt * k_ste2thr
        throttle = max(0.0, min(1.0, thr_unc + self.integ_thr))
        if d.throttle_max:
            throttle = 1.0
        if g.underspeed_mps > 0.0:  # ArduPilot's underspeed: slow at full throttle; held until back up
            self.underspeed = ((v < g.underspeed_mps and self.throttle_prev >= 0.95)
                               or (self.underspeed and st.z < z_dem and v < 1.1 * g.underspeed_mps))
        self.throttle_prev = throttle
        if self.underspeed:  # the pitch answers the airspeed alone (SKE weighting 2), at full throttle
            throttle = 1.0
            seb_err, seb_rate_dem, seb_rate = -2.0 * ske_err, -2.0 * v * vdot_dem, -2.0 * v * self.vdot
        else:
            seb_err = spe_err - ske_err
            seb_rate_dem = G * hdot_dem - v * vdot_dem
            seb_rate = G * hdot - v * self.vdot
        gain_inv = v * T * G
        pitch_unc = (seb_err + seb_rate_dem * T + (seb_rate_dem - seb_rate) * g.tecs_ptch_damp) / gain_inv
        theta_dem_raw = pitch_unc + self.integ_seb / gain_inv + math.radians(g.pitch_trim_deg)
        if self.pitch_lo < theta_dem_raw < self.pitch_hi and not self.underspeed:
            self.integ_seb += seb_err * g.tecs_integ * self.dt
        theta_dem = max(self.pitch_lo, min(self.pitch_hi, theta_dem_raw))
        if d.pitch_min is not None:
            theta_dem = max(theta_dem, min(d.pitch_min, self.pitch_hi))
        return (*self.inner.step(d.phi, theta_dem, st.phi, st.theta, st.p, st.q, st.beta), throttle)


class InnerLoops:
    """Bank and pitch demand -> aileron, elevator, rudder (normalised, JSBSim's pilot signs).

    PID on bank, PID on pitch with the ``1/cos(bank)`` lift compensation, sideslip to rudder;
    the integrators are clamped (bank +/-0.5 rad s, pitch +/-1 rad s).
    """

    def __init__(self, gains: Gains, dt: float):
        self.g, self.dt = gains, float(dt)
        self.integ_roll = 0.0
        self.integ_pitch = 0.0

    def step(self, phi_dem, theta_dem, phi, theta, p, q, beta) -> tuple[float, float, float]:
        g = self.g
        err_phi = phi_dem - phi
        self.integ_roll = max(-0.5, min(0.5, self.integ_roll + err_phi * self.dt))
        aileron = g.k_roll * err_phi - g.k_roll_rate * p + g.k_roll_int * self.integ_roll
        err_theta = theta_dem - theta
        self.integ_pitch = max(-1.0, min(1.0, self.integ_pitch + err_theta * self.dt))
        # a banked aircraft needs more lift for the same climb: 1/cos(phi) - 1 of extra pitch demand
        turn = 1.0 / max(math.cos(phi), 0.3) - 1.0
        elevator = -(g.k_pitch * (err_theta + 0.5 * turn) - g.k_pitch_rate * q + g.k_pitch_int * self.integ_pitch)
        rudder = g.k_beta * beta
        return max(-1.0, min(1.0, aileron)), max(-1.0, min(1.0, elevator)), max(-1.0, min(1.0, rudder))
