"""Mission files: a flight plan written for QGroundControl and the autopilot, and read back.

Written (:func:`mission_files`), one mission per sortie (``mission.plan``, or ``mission-1.plan``,
``mission-2.plan``, ... for a tank mission):

* ``.plan`` (QGroundControl's JSON): ``firmwareType`` 3 (ArduPilot) or 12 (PX4), ``vehicleType``
  1 (fixed wing); located items carry ``AltitudeMode`` and ``frame`` that agree, so that
  QGroundControl keeps the altitudes as written: ``amsl`` -> mode 2 (Absolute) with frame 0,
  ``relative`` -> mode 1 with frame 3, ``terrain`` -> mode 4 with frame 10 (QGroundControl's
  ``QGroundControlQmlGlobal::AltMode`` and ``SimpleMissionItem::_altitudeModeChanged``).  Mode 3
  ("calculated above terrain"), which QGroundControl recomputes from its own terrain service,
  is never written.  Items without a location are in the MISSION frame (2).
* ``.waypoints`` (``QGC WPL 110``): line 0 is home, then the items, tab-separated, 12 fields.
* ``mission.param`` (ArduPilot): ``NAME,VALUE`` lines with full-line ``#`` comments, the format
  Mission Planner, MAVProxy/pymavlink and the firmware's defaults parser all read.
* A sortie whose return flies to a rally point (:func:`~agrifly.flightplan.rally.build_rally_return`)
  carries it in the ``.plan``'s ``rallyPoints`` (``[lat, lon, alt]``, the altitude above home, as
  QGroundControl's ``RallyPointController`` saves it and ``RallyPointManager`` uploads it, in
  ``MAV_FRAME_GLOBAL_RELATIVE_ALT``), and beside a ``.waypoints`` in ``mission.rally`` (MAVProxy's
  rally file, ``RALLY lat lon alt break_alt land_dir flags``, as pymavlink's ``MAVRallyLoader``
  reads it).  ArduPilot stores the altitude in whole metres (``RallyLocation.alt``, int16): agrifly's
  is a multiple of 5 m.

Read (:func:`read_mission`): a ``.plan`` or ``.waypoints`` file into its home and items in the
terrain's local frame, refusing (one line) another vehicle type, an empty mission, a command or a
frame agrifly cannot fly; :func:`read_rally` its rally points.
"""

from __future__ import annotations

import json
import math
import os

from ..errors import AgriflyInputError
from ..flightplan import items as it
from ..flightplan.items import FRAME_OF, Item
from ..flightplan.params import rtl_loiter_radius
from ..terrain.base import height_beyond

EXPORT_FORMATS = ("plan", "waypoints", "geojson", "kml")
FILE_NAMES = {"plan": "mission.plan", "waypoints": "mission.waypoints", "geojson": "path.geojson", "kml": "path.kml"}
#: The rally file beside a ``.waypoints`` file: its name with this extension.
RALLY_EXT = ".rally"
#: QGroundControl's AltitudeMode of each altitude frame agrifly writes (QGroundControlQmlGlobal::AltMode).
QGC_ALT_MODE = {"amsl": 2, "relative": 1, "terrain": 4}
#: The located frames agrifly reads and flies.
READABLE_FRAMES = {it.FRAME_GLOBAL, it.FRAME_GLOBAL_RELATIVE_ALT, it.FRAME_GLOBAL_TERRAIN_ALT, 5, 6, 11}


def parse_formats(text: str) -> list[str]:
    """``"plan,waypoints"`` -> ``["plan", "waypoints"]``; ``"all"`` or ``""`` -> all; ``"none"`` -> []."""
    if text in ("all", ""):
        return list(EXPORT_FORMATS)
    if text == "none":
        return []
    out = []
    for part in text.split(","):
        part = part.strip().lower()
        if part in ("all", "none"):  # had been called an unknown format
            raise AgriflyInputError(f"export format {part} stands alone, not in a list: {text!r}")
        if part not in EXPORT_FORMATS:
            raise AgriflyInputError(f"unknown export format {part!r}; choose from {', '.join(EXPORT_FORMATS)}, all or none")
        if part not in out:
            out.append(part)
    return out


