"""Obstacle files: every feature is used or reported ignored, never silently dropped (issue 24)."""

import json
import warnings

import numpy as np
import pytest

from agrifly import GridTerrain
from agrifly.io.geofiles import read_obstacles
from support import obstacle_file

# a 300 m x 200 m DEM of tilted ground, 10 m cells, placed on the preset maps' default origin
TERRAIN = GridTerrain(np.add.outer(np.linspace(0.0, 20.0, 21), np.linspace(100.0, 130.0, 31)), cell=10.0)
B = TERRAIN.bounds


def _on_terrain(points: np.ndarray) -> bool:
    """The oracle: does any point of a densely sampled feature lie on the terrain?"""
    return bool(B.contains(points[:, 0], points[:, 1]).any())


def _densely(kind, pts, props):
    pts = np.asarray(pts, float).reshape(-1, 2)
    if kind == "Point":
        r = props["radius_m"] + 5.0  # the mast's radius and the obstacle margin
        a = np.linspace(0, 2 * np.pi, 720)
        rr = np.linspace(0, r, 60)[:, None]
        return (pts[0] + np.stack([rr * np.cos(a), rr * np.sin(a)], axis=-1)).reshape(-1, 2)
    t = np.linspace(0, 1, 4000)[:, None]
    edges = [p + t * (q - p) for p, q in zip(pts[:-1], pts[1:])]
    if kind == "Polygon":
        gx, gy = np.meshgrid(np.linspace(pts[:, 0].min(), pts[:, 0].max(), 300),
                             np.linspace(pts[:, 1].min(), pts[:, 1].max(), 300))
        edges.append(np.column_stack([gx.ravel(), gy.ravel()]))  # a rectangle: its bounding box is itself
    return np.concatenate(edges)


def _random_features(rng, n):
    feats = []
    for k in range(n):
        kind = rng.choice(["Polygon", "LineString", "Point"])
        c = rng.uniform([-120, -120], [420, 320])
        if kind == "Polygon":
            w, h = rng.uniform(10, 120, 2)
            pts = [c, c + [w, 0], c + [w, h], c + [0, h], c]
            props = {"name": f"zone {k}"}
        elif kind == "LineString":
            pts = [c, c + rng.uniform(-600, 600, 2)]
            props = {"name": f"wire {k}", "height_m": float(rng.uniform(5, 30))}
        else:
            pts = c
            props = {"name": f"mast {k}", "height_m": float(rng.uniform(5, 40)), "radius_m": float(rng.uniform(1, 8))}
        feats.append((str(kind), [list(map(float, p)) for p in pts] if kind != "Point" else list(map(float, pts)),
                      props))
    return feats


@pytest.mark.parametrize("seed", range(8))
def test_no_feature_is_silently_dropped(tmp_path, seed):
    rng = np.random.default_rng(seed)
    feats = _random_features(rng, 12)
    path, geo = obstacle_file(tmp_path, feats)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        hz = read_obstacles(path, geo, TERRAIN, 5.0)
    used = [z.name for z in hz.zones] + [w.name for w in hz.wires] + [m.name for m in hz.masts]
    names = [p["name"] for _, _, p in feats]
    assert sorted(used + list(hz.ignored)) == sorted(names)  # each feature once, used or ignored
    expected = {p["name"]: _on_terrain(_densely(kind, pts, p)) for kind, pts, p in feats}
    assert {n: n in used for n in names} == expected
    counts = hz.to_dict()["features"]
    assert counts == {"read": 12, "used": len(used), "ignored": list(hz.ignored)}
    if hz.ignored:
        assert len(caught) == 1 and f"{len(hz.ignored)} of 12 features lie wholly outside the terrain read" \
            in str(caught[0].message)
    else:
        assert not caught


def test_a_wire_whose_poles_both_stand_off_the_terrain_is_kept_at_its_height_over_it(tmp_path):
    # the line crosses the DEM from (-100, 100) to (400, 100): no vertex on it
    path, geo = obstacle_file(tmp_path, [("LineString", [(-100, 100), (400, 100)], {"name": "line", "height_m": 25})])
    hz = read_obstacles(path, geo, TERRAIN, 5.0)
    assert [w.name for w in hz.wires] == ["line"] and not hz.ignored
    x = np.linspace(0.0, 300.0, 61)
    ground = TERRAIN.height(x, np.full_like(x, 100.0))
    # a short crossing at each point of the line over the terrain must keep 25 m + 5 m above the ground there
    for xi, gi in zip(x, ground):
        req = hz.required(np.array([xi, xi]), np.array([95.0, 105.0]), 5.0)
        assert req.min() >= gi + 25.0 + 5.0 - 1e-9


def test_the_summary_counts_obstacles_read_used_and_ignored(tmp_path):
    from agrifly.cli import main

    p, _ = obstacle_file(tmp_path, [("Point", (100, 100), {"name": "mast", "height_m": 10, "radius_m": 2}),
                                    ("Point", (9000, 9000), {"name": "far mast", "height_m": 10, "radius_m": 2})])  # > 5 km off
    out = tmp_path / "run"
    assert main(["plan", "--obstacles", str(p), "--pop", "6", "--iters", "2", "--no-figure", "--export", "none",
                 "--out", str(out), "--allow-infeasible"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["safety"]["obstacles"]["features"] == {"read": 2, "used": 1, "ignored": ["far mast"]}
