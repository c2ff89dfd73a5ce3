"""The hybrid A* kernel of the route search (:mod:`.route`): its states, bins, heap and goal test.

Written for numba's nopython mode, on plain floats and arrays, so that :func:`kernel` can compile
it (numba is a dependency, loaded on the first search; its cache is kept); Python runs the same
code without numba.  What the search does, and why, is in :mod:`.route`'s docstring; this module
holds only the loops.  It imports nothing of agrifly's.
"""

from __future__ import annotations

import math

import numpy as np

from ..flight import jit

#: Headings of the lattice (each arc primitive turns through ``2 pi / HEADINGS``).
HEADINGS = 16


# Written for numba's nopython mode (:func:`_compiled`); Python runs the same code without it.

def _band_py(floor, ceiling, x0, y0, step, x, y):  # pragma: no cover - compiled by numba
    """Floor and ceiling at the raster node nearest ``(x, y)``; a wall outside the raster's nodes."""
    fx, fy = (x - x0) / step, (y - y0) / step
    if fx < 0.0 or fy < 0.0 or fx > floor.shape[1] - 1 or fy > floor.shape[0] - 1:
        return math.inf, -math.inf
    j, i = int(math.floor(fx + 0.5)), int(math.floor(fy + 0.5))
    return floor[i, j], ceiling[i, j]


def _tail_py(floor, ceiling, x0, y0, step, x, y, phi, z, xe, ye, ze, radius, tan_c, tan_d, near_m, t, end_ok):
    """The Dubins tail from ``(x, y, phi)`` at altitude ``z`` to the end: an arc turning ``t`` until
    the heading points at the end, then straight.  Returns ``(arc angle, straight length)``, or
    ``(-1, -1)`` when there is none that keeps the corridor and reaches ``ze``.

    The straight must be at least ``near_m`` long: its last ``near_m`` are flown on a line into
    the end that ``end_ok`` (``(2, 360)``, per degree of heading) certified exactly, descending at
    the dive limit (row 0) or climbing at the climb limit (row 1).  Up to where that line begins,
    the altitudes every profile within the limits can reach are propagated as an interval,
    ``[lo - tan_d ds, hi + tan_c ds]`` cut to the corridor at each sample (exact for the
    corridor), and the line's first altitude must lie in it; where both lines are certified, so
    is every line between them, and the interval need only meet that range."""
    cx, cy = x - t * radius * math.sin(phi), y + t * radius * math.cos(phi)
    vx, vy = xe - cx, ye - cy
    d = math.hypot(vx, vy)
    if d <= radius * 1.0001:
        return -1.0, -1.0
    straight = math.sqrt(d * d - radius * radius)
    if straight < near_m:
        return -1.0, -1.0
    psi = math.atan2(vy, vx) + t * math.atan2(radius, straight)
    deg = int(math.floor(math.degrees(psi) % 360.0 + 0.5)) % end_ok.shape[1]
    if not (end_ok[0, deg] or end_ok[1, deg]):
        return -1.0, -1.0
    arc = (t * (psi - phi)) % (2.0 * math.pi)
    until = radius * arc + straight - near_m  # where the certified line into the end begins
    n = int(math.ceil(until / step))
    ds = until / n if n > 0 else 0.0
    lo, hi = z, z
    for k in range(1, n + 1):
        lo, hi = lo - tan_d * ds, hi + tan_c * ds
        if k == n:
            break  # the line's first point: end_ok certified it
        s = k * ds
        if s <= radius * arc:
            a = phi + t * s / radius
            px, py = cx + t * radius * math.sin(a), cy - t * radius * math.cos(a)
        else:
            a = phi + t * arc
            px = cx + t * radius * math.sin(a) + (s - radius * arc) * math.cos(a)
            py = cy - t * radius * math.cos(a) + (s - radius * arc) * math.sin(a)
        fl, ce = _band(floor, ceiling, x0, y0, step, px, py)
        lo, hi = max(lo, fl), min(hi, ce)
        if lo > hi:
            return -1.0, -1.0
    high, low = ze + tan_d * near_m, ze - tan_c * near_m
    if end_ok[0, deg] and end_ok[1, deg]:
        # both lines certified: so is every line into the end between them (it lies between them)
        ok = lo <= high and hi >= low
    else:
        ok = (end_ok[0, deg] and lo <= high <= hi) or (end_ok[1, deg] and lo <= low <= hi)
    return (arc, straight) if ok else (-1.0, -1.0)


def _push_py(hf, hi, size, f, i):
    """Push ``(f, i)`` onto the binary heap held in ``hf, hi[:size]``; returns the new size."""
    k = size
    hf[k], hi[k] = f, i
    while k > 0:
        p = (k - 1) // 2
        if hf[p] <= hf[k]:
            break
        hf[p], hf[k] = hf[k], hf[p]
        hi[p], hi[k] = hi[k], hi[p]
        k = p
    return size + 1


def _pop_py(hf, hi, size):
    """Pop the smallest ``f`` of the heap; returns ``(state index, new size)``."""
    top = hi[0]
    size -= 1
    hf[0], hi[0] = hf[size], hi[size]
    k = 0
    while True:
        a, b, m = 2 * k + 1, 2 * k + 2, k
        if a < size and hf[a] < hf[m]:
            m = a
        if b < size and hf[b] < hf[m]:
            m = b
        if m == k:
            break
        hf[m], hf[k] = hf[k], hf[m]
        hi[m], hi[k] = hi[k], hi[m]
        k = m
    return top, size