def _altitude(item: Item, frame_name: str, geo, terrain, home_ground: float) -> float:
    """The altitude written for a located item in the chosen frame (m)."""
    x, y, z = item.xyz
    if frame_name == "amsl":
        return float(geo.amsl(z))
    if frame_name == "relative":
        return float(z - home_ground)
    return float(z - height_beyond(terrain, x, y)[0])


def item_frame(item: Item, frame_name: str) -> str:
    """The altitude frame a located item is written in: the chosen one, but a take-off above home where the
    terrain frame is chosen.  ArduPlane's ``do_takeoff`` takes ``next_WP_loc.alt - home.alt`` as the height to
    climb to, and ``set_next_WP`` keeps a terrain-frame altitude above the terrain (ArduPlane/commands.cpp,
    commands_logic.cpp): a take-off to 10 m above the terrain would be "complete" on the ground."""
    return "relative" if frame_name == "terrain" and item.command == it.NAV_TAKEOFF else frame_name


def _rows(sortie, plan, geo, terrain) -> list[tuple]:
    """``(command, frame, params[7], item, frame name)`` of each item of a sortie, in order."""
    home_ground = sortie.home[2]
    rows = []
    for item in sortie.items:
        p = [float(v) for v in item.params]
        if item.xyz is not None:
            lat, lon = (float(v) for v in geo.to_geo(item.xyz[0], item.xyz[1]))
            frame_name = item_frame(item, plan.settings.altitude_frame)
            rows.append((item.command, FRAME_OF[frame_name], p + [lat, lon, _altitude(item, frame_name, geo, terrain,
                                                                                  home_ground)], item, frame_name))
        else:
            rows.append((item.command, it.FRAME_MISSION, p + [float(v) for v in item.tail], item, None))
    return rows


def _json_number(v: float):
    return None if math.isnan(v) else round(v, 8)


def _rally_points(sortie, geo) -> list[list[float]]:
    """``[[lat, lon, alt above home]]`` of a sortie's rally point (none when its return flies home)."""
    if sortie.rally is None:
        return []
    lat, lon = (float(v) for v in geo.to_geo(sortie.rally[0], sortie.rally[1]))
    return [[round(lat, 8), round(lon, 8), round(float(sortie.rally[2] - sortie.home[2]), 3)]]


def qgc_plan(sortie, plan, geo, terrain) -> str:
    """QGroundControl ``.plan`` of one sortie (module docstring)."""
    frame_name = plan.settings.altitude_frame
    home_lat, home_lon = (float(v) for v in geo.to_geo(sortie.home[0], sortie.home[1]))
    items = []
    for command, frame, params, item, item_frame_name in _rows(sortie, plan, geo, terrain):
        values = [_json_number(v) for v in params]
        entry = {"autoContinue": True, "command": command, "doJumpId": len(items) + 1, "frame": frame,
                 "params": values, "type": "SimpleItem"}
        if item.xyz is not None:  # QGroundControl reads Altitude for params[6]: the two are one number, to the mm
            values[6] = round(params[6], 3)
            entry.update(AltitudeMode=QGC_ALT_MODE[item_frame_name], Altitude=values[6],
                         AMSLAltAboveTerrain=round(float(geo.amsl(item.xyz[2])), 3))
        items.append(entry)
    doc = {"fileType": "Plan", "geoFence": {"circles": [], "polygons": [], "version": 2}, "groundStation": "agrifly",
           "mission": {"cruiseSpeed": plan.airspeed_mps, "firmwareType": it.MAV_AUTOPILOT[plan.settings.autopilot],
                       "globalPlanAltitudeMode": QGC_ALT_MODE[frame_name], "hoverSpeed": 5, "items": items,
                       "plannedHomePosition": [round(home_lat, 8), round(home_lon, 8),
                                               round(float(geo.amsl(sortie.home[2])), 3)],
                       "vehicleType": it.MAV_TYPE_FIXED_WING, "version": 2},
           "rallyPoints": {"points": _rally_points(sortie, geo), "version": 2}, "version": 1}
    return json.dumps(doc, indent=2) + "\n"


