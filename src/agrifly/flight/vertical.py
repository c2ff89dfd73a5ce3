"""Paths derived from the decision variables so that they are flyable by construction.

The *terrain-following* formulation (the default of :func:`agrifly.plan`) keeps the
paper's decision variables, a cross-track offset and a height above ground per
control node, but does not fly the raw spline through them.  It derives:

1. **The horizontal track.**  The offset spline ``c(a)`` (``a`` the along-track
   distance) is smoothed by :func:`smooth_track` so that ``|c''| <= 1/R``; the
   track's curvature ``c'' / (1 + c'^2)^(3/2)`` is then at most ``1/R`` too.
2. **A floor.**  The higher of the paper's altitude spline through the nodes and
   the ground under the track plus the minimum clearance (with a margin), pinned to
   the mission's start and end altitudes at the two ends.
3. **The lowest slope-limited profile** over that floor, :func:`lowest_slope_profile`:
   two raise-only passes (forward for the dive limit, backward for the climb
   limit), as QGroundControl's terrain adjustment of survey altitudes does.  Each
   pass is one cumulative maximum: exact and vectorised over any batch.  If the
   passes raise an end point above its fixed altitude, no profile over this track
   can meet the climb or dive limits; by how much is the track's violation.
4. **Rounded pull-ups and push-overs**, :func:`smooth_profile`: the profile is
   raised (never lowered) so that ``|z''| <= 1/R`` in the vertical plane.

Both smoothings use the Lasry-Lions double envelope (Lasry & Lions 1986, "A remark
on regularization in Hilbert spaces", Israel J. Math. 55, 257-266): a
sup-convolution with the parabola ``-(a - b)^2 / (4R)`` followed by an
inf-convolution with ``(a - b)^2 / (2R)``,

    ``E(a) = min_b [ max_c ( z(c) - (b - c)^2 / (4R) ) + (a - b)^2 / (2R) ]``.

``E >= z``, ``-1/R <= E'' <= 1/R`` (sup- then inf-convolution with parameters
``2R > R``), and both convolutions preserve gradient bounds, so the climb and dive
limits of step 3 survive.  On a straight leg of gradient ``g`` the envelope lifts the
profile by ``R g^2 / 2``; :func:`smooth_profile` removes that lift at the fixed end
points by smoothing in frames tilted to the end gradients, and the symmetric
:func:`smooth_track` (the mean of the upper and the lower envelope) leaves straight
legs exactly where they are.

On data whose gradient is at most ``G`` the sup-convolution's maximiser lies within
``2 R G`` of the point and the inf-convolution's minimiser within ``R G``, so the
profile is continued past its ends by two such windows, and the NumPy reference
convolves over one window of neighbours each side.  The combination (3D turn of the path: horizontal and vertical
curvature together) is judged by :func:`agrifly.feasibility.check_path` on the
result, exactly as for any other path.

Every function takes arrays shaped ``(..., M)`` and returns the same shape.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from . import jit

#: Gradient margin (degrees) kept below the climb and dive limits by the derived profile.
GRADIENT_MARGIN_DEG = 0.5
#: Height (m) kept above the minimum clearance by the derived profile.
CLEARANCE_MARGIN_M = 1.0


def lowest_slope_profile(floor, s, climb_tan: float, dive_tan: float) -> np.ndarray:
    """The lowest altitudes ``z >= floor`` with ``-dive_tan <= dz/ds <= climb_tan``.

    Parameters
    ----------
    floor : ndarray, shape (..., M)
        Lowest allowed altitude of each sample (m).
    s : ndarray, shape (..., M) or (M,)
        Along-track horizontal distance of each sample (m), non-decreasing.
    climb_tan, dive_tan : float
        Tangents of the largest climb and dive angles (> 0).

    Returns
    -------
    ndarray, shape (..., M)
        ``z_i = max_j (floor_j - cost of the gradient limit from j to i)``.

    Notes
    -----
    Forward pass (dive): ``z_i = max_{j <= i} (floor_j - dive_tan (s_i - s_j))``, one
    cumulative maximum of ``floor + dive_tan s``.  Backward pass (climb):
    ``z_i = max_{j >= i} (z_j - climb_tan (s_j - s_i))``.  A sample raised in the
    backward pass still meets the dive limit toward the sample that raised it, so
    after both passes both limits hold; both passes only raise, so the result is
    the smallest profile that does.
    """
    floor = np.asarray(floor, dtype=float)
    s = np.broadcast_to(np.asarray(s, dtype=float), floor.shape)
    forward = np.maximum.accumulate(floor + dive_tan * s, axis=-1) - dive_tan * s
    back = np.flip(np.maximum.accumulate(np.flip(forward - climb_tan * s, axis=-1), axis=-1), axis=-1)
    return back + climb_tan * s


def _extended(z, s, k: int, odd: bool = False):
    """``z`` and ``s`` continued ``k`` samples past each end.

    Along the end gradients (straight lines), or with ``odd`` by point reflection
    through each end sample: ``z(s_0 - t) = 2 z(s_0) - z(s_0 + t)``, so that an
    operator that commutes with ``z -> -z`` and with reflection keeps the end values.
    """
    n = z.shape[-1]
    if odd:
        k = min(k, n - 1)
        head = slice(k, 0, -1)
        tail = slice(n - 2, n - 2 - k, -1)
        before = 2.0 * s[..., :1] - s[..., head]
        after = 2.0 * s[..., -1:] - s[..., tail]
        zb = 2.0 * z[..., :1] - z[..., head]
        za = 2.0 * z[..., -1:] - z[..., tail]
        return (np.concatenate([zb, z, za], axis=-1), np.concatenate([before, s, after], axis=-1))
    ds0 = s[..., 1:2] - s[..., :1]
    ds1 = s[..., -1:] - s[..., -2:-1]
    g0 = (z[..., 1:2] - z[..., :1]) / np.where(ds0 > 0, ds0, 1.0)
    g1 = (z[..., -1:] - z[..., -2:-1]) / np.where(ds1 > 0, ds1, 1.0)
    steps = np.arange(k, 0, -1)
    before = s[..., :1] - steps * np.maximum(ds0, 1e-9)
    after = s[..., -1:] + steps[::-1] * np.maximum(ds1, 1e-9)
    se = np.concatenate([before, s, after], axis=-1)
    ze = np.concatenate([z[..., :1] + g0 * (before - s[..., :1]), z, z[..., -1:] + g1 * (after - s[..., -1:])], axis=-1)
    return ze, se


def _envelope_numpy(ze, se, s, radius: float, k: int) -> np.ndarray:
    """Both convolutions over windows of ``2k + 1`` samples (the reference; also the fallback)."""
    width = 2 * k + 1
    zw = sliding_window_view(ze, width, axis=-1)  # (..., M + 2k, 2k + 1)
    sw = sliding_window_view(se, width, axis=-1)
    gap = se[..., k:-k, None] - sw
    dilated = np.max(zw - gap * gap * (0.25 / radius), axis=-1)  # (..., M + 2k), on se[k:-k]
    dw = sliding_window_view(dilated, width, axis=-1)  # (..., M, 2k + 1)
    gap = s[..., None] - sliding_window_view(se[..., k:-k], width, axis=-1)
    return np.min(dw + gap * gap * (0.5 / radius), axis=-1)


def _lower_envelope_py(p, g, alpha, q, out, v, zb):  # pragma: no cover - compiled by numba
    """``out_j = min_i g_i + alpha (q_j - p_i)^2`` for sorted ``p`` and ``q``, in O(n).

    The lower envelope of parabolas of Felzenszwalb & Huttenlocher (2012), "Distance
    transforms of sampled functions", Theory of Computing 8, for arbitrary sorted
    sample positions.  ``v`` and ``zb`` are work arrays of ``len(p)`` and ``len(p) + 1``.
    """
    n = p.shape[0]
    k = 0
    v[0] = 0
    zb[0] = -np.inf
    zb[1] = np.inf
    for i in range(1, n):
        while True:
            j = v[k]
            dp = p[i] - p[j]
            if dp <= 0.0:  # same position: keep the lower value
                if g[i] < g[j]:
                    if k == 0:
                        v[0] = i
                        break
                    k -= 1
                    continue
                i = -1
                break
            cut = ((g[i] + alpha * p[i] * p[i]) - (g[j] + alpha * p[j] * p[j])) / (2.0 * alpha * dp)
            if cut <= zb[k]:
                if k == 0:
                    v[0] = i
                    break
                k -= 1
                continue
            k += 1
            v[k] = i
            zb[k] = cut
            zb[k + 1] = np.inf
            break
    k = 0
    for j in range(q.shape[0]):
        while zb[k + 1] < q[j]:
            k += 1
        d = q[j] - p[v[k]]
        out[j] = g[v[k]] + alpha * d * d


def _envelope_rows_py(z, s, ext, odd, radius, out):  # pragma: no cover - compiled by numba
    """Exact double envelope of each row of ``(B, M)`` arrays, the rows continued ``ext``
    samples past both ends as :func:`_extended` does (the two fused, with no temporaries)."""
    m = z.shape[1]
    n = m + 2 * ext
    ze = np.empty(n)
    se = np.empty(n)
    v = np.empty(n, dtype=np.int64)
    zb = np.empty(n + 1)
    work = np.empty(n)
    for b in range(z.shape[0]):
        zr, sr = z[b], s[b]
        for i in range(m):
            ze[ext + i] = zr[i]
            se[ext + i] = sr[i]
        if odd:
            for j in range(ext):  # point reflection through each end sample
                se[ext - 1 - j] = 2.0 * sr[0] - sr[j + 1]
                ze[ext - 1 - j] = 2.0 * zr[0] - zr[j + 1]
                se[ext + m + j] = 2.0 * sr[m - 1] - sr[m - 2 - j]
                ze[ext + m + j] = 2.0 * zr[m - 1] - zr[m - 2 - j]
        else:  # straight on along the end gradients
            ds0 = sr[1] - sr[0]
            ds1 = sr[m - 1] - sr[m - 2]
            g0 = (zr[1] - zr[0]) / (ds0 if ds0 > 0 else 1.0)
            g1 = (zr[m - 1] - zr[m - 2]) / (ds1 if ds1 > 0 else 1.0)
            st0 = max(ds0, 1e-9)
            st1 = max(ds1, 1e-9)
            for j in range(ext):
                se[ext - 1 - j] = sr[0] - (j + 1) * st0
                ze[ext - 1 - j] = zr[0] + g0 * (se[ext - 1 - j] - sr[0])
                se[ext + m + j] = sr[m - 1] + (j + 1) * st1
                ze[ext + m + j] = zr[m - 1] + g1 * (se[ext + m + j] - sr[m - 1])
        for i in range(n):
            work[i] = -ze[i]
        _lower_envelope(se, work, 0.25 / radius, se, ze, v, zb)  # ze now holds -dilation
        for i in range(n):
            work[i] = -ze[i]
        _lower_envelope(se, work, 0.5 / radius, sr, out[b], v, zb)


_lower_envelope = _lower_envelope_py  # the compiled kernel replaces it (numba resolves globals when compiling)
_envelope_rows = None  # compiled on first use: loading numba and its cache costs a command ~0.35 s (flight.jit)


def _compiled_rows():
    """The compiled envelope kernel (numba, a dependency), or None without numba; NumPy is the
    reference and the fallback.  Compiled (or loaded from numba's cache) on the first call only,
    so that commands that derive no profile do not pay for numba."""
    global _envelope_rows, _lower_envelope
    if _envelope_rows is None:
        if jit.numba() is None:  # pragma: no cover - numba has wheels wherever agrifly is tested
            _envelope_rows = False
            return None
        _lower_envelope = jit.njit(_lower_envelope_py)
        _envelope_rows = jit.njit(_envelope_rows_py)
    return _envelope_rows or None


def upper_envelope(z, s, radius: float, window: int, exact: bool | None = None, odd: bool = False) -> np.ndarray:
    """The Lasry-Lions double envelope ``E >= z`` with ``|E''| <= 1/radius`` (module docstring).

    Parameters
    ----------
    z : ndarray, shape (..., M)
        Values (m) at the samples.
    s : ndarray, shape (..., M)
        Sample positions (m), increasing.
    radius : float
        R (m).
    window : int
        The profile is continued ``2 window`` samples past both ends along its end
        gradients; the NumPy path also limits each convolution to ``window``
        samples each side (exact when no farther sample can win, see the module
        docstring).
    exact : bool, optional
        True: the compiled linear-time kernel over all samples; False: the NumPy
        windowed reference.  Default: the kernel when numba is installed.
    odd : bool
        Continue the profile past its ends by point reflection instead (see
        :func:`_extended`).

    Returns
    -------
    ndarray, shape (..., M)
    """
    z = np.asarray(z, dtype=float)
    s = np.broadcast_to(np.asarray(s, dtype=float), z.shape)
    k = max(1, int(window))
    if odd and 2 * k > z.shape[-1] - 1:  # a short path: reflection has fewer samples to give
        k = (z.shape[-1] - 1) // 2
    kernel = _compiled_rows() if exact is None or exact else None
    if exact is None:
        exact = kernel is not None
    if not exact:
        ze, se = _extended(z, s, 2 * k, odd)
        return _envelope_numpy(ze, se, s, radius, k)
    if kernel is None:  # pragma: no cover
        raise RuntimeError("the exact envelope needs numba (pip install numba)")
    out = np.empty((int(np.prod(z.shape[:-1], dtype=int)), z.shape[-1]))
    kernel(np.ascontiguousarray(z.reshape(-1, z.shape[-1])), np.ascontiguousarray(s.reshape(-1, s.shape[-1])),
                   2 * k, bool(odd), float(radius), out)
    return out.reshape(z.shape)


def smooth_track(c, a, radius: float, window: int) -> np.ndarray:
    """Cross-track offsets with ``|c''| <= 1/radius``: mean of the upper and lower envelopes.

    The mean commutes with ``c -> -c``; with the track continued past its ends by
    point reflection it therefore keeps the end offsets (exactly while no sample
    beyond the window wins a convolution), and straight legs stay where they are.
    Curves tighter than the radius are eased.  Shapes as :func:`upper_envelope`.
    """
    c = np.asarray(c, dtype=float)
    a = np.broadcast_to(np.asarray(a, dtype=float), c.shape)
    return 0.5 * (upper_envelope(c, a, radius, window, odd=True) - upper_envelope(-c, a, radius, window, odd=True))


def smooth_profile(z, s, radius: float, window: int) -> np.ndarray:
    """Altitudes raised so that pull-ups and push-overs have radius >= ``radius``.

    The upper envelope is taken in two frames, tilted to the gradient of the first
    and of the last segment, and the two are blended linearly along the path: a
    straight first or last leg is then not lifted, so the fixed end altitudes are
    kept where the path leaves and reaches them in a straight line.  A tilt adds a
    straight line, which changes neither ``z''`` nor the bound ``E >= z``; the blend
    of two such envelopes keeps both (its weight's own gradient adds
    ``|E_1 - E_0| / L``, a small fraction of the limits).

    Parameters
    ----------
    z : ndarray, shape (..., M)
        A slope-limited profile (m), e.g. from :func:`lowest_slope_profile`.
    s : ndarray, shape (..., M)
        Along-track horizontal distance (m), increasing from 0.
    radius : float
        Vertical radius R (m).
    window : int
        See :func:`upper_envelope`.

    Returns
    -------
    ndarray, shape (..., M)
        ``>= z``; its end values may still exceed ``z``'s where an end leg is curved
        (see :func:`pin_ends`).
    """
    z = np.asarray(z, dtype=float)
    s = np.broadcast_to(np.asarray(s, dtype=float), z.shape)
    length = s[..., -1:] - s[..., :1]
    g0 = (z[..., 1:2] - z[..., :1]) / np.maximum(s[..., 1:2] - s[..., :1], 1e-9)
    g1 = (z[..., -1:] - z[..., -2:-1]) / np.maximum(s[..., -1:] - s[..., -2:-1], 1e-9)
    e0 = upper_envelope(z - g0 * s, s, radius, window) + g0 * s
    e1 = upper_envelope(z - g1 * s, s, radius, window) + g1 * s
    w = (s - s[..., :1]) / np.maximum(length, 1e-9)
    return (1.0 - w) * e0 + w * e1


def pin_ends(z, s, z_start, z_end, blend_m: float) -> np.ndarray:
    """Set the two end samples to fixed values, blending the change in smoothly.

    ``z + (z_start - z_0) w(s / b) + (z_end - z_M) w((L - s) / b)`` with
    ``w(t) = (1 - t)^2 (1 + 2 t)`` on ``[0, 1]`` (0 beyond): ``w(0) = 1``, and ``w``
    and its slope vanish at ``t = 1``, so the path keeps its shape past the blend
    distance ``b`` (m).  A change ``d`` adds at most ``1.5 d / b`` to the gradient
    and ``6 d / b^2`` to the curvature.

    Parameters
    ----------
    z, s : ndarray, shape (..., M)
    z_start, z_end : float or ndarray, shape (...)
    blend_m : float or ndarray, shape (...)
        Blend distance ``b`` (m), at most half the path.
    """
    z = np.asarray(z, dtype=float)
    s = np.broadcast_to(np.asarray(s, dtype=float), z.shape)
    length = s[..., -1:] - s[..., :1]
    b = np.maximum(np.minimum(np.asarray(blend_m, dtype=float)[..., None], 0.5 * length), 1e-9)

    def w(t):
        t = np.clip(t, 0.0, 1.0)
        return (1.0 - t) ** 2 * (1.0 + 2.0 * t)

    d0 = np.asarray(z_start, dtype=float)[..., None] - z[..., :1]
    d1 = np.asarray(z_end, dtype=float)[..., None] - z[..., -1:]
    out = z + d0 * w((s - s[..., :1]) / b) + d1 * w((s[..., -1:] - s) / b)
    out[..., 0] = z_start
    out[..., -1] = z_end
    return out


def margin_floor(x, y, ground, clearance_m: float, hazards=None) -> np.ndarray:
    """The lowest altitude that keeps the margin over sampled tracks ``(..., M)``: the ground's
    margin (``ground + clearance_m``) or what the hazards require (wires, masts, a coarse DEM's
    cell maxima, :meth:`agrifly.flight.hazards.Hazards.required`), whichever is higher.  What
    every check measures a path, a take-off, a landing or a way home against."""
    floor = ground + clearance_m
    if hazards is not None and not hazards.empty:
        floor = np.maximum(floor, hazards.required(x, y, clearance_m))
    return floor


def safe_floor(x, y, ground, clearance_m: float, hazards=None) -> np.ndarray:
    """The lowest altitude the derived profile flies at: :data:`CLEARANCE_MARGIN_M` above
    :func:`margin_floor`."""
    return margin_floor(x, y, ground, clearance_m, hazards) + CLEARANCE_MARGIN_M


def pinned_floor(floor, x, y, clearance_m: float, hazards, z_start, z_end) -> np.ndarray:
    """``floor`` ``(..., M)`` with its second and last-but-one samples raised so that the straight first
    and last segments, from ends pinned at ``z_start`` and ``z_end``, clear every coarse cell they cross.

    :func:`flyable_profile` (which calls this when given the ``track``) puts a pinned end's altitude in
    place of the floor at that sample, and with
    it the first segment's requirement, which :meth:`~agrifly.flight.hazards.Hazards.required` holds on
    both its samples; a segment climbing from a start just above its own cell's margin could then pass
    under a higher cell part way (Jacksboro mission 10 of ``benchmarks/flyable.py``: 0.1 m short, 14 m
    from the start, on every seed).  Each 2 m piece ``k`` of the segment
    (:meth:`~agrifly.flight.hazards.Hazards.end_pieces`), beginning a share ``t_k`` of it from the pinned end,
    with requirement ``R_k`` (its cells' highest node + ``clearance_m`` + :data:`CLEARANCE_MARGIN_M`) above the pinned end
    ``z_e``, needs the other sample at ``z_e + (R_k - z_e) / t_k`` at least: the straight segment is then
    at ``R_k`` or higher from ``t_k`` on.  A piece the end itself lies in (``t_k = 0``) is left to the
    end-point checks.  Unchanged without a coarse DEM's cell maxima or with fewer than three samples.
    """
    floor = np.array(floor, dtype=float)
    if hazards is None or getattr(hazards, "high_ground", None) is None or floor.shape[-1] < 3:
        return floor
    x, y = np.broadcast_to(np.asarray(x, float), floor.shape), np.broadcast_to(np.asarray(y, float), floor.shape)
    (t0, top0), (t1, top1) = hazards.end_pieces(x, y)
    # the last segment's pieces from the end: piece k of K begins a share t_k = k / K from it, at the far end of
    # piece K - 1 - k counted from the sample before (the shares are the same K + 1 points)
    for (t, top), z_e, at in (((t0, top0), z_start, 1), ((t1, top1[..., ::-1]), z_end, -2)):
        req = top + clearance_m + CLEARANCE_MARGIN_M
        z_e = np.asarray(z_e, dtype=float)[..., None]
        above = (t > 0.0) & (req > z_e)
        need = np.where(above, z_e + (req - z_e) / np.where(t > 0.0, t, 1.0), -np.inf).max(axis=-1)
        floor[..., at] = np.maximum(floor[..., at], need)
    return floor


def _gradient_limits(aircraft, rows: int) -> tuple[np.ndarray, np.ndarray]:
    """Tangents of the climb and dive limits less :data:`GRADIENT_MARGIN_DEG`, one row each ``(B, 1)``."""
    climb = np.full((rows, 1), math.tan(math.radians(aircraft.max_climb_deg - GRADIENT_MARGIN_DEG)))
    dive = np.full((rows, 1), math.tan(math.radians(aircraft.max_dive_deg - GRADIENT_MARGIN_DEG)))
    return climb, dive


def flyable_profile(floor, s, aircraft, radius_m: float, *, z_start=None, z_end=None,
                    spacing_m: float | None = None, track=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The flyable vertical profile over a floor: the one derivation every path's altitudes come from.

    1. the lowest profile at or above ``floor`` within the climb and dive limits less
       :data:`GRADIENT_MARGIN_DEG` (:func:`lowest_slope_profile`), the ends pinned to
       ``z_start``/``z_end`` when given;
    2. pull-ups and push-overs rounded to ``radius_m`` (:func:`smooth_profile`);
    3. the ends' lift blended out (:func:`pin_ends`) over a distance whose added gradient,
       ``1.5 lift / blend``, stays within the margin (never less than two radii);
    4. where the result still exceeds the aircraft's limits (the blend of the two tilted
       envelopes and the pinned ends add a little), derived again with the margin widened by
       1.5 times the excess, at most three times and to at most half the limit, on rows
       where a profile exists at all.

    Parameters
    ----------
    floor : ndarray, shape (B, M) or (M,)
        Lowest allowed altitude of each sample (m), e.g. :func:`safe_floor` or higher.
    s : ndarray, shape (B, M) or (M,)
        Horizontal distance along the track (m), increasing.
    aircraft : FixedWing
        The climb and dive limits.
    radius_m : float
        Vertical radius of pull-ups and push-overs (m).
    z_start, z_end : float or ndarray (B,), optional
        Fixed end altitudes (m); None leaves that end free.
    spacing_m : float, optional
        Sample spacing the envelope's reach is counted in (default the median spacing).
    track : (x, y, clearance_m, hazards), optional
        The samples' positions ``(..., M)`` (m), the margin and the hazards the floor was made with:
        with both ends pinned, the samples next to them are held so that the straight first and last
        segments clear the coarse cells they cross (:func:`pinned_floor`).

    Returns
    -------
    z : ndarray, shape of ``floor``
    raise_start, raise_end : ndarray, shape (B,) or ()
        How much higher the start and the end would have to be for a profile within the
        limits to exist over this floor (0 when one does, and at a free end).
    """
    floor = np.array(floor, dtype=float)
    single = floor.ndim == 1
    floor = np.atleast_2d(floor)
    s = np.broadcast_to(np.asarray(s, dtype=float), floor.shape)
    rows, m = floor.shape
    pinned = z_start is not None and z_end is not None
    if pinned:
        z0 = np.broadcast_to(np.asarray(z_start, dtype=float), (rows,))
        z1 = np.broadcast_to(np.asarray(z_end, dtype=float), (rows,))
        if track is not None:  # before the ends' own floor gives way to their altitudes
            x, y, clearance_m, hazards = track
            floor = pinned_floor(floor, np.atleast_2d(x), np.atleast_2d(y), clearance_m, hazards, z0, z1)
        floor[:, 0], floor[:, -1] = z0, z1
    climb_limit, dive_limit = math.tan(aircraft.max_climb_rad), math.tan(aircraft.max_dive_rad)
    climb, dive = _gradient_limits(aircraft, rows)
    if spacing_m is None:
        spacing_m = float(np.median(np.diff(s[0]))) if m > 1 else 1.0
    reach = 2.0 * radius_m * max(climb_limit, dive_limit) / max(spacing_m, 1e-6)
    window = max(1, min(m, math.ceil(reach) + 1))

    def derive(rows_, climb, dive):
        lowest = lowest_slope_profile(floor[rows_], s[rows_], climb, dive)
        z = smooth_profile(lowest, s[rows_], radius_m, window)
        if pinned:
            a, b = z0[rows_], z1[rows_]
            lift = np.maximum(np.abs(z[..., 0] - a), np.abs(z[..., -1] - b))
            slack = np.minimum(climb_limit - climb, dive_limit - dive)[:, 0]
            blend = np.maximum(2.0 * radius_m, 1.5 * lift / np.maximum(slack, 1e-6))
            z = pin_ends(z, s[rows_], a, b, blend)
        grad = np.diff(z, axis=-1) / np.maximum(np.diff(s[rows_], axis=-1), 1e-9)
        excess = np.maximum(np.max(grad, axis=-1) - climb_limit, np.max(-grad, axis=-1) - dive_limit)
        return lowest, z, excess

    everything = np.ones(rows, dtype=bool)
    lowest, z, excess = derive(everything, climb, dive)
    if pinned:
        up_start, up_end = lowest[:, 0] - z0, lowest[:, -1] - z1
    else:
        up_start = up_end = np.zeros(rows)
    for _ in range(3):  # only where a profile exists: elsewhere the raise is the verdict
        redo = (excess > 0) & (up_start <= 0) & (up_end <= 0)
        if not np.any(redo):
            break
        tighter = 1.5 * excess[redo, None]
        climb[redo] = np.maximum(climb[redo] - tighter, 0.5 * climb[redo])
        dive[redo] = np.maximum(dive[redo] - tighter, 0.5 * dive[redo])
        lowest[redo], z[redo], excess[redo] = derive(redo, climb[redo], dive[redo])
    up_start, up_end = np.maximum(up_start, 0.0), np.maximum(up_end, 0.0)
    if single:
        return z[0], up_start[0], up_end[0]
    return z, up_start, up_end


def profile_raises(floor, s, aircraft, z_start: float, z_end: float) -> tuple[float, float]:
    """Step 1 of :func:`flyable_profile` alone, on one track ``(M,)``: how much higher the start
    and the end would have to be for a profile within the limits to exist (0 when one does)."""
    floor = np.array(floor, dtype=float)
    floor[0], floor[-1] = z_start, z_end
    climb, dive = _gradient_limits(aircraft, 1)
    lowest = lowest_slope_profile(floor, s, float(climb[0, 0]), float(dive[0, 0]))
    return max(float(lowest[0] - z_start), 0.0), max(float(lowest[-1] - z_end), 0.0)
