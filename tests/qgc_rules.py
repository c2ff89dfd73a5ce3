"""QGroundControl's and the autopilots' rules for a mission file, transcribed as checks (the tests' oracle).

Each rule names the source it is read from (QGroundControl master, ``src/``; ArduPilot master;
PX4 main); ``docs/autopilots.md`` holds the same list for users.  :func:`plan_problems` returns
one line per broken rule; an empty list is a file QGroundControl loads with its altitudes as
written and the named firmware accepts.
"""

from __future__ import annotations

import math

#: QGroundControlQmlGlobal::AltMode -> the MAV_FRAME it writes (SimpleMissionItem::_altitudeModeChanged).
ALT_MODE_FRAME = {1: 3, 2: 0, 3: 0, 4: 10}
#: Commands that carry a location (MAVLink common.xml).
LOCATED = {16, 17, 18, 19, 21, 22, 31}
#: What PX4 refuses on a fixed wing (MissionFeasibilityChecker / mission_block.cpp): an item it
#: does not know aborts the upload.
PX4_REFUSED = {183, 216, 18}


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def plan_problems(doc: dict) -> list[str]:
    """The rules a ``.plan`` breaks (empty: none)."""
    out = []
    # PlanMasterController::loadFromJson, JsonHelper::validateInternalQGCJsonFile: the top level
    if doc.get("fileType") != "Plan":
        out.append("fileType is not Plan")
    if doc.get("version") != 1:
        out.append("version is not 1")
    if not isinstance(doc.get("groundStation"), str):
        out.append("groundStation is not a string")
    for key in ("mission", "geoFence", "rallyPoints"):
        if not isinstance(doc.get(key), dict):
            out.append(f"{key} is not an object")
    if out:
        return out
    m = doc["mission"]
    # MissionController::_loadJsonMissionFileV2, JsonHelper::loadGeoCoordinate
    home = m.get("plannedHomePosition")
    if not (isinstance(home, list) and len(home) == 3 and all(_number(v) for v in home)):
        out.append("plannedHomePosition is not [lat, lon, alt] of numbers")
    if not isinstance(m.get("items"), list):
        return out + ["mission.items is not an array"]
    if m.get("firmwareType") not in (3, 12):
        out.append(f"firmwareType {m.get('firmwareType')!r} is neither ArduPilot (3) nor PX4 (12)")
    for key in ("vehicleType", "cruiseSpeed", "hoverSpeed", "globalPlanAltitudeMode"):
        if key in m and not _number(m[key]):
            out.append(f"mission.{key} is not a number")
    if m.get("vehicleType") != 1:
        out.append("vehicleType is not 1 (fixed wing)")
    if m.get("globalPlanAltitudeMode", 0) not in (0, 1, 2, 3, 4):
        out.append("globalPlanAltitudeMode outside 0-4")
    # RallyPointController::load, GeoFenceController::load: version 2 with their arrays
    rp, gf = doc["rallyPoints"], doc["geoFence"]
    if rp.get("version") != 2 or not isinstance(rp.get("points"), list):
        out.append("rallyPoints is not {version: 2, points: [...]}")
    # JsonHelper::loadGeoCoordinateArray (altitude required); RallyPointManager uploads each in
    # MAV_FRAME_GLOBAL_RELATIVE_ALT, and ArduPilot's MissionItemProtocol_Rally stores the altitude as int16 metres
    for k, p in enumerate(rp.get("points") or [], start=1):
        if not (isinstance(p, list) and len(p) == 3 and all(_number(v) for v in p)):
            out.append(f"rally point {k} is not [lat, lon, alt]")
        elif not (-32768 <= p[2] <= 32767 and float(p[2]).is_integer()):
            out.append(f"rally point {k}: altitude {p[2]} is not whole metres (ArduPilot truncates it)")
    if not isinstance(gf.get("circles", []), list) or not isinstance(gf.get("polygons", []), list):
        out.append("geoFence circles/polygons are not arrays")
    for k, item in enumerate(m["items"]):
        out += [f"item {k + 1}: {p}" for p in _item_problems(item, k, m.get("firmwareType"))]
    return out


