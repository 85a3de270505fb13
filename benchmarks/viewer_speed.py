"""The viewer's page: size and time to open and play a long file; playback rate of a trial.

Run: ``python benchmarks/viewer_speed.py [--screenshot docs/images/viewer.png]``. Needs the
system's chromium (``make test`` installs it) and Playwright. No asserts: figures
and verdicts printed for docs/benchmarks.md.

- a 100,000-frame ``generate`` output: the page's size against
  1.4 x (frames x points x 3 x 4 bytes) + 3 MB, and the time from asking the
  browser for the page to the first frame played after pressing play (best of 3);
- the Plug-in Gait trial with ``--fit``: frames drawn per second while playing,
  and the time one drawing takes (the ceiling the display's rate hides).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from timing import verdict

ROOT = Path(__file__).resolve().parents[1]
TRIAL = ROOT / "tests" / "data" / "PiG_Motion-FlatFoot-Full.c3d"
FRAMES, POINTS = 100_000, 15
VIEWPORT = {"width": 1200, "height": 700}


def command(*args: str) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "arms_animation", *args], check=True,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def until(page, expression: str, timeout: float = 60.0) -> None:
    """Poll ``expression`` from here: the page's policy forbids the eval Playwright's
    own waiting would run inside it."""
    end = time.perf_counter() + timeout
    while not page.evaluate(expression):
        if time.perf_counter() > end:
            raise SystemExit(f"the page never said {expression}")
        time.sleep(0.005)


def open_and_play(browser, page_path: Path) -> tuple[float, float]:
    """Seconds to the page ready, and to its first frame played after pressing play."""
    context = browser.new_context(viewport=VIEWPORT, device_scale_factor=1)
    page = context.new_page()
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    start = time.perf_counter()
    page.goto(page_path.as_uri())
    until(page, "window.armsViewer && window.armsViewer.ready")
    ready = time.perf_counter() - start
    page.click("#play")
    until(page, "armsViewer.frame > 0")
    played = time.perf_counter() - start
    context.close()
    if errors:
        raise SystemExit(f"the page failed: {errors[0]}")
    return ready, played


def descendants_cpu() -> float:
    """CPU seconds (user + system) used so far by every process started under this one:
    Playwright's driver and the browser's processes (renderer, compositor, browser)."""
    parents, times = {}, {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as handle:
                fields = handle.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        parents[int(entry)] = int(fields[1])
        times[int(entry)] = (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    ours, total = {os.getpid()}, 0.0
    for pid in sorted(parents):  # children have larger ids, nearly always
        if parents[pid] in ours:
            ours.add(pid)
            total += times[pid]
    return total


def playback_rate(browser, page_path: Path, seconds: float = 4.0) -> tuple[float, float, dict]:
    """Frames drawn per second while playing, milliseconds per drawing (our script), and
    the main thread's milliseconds per frame by kind (Chromium's performance metrics)."""
    context = browser.new_context(viewport=VIEWPORT, device_scale_factor=1)
    page = context.new_page()
    page.goto(page_path.as_uri())
    until(page, "window.armsViewer && window.armsViewer.ready")
    cdp = context.new_cdp_session(page)
    cdp.send("Performance.enable")
    page.evaluate("armsViewer.setView('front')")

    def metrics() -> dict:
        return {m["name"]: m["value"] for m in cdp.send("Performance.getMetrics")["metrics"]}

    page.evaluate("armsViewer.stats.draws = 0; armsViewer.stats.drawMs = 0")
    before, cpu = metrics(), descendants_cpu()
    page.click("#play")
    page.wait_for_timeout(seconds * 1000)
    draws, ms = page.evaluate("[armsViewer.stats.draws, armsViewer.stats.drawMs]")
    after, cpu = metrics(), descendants_cpu() - cpu
    page.click("#play")
    context.close()
    per_frame = {kind: 1000 * (after[kind] - before[kind]) / max(draws, 1)
                 for kind in ("TaskDuration", "ScriptDuration", "LayoutDuration",
                              "RecalcStyleDuration")}
    per_frame["CPU of all the browser's processes"] = 1000 * cpu / max(draws, 1)
    return draws / seconds, ms / max(draws, 1), per_frame


BASELINE = """<canvas id=c width=880 height=600></canvas><script>
const g = document.getElementById("c").getContext("2d"); window.draws = 0;
function f() { g.fillStyle = "#1c1f24"; g.fillRect(0, 0, 880, 600); g.fillStyle = "#eee";
  for (let k = 0; k < 150; k++) g.fillRect(Math.random() * 880, Math.random() * 600, 6, 6);
  window.draws++; requestAnimationFrame(f); }
