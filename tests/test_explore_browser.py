"""The explorer in a real browser: headless Chromium (system package) driven by Selenium.

The server runs as ``underact explore --port 0 --no-browser`` in a subprocess;
the page's numbers are compared with ``underact grasp --json`` for the same
inputs. The latency test times parameter changes in the page itself, from the
key press to the repaint of both grasp plots (a ``requestAnimationFrame``
after their canvas paint). Skipped locally without Chromium, chromedriver or
Selenium; under CI (``CI`` set) their absence is a failure, since ``.ci/run``
installs them. With ``UNDERACT_SCREENSHOTS=DIR`` the screenshots are also
written to DIR (the README's and docs' pictures).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMEDRIVER = shutil.which("chromedriver")
#: The page must answer a parameter change within a frame budget (median over the changes) [ms].
LATENCY_TARGET_MS = 200.0


def _missing(what: str) -> None:
    if os.environ.get("CI"):
        pytest.fail(f"{what} is required on CI (.ci/run installs it)")
    pytest.skip(f"{what} not installed")


pytest.importorskip("bokeh")
try:
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys
except ImportError:  # pragma: no cover - depends on the environment
    webdriver = None

TIMEOUT = 60.0


def cli_json(*args: str) -> dict[str, Any]:
    """``underact grasp ARGS --json``, run in this process (the same command, without a start-up)."""
    from typer.testing import CliRunner

    from underact.cli import app

    out = CliRunner().invoke(app, ["grasp", *args, "--json"])
    assert out.exit_code == 0, out.output
    return dict(json.loads(out.stdout))


def shot(driver: Any, tmp_path: Path, name: str) -> Path:
    """Save a screenshot in ``tmp_path`` (and in ``$UNDERACT_SCREENSHOTS`` when set)."""
    path = tmp_path / name
    driver.save_screenshot(str(path))
    assert path.stat().st_size > 10_000
    if os.environ.get("UNDERACT_SCREENSHOTS"):
        shutil.copy(path, Path(os.environ["UNDERACT_SCREENSHOTS"]) / name)
    return path


@pytest.fixture(scope="module")
def server() -> Iterator[tuple[str, subprocess.Popen[str]]]:
    proc = subprocess.Popen([sys.executable, "-m", "underact", "explore", "--port", "0", "--no-browser"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert proc.stdout is not None
    lines = []  # a first run says that it compiles the kernels before it announces the URL
    while not (match := re.search(r"(http://\S+)", line := proc.stdout.readline())) and line:
        lines.append(line)
    try:
        assert match, f"no URL announced: {lines!r}"
        yield match.group(1), proc
    finally:
        proc.terminate()
        proc.wait(timeout=10)


@pytest.fixture(scope="module")
def downloads(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("downloads")


@pytest.fixture(scope="module")
def browser(downloads: Path) -> Iterator[Any]:
    if webdriver is None:
        _missing("selenium")
    if CHROMIUM is None or CHROMEDRIVER is None:
        _missing("chromium and chromium-driver")
    options = Options()
    options.binary_location = CHROMIUM
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1500,1250"):
        options.add_argument(arg)
    # two saves in a row (JSON, then MJCF): Chromium asks before a second download unless allowed
    options.add_experimental_option("prefs", {"download.default_directory": str(downloads),
                                              "download.prompt_for_download": False,
                                              "profile.default_content_setting_values.automatic_downloads": 1})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    try:
        yield driver
    finally:
        driver.quit()


def wait_for(driver: Any, script: str, *args: Any, until: Any = bool, timeout: float = TIMEOUT) -> Any:
    """Run ``script`` until ``until(result)`` holds; return the result."""
    end = time.monotonic() + timeout
    while True:
        value = driver.execute_script(script, *args)
        if until(value):
            return value
        if time.monotonic() > end:
            raise AssertionError(f"timed out waiting: {script} -> {value!r}")
        time.sleep(0.02)


MODEL = "return Bokeh.documents[0].get_model_by_name(arguments[0])"
#: A text of the page (the server's report, which the browser writes into the Div of that name).
TEXT = "return Bokeh.documents[0].get_model_by_name('report').data[arguments[0]][0]"
#: A data source's columns, typed arrays (numeric columns arrive binary) as lists.
DATA = ("const d = Bokeh.documents[0].get_model_by_name(arguments[0]).data;"
        "return Object.fromEntries(Object.entries(d).map(([k, v]) => [k, Array.from(v)]));")
VIEW = "return Bokeh.index.find_one(Bokeh.documents[0].get_model_by_name(arguments[0]))"
INPUT = VIEW + ".shadow_el.querySelector('input')"
SELECT = VIEW + ".shadow_el.querySelector('select')"
CLASSES = "return [...Bokeh.index.find_one(Bokeh.documents[0].get_model_by_name(arguments[0])).el.classList]"
VALUE = MODEL + ".value"
HISTORY_PEAK = "return Math.max(...Bokeh.documents[0].get_model_by_name('history').data.total)"
READY = ("return !document.getElementById('underact-loading') && window.Bokeh && Bokeh.documents.length "
         "&& Bokeh.documents[0].get_model_by_name('report').data.outcome[0]")
SHOWN = VIEW + ".markup_el.innerHTML"

#: Times each answer in the page: from the key press (Enter in a field, an arrow key in a select) or
#: the click, to the frame after both grasp plots painted the new grasp (its frames arrived).
LATENCY_JS = """
if (window.LAT) return;
const doc = Bokeh.documents[0];
window.LAT = {t0: null, arrived: null, painted: {}, done: [], waiting: null};
const start = (e) => { LAT.t0 = performance.now(); LAT.arrived = null; LAT.painted = {}; };
document.addEventListener('keydown', e => { if (['Enter', 'ArrowDown', 'ArrowUp'].includes(e.key)) start(e); }, true);
document.addEventListener('pointerdown', start, true);
doc.get_model_by_name('frames').properties.data.change.connect(() => {
  if (LAT.t0 !== null && LAT.arrived === null) LAT.arrived = performance.now();
});
for (const name of ['grasp_plot', 'history_plot']) {
  const view = Bokeh.index.find_one(doc.get_model_by_name(name));
  const paint = view.paint.bind(view);
  view.paint = () => {
    paint();
    if (LAT.t0 === null || LAT.arrived === null || LAT.painted[name]) return;
    LAT.painted[name] = true;
    requestAnimationFrame(() => {
      LAT.painted[name] = performance.now();
      const p = Object.values(LAT.painted);
      if (p.length == 2 && p.every(x => x !== true)) {
        LAT.done.push({ms: Math.max(...p) - LAT.t0, arrived: LAT.arrived - LAT.t0});
        LAT.t0 = null;
        if (LAT.waiting) { const w = LAT.waiting; LAT.waiting = null; w(LAT.done[LAT.done.length - 1]); }
      }
    });
  };
}
"""


#: Waits in the page for the answer after the first ``arguments[0]`` timed ones and returns its timing:
#: one call, so that the test's waiting does not load the page it times (polling the page every 20 ms
#: costs the browser about 0.13 s of CPU a second).
NEXT_ANSWER = """
const [count, reply] = [arguments[0], arguments[arguments.length - 1]];
if (LAT.done.length > count) reply(LAT.done[count]); else LAT.waiting = reply;
"""


#: The timed changes: a value typed into a field (then Enter), or a select moved down or up a row;
#: they end on the first view's scenario and mechanics (benchmarks/bench_explore.py times the same).
LATENCY_CHANGES: list[tuple[str, str]] = [
    *[("torque_ratio", v) for v in ("1.5", "1.8", "2.4", "2.8", "1.2", "0.9", "2")],
    *[("offset", v) for v in ("0.05", "0.14", "0.2", "0.08", "0.1")],
    *[("friction", v) for v in ("1.5", "2")], *[("stiffness_ratio", v) for v in ("1.2", "1")],
    *[("rest_distal", v) for v in ("40", "45")],
    ("scenario", "down"), ("scenario", "down"), ("scenario", "down"),
    ("scenario", "up"), ("scenario", "up"), ("scenario", "up"),
    ("mechanics", "down"), ("mechanics", "up"),
]


def outcome_text(driver: Any) -> str:
    return re.sub(r"<[^>]+>", "", driver.execute_script(TEXT, "outcome"))


def type_value(driver: Any, name: str, value: str) -> str:
    """Select the text of the numeric control ``name``, type ``value`` over it and press Enter
    (as a user replaces a number); return the outcome text before."""
    before = driver.execute_script(TEXT, "outcome")
    field = driver.execute_script(INPUT, name)
    # one call: a second would put the caret back at the end (ChromeDriver)
    field.send_keys(Keys.END, Keys.SHIFT, Keys.HOME, Keys.NULL, value if value else Keys.BACKSPACE, Keys.ENTER)
    return before


def page_force(driver: Any) -> float:
    return float(re.search(r"max F_Ru l/k1 = ([0-9.]+) =", outcome_text(driver)).group(1))


def check_matches_cli(driver: Any, args: list[str]) -> None:
    """The outcome text and the drawn force equal ``underact grasp --json`` for the same inputs."""
    ref = cli_json(*args)
    text = outcome_text(driver)
    head = "success" if ref["success"] else f"failure ({ref['outcome'].replace('_', ' ')})"
    assert text.lower().startswith(head + ":"), text
    assert page_force(driver) == pytest.approx(ref["max_force"], rel=5e-4)  # printed to 4 digits
    assert driver.execute_script(HISTORY_PEAK) == pytest.approx(ref["max_force"], rel=1e-9)


def answered(driver: Any, before: str) -> None:
    """Wait until the server answered the last change (its status line changes with each answer)."""
    wait_for(driver, TEXT, "status", until=lambda t: t and t != before)


@pytest.fixture(scope="module")
def page(server: tuple[str, subprocess.Popen[str]], browser: Any) -> Any:
    url, _ = server
    browser.get(url)
    wait_for(browser, READY)
    return browser


def test_page_shows_a_loading_note_until_the_explorer_is_drawn(server, page):
    url, _ = server
    with urllib.request.urlopen(url, timeout=TIMEOUT) as response:
        first = response.read().decode()
    assert 'id="underact-loading"' in first and "Loading the underact explorer" in first
    assert page.execute_script("return document.getElementById('underact-loading')") is None
    assert page.execute_script(SHOWN, "outcome").startswith("<p")  # the page shows the server's texts


def test_serves_only_loopback(server):
    url, proc = server
    assert url.startswith("http://127.0.0.1:")
    port = int(url.rsplit(":", 1)[1].strip("/"))
    tables = [Path("/proc/net/tcp"), Path("/proc/net/tcp6")]
    if not tables[0].exists():
        pytest.skip("no /proc/net/tcp to read the listening address from")
    listening = []
    for table in tables:
        for row in table.read_text().splitlines()[1:]:
            local, state = row.split()[1], row.split()[3]
            address, hex_port = local.split(":")
            if int(hex_port, 16) == port and state == "0A":  # LISTEN
                listening.append(address)
    assert listening == ["0100007F"]  # 127.0.0.1 only, no IPv6 or wildcard socket


def test_default_view_is_a_successful_grasp(page, tmp_path):
    """The first view: the paper's hand on r/l 0.7 at x_c 0.1, τr/kr 2, which succeeds."""
    assert outcome_text(page).startswith("Success:")
    check_matches_cli(page, ["--radius", "0.7", "--xc", "0.1", "--torque-ratio", "2"])
    cells = page.execute_script(DATA, "map_cells")
    assert cells["image"], "the force map is drawn"
    shot(page, tmp_path, "explorer.png")


