"""Wind drift of the released spray: where the droplets land, and the deposit with wind.

The model (documented with its sources in ``docs/wind.md``):

* **Spectrum.** The spray is a log-normal volume distribution around its volume median
  diameter (VMD) with geometric standard deviation ``gsd`` (default 1.5), split into
  ``bins`` classes of equal volume (default 12): class ``i`` has diameter
  ``VMD * gsd ** z_i`` with ``z_i`` the standard normal quantile of ``(i + 1/2) / bins``.
* **Settling velocity** of a water droplet in still air, from the drag balance
  ``(pi/6) d^3 (rho_w - rho_a) g = C_d (pi/8) d^2 rho_a v^2`` with the Schiller-Naumann drag
  ``C_d = 24/Re (1 + 0.15 Re^0.687)`` (``Re = rho_a v d / mu``, < 1000): Stokes' law
  ``v = (rho_w - rho_a) g d^2 / (18 mu)`` for small droplets (Re << 1, below about 80 um),
  drag-corrected above.  Solved by bisection on ``v``.
* **Displacement.** Released at height ``h`` above the ground into a uniform wind ``U``
  (from the path; evaporation and the aircraft's wake are not modelled), a droplet moves
  downwind at ``U`` while falling at ``v``: on flat ground it lands ``s0 = U h / v`` downwind.
  Where the ground rises or falls along the drift line by a secant slope ``g`` (measured
  over ``s0`` from the release point), it lands at ``s = h / (v / U + g)``; where the
  ground falls away faster than the droplet descends (``v / U + g <= 0``) or ``s`` exceeds
  ``MAX_DRIFT_M``, it is carried off (counted, never deposited).
* **Spread.** Turbulence spreads each class's deposit *along the wind* by a Gaussian of
  ``sigma = DISPERSION * s`` (a documented assumption, not a measurement); across a pass
  that is ``sigma |sin theta|`` (``theta`` between the wind and the pass), so the profile's
  FWHM becomes ``sqrt(w^2 + (2.3548 sigma sin theta)^2)`` (exact for the Gaussian profile)
  and a tailwind or headwind leaves the profile across the pass as it was.
* **Laying it down.** On a general path each segment's release lands as an isotropic
  Gaussian puff at its moved midpoint with the widened profile's sigma (puffs closer than
  sigma add up to a pass with that cross profile; each puff's mass is exact, so bends do
  not count liquid twice); straight spray runs (``agrifly cover``) use the closed form of
  :func:`agrifly.spray.straight_passes` per class instead (:mod:`agrifly.mission.wind`).

Mass is conserved: released = deposited on the grid + deposited off the grid + carried
off.  With no wind the deposit is exactly :func:`agrifly.spray.deposition`'s.
"""

from __future__ import annotations

import warnings

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..errors import AgriflyInputError, as_floats, comma_numbers, require_finite, require_type
from ..flight.aircraft import G, segment_times_s
from ..terrain.base import height_clamped
from .deposit import CoverageGrid, deposition, straight_passes

RHO_WATER = 998.2  # kg/m^3, 20 C
RHO_AIR = 1.204  # kg/m^3, 20 C, sea level
MU_AIR = 1.81e-5  # Pa s
#: Turbulent spread of a class's deposit per metre of drift (sigma / s).
DISPERSION = 0.25
#: Farther than this (m) a droplet counts as carried off.
MAX_DRIFT_M = 2000.0
#: Indicative volume median diameters (um) of the ASABE S572 spray quality classes: the
#: standard classes nozzles against reference nozzles measured on the same instrument,
#: so a class is a range that differs between laboratories; these are common mid-range values.
SPRAY_CLASSES = {"very-fine": 120.0, "fine": 185.0, "medium": 275.0, "coarse": 365.0, "very-coarse": 450.0,
                 "extremely-coarse": 575.0, "ultra-coarse": 700.0}
