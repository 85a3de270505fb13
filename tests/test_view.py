"""``arms-animation view``: the page's data, its safety with any file, its refusals.

What the page does in a browser is in ``test_view_browser.py``; here the page
is read as text: the data decoded back, the force plates against the plates.
"""

import base64
import html.parser
import json
import os
import subprocess
import sys
from dataclasses import replace

import ezc3d
import numpy as np
import pytest
from folders import SAMPLES, snapshot

from arms_animation.cli import main
from arms_animation.core.c3d import read_c3d, write_c3d
from arms_animation.core.viewer.plates import force_plates, plate_axes
from arms_animation.core.viewer.scene import lab_to_world

HOSTILE = ("</script><script>alert(1)</script>", "<img src=x onerror=alert(1)>")


class _Page(html.parser.HTMLParser):
    """The elements of a page as the browser's tokenizer sees them (the stdlib's)."""

    def __init__(self):
        super().__init__()
        self.tags, self.scripts, self._in = [], [], None

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))
        if tag == "script":
            self._in = dict(attrs)
            self.scripts.append([dict(attrs), ""])

    def handle_data(self, data):
        if self._in is not None:
            self.scripts[-1][1] += data

    def handle_endtag(self, tag):
        if tag == "script":
            self._in = None


def parsed(path):
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    return page


def scene_data(path):
    (data,) = [text for attrs, text in parsed(path).scripts
               if attrs.get("type") == "application/json"]
    return json.loads(data)


def floats(text):
    return np.frombuffer(base64.b64decode(text), dtype="<f4")


def view(*args):
    return main(["view", *map(str, args)])


def hostile_recording(folder):
    """A small C3D file whose every string shown in the page is a script or a tag."""
    frames = 60
    rng = np.random.default_rng(3)
    positions = np.array([0.2, 0.3, 1.0]) + 0.05 * rng.normal(size=(frames, 3, 3))
    plain = folder / "plain.c3d"
    write_c3d(plain, positions, 60, labels=["A", "B", "C"], descriptions=["a", "b", "c"],
              angles={"ANG": np.cumsum(rng.normal(size=(frames, 3)), axis=0)},
              events=[("Left", "Foot Strike", 0.3)])
    c = ezc3d.c3d(str(plain))
    point = c["parameters"]["POINT"]
    point["LABELS"]["value"] = [*HOSTILE, "x\u2028y&amp;", "<b>ang</b>"]
    point["DESCRIPTIONS"]["value"] = [HOSTILE[0]] * 4
    point["ANGLES"]["value"] = ["<b>ang</b>"]
    point["ANGLE_UNITS"]["value"] = ["<img src=x onerror=alert(2)>"]
    c["parameters"]["EVENT"]["LABELS"]["value"] = ["<img src=x onerror=alert(3)>"]
    c["parameters"]["EVENT"]["CONTEXTS"]["value"] = [HOSTILE[0]]
    target = folder / "<img src=x onerror=alert(4)>.c3d"
    c.write(str(target))
    return target


def test_the_page_carries_the_recording_as_packed_float32(trial, tmp_path):
    page = tmp_path / "pig.html"
    assert view(trial, "--output", page) == 0
    data = scene_data(page)
    recording = read_c3d(trial)
    assert data["frames"] == recording.frames and data["firstFrame"] == recording.first_frame
    markers = next(g for g in data["groups"] if g["name"] == "markers")
    index = [recording.labels.index(label) for label in markers["labels"]]
    assert {"LASI", "RTOE", "C7"} <= set(markers["labels"]) and "LFEO" not in markers["labels"]
    sent = floats(markers["positions"]).reshape(recording.frames, len(index), 3)
    expected = recording.points[:, index].astype(np.float32)
    assert np.array_equal(np.isnan(sent), np.isnan(expected))  # gaps stay gaps
    assert np.allclose(sent, expected, equal_nan=True)
    outputs = next(g for g in data["groups"] if g["name"] == "model outputs")
    assert {"LFEO", "PELO", "CentreOfMass"} <= set(outputs["labels"])
    assert len(data["curves"]) == 26 and data["curves"][0]["label"] == "LHipAngles"
    strikes = [e for e in data["events"] if e["label"] == "Foot Strike"]
    seconds = min(s for _, label, s in recording.events() if label == "Foot Strike")
    assert strikes[0]["frame"] == round(seconds * recording.rate) + 1 - recording.first_frame