def _search_py(floor, ceiling, x0, y0, step, bx0, by0, bxy, nbx, nby, bz, nbz,
               xs, ys, zs, xe, ye, ze, radius, tan_c, tan_d, near_m, reach_m, weight, turn_cost,
               max_expansions, capacity, start_ok, end_ok, phi0):
    """Hybrid A* (module docstring), on the headings ``phi0 + k 2 pi / HEADINGS``.  Returns ``(goal state,
    tail turn, tail arc, tail straight, expansions, parent, turn, heading index k)``; goal -1 when no track
    was found."""
    nth = HEADINGS
    dphi = 2.0 * math.pi / nth
    piece = radius * dphi
    nsub = max(1, int(math.ceil(piece / step)))
    ds = piece / nsub
    sx, sy, sz, sg = np.empty(capacity), np.empty(capacity), np.empty(capacity), np.empty(capacity)
    parent = np.empty(capacity, np.int32)
    turn = np.empty(capacity, np.int8)
    head = np.empty(capacity, np.int8)
    key = np.empty(capacity, np.int64)
    hf, hi = np.empty(capacity), np.empty(capacity, np.int64)
    best = np.full(nbx * nby * nth * nbz, -1, np.int32)
    size, n, expansions = 0, 0, 0
    for k in range(nth):
        if not start_ok[k].any():
            continue  # no way out on this heading: not even its goal connection (a tail the masks did not check)
        sx[n], sy[n], sz[n], sg[n], parent[n], turn[n], head[n], key[n] = xs, ys, zs, 0.0, -1, 0, k, -1
        size = _push(hf, hi, size, 0.0, n)
        n += 1
    while size > 0 and expansions < max_expansions:
        i, size = _pop(hf, hi, size)
        if key[i] >= 0 and best[key[i]] != i:
            continue  # a shorter track reached its bin since it was pushed
        expansions += 1
        x, y, z, phi = sx[i], sy[i], sz[i], phi0 + head[i] * dphi
        to_end = math.hypot(x - xe, y - ye)
        longest = to_end + radius * (2.0 * math.pi + 1.0)  # no tail is longer: a full circle, then the rest
        if to_end <= reach_m and z - tan_d * longest <= ze <= z + tan_c * longest:
            found, tarc, tlen = 0, -1.0, -1.0
            for t in (1, -1):
                arc, straight = _tail(floor, ceiling, x0, y0, step, x, y, phi, z, xe, ye, ze, radius, tan_c, tan_d,
                                      near_m, t, end_ok)
                if arc >= 0.0 and (found == 0 or radius * arc + straight < radius * tarc + tlen):
                    found, tarc, tlen = t, arc, straight
            if found != 0:
                return i, found, tarc, tlen, expansions, parent[:n], turn[:n], head[:n]
        first = parent[i] < 0
        for t in (-1, 0, 1):
            cx, cy = x - t * radius * math.sin(phi), y + t * radius * math.cos(phi)
            for v in (-1, 0, 1):
                if first and not start_ok[head[i], t + 1, v + 1]:
                    continue
                grade = tan_c if v > 0 else (-tan_d if v < 0 else 0.0)
                ok = True
                px, py, pz = x, y, z
                for k in range(1, nsub + 1):
                    s = k * ds
                    if t == 0:
                        px, py = x + s * math.cos(phi), y + s * math.sin(phi)
                    else:
                        a = phi + t * s / radius
                        px, py = cx + t * radius * math.sin(a), cy - t * radius * math.cos(a)
                    pz = z + grade * s
                    fl, ce = _band(floor, ceiling, x0, y0, step, px, py)
                    if ce == -math.inf or pz > ce:
                        ok = False
                        break
                    if pz < fl and not first:  # the first primitives were checked exactly (start_ok)
                        ok = False
                        break
                if not ok:
                    continue
                hk = (head[i] + t) % nth
                fl, ce = _band(floor, ceiling, x0, y0, step, px, py)
                bxi, byi = int((px - bx0) / bxy), int((py - by0) / bxy)
                bzi = min(max(int((pz - fl) / bz), 0), nbz - 1)
                if bxi < 0 or byi < 0 or bxi >= nbx or byi >= nby:
                    continue
                kk = ((byi * nbx + bxi) * nth + hk) * nbz + bzi
                g = sg[i] + piece * (1.0 + turn_cost * abs(t))
                j = best[kk]
                if j >= 0 and sg[j] <= g:
                    continue
                if n >= capacity:
                    return -1, 0, 0.0, 0.0, -expansions, parent[:n], turn[:n], head[:n]
                sx[n], sy[n], sz[n], sg[n], parent[n], turn[n], head[n], key[n] = px, py, pz, g, i, t, hk, kk
                best[kk] = n
                dz = ze - pz
                need = dz / tan_c if dz > 0 else -dz / tan_d
                h = max(math.hypot(xe - px, ye - py), need)
                size = _push(hf, hi, size, g + weight * h, n)
                n += 1
    return -1, 0, 0.0, 0.0, expansions, parent[:n], turn[:n], head[:n]


_band, _tail, _push, _pop, _search = _band_py, _tail_py, _push_py, _pop_py, _search_py
_compiled_search = None


def kernel():
    """The compiled search (numba; its cache kept), or the Python one without numba."""
    global _band, _tail, _push, _pop, _search, _compiled_search
    if _compiled_search is None:
        if jit.numba() is None:  # pragma: no cover - numba has wheels wherever agrifly is tested
            _compiled_search = _search_py
            return _compiled_search
        # the helpers first: numba resolves the globals the search calls when it compiles it
        _band, _tail, _push, _pop = (jit.njit(f) for f in (_band_py, _tail_py, _push_py, _pop_py))
        _compiled_search = _search = jit.njit(_search_py)
    return _compiled_search