DEFAULT_CLASS = "medium"
DEFAULT_GSD = 1.5
DEFAULT_BINS = 12
#: Wind above which agrifly refuses to plan spraying (m/s): commercial spray drones stop at about 6 m/s.
DEFAULT_MAX_WIND = 6.0


#: The strongest wind (m/s) accepted: a hurricane's; no one sprays in it, and far beyond, the drift overflows.
MAX_WIND_MPS = 70.0


@dataclass(frozen=True)
class Wind:
    """A uniform wind.

    Parameters
    ----------
    speed_mps : float
        Speed (m/s, >= 0).
    from_deg : float
        Direction the wind blows *from*, degrees clockwise from north (meteorological).
    """

    speed_mps: float
    from_deg: float = 0.0

    def __post_init__(self):
        s = float(require_finite("wind speed", self.speed_mps))
        if not 0 <= s <= MAX_WIND_MPS:  # 1e308 had overflowed the drift and failed with an IndexError
            raise AgriflyInputError(f"the wind speed must lie in [0, {MAX_WIND_MPS:g}] m/s, got {s:g}")
        require_finite("wind direction", self.from_deg)
        as_floats(self, "speed_mps", "from_deg")

    @classmethod
    def parse(cls, text: str | None, what: str = "the wind SPEED,FROM_DEG (m/s, degrees from north)") -> Wind | None:
        """``SPEED,FROM_DEG`` (m/s, degrees clockwise from north, taken modulo 360) -> a wind; None -> None."""
        if text is None:
            return None
        speed, direction = comma_numbers(text, 2, what)
        return cls(speed, direction % 360.0 if math.isfinite(direction) else direction)

    @property
    def toward(self) -> np.ndarray:
        """Unit vector (east, north) the wind blows toward."""
        a = math.radians(self.from_deg)
        return np.array([-math.sin(a), -math.cos(a)])

    @property
    def velocity(self) -> np.ndarray:
        return self.speed_mps * self.toward

    def to_dict(self) -> dict:
        return {"speed_mps": self.speed_mps, "from_deg": self.from_deg,
                "toward_vector": [float(v) for v in self.toward]}


def droplet_vmd(value) -> tuple[float, str]:
    """A volume median diameter in um (a number) or a spray class name (``fine``, ``medium``, ...)
    -> (VMD in um, description); one line on a mistake."""
    key = str(value).strip().lower().replace("_", "-").replace(" ", "-")
    if key in SPRAY_CLASSES:
        return SPRAY_CLASSES[key], f"{key} (indicative VMD {SPRAY_CLASSES[key]:g} um)"
    try:
        vmd = float(key)
    except ValueError:
        raise AgriflyInputError(f"the droplet VMD: expected microns or one of {', '.join(SPRAY_CLASSES)}, "
                                f"got {value!r}") from None
    if not (10.0 <= vmd <= 2000.0):
        raise AgriflyInputError(f"the droplet VMD must lie between 10 and 2000 um, got {vmd:g}")
    return vmd, f"VMD {vmd:g} um"


def settling_velocity(diameter_m) -> np.ndarray:
    """Terminal velocity (m/s) of water droplets in still air (module docstring), shape of the input."""
    d = np.atleast_1d(np.asarray(diameter_m, dtype=float))
    if np.any(d <= 0):
        raise AgriflyInputError("droplet diameters must be > 0")
    buoyant = (RHO_WATER - RHO_AIR) * G

    def excess(v):  # weight minus drag, per unit volume scale
        re = RHO_AIR * v * d / MU_AIR
        cd = np.where(re < 1000, 24.0 / np.maximum(re, 1e-300) * (1 + 0.15 * re**0.687), 0.44)
        return buoyant * d - 0.75 * cd * RHO_AIR * v * v

    lo, hi = np.zeros_like(d), np.full_like(d, 100.0)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        up = excess(np.maximum(mid, 1e-12)) > 0
        lo, hi = np.where(up, mid, lo), np.where(up, hi, mid)
    v = 0.5 * (lo + hi)
    return v.reshape(np.shape(diameter_m)) if np.ndim(diameter_m) else v[0]