@pytest.mark.slow
def test_answers_within_a_frame(page):
    """>= 20 parameter changes, typed or keyed in the page: the median answer is <= 200 ms,
    from the key press to the frame after both grasp plots painted it (printed: min, median,
    max, by control, and the load average).

    Marked slow (``pytest -m slow``): a timed test, whose result is the machine's load as much
    as the page's. On the project's 2-core machine, shared, it does not meet its target: median
    316 ms at load 3.6 and 445-570 ms at 7-9 (596-782 ms before the answers were made lighter,
    measured back to back); ``benchmarks/bench_explore.py --browser`` shows where the time goes.
    """
    page.execute_script(LATENCY_JS)
    page.set_script_timeout(TIMEOUT)
    ms: dict[str, list[float]] = {}
    for name, value in LATENCY_CHANGES:
        before = page.execute_script(TEXT, "status")
        count = page.execute_script("return LAT.done.length")
        if value in ("down", "up"):
            page.execute_script(SELECT, name).send_keys(Keys.ARROW_DOWN if value == "down" else Keys.ARROW_UP)
        else:
            type_value(page, name, value)
        done = page.execute_async_script(NEXT_ANSWER, count)
        answered(page, before)
        ms.setdefault(name, []).append(done["ms"])
        time.sleep(0.15)
    every = [x for v in ms.values() for x in v]
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"\nbrowser: {len(every)} changes, key/click to repaint: min {min(every):.0f} ms, median "
          f"{statistics.median(every):.0f} ms, max {max(every):.0f} ms (load average {load:.1f}); by control: "
          + ", ".join(f"{k} {statistics.median(v):.0f}" for k, v in ms.items()))
    assert len(every) >= 20
    assert page.execute_script(VALUE, "scenario") == "1" and page.execute_script(VALUE, "mechanics") == "contacts"
    assert statistics.median(every) <= LATENCY_TARGET_MS


