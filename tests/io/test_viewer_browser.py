"""mission.html and the reproduction's report.html in a real browser (headless Chromium).

Each page is loaded from disk with no network.  A copy of it is instrumented with a
script at the top of its <head> that records uncaught errors, rejected promises and
``console.error`` calls, and after load writes them, the plotly traces of the page,
whether its images decoded and what mission.html's top view drew, into the DOM, which
Chromium dumps.  A screenshot of the page itself (not instrumented) must not be blank.
mission.html is also loaded with WebGL turned off (``NO_WEBGL``): its top view must still
be drawn, and a note must stand where the 3D view would be.

CI installs Debian's chromium (.ci/run); elsewhere these tests are skipped when no
Chromium is installed, and fail in CI (``CI`` set) rather than skip.
"""

import html
import json
import os
import re
import shutil
import subprocess

import numpy as np
import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None and not os.environ.get("CI"),
                                reason="no Chromium here (CI installs Debian's chromium)")

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--disable-quic",
         "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--virtual-time-budget=15000", "--window-size=1400,900"]
#: No WebGL at all: no GPU and no software fallback (SwiftShader) either.
NO_WEBGL = [f for f in FLAGS if f != "--enable-unsafe-swiftshader"] + ["--disable-software-rasterizer",
                                                                        "--disable-webgl"]

PROBE = """<script>
window.__agriflyErrors = [];
window.addEventListener('error', function (e) { window.__agriflyErrors.push('error: ' + e.message); });
window.addEventListener('unhandledrejection', function (e) { window.__agriflyErrors.push('rejection: ' + e.reason); });
(function () { var ce = console.error; console.error = function () {
  window.__agriflyErrors.push('console.error: ' + Array.prototype.join.call(arguments, ' ')); ce.apply(console, arguments); }; })();
function __agriflyTop() {  // what mission.html's top view (the 2D subplot) drew
  var gd = document.querySelector('.js-plotly-plot'), drag = document.querySelector('.nsewdrag');
  var top = document.querySelector('.js-plotly-plot .cartesianlayer .subplot.xy');
  var r = drag ? drag.getBoundingClientRect() : null;
  return top ? {images: Array.prototype.map.call(top.querySelectorAll('image'), function (i) {
                  return (i.getAttribute('href') || i.getAttribute('xlink:href') || '').length; }),
                lines: top.querySelectorAll('.scatterlayer .trace path.js-line').length,
                points: top.querySelectorAll('.scatterlayer .trace .points path').length,
                rect: r && [r.left, r.top, r.right, r.bottom],
                waypoints: gd.data.filter(function (t) { return t.name === 'waypoints'; }).map(function (t) {
                  return t.visible; })} : null; }
window.addEventListener('load', function () { setTimeout(function () {
  var plots = Array.prototype.map.call(document.querySelectorAll('.js-plotly-plot'), function (g) {
    return (g.data || []).map(function (t) { return t.type + ':' + t.name; }); });
  var images = Array.prototype.map.call(document.images, function (i) { return i.complete && i.naturalWidth > 0; });
  var fetched = performance.getEntriesByType('resource').map(function (r) { return r.name; });
  var notes = Array.prototype.map.call(document.querySelectorAll('.no-webgl'), function (d) {
    var r = d.getBoundingClientRect(); return {text: d.textContent, rect: [r.left, r.top, r.right, r.bottom]}; });
  var result = {errors: window.__agriflyErrors, plots: plots, images: images, fetched: fetched, notes: notes,
                webgl: !!document.createElement('canvas').getContext('webgl'), top: __agriflyTop()};
  // then press the "waypoints on" button, as a user would
  var on = Array.prototype.filter.call(document.querySelectorAll('.updatemenu-button'), function (b) {
    return b.textContent === 'waypoints on'; });
  if (on.length) on[0].dispatchEvent(new MouseEvent('click', {bubbles: true}));
  setTimeout(function () {
    result.afterWaypointsOn = on.length ? __agriflyTop() : null;
    var pre = document.createElement('pre'); pre.id = 'agrifly-probe';
    pre.textContent = JSON.stringify(result); document.body.appendChild(pre); }, 1000); }, 2000); });
</script>"""


