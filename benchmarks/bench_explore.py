"""Where the explorer's answer to a control change spends its time: the server, the patch, the browser.

The server side: the explorer's page (:class:`underact.explore.app.Explorer`)
is built into a Bokeh document without a browser; each control is changed
``--repeat`` times to new values and each redraw is timed: ``compute``
(validation and the grasp's simulation), ``update`` (the plots' data
sources, and the design's files, which a served page sends in a later patch), the CPU time of the whole answer including its serialisation into
a Bokeh patch, and the patch's size (binary buffers, each a websocket
message, and bytes). A new object size or hand also computes the force map
and the Q map, which a served page leaves to its map worker; here they are
computed inline (the rows "maps inline").

``--browser`` then serves the explorer (``underact explore``) and drives it in
headless Chromium (Selenium), as the browser test does: each change typed or
keyed in the page, timed from the key press to the frame after both grasp
plots painted the answer, with the time the answer arrived, and the CPU time
per change of the server and of Chromium (from ``/proc``, Linux)::

    python benchmarks/bench_explore.py
    python benchmarks/bench_explore.py --browser
    python benchmarks/bench_explore.py --repeat 20 --animations

``--animations`` also times :func:`underact.figures.animation.animate_grasp`
at the CLI's default (30 frames, figure dpi) and at the reproduce gallery's
resolution.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

#: Each control and the first of its values; each change adds ``step`` (a new grasp each time).
#: Changing the object's size or the hand also computes its force map and Q map.
CHANGES = {
    "torque_ratio": (1.0, 0.013),
    "offset": (0.05, 0.003),
    "radius": (0.5, 0.01),
    "rest_proximal": (25.0, 0.1),
    "stiffness_ratio": (1.0, 0.01),
    "friction": (2.0, 0.01),
}


def bench_explorer(repeat: int) -> list[tuple[str, float, float, float, int, int]]:
    """Per control: median compute, update and CPU [ms] of an answer, its patch's buffers and bytes."""
    from bokeh.document import Document
    from bokeh.protocol import Protocol

    from underact.explore.app import Explorer

    doc = Document()
    page = Explorer(doc)
    events: list[Any] = []
    doc.on_change(events.append)
    protocol = Protocol()

    def answer(widget: Any, value: Any) -> tuple[float, int, int]:
        events.clear()
        start = time.process_time()
        widget.value = value
        msg = protocol.create("PATCH-DOC", events)
        size = len(msg.content_json) + sum(len(b.data) for b in msg.buffers)
        return 1e3 * (time.process_time() - start), len(msg.buffers), size

    rows = []
    for name, (first, step) in CHANGES.items():
        page.timings.clear()
        answers = [answer(page.inputs[name], first + k * step) for k in range(1, repeat + 1)]
        page.inputs[name].value = first
        t = page.timings[:repeat]
        label = name if name in ("torque_ratio", "offset") else f"{name} (maps inline)"
        rows.append((label, statistics.median(x.compute_ms for x in t), statistics.median(x.update_ms for x in t),
                     statistics.median(a[0] for a in answers), answers[-1][1], answers[-1][2]))
    for scenario in ("2", "1a", "1"):
        page.timings.clear()
        cpu, buffers, size = answer(page.selects["scenario"], scenario)
        x = page.timings[-1]
        rows.append((f"scenario -> {scenario} (maps inline)", x.compute_ms, x.update_ms, cpu, buffers, size))
    return rows


def _process_tree(pid: int) -> list[int]:
    found, todo = [], [pid]
    while todo:
        p = todo.pop()
        found.append(p)
        try:
            for task in os.listdir(f"/proc/{p}/task"):
                todo += [int(c) for c in Path(f"/proc/{p}/task/{task}/children").read_text().split()]
        except OSError:
            pass
    return found


def _cpu_ms(pids: list[int]) -> float:
    """User and system CPU time of processes [ms] (those that ended count 0)."""
    ticks = 0
    for p in pids:
        try:
            fields = Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        ticks += int(fields[11]) + int(fields[12])
    return 1e3 * ticks / os.sysconf("SC_CLK_TCK")


