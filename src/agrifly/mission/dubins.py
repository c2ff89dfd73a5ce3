"""Shortest paths of bounded curvature between two poses in the plane (Dubins 1957).

A fixed-wing turn in the headland is flown at a constant bank, i.e. on circles of a
radius ``R >= R_min``.  Dubins showed that the shortest path of curvature at most
``1/R`` between two poses (point and heading) is one of six *words* of three pieces,
``L`` (left arc), ``R`` (right arc) and ``S`` (straight): LSL, RSR, LSR, RSL, RLR, LRL
(L. E. Dubins, "On curves of minimal length with a constraint on average curvature",
Amer. J. Math. 79, 1957).  The closed forms of the piece lengths below follow
A. M. Shkel and V. Lumelsky, "Classification of the Dubins set", Robotics and
Autonomous Systems 34, 2001: with the goal moved to the x axis at normalised distance
``d = D / R``, and the headings ``alpha``, ``beta`` measured from the line joining the
two points, each word's lengths ``(t, p, q)`` (in units of R) are explicit.  Headings
here are mathematical angles (radians, counter-clockwise from the x axis).

Every function is vectorised over arrays of poses; the tests check each word by
flying its pieces and arriving at the goal.
"""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * np.pi
WORDS = ("LSL", "RSR", "LSR", "RSL", "RLR", "LRL")
#: A straight piece shorter than this (in units of R) between two arcs on one circle: one arc.
ARC_ONLY = 1e-6


def _mod(a):
    return np.mod(a, TWO_PI)


def _words(alpha, beta, d):
    """``(6, ...)`` arrays of t, p, q for each word (NaN where a word does not exist)."""
    sa, ca, sb, cb = np.sin(alpha), np.cos(alpha), np.sin(beta), np.cos(beta)
    cab = np.cos(alpha - beta)
    nan = np.full(np.shape(d), np.nan)
    t, p, q = [], [], []

    def add(tt, pp, qq, ok):
        t.append(np.where(ok, tt, nan))
        p.append(np.where(ok, pp, nan))
        q.append(np.where(ok, qq, nan))

    with np.errstate(invalid="ignore"):
        # LSL (and RSR below): where the two circles coincide (p ~ 0, one arc), rounding can make p^2
        # a little negative (the word lost) or lose the straight piece's direction (t + q a full turn
        # long); the arc is then the turn from alpha to beta
        p2 = 2 + d * d - 2 * cab + 2 * d * (sa - sb)
        tmp = np.arctan2(cb - ca, d + sa - sb)
        tt, pp, qq = _mod(-alpha + tmp), np.sqrt(np.maximum(p2, 0)), _mod(beta - tmp)
        arc = (pp < ARC_ONLY) & (tt + qq >= TWO_PI)
        add(np.where(arc, _mod(beta - alpha), tt), pp, np.where(arc, 0.0, qq), p2 >= -ARC_ONLY**2)
        # RSR
        p2 = 2 + d * d - 2 * cab + 2 * d * (sb - sa)
        tmp = np.arctan2(ca - cb, d - sa + sb)
        tt, pp, qq = _mod(alpha - tmp), np.sqrt(np.maximum(p2, 0)), _mod(-beta + tmp)
        arc = (pp < ARC_ONLY) & (tt + qq >= TWO_PI)
        add(np.where(arc, _mod(alpha - beta), tt), pp, np.where(arc, 0.0, qq), p2 >= -ARC_ONLY**2)
        # LSR
        p2 = -2 + d * d + 2 * cab + 2 * d * (sa + sb)
        pp = np.sqrt(np.maximum(p2, 0))
        tmp = np.arctan2(-ca - cb, d + sa + sb) - np.arctan2(-2.0, pp)
        add(_mod(-alpha + tmp), pp, _mod(-_mod(beta) + tmp), p2 >= 0)
        # RSL
        p2 = d * d - 2 + 2 * cab - 2 * d * (sa + sb)
        pp = np.sqrt(np.maximum(p2, 0))
        tmp = np.arctan2(ca + cb, d - sa - sb) - np.arctan2(2.0, pp)
        add(_mod(alpha - tmp), pp, _mod(beta - tmp), p2 >= 0)
        # RLR
        c = (6 - d * d + 2 * cab + 2 * d * (sa - sb)) / 8
        pp = _mod(TWO_PI - np.arccos(np.clip(c, -1, 1)))
        tt = _mod(alpha - np.arctan2(ca - cb, d - sa + sb) + pp / 2)
        add(tt, pp, _mod(alpha - beta - tt + pp), np.abs(c) <= 1)
        # LRL
        c = (6 - d * d + 2 * cab + 2 * d * (sb - sa)) / 8
        pp = _mod(TWO_PI - np.arccos(np.clip(c, -1, 1)))
        tt = _mod(-alpha - np.arctan2(ca - cb, d + sa - sb) + pp / 2)
        add(tt, pp, _mod(_mod(beta) - alpha - tt + pp), np.abs(c) <= 1)
    return np.array(t), np.array(p), np.array(q)


