"""The viewer's page in a real browser: headless Chromium (the system's ``chromium``) by Playwright.

Pages are made from the sample recordings; each test opens one from disk
(``file://``) and listens for console errors, script errors, dialogs and
every request. Pixels are checked against where the page's camera says the
markers are, projected here from the file as ezc3d reads it.
"""

import io
import shutil
import time

import ezc3d
import numpy as np
import pytest
from folders import SAMPLES
from PIL import Image
from playwright.sync_api import sync_playwright
from test_view import HOSTILE, hostile_recording

from arms_animation.cli import main
from arms_animation.core.c3d import write_c3d

VIEWPORT = {"width": 1100, "height": 700}


@pytest.fixture(scope="module")
def browser():
    executable = shutil.which("chromium") or shutil.which("chromium-browser")
    if executable is None:
        pytest.fail("no chromium on the PATH: install the system's chromium package "
                    "(make test does: apt-get install -y chromium)")
    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=executable,
                                              args=["--no-sandbox"])
        yield chromium
        chromium.close()


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    """The pages the tests open, made once by the command a user runs."""
    folder = tmp_path_factory.mktemp("pages")
    made = {}
    for name, source, extra in (
            ("pig", SAMPLES / "PiG_Motion-FlatFoot-Full.c3d", ["--fit"]),
            ("bts", SAMPLES / "BTS.c3d", []),
            ("plates", SAMPLES / "quirks" / "ADemo1_rewrite_c3d_pc_float.c3d", []),
            ("hostile", hostile_recording(folder), [])):
        made[name] = folder / f"{name}.html"
        assert main(["view", str(source), "-o", str(made[name]), *extra]) == 0
    return made


class Opened:
    """A page opened from disk, with everything it said and asked for."""

    def __init__(self, browser, path):
        self.context = browser.new_context(viewport=VIEWPORT, device_scale_factor=1)
        self.page = self.context.new_page()
        self.errors, self.dialogs, self.requests = [], [], []
        self.page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("dialog", lambda d: (self.dialogs.append(d.message), d.dismiss()))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.context.route("**/*", lambda route: (self.requests.append(route.request.url),
                                                  route.continue_()))
        self.url = path.as_uri()
        self.page.goto(self.url)
        until(self.page, "window.armsViewer && window.armsViewer.ready")

    def frame(self):
        return self.page.evaluate("armsViewer.frame")

    def only_the_page_was_asked_for(self):
        return set(self.requests) == {self.url}


@pytest.fixture
def opened(browser):
    made = []

    def open_page(path):
        made.append(Opened(browser, path))
        return made[-1]

    yield open_page
    for page in made:
        page.context.close()


def until(page, expression, timeout=30.0):
    """Poll from here: the page's policy refuses the eval Playwright's waiting runs in it."""
    end = time.monotonic() + timeout
    while not page.evaluate(expression):
        assert time.monotonic() < end, f"the page never said {expression}"
        time.sleep(0.01)


def settle(page):
    page.evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


def canvas_pixels(page) -> np.ndarray:
    png = page.locator("#view").screenshot()
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def marker_pixels(rgb: np.ndarray) -> np.ndarray:
    """Where the markers' colour (a light grey, #e8e8e8) is, within anti-aliasing."""
    return (rgb.min(axis=2) > 200) & (np.ptp(rgb, axis=2) < 24)


def projected(camera, world: np.ndarray) -> np.ndarray:
    """Pixels of world points through the camera the page reports (a pinhole)."""
    eye = np.array(camera["eye"])
    basis = np.array([camera["right"], camera["up"], camera["forward"]])
    local = (world - eye) @ basis.T
    x = camera["width"] / 2 + camera["focal"] * local[:, 0] / local[:, 2]
    y = camera["height"] / 2 - camera["focal"] * local[:, 1] / local[:, 2]
    return np.column_stack([x, y])


def markers_by_ezc3d(path, labels, frame):
    """The named markers at a frame (metres), NaN where ezc3d says the sample is invalid."""
    c = ezc3d.c3d(str(path))
    names = [s.strip() for s in c["parameters"]["POINT"]["LABELS"]["value"]]
    index = [names.index(label) for label in labels]
    points = c["data"]["points"][:, index, frame]  # (4, n)
    xyz = points[:3].T / 1000.0
    xyz[points[3] < 0] = np.nan
    return xyz


@pytest.mark.parametrize("name", ["pig", "bts", "plates", "hostile"])
def test_the_page_loads_without_an_error_or_a_request(name, pages, opened):
    page = opened(pages[name])
    settle(page.page)
    assert page.errors == [] and page.dialogs == []
    assert page.only_the_page_was_asked_for(), page.requests