def _wpl_number(v: float) -> str:
    return "nan" if math.isnan(v) else f"{v:.8f}".rstrip("0").rstrip(".") if abs(v) < 1e6 else f"{v:.3f}"


def qgc_wpl(sortie, plan, geo, terrain) -> str:
    """``QGC WPL 110`` of one sortie: line 0 home (AMSL), then the items (module docstring)."""
    home_lat, home_lon = (float(v) for v in geo.to_geo(sortie.home[0], sortie.home[1]))
    rows = [(it.NAV_WAYPOINT, it.FRAME_GLOBAL, [0.0, 0.0, 0.0, 0.0, home_lat, home_lon, float(geo.amsl(sortie.home[2]))])]
    rows += [(c, f, p) for c, f, p, *_ in _rows(sortie, plan, geo, terrain)]
    lines = ["QGC WPL 110"]
    for index, (command, frame, p) in enumerate(rows):
        fields = [str(index), "1" if index == 0 else "0", str(frame), str(command)]
        fields += [_wpl_number(v) for v in p[:4]]
        fields += [f"{p[4]:.8f}" if not math.isnan(p[4]) else "nan", f"{p[5]:.8f}" if not math.isnan(p[5]) else "nan",
                   f"{p[6]:.3f}" if not math.isnan(p[6]) else "nan", "1"]
        lines.append("\t".join(fields))
    return "\n".join(lines) + "\n"


def rally_file(sortie, geo) -> str:
    """MAVProxy's rally file of a sortie's rally point (module docstring): break altitude 0, no landing
    direction, no flags (ArduPlane's RTL reads the position and altitude only); a comment alone for a
    sortie that returns home (loaded, it clears the rally points an earlier sortie left)."""
    points = _rally_points(sortie, geo)
    return ("# agrifly: the rally point of this sortie\n" if points else
            "# agrifly: no rally point for this sortie: its return flies home\n") + "".join(f"RALLY {lat:.8f}\t{lon:.8f}\t{alt:.0f}\t0\t0\t0\n" for lat, lon, alt in points)


def param_file(plan) -> str:
    """``mission.param`` (ArduPilot): ``NAME,VALUE`` per line, each after a comment saying why."""
    out = ["# agrifly: the ArduPlane parameters this mission assumes (ArduPlane 4.5+ names; the altitude slope "
           "under both its names, ALT_SLOPE_MIN and GLIDE_SLOPE_MIN)",
           "# load in the ground station before flying; docs/from-plan-to-aircraft.md says which to keep"]
    for name, value, why in plan.params:
        out.append(f"# {why}")
        out.append(f"{name},{value:g}")
    return "\n".join(out) + "\n"


def sortie_names(plan, ext: str) -> list[str]:
    """``mission.EXT`` for one sortie, ``mission-1.EXT``, ``mission-2.EXT``, ... for several."""
    n = len(plan.sorties)
    return [f"mission.{ext}"] if n == 1 else [f"mission-{k + 1}.{ext}" for k in range(n)]


def sortie_number(name) -> int:
    """The sortie of a mission file named by :func:`sortie_names` (0 for the one of a single sortie),
    to put a run's files in the order they are flown."""
    stem = os.path.basename(os.fspath(name)).split(".")[0]
    return int(stem.split("-")[-1]) if "-" in stem else 0


def rtl_of(params: dict) -> tuple[float, float] | None:
    """``(RTL_ALTITUDE, the loiter radius)`` of ``mission.param``'s values
    (:func:`~agrifly.flightplan.params.rtl_loiter_radius`), or None without an RTL altitude."""
    if "RTL_ALTITUDE" not in params:
        return None
    return float(params["RTL_ALTITUDE"]), abs(rtl_loiter_radius(params))