def every_word(p0, h0, p1, h1, radius: float):
    """Each of the six words from pose ``(p0, h0)`` to ``(p1, h1)`` (shapes as :func:`shortest`).

    Returns
    -------
    length : ndarray, shape (6, ...)
        Path length (m) of each word of :data:`WORDS`, ``inf`` where it does not exist.
    t, p, q : ndarray, shape (6, ...)
        Its three pieces in units of R (NaN where it does not exist).
    """
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    dx, dy = p1[..., 0] - p0[..., 0], p1[..., 1] - p0[..., 1]
    d = np.hypot(dx, dy) / radius
    phi = np.arctan2(dy, dx)
    alpha, beta = _mod(np.asarray(h0, float) - phi), _mod(np.asarray(h1, float) - phi)
    t, p, q = _words(alpha, beta, d)
    total = t + p + q
    return np.where(np.isnan(total), np.inf, total * radius), t, p, q


def shortest(p0, h0, p1, h1, radius: float):
    """The shortest Dubins path from pose ``(p0, h0)`` to ``(p1, h1)``.

    Parameters
    ----------
    p0, p1 : array_like, shape (..., 2)
        Start and goal points (m).
    h0, h1 : array_like, shape (...)
        Headings (rad, counter-clockwise from the x axis).
    radius : float
        Turn radius R (m).

    Returns
    -------
    length : ndarray, shape (...)
        Path length (m).
    word : ndarray of int, shape (...)
        Index into :data:`WORDS`.
    pieces : ndarray, shape (..., 3)
        Lengths of the three pieces in units of R (arcs: angles in radians).
    """
    total, t, p, q = every_word(p0, h0, p1, h1, radius)
    word = np.argmin(total, axis=0)
    pick = lambda a: np.take_along_axis(a, word[None], axis=0)[0]  # noqa: E731
    return pick(total), word, np.stack([pick(t), pick(p), pick(q)], axis=-1)


def sample(p0, h0, word: int, pieces, radius: float, step: float) -> np.ndarray:
    """Points along one Dubins path every ``step`` metres or less, both ends included.

    Returns
    -------
    ndarray, shape (K, 3)
        ``x, y, heading`` of each point.
    """
    x, y, h = float(p0[0]), float(p0[1]), float(h0)
    out = [(x, y, h)]
    for kind, length in zip(WORDS[int(word)], np.asarray(pieces, float) * radius):
        if length <= 0:
            continue
        n = max(1, int(np.ceil(length / step)))
        a = np.linspace(0.0, length, n + 1)[1:]
        if kind == "S":
            xs, ys, hs = x + a * np.cos(h), y + a * np.sin(h), np.full(n, h)
        else:
            sign = 1.0 if kind == "L" else -1.0
            hs = h + sign * a / radius
            xs = x + sign * radius * (np.sin(hs) - np.sin(h))
            ys = y - sign * radius * (np.cos(hs) - np.cos(h))
        out.extend(zip(xs, ys, hs))
        x, y, h = float(xs[-1]), float(ys[-1]), float(hs[-1])
    return np.array(out)


def tangent_angle(centre, radius: float, point, sense: float) -> float | None:
    """Where a straight line through ``point`` touches the circle of ``radius`` round ``centre``: the
    angle (rad) of the tangent point round the centre, the one where a course along the line towards
    ``point`` (``sense = -1`` for a circle flown counter-clockwise, ``+1`` clockwise) or from it
    (``sense = +1`` counter-clockwise, ``-1`` clockwise) runs on along the circle; None where
    ``point`` lies on or inside the circle (no line through it touches the circle).
    """
    v = np.asarray(point, float)[:2] - np.asarray(centre, float)[:2]
    d = float(np.hypot(*v))
    if not d > radius:
        return None
    return math.atan2(v[1], v[0]) + sense * math.acos(radius / d)


def tangent_approaches(point, goal, goal_heading: float, radius: float) -> list[tuple[np.ndarray, float, float]]:
    """The two shortest ways from ``point`` (any heading) onto the pose ``(goal, goal_heading)``:
    a straight line tangent to one of the pose's turning circles, then the arc along it into the pose
    (the shortest paths of bounded curvature from a point of free heading to a pose are of this kind
    when the point lies outside the circle: Bui, Souères, Boissonnat and Laumond, "Shortest path
    synthesis for Dubins non-holonomic robot", ICRA 1994, by reversing their free final heading).

    Returns ``[(T, heading at T, length)]``, one per circle (left turn, then right) that ``point``
    lies outside: ``T`` ``(2,)`` where the line meets the circle, the line's heading (rad) and the
    whole length ``|point T| + arc`` (m).  The shorter of two is the shortest path of the radius
    from the point; with one (the point inside the other circle) a shorter path of another kind
    may exist.
    """
    p, g = np.asarray(point, float)[:2], np.asarray(goal, float)[:2]
    out = []
    for sign in (1.0, -1.0):  # the left (counter-clockwise) circle, then the right
        c = g + sign * radius * np.array([-np.sin(goal_heading), np.cos(goal_heading)])
        phi = tangent_angle(c, radius, p, sign)  # from the point onto the circle
        if phi is None:
            continue
        t = c + radius * np.array([np.cos(phi), np.sin(phi)])
        phi_goal = float(np.arctan2(g[1] - c[1], g[0] - c[0]))
        arc = float(_mod(sign * (phi_goal - phi)))
        out.append((t, phi + sign * 0.5 * np.pi, float(np.hypot(*(t - p))) + radius * arc))
    return out