requestAnimationFrame(f);</script>"""


def baseline_rate(browser, seconds: float = 4.0) -> tuple[float, float]:
    """Frames per second of a bare page that fills a canvas of the same size at every frame:
    what this browser on this machine presents at best, measured in the same run; and the
    CPU milliseconds per frame of all the browser's processes."""
    context = browser.new_context(viewport=VIEWPORT, device_scale_factor=1)
    page = context.new_page()
    page.set_content(BASELINE)
    page.wait_for_timeout(300)
    start, cpu = page.evaluate("window.draws"), descendants_cpu()
    page.wait_for_timeout(seconds * 1000)
    draws, cpu = page.evaluate("window.draws") - start, descendants_cpu() - cpu
    context.close()
    return draws / seconds, 1000 * cpu / max(draws, 1)


def screenshot(browser, page_path: Path, target: Path) -> None:
    """The picture of docs/viewer.md: the fitted trial mid-stride, seen from the side."""
    context = browser.new_context(viewport=VIEWPORT, device_scale_factor=1)
    page = context.new_page()
    page.goto(page_path.as_uri())
    until(page, "window.armsViewer && window.armsViewer.ready")
    page.evaluate("armsViewer.setFrame(140)")
    page.keyboard.press("2")  # the side view
    page.mouse.move(450, 400)
    page.mouse.down()
    page.mouse.move(400, 385, steps=5)  # a little orbit: the figure's depth shows
    page.mouse.up()
    page.mouse.wheel(0, -400)  # closer
    page.wait_for_timeout(300)
    page.screenshot(path=str(target))
    context.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--screenshot", type=Path, help="also save the viewer's picture here")
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    executable = shutil.which("chromium")
    if executable is None:
        raise SystemExit("no chromium on the PATH (apt-get install -y chromium)")
    with tempfile.TemporaryDirectory() as folder, sync_playwright() as playwright:
        folder = Path(folder)
        long_c3d, long_page = folder / "long.c3d", folder / "long.html"
        command("generate", "lifting", "-o", str(long_c3d), "--frames", str(FRAMES))
        build = min(command("view", str(long_c3d), "-o", str(long_page)) for _ in range(2))
        size = long_page.stat().st_size
        bound = 1.4 * FRAMES * POINTS * 3 * 4 + 3e6
        trial_page = folder / "trial.html"
        command("view", str(TRIAL), "--fit", "-o", str(trial_page))
        browser = playwright.chromium.launch(executable_path=executable, args=["--no-sandbox"])
        print(f"chromium {browser.version}, headless, no GPU (canvas 2-D drawn on the CPU)")
        timings = [open_and_play(browser, long_page) for _ in range(3)]
        ready, played = min(timings, key=lambda t: t[1])
        fps, ms, main_thread = playback_rate(browser, trial_page)
        bare, bare_cpu = baseline_rate(browser)
        if args.screenshot:
            screenshot(browser, trial_page, args.screenshot)
            print(f"screenshot: {args.screenshot}")
        browser.close()
    print(f"{FRAMES:,}-frame file: page {size / 1e6:.1f} MB (bound {bound / 1e6:.1f} MB: "
          f"{verdict(size <= bound)}), written in {build:.1f} s")
    print(f"  opened (data decoded, first drawing) in {ready:.2f} s, first frame played "
          f"{played:.2f} s after asking for the page (target 3 s: {verdict(played <= 3.0)})")
    print(f"PiG trial with --fit: {fps:.0f} frames drawn per second while playing "
          f"(target 60: {verdict(fps >= 58)}), {ms:.2f} ms per drawing "
          f"(ceiling {1000 / ms:.0f} per second); a bare page filling a canvas as large: "
          f"{bare:.0f} per second, {bare_cpu:.1f} ms of CPU per frame")
    print("  main thread per frame drawn: " + ", ".join(
        f"{kind.replace('Duration', '').lower()} {value:.1f} ms"
        for kind, value in main_thread.items()))
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