def bench_browser() -> tuple[dict[str, list[dict[str, float]]], dict[str, float]]:
    """The browser test's changes in headless Chromium: timings per control, and the CPU per change."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.keys import Keys

    import test_explore_browser as t

    if t.CHROMIUM is None or t.CHROMEDRIVER is None:
        raise SystemExit("--browser needs chromium and chromedriver")
    server = subprocess.Popen([sys.executable, "-m", "underact", "explore", "--port", "0", "--no-browser"],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert server.stdout is not None
    while not (match := re.search(r"(http://\S+)", line := server.stdout.readline())) and line:
        pass
    options = Options()
    options.binary_location = t.CHROMIUM
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1500,1250"):
        options.add_argument(arg)
    service = Service(t.CHROMEDRIVER)
    driver = webdriver.Chrome(service=service, options=options)
    timings: dict[str, list[dict[str, float]]] = {}
    try:
        assert match, "no URL announced"
        driver.get(match.group(1))
        t.wait_for(driver, t.READY)
        time.sleep(2)  # the first view's maps
        driver.execute_script(t.LATENCY_JS)
        driver.set_script_timeout(t.TIMEOUT)
        assert service.process is not None
        chromium = [p for p in _process_tree(service.process.pid) if p != service.process.pid]
        cpu0 = (_cpu_ms([server.pid]), _cpu_ms(chromium))
        for name, value in t.LATENCY_CHANGES:
            before = driver.execute_script(t.TEXT, "status")
            count = driver.execute_script("return LAT.done.length")
            if value in ("down", "up"):
                driver.execute_script(t.SELECT, name).send_keys(Keys.ARROW_DOWN if value == "down" else Keys.ARROW_UP)
            else:
                t.type_value(driver, name, value)
            timings.setdefault(name, []).append(driver.execute_async_script(t.NEXT_ANSWER, count))
            t.answered(driver, before)
            time.sleep(0.15)
        n = len(t.LATENCY_CHANGES)
        cpu = {"server": (_cpu_ms([server.pid]) - cpu0[0]) / n, "chromium": (_cpu_ms(chromium) - cpu0[1]) / n}
    finally:
        driver.quit()
        server.terminate()
        server.wait(timeout=30)
    return timings, cpu


def bench_animations() -> list[tuple[str, float]]:
    """Wall time [s] of animating one grasp at the CLI's and at the gallery's settings."""
    from underact.design import GraspObject, HandDesign
    from underact.figures.animation import animate_grasp
    from underact.paper.pipeline import ANIMATION_DPI, ANIMATION_FRAMES
    from underact.simulate import simulate

    res = simulate(HandDesign(), GraspObject(0.5, 0.2))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        animate_grasp(res, Path(tmp) / "warm.gif", frames=2, dpi=ANIMATION_DPI)
        for label, frames, dpi in (("CLI default (30 frames, 100 dpi)", 30, None),
                                   (f"gallery ({ANIMATION_FRAMES} frames, {ANIMATION_DPI} dpi)",
                                    ANIMATION_FRAMES, ANIMATION_DPI)):
            start = time.perf_counter()
            animate_grasp(res, Path(tmp) / "grasp.gif", frames=frames, dpi=dpi)
            rows.append((label, time.perf_counter() - start))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=10, help="changes per control")
    parser.add_argument("--browser", action="store_true", help="also time the changes in headless Chromium")
    parser.add_argument("--animations", action="store_true", help="also time grasp animations")
    args = parser.parse_args()
    print("| control change | compute ms | update ms | answer CPU ms (with its patch) | patch buffers | patch kB |")
    print("|---|---|---|---|---|---|")
    for name, c, u, answer_cpu, buffers, size in bench_explorer(args.repeat):
        print(f"| {name} | {c:.1f} | {u:.1f} | {answer_cpu:.1f} | {buffers} | {size / 1e3:.1f} |")
    if args.browser:
        timings, cpu = bench_browser()
        every = [x["ms"] for v in timings.values() for x in v]
        print("\n| control (Chromium) | changes | key to repaint ms (median) | key to answer ms (median) |")
        print("|---|---|---|---|")
        for name, v in timings.items():
            print(f"| {name} | {len(v)} | {statistics.median(x['ms'] for x in v):.0f} | "
                  f"{statistics.median(x['arrived'] for x in v):.0f} |")
        print(f"| all | {len(every)} | min {min(every):.0f}, median {statistics.median(every):.0f}, "
              f"max {max(every):.0f} | |")
        print(f"\nCPU per change: server {cpu['server']:.0f} ms, Chromium {cpu['chromium']:.0f} ms; "
              f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    if args.animations:
        print("\n| animation | wall s |\n|---|---|")
        for label, seconds in bench_animations():
            print(f"| {label} | {seconds:.2f} |")


if __name__ == "__main__":
    main()