def stokes_velocity(diameter_m) -> np.ndarray:
    """Stokes' law ``(rho_w - rho_a) g d^2 / (18 mu)`` (m/s)."""
    d = np.asarray(diameter_m, dtype=float)
    return (RHO_WATER - RHO_AIR) * G * d * d / (18.0 * MU_AIR)


@dataclass(frozen=True)
class Spectrum:
    """Equal-volume classes of a log-normal droplet spectrum."""

    vmd_um: float = SPRAY_CLASSES[DEFAULT_CLASS]
    gsd: float = DEFAULT_GSD
    bins: int = DEFAULT_BINS

    def __post_init__(self):
        # the command line's rule (droplet_vmd), for every caller: a NaN or 0.001 um VMD had scored 0 L/ha
        for name, value in (("vmd_um", self.vmd_um), ("gsd", self.gsd), ("bins", self.bins)):
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise AgriflyInputError(f"the spectrum's {name} must be a number, got {value!r}")
        if not 10.0 <= self.vmd_um <= 2000.0:
            raise AgriflyInputError(f"the droplet VMD must lie between 10 and 2000 um, got {self.vmd_um:g}")
        if not self.gsd >= 1.0:
            raise AgriflyInputError(f"the spectrum's geometric standard deviation must be >= 1, got {self.gsd:g}")
        if not (float(self.bins).is_integer() and self.bins >= 1):
            raise AgriflyInputError(f"the spectrum needs a whole number of classes, at least one, got {self.bins!r}")
        object.__setattr__(self, "bins", int(self.bins))

    @property
    def diameters_m(self) -> np.ndarray:
        from scipy.stats import (
            norm,  # lazy: scipy, loaded when a droplet spectrum is used
        )

        z = norm.ppf((np.arange(self.bins) + 0.5) / self.bins)
        return self.vmd_um * 1e-6 * self.gsd ** z

    @cached_property
    def settling_mps(self) -> np.ndarray:
        """Settling velocity (m/s) of each class (computed once; read-only, as the spectrum is frozen)."""
        v = settling_velocity(self.diameters_m)
        v.flags.writeable = False
        return v

    @property
    def fractions(self) -> np.ndarray:
        return np.full(self.bins, 1.0 / self.bins)

    def to_dict(self) -> dict:
        d = self.diameters_m
        return {"vmd_um": self.vmd_um, "gsd": self.gsd, "classes": self.bins,
                "diameters_um": [float(v) for v in d * 1e6],
                "settling_mps": [float(v) for v in self.settling_mps]}


@dataclass(frozen=True)
class Weather:
    """The air a mission sprays in: the wind, the droplet spectrum, and the wind it may be flown in.

    Parameters
    ----------
    wind : Wind, optional
        None: still air.
    spectrum : Spectrum
        The droplets (default medium).
    max_wind_mps : float or None
        Spraying is refused above this wind (default :data:`DEFAULT_MAX_WIND`); None for no
        limit (an evaluation of what would happen).
    """

    wind: Wind | None = None
    spectrum: Spectrum = field(default_factory=Spectrum)
    max_wind_mps: float | None = DEFAULT_MAX_WIND

    def __post_init__(self):
        require_type("wind", self.wind, (Wind, type(None)))
        require_type("spectrum", self.spectrum, Spectrum)
        # nothing the user gave is silently ignored: these act on a wind only (a spectrum on one that blows:
        # a 0 m/s wind had let it pass unwarned once the evaluation trusted this warning, a review)
        if not self.windy and self.spectrum != Spectrum():
            warnings.warn(f"the droplet spectrum (VMD {self.spectrum.vmd_um:g} um) does nothing in still air: "
                          "droplets drift only in a wind")
        if self.wind is None and self.max_wind_mps not in (None, DEFAULT_MAX_WIND):
            warnings.warn(f"the wind limit of {self.max_wind_mps:g} m/s does nothing without a wind")
        if self.max_wind_mps is not None:
            limit = float(require_finite("the wind limit", self.max_wind_mps))
            if limit < 0:
                raise AgriflyInputError(f"the wind limit must be >= 0 m/s, got {limit:g}")
            if self.wind is not None and self.wind.speed_mps > limit:
                raise AgriflyInputError(f"the wind {self.wind.speed_mps:g} m/s exceeds the spraying limit {limit:g} m/s; "
                                        "agrifly evaluate can still report what would happen")

    @property
    def windy(self) -> bool:
        """Whether any wind blows (the deposit then drifts)."""
        return self.wind is not None and self.wind.speed_mps > 0