def test_torque_ratio_change_matches_the_cli(page):
    before = page.execute_script(TEXT, "status")
    type_value(page, "torque_ratio", "2.5")
    answered(page, before)
    assert page.execute_script(VALUE, "torque_ratio") == 2.5
    check_matches_cli(page, ["--radius", "0.7", "--xc", "0.1", "--torque-ratio", "2.5"])
    assert "torque_ratio=2.5" in page.execute_script("return window.location.search")


def test_bad_values_name_the_fields_grey_the_plots_and_keep_the_server(page, server, tmp_path):
    _, proc = server
    before = page.execute_script(TEXT, "status")
    page.execute_script(SELECT, "scenario").send_keys(Keys.ARROW_DOWN)  # 1 -> 1a
    answered(page, before)
    assert page.execute_script(VALUE, "scenario") == "1a"
    assert page.execute_script(VALUE, "travel") == pytest.approx(0.09)  # the paper's travel
    before = page.execute_script(TEXT, "status")
    type_value(page, "travel", "")  # an emptied field
    answered(page, before)
    message = page.execute_script(TEXT, "message")
    assert "travel" in message and "empty" in message and "[0, 2]" in message
    assert "bad" in page.execute_script(CLASSES, "travel")
    assert "stale" in page.execute_script(CLASSES, "grasp_plot")
    before = page.execute_script(TEXT, "status")
    type_value(page, "radius", "1.5")  # too big for the hand: two fields bad at once
    answered(page, before)
    message = page.execute_script(TEXT, "message")
    assert "travel" in message and "object radius r/l (radius) = 1.5" in message
    assert "bad" in page.execute_script(CLASSES, "radius") and "bad" in page.execute_script(CLASSES, "travel")
    shot(page, tmp_path, "explorer-bad-input.png")
    before = page.execute_script(TEXT, "status")
    type_value(page, "travel", "0.09")
    answered(page, before)
    message = page.execute_script(TEXT, "message")
    assert "object radius r/l (radius) = 1.5" in message and "half the fingertip gap" in message
    assert "bad" in page.execute_script(CLASSES, "radius") and "bad" not in page.execute_script(CLASSES, "travel")
    # the fields carry their allowed ranges (the spinner keeps a typed value inside them)
    assert page.execute_script(MODEL + ".low", "torque_ratio") == pytest.approx(1e-3)
    assert page.execute_script(MODEL + ".high", "torque_ratio") == pytest.approx(1e3)
    assert page.execute_script(MODEL + ".high", "friction") == pytest.approx(10.0)
    for name, value in (("radius", "0.7"), ("torque_ratio", "2")):
        before = page.execute_script(TEXT, "status")
        type_value(page, name, value)
        answered(page, before)
    wait_for(page, TEXT, "message", until=lambda t: t == "")
    assert "stale" not in page.execute_script(CLASSES, "grasp_plot")
    assert proc.poll() is None
    check_matches_cli(page, ["--radius", "0.7", "--xc", "0.1", "--torque-ratio", "2", "--scenario", "1a",
                             "--travel", "0.09"])
    before = page.execute_script(TEXT, "status")
    page.execute_script(SELECT, "scenario").send_keys(Keys.ARROW_UP)
    answered(page, before)


