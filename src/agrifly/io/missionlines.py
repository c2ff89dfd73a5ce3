"""What a mission file flies beyond the planned path, as lines for ``mission.html``
(:mod:`agrifly.io.viewer`): the take-off, the way home, the landing, the circles."""

from __future__ import annotations

import math

import numpy as np

from ..flightplan import items as it


def mission_file_lines(sorties) -> list[tuple[np.ndarray, list[str]]]:
    """What a mission file flies, as lines: per sortie, from home through every located item in
    order, each loiter circle (``NAV_LOITER_TO_ALT``'s radius) once round, and the return to launch
    to home at ``RTL_ALTITUDE`` and round its ``RTL_RADIUS`` (or to the rally point and round it),
    also after the last item of a mission that ends without a return or a landing (ArduPlane
    switches to RTL when its mission is complete).

    Parameters
    ----------
    sorties : list of (home, items, rtl[, rally])
        ``home`` (x, y, z) on the ground; ``items`` :class:`~agrifly.flightplan.items.Item` in
        order; ``rtl`` (altitude above home, radius) in m, or None (the return drawn straight
        home at the last altitude); ``rally`` (x, y, z, radius) in m, or None: the rally point
        the return flies to instead of home.

    Returns
    -------
    list of (ndarray (K, 3), list of str)
        Each sortie's points and what each is.
    """
    out = []
    ring = np.linspace(0.0, 2.0 * math.pi, 73)
    for home, items, rtl, *rally in sorties:
        rally = rally[0] if rally else None
        pts, what = [tuple(float(v) for v in home)], ["home"]
        def ret(why: str) -> None:
            """ArduPlane's RTL from the last point: to the rally point, or home at the RTL altitude, and its circle."""
            if rally is not None:
                x, y, z, r = (float(v) for v in rally)
                where, circle = f"{why} to the rally point", "rally point: loiter circle"
            else:
                x, y = float(home[0]), float(home[1])
                z, r = (float(home[2]) + rtl[0], rtl[1]) if rtl else (pts[-1][2], None)
                where, circle = why, "return to launch: loiter circle"
            pts.append((x, y, z))
            what.append(where)
            if r is not None:
                pts.extend((x + r * math.cos(a), y + r * math.sin(a), z) for a in ring)
                what.extend([circle] * len(ring))

        for item in items:
            if item.command == it.NAV_RETURN_TO_LAUNCH:
                ret("return to launch" if rally is None else "return")
            elif item.xyz is not None:
                x, y, z = (float(v) for v in item.xyz)
                if item.command == it.NAV_LOITER_TO_ALT:
                    r, z0 = abs(float(item.params[1])), pts[-1][2]
                    a0 = math.atan2(pts[-1][1] - y, pts[-1][0] - x)
                    side = -1.0 if item.params[1] > 0 else 1.0  # a negative radius circles counter-clockwise
                    pts += [(x + r * math.cos(a0 + side * a), y + r * math.sin(a0 + side * a),
                             z0 + (z - z0) * a / (2.0 * math.pi)) for a in ring]
                    what += [item.what] * len(ring)
                else:
                    pts.append((x, y, z))
                    what.append(item.what)
        if not any(item.command in (it.NAV_RETURN_TO_LAUNCH, it.NAV_LAND) for item in items):
            ret("end of the mission, then the return to launch" if rally is None else "end of the mission, then the return")
        out.append((np.array(pts, dtype=float), what))
    return out


def mission_file_traces(lines, datum: float) -> list:
    """The 3D trace of :func:`mission_file_lines` (one, the sorties separated by breaks)."""
    if not lines:
        return []
    pts = np.vstack([np.vstack([p, np.full((1, 3), np.nan)]) for p, _ in lines])[:-1]
    what = [w for _, ws in lines for w in ws + [""]][:-1]
    text = [f"{w}<br>{z + datum:.1f} m AMSL" if w else "" for w, z in zip(what, pts[:, 2])]
    return [dict(type="scatter3d", x=pts[:, 0].round(2), y=pts[:, 1].round(2), z=pts[:, 2].round(2),
                 mode="lines", name="mission file (take-off, return)", line=dict(width=3, color="#222222", dash="dash"),
                 text=text, hovertemplate="%{text}<extra></extra>", connectgaps=False)]