def drift_distances(xy: np.ndarray, release_agl: np.ndarray, terrain, wind: Wind, spectrum: Spectrum) -> np.ndarray:
    """Downwind landing distance (m) of each class from each release point: ``(bins, M)``.

    ``inf`` where the class is carried off (module docstring).
    """
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    h = np.maximum(np.asarray(release_agl, dtype=float).reshape(-1), 0.0)
    if wind.speed_mps == 0:
        return np.zeros((spectrum.bins, len(xy)))
    v = spectrum.settling_mps[:, None]  # (K, 1)
    u = wind.speed_mps
    s0 = u * h[None, :] / v  # flat ground
    w = wind.toward
    ground0 = height_clamped(terrain, xy[:, 0], xy[:, 1])[None, :]
    far = xy[None, :, :] + s0[..., None] * w
    ground1 = height_clamped(terrain, far[..., 0], far[..., 1])
    slope = np.where(s0 > 1e-9, (ground1 - ground0) / np.maximum(s0, 1e-9), 0.0)
    denom = v / u + slope
    with np.errstate(divide="ignore"):
        s = np.where(denom > 0, h[None, :] / np.where(denom > 0, denom, 1.0), np.inf)
    return np.where(s > MAX_DRIFT_M, np.inf, s)


def widened_swath(swath_m, distance_m, sin_cross=1.0) -> np.ndarray:
    """FWHM (m) across a pass of a deposit spread along the wind over ``distance_m`` of drift;
    ``sin_cross`` is the sine of the angle between the wind and the pass."""
    spread = 2.3548200450309493 * DISPERSION * np.asarray(distance_m) * np.abs(np.asarray(sin_cross, float))
    return np.sqrt(np.asarray(swath_m, float) ** 2 + spread**2)


def release_distances(path: np.ndarray, terrain, wind: Wind, spectrum: Spectrum) -> np.ndarray:
    """:func:`drift_distances` of a sampled path's samples ``(M, 3)``, released at their height above the
    ground: ``(bins, M)``."""
    agl = path[:, 2] - height_clamped(terrain, path[:, 0], path[:, 1])
    return drift_distances(path[:, :2], agl, terrain, wind, spectrum)


def mean_landing_m(distances: np.ndarray) -> np.ndarray:
    """The mean landing distance (m) of each release's droplet classes not carried off (0 where every class
    is), ``distances`` ``(bins, ...)``: the shift a pass is counted at where its spray lands."""
    finite = np.isfinite(distances)
    return np.where(finite, distances, 0.0).sum(axis=0) / np.maximum(finite.sum(axis=0), 1)