def test_slider_and_play_draw_between_the_engine_states(page, tmp_path):
    """The slider is in τ/k1; play draws more poses than the engine has states (it draws between them)."""
    frames = page.execute_script(DATA, "frames")
    assert len(frames["progress"]) >= 100
    end = page.execute_script(MODEL + ".end", "progress")
    assert end == pytest.approx(frames["progress"][-1])
    page.execute_script(MODEL + ".value = arguments[1]", "progress", end / 2)
    fingers = page.execute_script(DATA, "fingers")
    i = min(range(len(frames["progress"])), key=lambda k: abs(frames["progress"][k] - end / 2))
    width = len(frames["xy"]) // len(frames["progress"])  # a row per frame (FRAME_COLUMNS), flattened
    assert fingers["xs"][1] == pytest.approx([frames["xy"][i * width + 2 * k] for k in (3, 4, 5)])
    shot(page, tmp_path, "explorer-instant.png")
    page.execute_script(MODEL + ".value = 0", "progress")
    # count the poses drawn, in the page (each redraw of the fingers during play)
    page.execute_script("window.POSES = new Set(); const f = Bokeh.documents[0].get_model_by_name('fingers');"
                        "f.change.connect(() => POSES.add(f.data.xs[1].join(',')));")
    page.execute_script(VIEW + ".shadow_el.querySelector('button').click()", "play")
    wait_for(page, MODEL + ".label", "play", until=lambda t: t.startswith("❚❚"))
    wait_for(page, MODEL + ".label", "play", until=lambda t: t.startswith("▶"))
    assert page.execute_script(VALUE, "progress") == pytest.approx(end)
    poses = page.execute_script("return POSES.size")
    states = int(sum(frames["state"])) if "state" in frames else len(page.execute_script(DATA, "history")["s"])
    print(f"\nbrowser: play drew {poses} poses of a grasp of {states} engine states")
    assert poses > states, f"play showed {poses} poses"