@pytest.mark.parametrize("name, source, up, frame", [
    ("pig", "PiG_Motion-FlatFoot-Full.c3d", (0, 0, 1), 150),
    ("bts", "BTS.c3d", (0, 1, 0), 450)])
def test_the_markers_are_drawn_where_the_camera_puts_them(name, source, up, frame, pages,
                                                          opened):
    page = opened(pages[name]).page
    page.evaluate("armsViewer.setView('front')")
    page.evaluate(f"armsViewer.setFrame({frame})")
    for layer in page.locator("#layers input").all()[1:]:  # the markers alone
        layer.uncheck()
    settle(page)
    camera = page.evaluate("armsViewer.camera()")
    labels = page.evaluate("JSON.parse(document.getElementById('scene-data').textContent)"
                           ".groups[0].labels")
    lab = markers_by_ezc3d(SAMPLES / source, labels, frame)
    right = np.array([1.0, 0, 0])
    vertical = np.array(up, dtype=float)
    world = lab @ np.stack([right, np.cross(vertical, right), vertical]).T
    where = projected(camera, world[np.isfinite(world).all(axis=1)])
    rgb = canvas_pixels(page)
    white = marker_pixels(rgb)
    ys, xs = np.nonzero(white)
    assert len(where) > 15 and len(xs) > 5 * len(where)
    drawn = [white[max(int(y) - 2, 0):int(y) + 3, max(int(x) - 2, 0):int(x) + 3].any()
             for x, y in where]
    assert np.mean(drawn) > 0.95  # each marker is drawn at its place ...
    nearest = np.min(np.hypot(xs[:, None] - where[None, :, 0],
                              ys[:, None] - where[None, :, 1]), axis=1)
    assert np.mean(nearest < 5) > 0.98  # ... and nothing of their colour elsewhere
    height, width = np.ptp(ys), np.ptp(xs)
    assert height > 1.3 * width  # a walker seen from the front stands upright


def test_a_gap_is_not_drawn_at_the_origin(tmp_path, opened):
    frames = 40
    markers = np.array([[0.4, 0.0, 0.2], [-0.4, 0.0, 0.2], [0.0, 0.0, 0.0]])  # and the origin
    positions = np.tile(markers[:2], (frames, 1, 1))
    positions[10:20, 1] = np.nan  # the second marker is lost for ten frames
    source, path = tmp_path / "gap.c3d", tmp_path / "gap.html"
    write_c3d(source, positions, 50, labels=["KEPT", "LOST"], descriptions=["", ""])
    assert main(["view", str(source), "-o", str(path)]) == 0
    page = opened(path).page
    camera = page.evaluate("armsViewer.camera()")
    kept, lost, origin = projected(camera, markers)
    assert 0 < origin[0] < camera["width"] and 0 < origin[1] < camera["height"]  # in view

    def white_near(rgb, x, y):
        return marker_pixels(rgb)[int(y) - 3:int(y) + 4, int(x) - 3:int(x) + 4].any()

    for frame, lost_shown in ((5, True), (15, False)):
        page.evaluate(f"armsViewer.setFrame({frame})")
        settle(page)
        rgb = canvas_pixels(page)
        assert white_near(rgb, *kept) and white_near(rgb, *lost) == lost_shown
        assert not white_near(rgb, *origin)
        assert marker_pixels(rgb).sum() < (2 if lost_shown else 1) * 80  # no third point


def test_a_y_up_lab_stands_on_the_page_floor(pages, opened):
    page = opened(pages["bts"]).page
    matrix = np.array(page.evaluate("armsViewer.labToWorld")).reshape(3, 3)
    assert np.array_equal(matrix @ [0, 1, 0], [0, 0, 1])


def test_play_advances_and_pause_stops(pages, opened):
    page = opened(pages["pig"])
    assert page.frame() == 0
    page.page.click("#play")
    page.page.wait_for_timeout(600)
    assert page.frame() > 10  # 100 Hz: some 60 frames in 0.6 s
    page.page.click("#play")
    stopped = page.frame()
    page.page.wait_for_timeout(300)
    assert page.frame() == stopped and page.page.inner_text("#play") == "Play"