def drifted_deposition(path, grid, swath_m, flow_lpm: float, airspeed_mps: float, terrain, wind: Wind | None,
                       spectrum: Spectrum | None = None, profile: str = "gaussian", spray=None, distances=None):
    """Deposit (L/ha) of a sampled path under wind, and the drift figures.

    Parameters
    ----------
    path : ndarray, shape (M, 3)
    grid : CoverageGrid
    swath_m : float or ndarray (M,)
    flow_lpm, airspeed_mps : float
    terrain : Terrain
        Gives the release heights and the ground along the drift lines.
    wind : Wind or None
        None or speed 0: exactly :func:`agrifly.spray.deposition`.
    spectrum : Spectrum, optional
    spray : ndarray of bool (M,), optional
        Sprayer state per sample (default: always on).
    distances : ndarray (bins, M), optional
        The samples' :func:`drift_distances`, where the caller has them already.

    Returns
    -------
    dose : ndarray (ny, nx)
    figures : dict
        ``distances`` ((bins, M) landing distances), ``carried_off_share``, ``spray_s`` (the time spraying, over
        the ground: the liquid released is the flow times it).
    """
    path = np.asarray(path, dtype=float)
    swath = np.broadcast_to(np.asarray(swath_m, dtype=float), (len(path),))
    on = np.ones(len(path) - 1, bool) if spray is None else np.asarray(spray, bool)[:-1]
    if wind is None or wind.speed_mps == 0:
        seconds = np.linalg.norm(np.diff(path, axis=0), axis=1) / airspeed_mps
        return deposition(path, grid, swath, flow_lpm, airspeed_mps, profile), {
            "distances": None, "carried_off_share": 0.0, "spray_s": float(seconds[on].sum())}
    spectrum = spectrum or Spectrum()
    dist = release_distances(path, terrain, wind, spectrum) if distances is None else distances
    dose = np.zeros(grid.shape)
    lost = np.isinf(dist)
    seconds = _flown_times(path, airspeed_mps, wind, on)
    spray_s = float(seconds[on].sum())
    base = 0.5 * (swath[:-1] + swath[1:]) / 2.3548200450309493
    on = on & (base > 0)  # a segment of no swath sprays nothing, as in :func:`~agrifly.spray.deposit.deposition`
    for k, frac in enumerate(spectrum.fractions):
        s = np.where(lost[k], 0.0, dist[k])
        moved = path[:, :2] + s[:, None] * wind.toward
        # each segment's release lands as a Gaussian puff at its moved midpoint: the profile's sigma all
        # round, plus the turbulent spread along the wind; puffs closer than sigma add up to the pass's
        # cross profile, and each puff's mass is exact
        mass = flow_lpm / 60.0 * frac * seconds  # litres released over each segment: its time over the ground
        mid = 0.5 * (moved[:-1] + moved[1:])
        keep = on & ~lost[k, :-1] & ~lost[k, 1:]
        along = DISPERSION * 0.5 * (s[:-1] + s[1:])
        dose += _puffs(grid, mid[keep], base[keep], along[keep], wind.toward, mass[keep])
    # the share of the litres released that never lands: each class's mass share over the segments it is lost on,
    # weighed by their time (a plain mean over samples had weighed a slow pass as a fast one)
    lost_s = sum(frac * float(seconds[on & (lost[k, :-1] | lost[k, 1:])].sum())
                 for k, frac in enumerate(spectrum.fractions))
    released_s = float(seconds[on].sum())
    carried = lost_s / released_s if released_s > 0 else 0.0  # a sprayer never on carries nothing off
    return dose, {"distances": dist, "carried_off_share": carried, "spray_s": spray_s}


def _flown_times(path, airspeed_mps: float, wind: Wind, on=None) -> np.ndarray:
    """The time (s) each segment of ``path`` ``(N, 3)`` is flown in ``wind`` at ``airspeed_mps``
    (:func:`~agrifly.flight.aircraft.segment_times_s`); refused where a segment sprayed (``on``, default every
    one) cannot be flown: the wind outruns the aircraft along it."""
    t = segment_times_s(path, airspeed_mps, wind.velocity)
    if not np.all(np.isfinite(t if on is None else t[on])):
        raise AgriflyInputError(f"a {wind.speed_mps:g} m/s wind outruns the aircraft on part of the path: the "
                                f"{airspeed_mps:g} m/s airspeed, less what its climb or dive there takes, cannot hold "
                                "the track against it")
    return t