def test_pin_compare_and_export(page, downloads, tmp_path):
    page.execute_script(VIEW + ".shadow_el.querySelector('button').click()", "pin")
    wait_for(page, TEXT, "compare", until=lambda t: "pinned" in t)
    before = page.execute_script(TEXT, "status")
    type_value(page, "torque_ratio", "1.2")
    answered(page, before)
    table = re.sub(r"<[^>]+>", " ", page.execute_script(TEXT, "compare"))
    assert "torque ratio" in table and "2" in table and "1.2" in table
    assert page.execute_script(DATA, "pinned_history")["s"]
    shot(page, tmp_path, "explorer-compare.png")
    command = re.sub(r"<[^>]+>", "", page.execute_script(TEXT, "command"))
    assert "underact grasp --radius 0.7 --xc=0.1 --torque-ratio 1.2" in command
    # the design's files follow the answer in a patch of their own
    wait_for(page, "return Bokeh.documents[0].get_model_by_name('export').data.stem[0]",
             until=lambda stem: "-tr1.2-" in stem)
    def saved(suffix: str) -> list[Path]:
        return [p for p in downloads.iterdir() if p.suffix == suffix]

    for button, suffix in (("export_json", ".json"), ("export_mjcf", ".xml")):  # one save at a time
        page.execute_script(VIEW + ".shadow_el.querySelector('button').click()", button)
        end = time.monotonic() + TIMEOUT
        while time.monotonic() < end and not saved(suffix):
            time.sleep(0.1)
    files = {p.suffix: p for p in downloads.iterdir()}
    design = json.loads(files[".json"].read_text())
    ref = cli_json("--radius", "0.7", "--xc", "0.1", "--torque-ratio", "1.2")
    assert design["max_force"] == pytest.approx(ref["max_force"], rel=1e-12)
    assert command.endswith(design["command"])
    assert files[".xml"].read_text().lstrip().startswith("<mujoco")
    page.execute_script(VIEW + ".shadow_el.querySelector('button').click()", "unpin")
    wait_for(page, TEXT, "compare", until=lambda t: t == "")


