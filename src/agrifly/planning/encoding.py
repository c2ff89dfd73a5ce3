"""Path encoding: decision vectors -> control nodes -> a smooth sampled 3D path (batched).

The encoding generalises the public MATLAB code the paper's costs match (docs/design.md
item 2): there, node x's were fixed at even spacing and the decision vector held the
nodes' y's and z's.  Here the ``n_nodes`` control nodes sit at fixed *stations*
``s_k = k / (n_nodes + 1)`` along the horizontal start-end line; each node has two
decision variables:

* a cross-track offset ``c_k`` (m), perpendicular to the start-end line, to the left
  when looking from start to end;
* a height above ground ``h_k`` (m) at the node's horizontal position.

Decision vector layout (``D = 2 * n_nodes``): ``[c_1 .. c_n, h_1 .. h_n]``.

The offsets and the heights (converted to altitudes ``z = terrain + h``) are
interpolated by a natural cubic spline in the station parameter ``s`` through
``s = 0`` (start, offset 0) and ``s = 1`` (end, offset 0), and sampled at
``n_samples`` evenly spaced ``s``.  The along-track coordinate is therefore exactly
linear in ``s``; the first and last samples are exactly the start and end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import AgriflyInputError, require_finite, require_int_at_least, require_range
from ..flight.aircraft import FixedWing
from ..flight.geometry import along_track
from ..flight.vertical import flyable_profile, pin_ends, safe_floor, smooth_track
from ..terrain.base import Terrain, height_clamped

#: Default number of control nodes (decision dimension is twice this).
DEFAULT_NODES = 5
#: Default number of samples along the path (the "nodes" of Eq. 2-5).
DEFAULT_SAMPLES = 100


def natural_spline_basis(knots: np.ndarray, at: np.ndarray) -> np.ndarray:
    """Matrix mapping knot values to natural-cubic-spline values.

    Parameters
    ----------
    knots : ndarray, shape (K,)
        Strictly increasing knot positions, K >= 2.
    at : ndarray, shape (M,)
        Where to evaluate, within ``[knots[0], knots[-1]]``.

    Returns
    -------
    ndarray, shape (M, K)
        ``B`` with ``spline(at) = B @ values`` for any knot values (zero second
        derivative at both ends).  Rows at the end knots are exact unit vectors.
    """
    knots = np.asarray(knots, dtype=float)
    at = np.asarray(at, dtype=float)
    k = knots.size
    h = np.diff(knots)
    # second derivatives m = S @ y, with m_0 = m_{K-1} = 0 (natural end conditions)
    second = np.zeros((k, k))
    if k > 2:
        a = np.zeros((k - 2, k - 2))
        c = np.zeros((k - 2, k))
        for i in range(1, k - 1):
            r = i - 1
            a[r, r] = 2.0 * (h[i - 1] + h[i])
            if r > 0:
                a[r, r - 1] = h[i - 1]
            if r < k - 3:
                a[r, r + 1] = h[i]
            c[r, i - 1] += 6.0 / h[i - 1]
            c[r, i] += -6.0 / h[i - 1] - 6.0 / h[i]
            c[r, i + 1] += 6.0 / h[i]
        second[1:-1] = np.linalg.solve(a, c)
    seg = np.clip(np.searchsorted(knots, at, side="right") - 1, 0, k - 2)
    s0, s1, hs = knots[seg], knots[seg + 1], h[seg]
    left = (s1 - at) / hs
    right = (at - s0) / hs
    eye = np.eye(k)
    basis = (
        left[:, None] * eye[seg] + right[:, None] * eye[seg + 1]
        + ((left**3 - left) * hs**2 / 6.0)[:, None] * second[seg]
        + ((right**3 - right) * hs**2 / 6.0)[:, None] * second[seg + 1]
    )
    basis[np.isclose(at, knots[0], rtol=0, atol=1e-15)] = eye[0]
    basis[np.isclose(at, knots[-1], rtol=0, atol=1e-15)] = eye[-1]
    return basis


def apply_basis(basis: np.ndarray, values: np.ndarray) -> np.ndarray:
    """``values (..., K) -> (..., M)`` through ``basis (M, K)``.

    Accumulates knot by knot (K is small) so that the result for one path does not
    depend on how many paths are batched with it (BLAS matmul may reorder sums).
    """
    out = np.zeros(values.shape[:-1] + (basis.shape[0],))
    for k in range(basis.shape[1]):
        out = out + values[..., k, None] * basis[:, k]
    return out


@dataclass(frozen=True)
class PathEncoding:
    """Decision vector <-> sampled path for one mission (start, end) over a terrain.

    Parameters
    ----------
    terrain : Terrain
        The map; start, end and control nodes lie inside its bounds.
    start, end : array_like, shape (3,)
        ``(x, y, z)`` in metres, z above the terrain datum.  Must differ horizontally.
    n_nodes : int
        Control nodes between start and end (>= 1). Default 5, so ``D = 10``.
    n_samples : int
        Samples of the sampled path including start and end (>= 3). Default 100.
    height_bounds : (float, float)
        Range of the per-node height above ground (m). Default ``(8, 30)``, the default
        aircraft's spraying band.

    Attributes
    ----------
    lower, upper : ndarray, shape (D,)
        Decision bounds.  Each offset's range keeps its node inside the map.
    """

    terrain: Terrain
    start: np.ndarray
    end: np.ndarray
    n_nodes: int = DEFAULT_NODES
    n_samples: int = DEFAULT_SAMPLES
    height_bounds: tuple[float, float] = (8.0, 30.0)
    hazards: object = None  # agrifly.flight.hazards.Hazards: obstacles, no-fly zones, coarse-cell maxima
    lower: np.ndarray = field(init=False, repr=False)
    upper: np.ndarray = field(init=False, repr=False)
    stations: np.ndarray = field(init=False, repr=False)
    sample_stations: np.ndarray = field(init=False, repr=False)
    basis: np.ndarray = field(init=False, repr=False)
    normal: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731 (frozen dataclass)
        start = require_finite("start", self.start).reshape(-1)
        end = require_finite("end", self.end).reshape(-1)
        if start.shape != (3,) or end.shape != (3,):
            raise AgriflyInputError("start and end must be three numbers x,y,z")
        n_nodes = require_int_at_least("n_nodes", self.n_nodes, 1)
        n_samples = require_int_at_least("n_samples", self.n_samples, 3)
        lo_h, hi_h = require_range("height_bounds (m above ground)", self.height_bounds, 0.0)
        b = self.terrain.bounds
        for label, p in (("start", start), ("end", end)):
            if not bool(b.contains(p[0], p[1])):
                raise AgriflyInputError(
                    f"{label} ({p[0]:g}, {p[1]:g}) is outside the map "
                    f"(x in [{b.xmin:g}, {b.xmax:g}], y in [{b.ymin:g}, {b.ymax:g}])"
                )
        delta = end[:2] - start[:2]
        dist = float(np.hypot(*delta))
        if dist < 1e-6:
            raise AgriflyInputError("start and end must differ horizontally")
        along = delta / dist
        normal = np.array([-along[1], along[0]])
        stations = np.arange(1, n_nodes + 1) / (n_nodes + 1)
        # offset range keeping each node p_k + t * normal inside the map
        base = start[:2] + stations[:, None] * delta
        t_lo = np.full(n_nodes, -np.inf)
        t_hi = np.full(n_nodes, np.inf)
        for axis, (lo, hi) in enumerate(((b.xmin, b.xmax), (b.ymin, b.ymax))):
            nv = normal[axis]
            if abs(nv) > 1e-12:
                a1 = (lo - base[:, axis]) / nv
                a2 = (hi - base[:, axis]) / nv
                t_lo = np.maximum(t_lo, np.minimum(a1, a2))
                t_hi = np.minimum(t_hi, np.maximum(a1, a2))
        set_("start", start)
        set_("end", end)
        set_("n_nodes", n_nodes)
        set_("n_samples", n_samples)
        set_("height_bounds", (lo_h, hi_h))
        set_("normal", normal)
        set_("stations", stations)
        set_("lower", np.concatenate([t_lo, np.full(n_nodes, lo_h)]))
        set_("upper", np.concatenate([t_hi, np.full(n_nodes, hi_h)]))
        knots = np.concatenate([[0.0], stations, [1.0]])
        samples = np.linspace(0.0, 1.0, n_samples)
        set_("sample_stations", samples)
        set_("basis", natural_spline_basis(knots, samples))

    @property
    def layout(self) -> str:
        """What the decision vector holds, in order (``summary.json``'s ``encoding.layout``)."""
        return "cross-track offsets c_1..c_n (m, left of start->end), then heights above ground h_1..h_n (m)"

    @property
    def dim(self) -> int:
        """Decision dimension ``D = 2 * n_nodes``."""
        return 2 * self.n_nodes

    def _split(self, X) -> tuple[np.ndarray, np.ndarray]:
        X = np.asarray(X, dtype=float)
        if X.shape[-1:] != (self.dim,):
            raise AgriflyInputError(f"decision vectors must end in dimension {self.dim}, got shape {X.shape}")
        return X[..., : self.n_nodes], X[..., self.n_nodes : 2 * self.n_nodes]  # then any subclass's own genes

    def nodes(self, X) -> np.ndarray:
        """Control nodes including start and end.

        Parameters
        ----------
        X : array_like, shape (..., D)

        Returns
        -------
        ndarray, shape (..., n_nodes + 2, 3)
            ``(x, y, z)`` per node, z = terrain height + decision height.
        """
        offsets, heights = self._split(X)
        delta = self.end[:2] - self.start[:2]
        xy = (
            self.start[:2] + self.stations[:, None] * delta
            + offsets[..., :, None] * self.normal
        )
        z = height_clamped(self.terrain, xy[..., 0], xy[..., 1]) + heights
        inner = np.concatenate([xy, z[..., None]], axis=-1)
        lead = inner.shape[:-2]
        first = np.broadcast_to(self.start, lead + (1, 3))
        last = np.broadcast_to(self.end, lead + (1, 3))
        return np.concatenate([first, inner, last], axis=-2)

    @property
    def formulation(self) -> str:
        """``"paper"``: the spline through the nodes is the path (the paper's formulation)."""
        return "paper"

    def cross_track(self, offsets) -> np.ndarray:
        """Spline of the cross-track offsets at the samples: ``(..., n) -> (..., M)`` (m)."""
        zeros = np.zeros(np.shape(offsets)[:-1] + (1,))
        return apply_basis(self.basis, np.concatenate([zeros, offsets, zeros], axis=-1))

    def track(self, cross) -> tuple[np.ndarray, np.ndarray]:
        """Horizontal samples ``x, y`` (each ``(..., M)``) of cross-track offsets ``(..., M)``."""
        s = self.sample_stations
        delta = self.end[:2] - self.start[:2]
        x = self.start[0] + s * delta[0] + cross * self.normal[0]
        y = self.start[1] + s * delta[1] + cross * self.normal[1]
        for arr, k in ((x, 0), (y, 1)):  # exact end points
            arr[..., 0] = self.start[k]
            arr[..., -1] = self.end[k]
        return x, y

    def decode_parts(self, X) -> tuple:
        """``x, y, z`` (each ``(..., M)``), the formulation's own violation ``(...)``, and
        the ground height under the samples ``(..., M)`` when the decoding computed it
        (else None).

        The paper's formulation has no violation of its own (zeros) and does not look
        at the ground between nodes; see :class:`TerrainFollowingEncoding`.
        """
        offsets, _ = self._split(X)
        x, y = self.track(self.cross_track(offsets))
        alt = apply_basis(self.basis, self.nodes(X)[..., 2])  # (..., M)
        alt[..., 0] = self.start[2]
        alt[..., -1] = self.end[2]
        return x, y, alt, np.zeros(x.shape[:-1]), None

    def decode_components(self, X) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Like :meth:`decode`, as three arrays ``x, y, z`` each shaped ``(..., n_samples)``."""
        return self.decode_parts(X)[:3]

    def decode(self, X) -> np.ndarray:
        """Sampled path of each decision vector.

        Parameters
        ----------
        X : array_like, shape (..., D)

        Returns
        -------
        ndarray, shape (..., n_samples, 3)
            Samples ``(x, y, z)`` in metres; sample 0 is ``start``, the last is ``end``.
        """
        return np.stack(self.decode_components(X), axis=-1)


#: Radius of the derived path's horizontal and vertical curves, as a multiple of R_min.
#: Both curvatures at 1/(1.5 R_min) combine to a 3D turn within R_min
#: (sqrt(2) / 1.5 = 0.94); see :class:`TerrainFollowingEncoding`.
CURVE_RADIUS_FACTOR = 1.5


@dataclass(frozen=True)
class TerrainFollowingEncoding(PathEncoding):
    """The terrain-following formulation: the path is derived so that it can be flown.

    The decision vector is the paper's (cross-track offsets, then heights above
    ground per node, ``D = 2 n_nodes``), and so are the bounds, but the paper's path
    through the nodes is only the *wanted* one: the path flies the lowest profile at
    or above it that the aircraft can fly (:mod:`agrifly.profile`):

    1. the offset spline is smoothed to curves of radius
       ``CURVE_RADIUS_FACTOR * R_min`` (:func:`~agrifly.profile.smooth_track`),
       and its end points kept on the mission's;
    2. the floor is ``max(z(s), ground + min_clearance + CLEARANCE_MARGIN_M)``, and
       above wires, masts and coarse cells' maxima (:class:`agrifly.flight.hazards.Hazards`),
       ``z(s)`` the paper's altitude spline through the nodes (ground at a node plus
       its height) and the end points, pinned to the start and end altitudes;
    3. the lowest profile over the floor within the climb and dive limits, less
       ``GRADIENT_MARGIN_DEG`` (:func:`~agrifly.profile.lowest_slope_profile`);
    4. pull-ups and push-overs rounded to the same radius
       (:func:`~agrifly.profile.smooth_profile`), ends pinned
       (:func:`~agrifly.profile.pin_ends`).

    A route over which no such profile exists (terrain that rises faster than the
    aircraft can climb out of the start, or falls toward the end) has its end points
    raised by step 3; the raise (m) is this formulation's violation, and the path is
    then pinned back to the end points, where the usual checks see the too steep
    legs.  The path may rise above the spraying band where the terrain demands it,
    up to the aircraft's ceiling ``max_agl_m`` (checked and penalised like the other
    limits).

    Parameters
    ----------
    aircraft : FixedWing
        The limits the derived path is built to respect.
    Other parameters as :class:`PathEncoding`.
    """

    aircraft: FixedWing = field(default_factory=FixedWing)

    @property
    def formulation(self) -> str:
        return "terrain-following"

    def end_raises(self, X) -> tuple[np.ndarray, np.ndarray]:
        """How far (m) the start and the end would have to rise for a flyable profile to
        exist over each vector's track: 0 and 0 where one exists.  Shapes ``(...)``."""
        return self._derive(X)[3:5]

    def decode_parts(self, X):
        x, y, z, up_start, up_end, ground = self._derive(X)
        return x, y, z, up_start + up_end, ground

    def seed_routes(self) -> np.ndarray:
        """Structured starting points: routes that swing left or right of the direct line.

        Offset shapes ``A phi(s)`` at the node stations: one swing peaking at a quarter,
        half and three quarters of the way (``phi = sin(pi s^q)`` with ``q`` chosen so),
        amplitudes of 1/3, 2/3 and all of the offset range on either side, the direct
        line, and S-shaped routes ``A sin(2 pi s)`` of half and all of the range on
        either side (23 in all).  Node heights at the bottom of their range: the lowest
        wanted profile, which the derivation raises where the terrain demands.  Clipped
        to the bounds.  Optimisers put them in the first rows of their initial
        population (:meth:`agrifly.optimizers.Search.seeded`), so that every search
        starts with each way around the terrain represented.

        Returns
        -------
        ndarray, shape (23, D)
        """
        st = self.stations
        n = self.n_nodes
        reach = max(float(np.max(self.upper[:n])), float(-np.min(self.lower[:n])), 1e-9)
        shapes = [np.sin(np.pi * st ** (math.log(0.5) / math.log(peak))) for peak in (0.25, 0.5, 0.75)]
        offsets = [np.zeros(n)]
        offsets += [a * reach * shape for shape in shapes for a in (-1.0, -2 / 3, -1 / 3, 1 / 3, 2 / 3, 1.0)]
        offsets += [a * reach * np.sin(2 * np.pi * st) for a in (-1.0, -0.5, 0.5, 1.0)]
        X = np.array([np.concatenate([o, np.full(n, self.height_bounds[0])]) for o in offsets])
        return np.clip(X, self.lower[:2 * n], self.upper[:2 * n])

    @property
    def curve_radius_m(self) -> float:
        return CURVE_RADIUS_FACTOR * self.aircraft.r_min_m

    @property
    def sample_spacing_m(self) -> float:
        """Horizontal spacing (m) of the samples of the straight start-end line."""
        return float(np.hypot(*(self.end[:2] - self.start[:2]))) / (self.n_samples - 1)

    def _window(self, gradient: float) -> int:
        """Samples each side one convolution of the envelope can reach on data of gradient
        at most ``G``: the sup-convolution's maximiser lies ``2 R G`` away (the
        inf-convolution's ``R G``), plus one sample."""
        return max(1, min(self.n_samples, math.ceil(2.0 * self.curve_radius_m * gradient / self.sample_spacing_m) + 1))

    def _derive(self, X):
        """``x, y, z`` (each ``(..., M)``) and the start's and end's raises ``(...)``."""
        X = np.asarray(X, dtype=float)
        lead = X.shape[:-1]
        x, y, z, up_start, up_end, ground = self._derive_rows(X.reshape(-1, X.shape[-1]) if X.ndim != 2 else X)
        m = x.shape[-1]
        return (x.reshape(lead + (m,)), y.reshape(lead + (m,)), z.reshape(lead + (m,)),
                up_start.reshape(lead), up_end.reshape(lead), ground.reshape(lead + (m,)))

    def _smoothed_track(self, offsets) -> tuple[np.ndarray, np.ndarray]:
        """Step 1: the offset spline smoothed to the curve radius, its ends kept on the mission's:
        ``x, y`` of the samples, each ``(B, M)``."""
        radius = self.curve_radius_m
        along = self.sample_stations * float(np.hypot(*(self.end[:2] - self.start[:2])))
        cross = smooth_track(self.cross_track(offsets), along, radius, self._window(0.3))
        return self.track(pin_ends(cross, along, 0.0, 0.0, 2.0 * radius))

    def _derive_rows(self, X):
        """:meth:`_derive` of vectors ``(B, D)``; also returns the ground under the samples."""
        offsets, _ = self._split(X)
        x, y = self._smoothed_track(offsets)
        # the paper's altitude spline through the nodes (ground at the node + its height)
        return (x, y, *self._profile(x, y, apply_basis(self.basis, self.nodes(X)[..., 2])))

    def _profile(self, x, y, wanted, ground=None):
        """``z, raise_start, raise_end, ground`` over tracks ``x, y`` ``(B, M)``: the flyable profile
        (:func:`~agrifly.flight.vertical.flyable_profile`) over the higher of ``wanted`` and the safe
        floor, its ends pinned to the mission's; ``ground`` the heights under ``x, y`` if known."""
        ground = height_clamped(self.terrain, x, y) if ground is None else ground
        clearance = self.aircraft.min_clearance_m
        floor = np.maximum(wanted, safe_floor(x, y, ground, clearance, self.hazards))
        z, up_start, up_end = flyable_profile(floor, along_track(np.stack([x, y], axis=-1)), self.aircraft,
                                              self.curve_radius_m, z_start=self.start[2], z_end=self.end[2],
                                              spacing_m=self.sample_spacing_m, track=(x, y, clearance, self.hazards))
        return z, up_start, up_end, ground