def _chromium(tmp_path, *args, flags=FLAGS):
    assert CHROMIUM is not None, "CI must install chromium (see .ci/run)"
    profile = tmp_path / f"profile-{len(list(tmp_path.iterdir()))}"
    return subprocess.run([CHROMIUM, *flags, f"--user-data-dir={profile}", *args], capture_output=True, text=True,
                          timeout=180)


def probe(page, tmp_path, flags=FLAGS) -> dict:
    text = page.read_text()
    instrumented = tmp_path / ("probe-" + page.name)
    instrumented.write_text(text.replace("<head>", "<head>" + PROBE, 1))
    proc = _chromium(tmp_path, "--dump-dom", instrumented.as_uri(), flags=flags)
    found = re.search(r'<pre id="agrifly-probe">(.*?)</pre>', proc.stdout, flags=re.S)
    assert found, f"the page did not finish loading: {proc.stderr[-2000:]}"
    return json.loads(html.unescape(found.group(1)))


def screenshot(page, tmp_path, flags=FLAGS, name=None) -> np.ndarray:
    """The page as Chromium shows it in a 1400 x 900 window: RGB in [0, 1], shape (900, 1400, 3)."""
    from matplotlib.image import imread

    shot = tmp_path / f"{name or page.stem}.png"
    _chromium(tmp_path, f"--screenshot={shot}", page.as_uri(), flags=flags)
    return imread(shot)[..., :3]


def not_blank(pixels, where="the screenshot") -> None:
    assert pixels.std() > 0.05, f"{where} is blank"
    assert np.mean(pixels.min(axis=-1) < 0.9) > 0.05, f"{where} is nearly all white"


def screenshot_is_not_blank(page, tmp_path) -> None:
    not_blank(screenshot(page, tmp_path))


def region(pixels, rect) -> np.ndarray:
    """The pixels inside a DOM rectangle ``[left, top, right, bottom]`` (CSS px), 4 px in from its edges."""
    left, top, right, bottom = (int(round(v)) for v in rect)
    return pixels[top + 4:bottom - 4, left + 4:right - 4]


@pytest.fixture(scope="module")
def mission_page(tmp_path_factory):
    from agrifly.cli import main

    out = tmp_path_factory.mktemp("mission") / "run"
    assert main(["plan", "--map", "map3", "--pop", "30", "--iters", "8", "--out", str(out), "--allow-infeasible"]) == 0
    return out / "mission.html"


def test_mission_html_loads_with_every_layer_and_no_error(mission_page, tmp_path):
    result = probe(mission_page, tmp_path)
    assert result["errors"] == []
    assert not [u for u in result["fetched"] if not u.startswith(("file:", "data:", "blob:"))]  # no network
    (traces,) = result["plots"]
    assert traces == ["surface:terrain", "surface:coverage layer", "scatter3d:mission file (take-off, return)",
                      "scatter3d:path (colour: m AGL)", "scatter3d:sprayer on (in the band)", "scatter3d:waypoints",
                      "heatmap:ground (top view)", "heatmap:hillshade", "heatmap:coverage layer",
                      "scatter:mission file (take-off, return)", "scatter:sprayer on (in the band)",
                      "scatter:path (colour: m AGL)", "scatter:waypoints"]
    assert result["webgl"] and result["notes"] == []  # the 3D view drawn (SwiftShader's WebGL)
    screenshot_is_not_blank(mission_page, tmp_path)


def test_mission_html_is_self_contained(mission_page):
    text = mission_page.read_text()
    assert not re.search(r"<script[^>]*\ssrc=", text[:5000] + text[-20000:])  # plotly.js inlined, not linked
    assert 3e6 < len(text.encode()) < 15e6  # the data decimated


def test_report_html_loads_with_its_figures_and_no_error(tmp_path_factory, tmp_path):
    from agrifly.experiments import reproduce

    out = tmp_path_factory.mktemp("report")
    reproduce(out, quick=True, only="terrain,constraints", jobs=1, progress=False)
    page = out / "report.html"
    result = probe(page, tmp_path)
    assert result["errors"] == [] and not [u for u in result["fetched"] if u.startswith("http")]
    assert len(result["images"]) >= 2 and all(result["images"])
    screenshot_is_not_blank(page, tmp_path)