def test_with_fit_the_page_has_the_skeleton_and_its_angles(trial, tmp_path, capsys):
    page = tmp_path / "fit.html"
    assert view(trial, "--fit", "--output", page) == 0
    data = scene_data(page)
    fitted = next(g for g in data["groups"] if g["name"] == "fitted joints")
    assert fitted["labels"][:2] == ["BACK", "LHJC"] and len(fitted["segments"]) == 14
    sides = {fitted["labels"][j]: side for _, j, side in fitted["segments"]}
    assert sides["LKJC"] == -1 and sides["RKJC"] == 1 and sides["NECK"] == 0
    xyz = floats(fitted["positions"]).reshape(data["frames"], 15, 3)
    hips = read_c3d(trial).point("LASI")
    assert np.nanmedian(np.linalg.norm(xyz[:, 1] - hips, axis=1)) < 0.2  # in the lab, by LASI
    groups = {c["group"] for c in data["curves"]}
    assert groups == {"recording", "fit"}
    assert "15 fitted joints" in capsys.readouterr().out


def test_a_fitted_file_shows_our_joint_centres_joined(trial, tmp_path):
    fitted, page = tmp_path / "fitted.c3d", tmp_path / "fitted.html"
    assert main(["fit", str(trial), "--output", str(fitted)]) == 0
    assert view(fitted, "-o", page) == 0
    groups = {group["name"]: group for group in scene_data(page)["groups"]}
    assert len(groups["joint centres"]["segments"]) == 14  # beside the kept markers' own


def test_a_y_up_lab_is_turned_upright():
    world = lab_to_world("+X", "+Y")  # BTS.c3d's screen axes
    assert np.array_equal(world @ [0, 1, 0], [0, 0, 1])  # the lab's Y is the page's up
    assert np.array_equal(world @ [1, 0, 0], [1, 0, 0])
    assert np.isclose(np.linalg.det(world), 1.0)  # a turn, not a mirror
    bts = read_c3d(SAMPLES / "BTS.c3d")
    head = np.nanmax(bts.points[..., 1])
    assert head > 1.2 and np.nanmax(bts.points[..., 2]) < 1.0  # why Y must be turned up


@pytest.mark.parametrize("name, types", [
    ("PiG_Motion-FlatFoot-Full.c3d", {2}), ("BTS.c3d", {2}), ("Gait.c3d", {4}),
    ("quirks/ADemo1_rewrite_c3d_pc_float.c3d", {3}), ("quirks/FP1.C3D", {3})])
def test_the_force_pushes_up_from_inside_the_plate(name, types):
    recording = read_c3d(SAMPLES / name)
    up = lab_to_world(recording.x_screen, recording.y_screen)[2]
    warnings = []
    plates = force_plates(recording, up, warnings)
    assert plates and {p.plate_type for p in plates} == types and not warnings
    loaded = 0
    for plate in plates:
        on = ~np.isnan(plate.force[:, 0])
        loaded += on.sum()
        if not on.any():
            continue
        force = plate.force[on]
        assert np.median(force @ up) > 100  # newtons, upward: a foot stands on it
        axes = plate_axes(plate.corners)
        local = (plate.cop[on] - plate.corners.mean(axis=0)) @ axes  # plate's own x, y, z
        half = np.abs((plate.corners - plate.corners.mean(axis=0)) @ axes).max(axis=0)
        inside = (np.abs(local[:, :2]) <= half[:2] + 0.02).all(axis=1)
        assert inside.mean() > 0.95 and np.allclose(local[:, 2], 0, atol=1e-6)
    assert loaded > 50