def _puffs(grid, centres: np.ndarray, sigma: np.ndarray, sigma_wind: np.ndarray, toward: np.ndarray,
           litres: np.ndarray) -> np.ndarray:
    """Deposit (L/ha) of Gaussian puffs of ``litres`` each: covariance ``sigma^2 I + sigma_wind^2 w w^T``
    (``w`` the wind's unit vector), over the cells within 5 standard deviations."""
    out = np.zeros(grid.shape)
    b, c = grid.bounds, grid.cell_m
    wx, wy = float(toward[0]), float(toward[1])
    for (x, y), s0, sw, q in zip(centres, sigma, sigma_wind, litres):
        s_w = math.sqrt(s0 * s0 + sw * sw)  # along the wind
        r = 5.0 * s_w
        i0, i1 = max(0, int((x - r - b.xmin) / c)), min(grid.nx, int((x + r - b.xmin) / c) + 2)
        j0, j1 = max(0, int((y - r - b.ymin) / c)), min(grid.ny, int((y + r - b.ymin) / c) + 2)
        if i0 >= i1 or j0 >= j1:
            continue
        dx = (b.xmin + (np.arange(i0, i1) + 0.5) * c - x)[None, :]
        dy = (b.ymin + (np.arange(j0, j1) + 0.5) * c - y)[:, None]
        along = dx * wx + dy * wy
        across = -dx * wy + dy * wx
        g = np.exp(-0.5 * ((along / s_w) ** 2 + (across / s0) ** 2))
        out[j0:j1, i0:i1] += (q / (2 * np.pi * s_w * s0) * 1e4) * g  # litres per m^2 -> L/ha
    return out


def drift_report(distances, spray=None) -> dict:
    """Mass-weighted drift figures: mean and 90th-percentile landing distance, carried-off share."""
    if distances is None:
        return {"mean_drift_m": 0.0, "p90_drift_m": 0.0, "carried_off_share": 0.0}
    d = np.asarray(distances, float)
    if spray is not None:
        d = d[:, np.asarray(spray, bool)]
    if d.size == 0:  # nothing sprayed: nothing drifts
        return {"mean_drift_m": None, "p90_drift_m": None, "carried_off_share": 0.0}
    finite = d[np.isfinite(d)]
    if finite.size == 0:
        return {"mean_drift_m": None, "p90_drift_m": None, "carried_off_share": 1.0}
    return {"mean_drift_m": float(finite.mean()), "p90_drift_m": float(np.percentile(finite, 90)),
            "carried_off_share": float(np.mean(~np.isfinite(d)))}


def mass_balance(dose, grid, target, released_l: float, carried_off_share: float, dosed_lpha: float) -> dict:
    """Where the released liquid went (L): on the target, elsewhere on the grid, off the grid,
    carried off; and the area outside the target dosed at least ``dosed_lpha`` (m^2)."""
    cell_ha = grid.cell_m ** 2 / 1e4
    on_grid = float(np.sum(dose)) * cell_ha
    inside = np.ones(grid.shape, bool) if target is None else np.asarray(target, bool)
    in_target = float(np.sum(dose[inside])) * cell_ha
    carried = carried_off_share * released_l
    return {"released_l": released_l, "in_target_l": in_target, "outside_target_on_grid_l": on_grid - in_target,
            "off_grid_l": max(0.0, released_l - carried - on_grid), "carried_off_l": carried,
            "outside_target_share": (released_l - in_target) / released_l if released_l > 0 else 0.0,
            "dosed_outside_m2": float(np.count_nonzero((dose >= dosed_lpha) & ~inside)) * grid.cell_m ** 2}