def test_the_probe_sees_errors(tmp_path):
    page = tmp_path / "broken.html"
    page.write_text("<!doctype html><html><head></head><body><p>x</p>"
                    "<script>console.error('bad thing'); undefinedFunction();</script></body></html>")
    errors = probe(page, tmp_path)["errors"]
    assert any("bad thing" in e for e in errors) and any("undefinedFunction" in e for e in errors)


@pytest.fixture(scope="module")
def cover_page(tmp_path_factory):
    """A cover mission with wind and a mast: every layer of the viewer (a band wide enough for the
    sprayer to open on these steep lanes: the coverage layer needs spray)."""
    from agrifly.cli import main

    base = tmp_path_factory.mktemp("cover")
    obstacles = base / "mast.geojson"
    from agrifly.terrain.geo import DEFAULT_ORIGIN, GeoReference

    lat, lon = GeoReference(*DEFAULT_ORIGIN).to_geo(180.0, 20.0)
    obstacles.write_text(json.dumps({"type": "Feature", "properties": {"name": "mast", "height_m": 20, "radius_m": 2},
                                     "geometry": {"type": "Point", "coordinates": [float(lon), float(lat)]}}))
    out = base / "run"
    assert main(["cover", "--map", "map1", "--field", "115,55;160,55;160,85;115,85", "--airspeed", "10",
                 "--max-bank", "40", "--swath", "10", "--spray-band", "5,60", "--min-clearance", "3", "--spray-agl",
                 "8", "--wind", "1,180", "--obstacles", str(obstacles), "--out", str(out), "--allow-infeasible",
                 "--export", "none"]) in (0, 3)
    return out / "mission.html"


def test_cover_mission_html_shows_field_lanes_phases_obstacles_and_wind(cover_page, tmp_path):
    result = probe(cover_page, tmp_path)
    assert result["errors"] == []
    assert not [u for u in result["fetched"] if not u.startswith(("file:", "data:", "blob:"))]
    (traces,) = result["plots"]
    for expected in ("surface:terrain", "surface:coverage layer", "scatter3d:field outline",
                     "scatter3d:lanes (on the ground)", "scatter3d:mast", "scatter3d:transit", "scatter3d:turn",
                     "scatter3d:sprayer on", "scatter3d:waypoints", "cone:wind"):
        assert expected in traces, (expected, traces)
    for expected in ("heatmap:ground (top view)", "heatmap:hillshade", "heatmap:coverage layer",
                     "scatter:field outline", "scatter:lanes (on the ground)", "scatter:mast", "scatter:sprayer on",
                     "scatter:waypoints"):
        assert expected in traces, (expected, traces)  # the top view's
    assert any(t.startswith("scatter3d:wind 1 m/s from 180 deg") for t in traces)
    assert any(t.startswith("scatter:wind 1 m/s from 180 deg") for t in traces)
    assert result["webgl"] and result["notes"] == []
    screenshot_is_not_blank(cover_page, tmp_path)


@pytest.mark.parametrize("page", ["cover_page", "mission_page"])
def test_without_webgl_the_top_view_is_drawn_and_a_note_stands_for_the_3d_view(page, request, tmp_path):
    from agrifly.io.viewer import NO_WEBGL_NOTE

    page = request.getfixturevalue(page)
    result = probe(page, tmp_path, flags=NO_WEBGL)
    assert not result["webgl"] and result["errors"] == []
    (note,) = result["notes"]
    assert note["text"] == NO_WEBGL_NOTE  # not plotly's link to get.webgl.org
    top = result["top"]
    # the top view's ground (elevation, hillshade, coverage) as decoded images, its lines as SVG paths
    assert len(top["images"]) >= 3 and min(top["images"]) > 1000
    assert top["lines"] >= 3
    assert note["rect"][2] <= top["rect"][0]  # the note covers the 3D view only, left of the top view
    # the "waypoints on" button works without WebGL too
    after = result["afterWaypointsOn"]
    assert top["waypoints"] == ["legendonly", "legendonly"] and after["waypoints"] == [True, True]
    assert after["points"] > top["points"] and after["images"] == top["images"]  # their markers drawn
    pixels = screenshot(page, tmp_path, flags=NO_WEBGL)
    not_blank(region(pixels, top["rect"]), "the top view")
    grey = region(pixels, note["rect"])
    assert np.mean(np.abs(grey - grey[0, 0]).max(axis=-1) < 0.02) > 0.9  # the note on its plain background