def mission_files(plan, geo, terrain, formats) -> dict[str, bytes]:
    """The contents of the mission files asked for (``plan``, ``waypoints``), and ``mission.param``
    for ArduPilot, by file name (nothing is written); none when neither is asked for."""
    out = {}
    if not {"plan", "waypoints"} & set(formats):
        return out
    for fmt, ext, writer in (("plan", "plan", qgc_plan), ("waypoints", "waypoints", qgc_wpl)):
        if fmt in formats:
            for name, sortie in zip(sortie_names(plan, ext), plan.sorties):
                out[name] = writer(sortie, plan, geo, terrain).encode()
                # every sortie's, once one has a rally point: an empty file clears what an earlier sortie loaded
                # (ArduPilot keeps rally points between missions; QGroundControl uploads each .plan's, empty or not)
                if fmt == "waypoints" and any(x.rally is not None for x in plan.sorties):
                    out[os.path.splitext(name)[0] + RALLY_EXT] = rally_file(sortie, geo).encode()
    if plan.params:
        out["mission.param"] = param_file(plan).encode()
    return out


# --------------------------------------------------------------------------- reading


def _refuse(name: str, why: str):
    raise AgriflyInputError(f"mission file {name!r}: {why}")


def _read_plan(name: str, text: str):
    try:
        doc = json.loads(text)
    except ValueError as exc:
        _refuse(name, f"not valid JSON ({exc})")
    if not isinstance(doc, dict) or doc.get("fileType") != "Plan" or not isinstance(doc.get("mission"), dict):
        _refuse(name, "not a QGroundControl plan (fileType Plan with a mission)")
    m = doc["mission"]
    if m.get("vehicleType", it.MAV_TYPE_FIXED_WING) != it.MAV_TYPE_FIXED_WING:
        _refuse(name, f"a plan for vehicle type {m.get('vehicleType')!r}, not a fixed wing (1)")
    home = m.get("plannedHomePosition")
    if not (isinstance(home, list) and len(home) == 3 and all(isinstance(v, (int, float)) for v in home)):
        _refuse(name, "plannedHomePosition must be [lat, lon, alt]")
    rows = []
    for k, item in enumerate(m.get("items") or []):
        if not isinstance(item, dict) or item.get("type") != "SimpleItem":
            _refuse(name, f"item {k + 1} is not a simple item (agrifly flies simple items only)")
        params = item.get("params")
        if not (isinstance(params, list) and len(params) == 7):
            _refuse(name, f"item {k + 1} needs seven params")
        numbers = (item.get("command", -1), item.get("frame", -1), *(v for v in params if v is not None))
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in numbers):
            _refuse(name, f"item {k + 1}: its command, frame and params must be numbers (null for an unused param)")
        rows.append((int(item.get("command", -1)), int(item.get("frame", -1)),
                     [math.nan if v is None else float(v) for v in params]))
    firmware = {3: "ardupilot", 12: "px4"}.get(m.get("firmwareType"), "")
    return firmware, tuple(float(v) for v in home), rows, doc.get("rallyPoints") or {}


def _read_wpl(name: str, text: str):
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if not lines or lines[0].strip() not in ("QGC WPL 110",):
        _refuse(name, "a .waypoints file begins with the line QGC WPL 110")
    rows = []
    for n, line in enumerate(lines[1:], start=2):
        f = line.split("\t") if "\t" in line else line.split()
        if len(f) != 12:
            _refuse(name, f"line {n} has {len(f)} fields, not 12")
        try:
            rows.append((int(f[3]), int(f[2]), [float(v) for v in f[4:11]]))
        except ValueError:
            _refuse(name, f"line {n} holds a field that is not a number")
    if not rows:
        _refuse(name, "no home line")
    home = rows[0][2][4:7]
    return "ardupilot", tuple(home), rows[1:]