def test_the_slider_sets_the_frame_and_the_angle_cursor_follows(pages, opened):
    page = opened(pages["pig"])
    slider = page.page.locator("input[type=range]").first
    assert slider.get_attribute("id") == "frame"
    frames = page.page.evaluate("armsViewer.frames")
    chart = page.page.locator(".chart canvas").first.bounding_box()
    cursor = page.page.locator("#curves .cursor")
    assert abs(cursor.bounding_box()["x"] - chart["x"]) < 1.5
    slider.fill("200")  # sets the value and sends an input event, as a user's drag does
    assert page.frame() == 200
    assert page.page.inner_text("#frame-number").startswith(f"frame {148 + 200} ")
    expected = chart["x"] + chart["width"] * 200 / (frames - 1)
    assert abs(cursor.bounding_box()["x"] - expected) < 1.5
    slider.focus()
    page.page.keyboard.press("ArrowRight")  # the slider's own key, one input event
    assert page.frame() == 201 and slider.input_value() == "201"
    events = page.page.evaluate("JSON.parse(document.getElementById('scene-data')"
                                ".textContent).events")
    marks = page.page.locator("#marks .mark")
    assert marks.count() == len(events) == 12  # the trial's foot strikes and offs
    track = page.page.locator("#marks").bounding_box()
    for k in (0, len(events) - 1):
        mark = marks.nth(k).bounding_box()
        at = track["x"] + track["width"] * events[k]["frame"] / (frames - 1)
        assert abs(mark["x"] + mark["width"] / 2 - at) < 1.5
    colours = {"Left": "rgb(77, 141, 247)", "Right": "rgb(242, 140, 40)"}  # as the segments
    for k, event in enumerate(events):
        shown = marks.nth(k).evaluate("e => getComputedStyle(e).backgroundColor")
        assert shown == colours[event["context"]]


def test_the_keys_play_and_step(pages, opened):
    page = opened(pages["pig"])
    page.page.evaluate("document.activeElement.blur()")
    page.page.keyboard.press("ArrowRight")
    page.page.keyboard.press("Shift+ArrowRight")
    assert page.frame() == 11
    page.page.keyboard.press("ArrowLeft")
    assert page.frame() == 10
    page.page.keyboard.press(" ")
    page.page.wait_for_timeout(400)
    page.page.keyboard.press(" ")
    assert page.frame() > 15 and not page.page.evaluate("armsViewer.playing")


def test_the_views_turn_the_camera(pages, opened):
    page = opened(pages["pig"]).page
    looks = {}
    for key, view in (("1", "front"), ("2", "side"), ("3", "top")):
        page.keyboard.press(key)
        looks[view] = np.array(page.evaluate("armsViewer.camera().forward"))
    assert np.allclose(looks["front"][:2], [0, 1], atol=0.1)  # along the lab's +Y
    assert np.allclose(looks["side"][:2], [-1, 0], atol=0.1)  # from +X
    assert looks["top"][2] < -0.99  # straight down


def test_hostile_strings_show_as_text_and_run_nothing(pages, opened):
    page = opened(pages["hostile"])
    p = page.page
    p.locator("#labels").check()
    for layer in p.locator("#layers input").all():
        layer.check()
    settle(p)
    camera = p.evaluate("armsViewer.camera()")
    first = markers_by_ezc3d(pages["hostile"].parent / "<img src=x onerror=alert(4)>.c3d",
                             [HOSTILE[0]], 0)
    (x, y), = projected(camera, first)
    box = p.locator("#view").bounding_box()
    p.mouse.move(box["x"] + x, box["y"] + y)
    assert p.inner_text("#tip") == HOSTILE[0] + " — markers\n" + HOSTILE[0]  # its description
    assert p.inner_text(".chart .name") == "<b>ang</b> (<img src=x onerror=alert(2)>)"
    assert p.inner_text("#title") == "<img src=x onerror=alert(4)>.c3d"
    assert "<img src=x onerror=alert(3)>" in p.locator("#marks .mark").first.get_attribute(
        "title")
    assert p.evaluate("document.querySelectorAll('img, b, script').length") == 2  # ours
    p.wait_for_timeout(200)
    assert page.dialogs == [] and page.errors == [] and page.only_the_page_was_asked_for()


def test_the_policy_refuses_a_request_made_from_the_page(pages, opened):
    page = opened(pages["pig"])
    said = page.page.evaluate("fetch('http://127.0.0.1:9/x').then(() => 'fetched', "
                              "e => 'refused')")
    assert said == "refused" and page.only_the_page_was_asked_for()
    assert any("Content Security Policy" in e for e in page.errors)


def test_the_force_arrow_is_drawn_when_the_plate_is_loaded(pages, opened):
    page = opened(pages["plates"]).page
    data = "JSON.parse(document.getElementById('scene-data').textContent)"
    force = np.frombuffer(__import__("base64").b64decode(
        page.evaluate(f"{data}.plates[0].force")), dtype="<f4").reshape(-1, 3)
    loaded = int(np.argmax(np.isfinite(force[:, 0])))
    green = {}
    for frame in (0, loaded + 20):
        page.evaluate(f"armsViewer.setFrame({frame})")
        settle(page)
        rgb = canvas_pixels(page)
        green[frame] = ((rgb[..., 1] > 180) & (rgb[..., 0] < 120) & (rgb[..., 2] < 160)).sum()
    assert np.isnan(force[0, 0]) and green[0] == 0 and green[loaded + 20] > 100