def drifted_passes(grid: CoverageGrid, starts, ends, agl_start, agl_end, count_width_m: float, swath_m: float, *,
                   terrain, wind: Wind, spectrum: Spectrum, flow_lpm: float, airspeed_mps: float,
                   profile: str = "gaussian") -> tuple[np.ndarray, np.ndarray, dict]:
    """Counts, deposit and drift figures of straight runs under wind (module docstring).

    Parameters
    ----------
    starts, ends : ndarray, shape (K, 2)
    agl_start, agl_end : ndarray, shape (K,)
        Release heights above ground at the runs' ends (m).

    Returns
    -------
    counts, dose : ndarray (ny, nx)
    figures : dict
        ``distances`` ((bins, 2K) landing distances at the run ends), ``carried_off_share``
        (mass share that never lands), ``mean_shift_m`` per run.
    """
    a = np.asarray(starts, float).reshape(-1, 2)
    b = np.asarray(ends, float).reshape(-1, 2)
    w = wind.toward
    lengths = np.hypot(*(b - a).T)
    # each run's time and speed over the ground (the wind triangle along it): a run into a headwind takes longer,
    # so it releases more of the flow and leaves more per metre
    ends_xyz = np.zeros((2 * len(a), 3))
    ends_xyz[0::2, :2], ends_xyz[1::2, :2] = a, b
    runs = np.arange(max(0, 2 * len(a) - 1)) % 2 == 0  # a0-b0, b0-a1 (between runs: not sprayed), a1-b1, ...
    run_s = _flown_times(ends_xyz, airspeed_mps, wind, runs)[0::2] if len(a) else np.zeros(0)
    ground = np.divide(lengths, run_s, out=np.full(len(a), float(airspeed_mps)), where=lengths > 0)
    da = drift_distances(a, agl_start, terrain, wind, spectrum)  # (bins, K)
    db = drift_distances(b, agl_end, terrain, wind, spectrum)
    dose = np.zeros(grid.shape)
    lost_mass = 0.0
    direction = (b - a) / np.maximum(lengths, 1e-12)[:, None]
    sin_cross = np.abs(direction[:, 0] * w[1] - direction[:, 1] * w[0])  # |pass x wind|
    for k, frac in enumerate(spectrum.fractions):
        ok = np.isfinite(da[k]) & np.isfinite(db[k])
        lost_mass += frac * float(np.sum(run_s[~ok]))
        if ok.any():
            width = widened_swath(swath_m, 0.5 * (da[k, ok] + db[k, ok]), sin_cross[ok])
            a_k, b_k = a[ok] + da[k, ok, None] * w, b[ok] + db[k, ok, None] * w
            # the class lands along a line as long as the run only where its ends drift alike (a run along the
            # wind rising or falling over the ground lands stretched or shrunk): laid down at its length over the
            # run's time, so that it holds the litres released, flow x time (it had held flow x time x its
            # length over the run's, and a cover in wind had landed more than it released)
            moved = np.hypot(*(b_k - a_k).T)
            speed = np.divide(moved, run_s[ok], out=ground[ok].copy(), where=(moved > 0) & (run_s[ok] > 0))
            _, part = straight_passes(grid, a_k, b_k, count_width_m, width, flow_lpm=flow_lpm * frac,
                                      airspeed_mps=speed, profile=profile)
            dose += part
    both = np.concatenate([da, db], axis=1)
    mean = mean_landing_m(0.5 * (da + db))  # (K,): a run whose every class is carried off is not shifted
    counts, _ = straight_passes(grid, a + mean[:, None] * w, b + mean[:, None] * w, count_width_m, swath_m,
                                flow_lpm=flow_lpm, airspeed_mps=ground, profile=profile)
    total = float(np.sum(run_s))
    return counts, dose, {"distances": both, "carried_off_share": lost_mass / total if total > 0 else 0.0,
                          "mean_shift_m": mean}


def release_heights(path, terrain, a_idx, b_idx) -> tuple[np.ndarray, np.ndarray]:
    """Heights above ground (m) of a path at the start and end samples of its spray runs."""
    agl = path[:, 2] - height_clamped(terrain, path[:, 0], path[:, 1])
    return agl[a_idx], agl[b_idx]