def _read_rows(filename) -> tuple[str, str, tuple, list, list]:
    """``(name, firmware, home (lat, lon, alt), rows, rally)`` of a mission file, each row ``(command, frame,
    params[7])``, its rally points as :func:`_rally_rows` reads them."""
    name = os.fspath(filename)
    if not os.path.isfile(name):
        raise AgriflyInputError(f"mission file {name!r} does not exist")
    with open(name, encoding="utf-8", errors="replace") as fh:
        text = fh.read()
    ext = os.path.splitext(name)[1].lower()
    if ext == ".plan":
        firmware, home, rows, rally = _read_plan(name, text)
    elif ext in (".waypoints", ".txt"):
        (firmware, home, rows), rally = _read_wpl(name, text), None
    else:
        _refuse(name, "use a .plan or .waypoints file")
    return name, firmware, home, rows, _rally_rows(name, rally)


def mission_points(filename, geo) -> list[tuple[float, float]]:
    """Local ``(x, y)`` of a mission file's home and located items, in ``geo``'s frame: where the
    terrain under it must be read."""
    name, _, home, rows, rally = _read_rows(filename)
    if geo is None:
        _refuse(name, "its positions are in degrees and this terrain has no geographic reference")
    pts = [(home[0], home[1])] + [(p[4], p[5]) for c, _, p in rows if c in it.WITH_LOCATION]
    pts += [(lat, lon) for lat, lon, _ in rally]
    return [tuple(float(v) for v in geo.from_geo(lat, lon)) for lat, lon in pts]


def read_mission(filename, site) -> tuple[str, tuple, list]:
    """``(firmware, home (x, y, z), items)`` of a ``.plan`` or ``.waypoints`` file, in the local
    frame of ``site`` (module docstring); the items are :class:`~agrifly.flightplan.items.Item`."""
    name, firmware, home, rows, _ = _read_rows(filename)
    if site.geo is None:
        _refuse(name, "its positions are in degrees and this terrain has no geographic reference")
    if not rows:
        _refuse(name, "the mission is empty")
    datum = float(site.geo.amsl(0.0))
    hx, hy = (float(v) for v in site.geo.from_geo(home[0], home[1]))
    home_z = float(home[2]) - datum
    items = []
    executed = it.EXECUTED.get(firmware, set(it.NAMES))
    for k, (command, frame, p) in enumerate(rows):
        if command not in it.NAMES:
            _refuse(name, f"item {k + 1}: command {command} is not one agrifly flies")
        if command not in executed:
            _refuse(name, f"item {k + 1} ({it.NAMES[command]}): {'ArduPlane' if firmware == 'ardupilot' else 'PX4'} "
                          "does not execute it on a fixed wing")
        bad = [j + 1 for j in range(3) if not math.isfinite(p[j])]
        if bad and firmware != "px4":  # PX4's DO_SET_ACTUATOR leaves its other outputs alone with NaN
            _refuse(name, f"item {k + 1} ({it.NAMES[command]}): param{bad[0]} is not a number (ArduPilot refuses NaN "
                          "in params 1-3)")
        if command in it.WITH_LOCATION:
            if not (math.isfinite(p[4]) and math.isfinite(p[5]) and math.isfinite(p[6])):
                _refuse(name, f"item {k + 1} ({it.NAMES[command]}): its position or altitude is not a number")
            if frame not in READABLE_FRAMES:
                _refuse(name, f"item {k + 1} ({it.NAMES[command]}): frame {frame} is not one agrifly can fly")
            x, y = (float(v) for v in site.geo.from_geo(p[4], p[5]))
            if frame in (it.FRAME_GLOBAL, 5):
                z = p[6] - datum
            elif frame in (it.FRAME_GLOBAL_RELATIVE_ALT, 6):
                z = home_z + p[6]
            else:
                ground, known = height_beyond(site.terrain, x, y)  # as the writer took it: a preset map's everywhere
                if not bool(known):
                    _refuse(name, f"item {k + 1} is above the terrain but outside the terrain read")
                z = float(ground) + p[6]
            items.append(Item(command, tuple(p[:4]), (x, y, float(z)), it.NAMES[command], frame=frame))
        else:
            items.append(Item(command, tuple(p[:4]), None, it.NAMES[command], tail=tuple(p[4:7])))
    return firmware, (hx, hy, home_z), items