def test_a_plate_of_another_type_is_outlined_with_a_warning():
    recording = read_c3d(SAMPLES / "PiG_Motion-FlatFoot-Full.c3d")
    parameters = dict(recording.parameters)
    parameters["FORCE_PLATFORM"] = {**parameters["FORCE_PLATFORM"], "TYPE": np.array([2, 6])}
    warnings = []
    first, second = force_plates(replace(recording, parameters=parameters),
                                 np.array([0, 0, 1.0]), warnings)
    assert np.isfinite(first.force).any() and np.isnan(second.force).all()
    assert second.corners.shape == (4, 3)
    assert len(warnings) == 1 and "plate 2 is of type 6" in warnings[0]


def test_hostile_strings_stay_inside_the_data(tmp_path):
    source = hostile_recording(tmp_path)
    page = tmp_path / "hostile.html"
    assert view(source, "-o", page) == 0
    text = page.read_text(encoding="utf-8")
    doc = parsed(page)
    assert [t for t, _ in doc.tags].count("script") == 2 and "img" not in [t for t, _ in doc.tags]
    assert text.count("</script>") == 2 and "<img" not in text and "\u2028" not in text
    data = scene_data(page)
    labels = data["groups"][0]["labels"]
    assert labels[:2] == list(HOSTILE)  # the strings arrive whole, as text
    assert data["groups"][0]["descriptions"][0] == HOSTILE[0]
    assert data["curves"][0]["unit"] == "<img src=x onerror=alert(2)>"
    assert data["events"][0]["label"] == "<img src=x onerror=alert(3)>"
    assert data["title"] == source.name


def test_the_page_asks_for_nothing_from_outside(trial, tmp_path):
    page = tmp_path / "pig.html"
    assert view(trial, "-o", page) == 0
    doc = parsed(page)
    csp = next(a["content"] for t, a in doc.tags if a.get("http-equiv") ==
               "Content-Security-Policy")
    assert "default-src 'none'" in csp and "connect-src 'none'" in csp
    assert "unsafe-inline" not in csp and "unsafe-eval" not in csp
    for tag, attrs in doc.tags:
        assert not {"src", "href", "action", "srcset"} & set(attrs), (tag, attrs)


def test_the_page_is_little_more_than_its_arrays(tmp_path):
    source, page = tmp_path / "long.c3d", tmp_path / "long.html"
    assert main(["generate", "lifting", "-o", str(source), "--frames", "5000"]) == 0
    assert view(source, "-o", page) == 0
    raw = 5000 * 15 * 3 * 4
    assert raw < page.stat().st_size <= 1.4 * raw + 3e6
    (group,) = scene_data(page)["groups"]  # a generate output: our joints, joined
    assert group["name"] == "joint centres" and len(group["segments"]) == 14


def test_the_default_page_is_named_after_the_file_here(trial, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert view(trial) == 0
    assert (tmp_path / "PiG_Motion-FlatFoot-Full.html").is_file()


@pytest.mark.parametrize("args, words", [
    (["{bad}"], "parameter"),
    (["{trial}", "-o", "{tmp}/missing/page.html"], "does not exist"),
    (["{trial}", "-o", "{tmp}/page.txt"], ".html"),
    (["{tmp}/nothing.c3d"], "nothing.c3d"),
    (["{trial}", "--fit", "--markers", "no-such-set", "-o", "{tmp}/p.html"], "no-such-set"),
])
def test_bad_input_is_one_line_and_exit_2(args, words, trial, tmp_path, capsys):
    bad = SAMPLES / "bad" / "bad_parameter_section.c3d"
    args = [a.format(bad=bad, trial=trial, tmp=tmp_path) for a in args]
    before = snapshot(tmp_path)
    assert view(*args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and words in err[0]
    assert snapshot(tmp_path) == before


def test_open_without_a_browser_writes_the_page_and_says_how_to_open_it(trial, tmp_path):
    page = tmp_path / "pig.html"
    empty = tmp_path / "bin"
    empty.mkdir()
    env = {"PATH": str(empty), "PYTHONPATH": os.environ.get("PYTHONPATH", ""),
           "HOME": str(tmp_path)}  # no DISPLAY, no browser on the PATH
    done = subprocess.run([sys.executable, "-m", "arms_animation", "view", str(trial), "-o",
                           str(page), "--open"], env=env, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 2 and page.stat().st_size > 100_000
    (line,) = done.stderr.strip().splitlines()
    assert line.startswith("error: ") and page.as_uri() in line and "browser" in line