def _item_problems(item: dict, k: int, firmware) -> list[str]:
    out = []
    # MissionItem::load(QJsonObject): type, frame, command, params[7], autoContinue bool, doJumpId
    if item.get("type") != "SimpleItem":
        return ["not a SimpleItem"]
    for key in ("frame", "command"):
        if not _number(item.get(key)):
            out.append(f"{key} is not a number")
    params = item.get("params")
    if not (isinstance(params, list) and len(params) == 7):
        return out + ["params is not an array of 7"]
    if not all(v is None or _number(v) for v in params[:4]):
        out.append("params 1-4 are not numbers or null")
    if not all(_number(v) for v in params[4:]):
        out.append("params 5-7 are not numbers")
    if not isinstance(item.get("autoContinue"), bool):
        out.append("autoContinue is not a boolean")
    if item.get("doJumpId") != k + 1:
        out.append(f"doJumpId {item.get('doJumpId')!r} is not its sequence number {k + 1}")
    command, frame = item.get("command"), item.get("frame")
    # AP_Mission::mavlink_int_to_mission_cmd: NaN in params 1-3, or in param 4 but for a few commands
    if firmware == 3 and any(v is None for v in params[:3]):
        out.append("a NaN (null) in params 1-3, which ArduPilot refuses")
    if firmware == 3 and params[3] is None and command not in (16, 17, 21, 22, 84, 85):
        out.append("a NaN (null) param 4 on a command ArduPilot refuses it for")
    # SimpleMissionItem::load: altitude keys all or none, and the mode agrees with the frame
    alt_keys = {"AltitudeMode", "Altitude", "AMSLAltAboveTerrain"} & set(item)
    if alt_keys and len(alt_keys) != 3:
        out.append("AltitudeMode, Altitude and AMSLAltAboveTerrain must come together")
    if len(alt_keys) == 3:
        mode = item["AltitudeMode"]
        if ALT_MODE_FRAME.get(mode) != frame:
            out.append(f"AltitudeMode {mode} with frame {frame}: QGroundControl rewrites the frame")
        if mode == 3:
            out.append("AltitudeMode 3 (calculated above terrain): QGroundControl recomputes the altitude")
        if not _number(item["Altitude"]) or (mode in (1, 2, 4) and abs(item["Altitude"] - params[6]) > 1e-6):
            out.append("Altitude is not params[6]")
    if command in LOCATED:
        lat, lon, alt = params[4:7]
        if not (-90 <= lat <= 90 and -180 <= lon <= 180 and abs(alt) < 83000):
            out.append("position outside the ranges AP_Mission accepts")
        if frame not in (0, 3, 10):
            out.append(f"located item in frame {frame}")
        if command == 16 and all(_number(v) for v in params[1:3]) and (params[1] > 255 or params[2] > 255):
            out.append("waypoint acceptance or pass-by over 255 m (ArduPlane clamps them)")
    elif frame != 2:
        out.append(f"an item without a location in frame {frame}, not MISSION (2)")
    if firmware == 12:  # PX4 refuses these on a fixed wing
        if command in PX4_REFUSED:
            out.append(f"command {command}, which PX4 refuses")
        if frame == 10:
            out.append("the terrain frame, which PX4 refuses")
    if firmware == 3 and command == 216:
        out.append("DO_SPRAYER, which ArduPlane accepts and ignores (no sprayer library on Plane)")
    return out


def wpl_problems(text: str, firmware: str = "ardupilot") -> list[str]:
    """The rules a ``QGC WPL 110`` file breaks (MissionController::_loadTextMissionFile,
    MissionItem::load(QTextStream)): the header, then 12 tab-separated fields per line; for
    ArduPilot no NaN in params 1-3 (AP_Mission)."""
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines = lines[:-1]
    out = [] if lines and lines[0] == "QGC WPL 110" else ["the first line is not QGC WPL 110"]
    for n, line in enumerate(lines[1:], start=2):
        f = line.split("\t")
        if len(f) != 12:
            out.append(f"line {n}: {len(f)} tab-separated fields, not 12")
            continue
        if int(f[0]) != n - 2:
            out.append(f"line {n}: sequence {f[0]}, not {n - 2}")
        try:
            values = [float(v) for v in f[4:11]]
        except ValueError:
            out.append(f"line {n}: a field that is not a number")
            continue
        if firmware == "ardupilot" and not all(math.isfinite(v) for v in values[:3]):
            out.append(f"line {n}: NaN in params 1-3")
    return out