def _rally_rows(name: str, rally) -> list[tuple[float, float, float]]:
    """``[(lat, lon, alt above home)]``: a ``.plan``'s ``rallyPoints`` object ``rally`` as parsed, or (``rally``
    None) the rally file beside a ``.waypoints`` (its name with :data:`RALLY_EXT`; none when there is none)."""
    points, source = [], name
    if rally is not None:
        if not isinstance(rally, dict) or not isinstance(rally.get("points", []), list):
            _refuse(name, "rallyPoints must be {version: 2, points: [[lat, lon, alt], ...]}")
        for k, p in enumerate(rally.get("points") or [], start=1):
            if not (isinstance(p, list) and len(p) == 3 and all(isinstance(v, (int, float)) for v in p)):
                _refuse(name, f"rally point {k} must be [lat, lon, alt]")
            points.append(tuple(float(v) for v in p))
    else:
        source = os.path.splitext(name)[0] + RALLY_EXT
        if not os.path.isfile(source):
            return []
        with open(source, encoding="utf-8", errors="replace") as fh:
            for n, line in enumerate(fh, start=1):
                fields = line.split()
                if not fields or fields[0].startswith("#"):
                    continue
                if len(fields) != 7 or fields[0].upper() != "RALLY":
                    _refuse(source, f"line {n} is not RALLY lat lon alt break_alt land_dir flags")
                try:
                    points.append((float(fields[1]), float(fields[2]), float(fields[3])))
                except ValueError:
                    _refuse(source, f"line {n} holds a field that is not a number")
    for k, (lat, lon, alt) in enumerate(points, start=1):
        if not all(math.isfinite(v) for v in (lat, lon, alt)) or abs(lat) > 90 or abs(lon) > 180:
            _refuse(source, f"rally point {k} is not a position")
    return points


def read_rally(filename, site) -> list[tuple[float, float, float]]:
    """The rally points of a mission file (:func:`_rally_rows`), local ``(x, y, z)``, ``z`` above the datum
    (ArduPilot counts a rally point's altitude above home); refused (one line) when malformed."""
    name, _, home, _, rally = _read_rows(filename)
    if site.geo is None:
        _refuse(name, "its positions are in degrees and this terrain has no geographic reference")
    home_z = float(home[2]) - float(site.geo.amsl(0.0))
    return [(*(float(v) for v in site.geo.from_geo(lat, lon)), home_z + alt) for lat, lon, alt in rally]


def read_param_file(filename) -> dict[str, float]:
    """``{NAME: value}`` of an ArduPilot parameter file.

    Reads Mission Planner's and MAVProxy's ``NAME,VALUE`` and ``NAME VALUE`` lines (with full-line
    ``#`` comments, as pymavlink's ``MAVParmDict.load``) and QGroundControl's tab-separated
    ``vehicle component NAME VALUE type`` lines; refuses (one line) anything else.
    """
    name = os.fspath(filename)
    if not os.path.isfile(name):
        raise AgriflyInputError(f"parameter file {name!r} does not exist")
    out = {}
    with open(name, encoding="utf-8", errors="replace") as fh:
        for n, raw in enumerate(fh, start=1):
            line = raw.strip()
            if not line or line.startswith("#"):
                continue
            fields = line.split("\t") if line.count("\t") == 4 else line.replace(",", " ").split()
            if len(fields) == 5:
                fields = fields[2:4]
            if len(fields) != 2:
                raise AgriflyInputError(f"parameter file {name!r}, line {n}: expected NAME,VALUE, got {line!r}")
            key, value = fields
            try:
                out[key.strip().upper()] = float(value)
            except ValueError:
                raise AgriflyInputError(f"parameter file {name!r}, line {n}: {value!r} is not a number") from None
    return out