def test_address_restores_the_controls(server, browser):
    url, _ = server
    browser.get(url + "?radius=0.5&offset=0.12&torque_ratio=1.5&scenario=2&bogus=1")
    wait_for(browser, READY)
    assert browser.execute_script(VALUE, "radius") == 0.5
    assert browser.execute_script(VALUE, "scenario") == "2"
    assert "bogus" in browser.execute_script(TEXT, "notes")
    check_matches_cli(browser, ["--radius", "0.5", "--xc", "0.12", "--torque-ratio", "1.5", "--scenario", "2"])


def test_map_click_selects_that_grasp(server, browser, tmp_path):
    """Click the map cell of (torque ratio 2.5, x_c/l 0.1): the controls and the grasp follow."""
    url, _ = server
    browser.get(url)
    page = browser
    wait_for(page, READY)
    target = (2.5, 0.1)
    x, y = page.execute_script(
        "const v = Bokeh.index.find_one(Bokeh.documents[0].get_model_by_name('map_plot'));"
        "const box = v.el.getBoundingClientRect();"
        "return [box.left + v.frame.x_scale.compute(arguments[0]),"
        "        box.top + v.frame.y_scale.compute(arguments[1])];", *target)
    before = page.execute_script(TEXT, "status")
    ActionChains(page).move_by_offset(0, 0).perform()
    actions = ActionChains(page)
    actions.w3c_actions.pointer_action.move_to_location(int(round(x)), int(round(y)))
    actions.w3c_actions.pointer_action.click()
    actions.perform()
    answered(page, before)
    assert page.execute_script(VALUE, "torque_ratio") == pytest.approx(target[0])
    assert page.execute_script(VALUE, "offset") == pytest.approx(target[1])
    marker = page.execute_script(DATA, "map_marker")
    assert marker["x"] == [pytest.approx(target[0])] and marker["y"] == [pytest.approx(target[1])]
    check_matches_cli(page, ["--radius", "0.7", "--xc", "0.1", "--torque-ratio", "2.5"])


def test_overlapping_fingers_get_a_note(server, browser, tmp_path):
    url, _ = server
    browser.get(url + "?radius=0.3&offset=0.2&torque_ratio=1.6")
    wait_for(browser, READY)
    note = browser.execute_script(TEXT, "note")
    assert "overlap" in note and "out of the plane" in note
    shot(browser, tmp_path, "explorer-overlap.png")
