"""The explorer in a real browser: headless Chromium (system package) driven by Selenium.

The server runs as ``underact explore --port 0 --no-browser`` in a subprocess;
the page's numbers are compared with ``underact grasp --json`` for the same
inputs. Skipped locally without Chromium, chromedriver or Selenium; under CI
(``CI`` set) their absence is a failure, since ``.ci/run`` installs them.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMEDRIVER = shutil.which("chromedriver")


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

TIMEOUT = 30.0


def cli_json(*args: str) -> dict[str, Any]:
    """``underact grasp ARGS --json``, run in this process (the same command, without a start-up)."""
    from typer.testing import CliRunner

    from underact.cli import app

    out = CliRunner().invoke(app, ["grasp", *args, "--json"])
    assert out.exit_code == 0, out.output
    return dict(json.loads(out.stdout))


@pytest.fixture(scope="module")
def server() -> Iterator[tuple[str, subprocess.Popen[str]]]:
    proc = subprocess.Popen([sys.executable, "-m", "underact", "explore", "--port", "0", "--no-browser"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert proc.stdout is not None
    line = proc.stdout.readline()
    match = re.search(r"(http://\S+)", line)
    try:
        assert match, f"no URL announced: {line!r}"
        yield match.group(1), proc
    finally:
        proc.terminate()
        proc.wait(timeout=10)


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    if webdriver is None:
        _missing("selenium")
    if CHROMIUM is None or CHROMEDRIVER is None:
        _missing("chromium and chromium-driver")
    options = Options()
    options.binary_location = CHROMIUM
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1500,1000"):
        options.add_argument(arg)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    try:
        yield driver
    finally:
        driver.quit()


def wait_for(driver: Any, script: str, *args: Any, until: Any = bool) -> Any:
    """Run ``script`` until ``until(result)`` holds; return the result."""
    end = time.monotonic() + TIMEOUT
    while True:
        value = driver.execute_script(script, *args)
        if until(value):
            return value
        if time.monotonic() > end:
            raise AssertionError(f"timed out waiting: {script} -> {value!r}")
        time.sleep(0.02)


MODEL = "return Bokeh.documents[0].get_model_by_name(arguments[0])"
TEXT = MODEL + ".text"
INPUT = "return Bokeh.index.find_one(Bokeh.documents[0].get_model_by_name(arguments[0])).shadow_el.querySelector('input')"
VALUE = MODEL + ".value"
HISTORY_PEAK = "return Math.max(...Bokeh.documents[0].get_model_by_name('history').data.total)"


def outcome_text(driver: Any) -> str:
    return re.sub(r"<[^>]+>", "", driver.execute_script(TEXT, "outcome"))


def type_value(driver: Any, name: str, value: str) -> str:
    """Type ``value`` into the numeric control ``name`` and press Enter; return the outcome text before."""
    before = driver.execute_script(TEXT, "outcome")
    field = driver.execute_script(INPUT, name)
    field.send_keys(Keys.END, *[Keys.BACKSPACE] * len(field.get_attribute("value") or ""))
    field.send_keys(value, Keys.ENTER)
    return before


def page_force(driver: Any) -> float:
    return float(re.search(r"max F_Ru l/k1 = ([0-9.]+)\s*$", outcome_text(driver)).group(1))


def check_matches_cli(driver: Any, args: list[str]) -> None:
    """The outcome text and the drawn force equal ``underact grasp --json`` for the same inputs."""
    ref = cli_json(*args)
    text = outcome_text(driver)
    head = "success" if ref["success"] else f"failure ({ref['outcome'].replace('_', ' ')})"
    assert text.lower().startswith(head + ":"), text
    assert page_force(driver) == pytest.approx(ref["max_force"], rel=5e-4)  # printed to 4 digits
    assert driver.execute_script(HISTORY_PEAK) == pytest.approx(ref["max_force"], rel=1e-9)


@pytest.fixture(scope="module")
def page(server: tuple[str, subprocess.Popen[str]], browser: Any) -> Any:
    url, _ = server
    browser.get(url)
    wait_for(browser, "return window.Bokeh && Bokeh.documents.length && "
             "Bokeh.documents[0].get_model_by_name('outcome').text")
    return browser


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


def test_torque_ratio_change_matches_the_cli(page, tmp_path):
    check_matches_cli(page, ["--radius", "0.5", "--xc", "0.2", "--torque-ratio", "1.0"])
    before = type_value(page, "torque_ratio", "2")
    start = time.perf_counter()
    wait_for(page, TEXT, "outcome", until=lambda t: t and t != before)
    seconds = time.perf_counter() - start
    print(f"\nbrowser: torque ratio typed -> outcome redrawn in {1e3 * seconds:.0f} ms; "
          f"{page.execute_script(TEXT, 'timing')}")
    assert page.execute_script(VALUE, "torque_ratio") == 2
    check_matches_cli(page, ["--radius", "0.5", "--xc", "0.2", "--torque-ratio", "2"])
    page.save_screenshot(str(tmp_path / "explorer.png"))
    assert (tmp_path / "explorer.png").stat().st_size > 10_000


def test_bad_value_is_a_message_and_the_server_keeps_running(page, server):
    _, proc = server
    type_value(page, "torque_ratio", "-1")
    message = wait_for(page, TEXT, "message", until=lambda t: "torque_ratio = -1 " in t)
    assert "torque_ratio" in message and "invalid" in message and "[0.001, 1000]" in message
    type_value(page, "torque_ratio", "1.5")
    wait_for(page, TEXT, "message", until=lambda t: t == "")
    type_value(page, "radius", "1.5")
    message = wait_for(page, TEXT, "message", until=lambda t: "object_radius = 1.5" in t)
    assert "half the fingertip gap" in message
    type_value(page, "radius", "0.5")
    wait_for(page, TEXT, "message", until=lambda t: t == "")
    assert proc.poll() is None
    check_matches_cli(page, ["--radius", "0.5", "--xc", "0.2", "--torque-ratio", "1.5"])


def test_map_click_selects_that_grasp(page, tmp_path):
    """Click the map cell of (torque ratio 2.5, x_c/l 0.1): the controls and the grasp follow."""
    target = (2.5, 0.1)
    x, y = page.execute_script(
        "const v = Bokeh.index.find_one(Bokeh.documents[0].get_model_by_name('map_plot'));"
        "const box = v.el.getBoundingClientRect();"
        "return [box.left + v.frame.x_scale.compute(arguments[0]),"
        "        box.top + v.frame.y_scale.compute(arguments[1])];", *target)
    before = page.execute_script(TEXT, "outcome")
    ActionChains(page).move_by_offset(0, 0).perform()
    actions = ActionChains(page)
    actions.w3c_actions.pointer_action.move_to_location(int(round(x)), int(round(y)))
    actions.w3c_actions.pointer_action.click()
    actions.perform()
    wait_for(page, TEXT, "outcome", until=lambda t: t != before)
    assert page.execute_script(VALUE, "torque_ratio") == pytest.approx(target[0])
    assert page.execute_script(VALUE, "offset") == pytest.approx(target[1])
    marker = page.execute_script(MODEL + ".data", "map_marker")
    assert marker["x"] == [pytest.approx(target[0])] and marker["y"] == [pytest.approx(target[1])]
    check_matches_cli(page, ["--radius", "0.5", "--xc", "0.1", "--torque-ratio", "2.5"])
    page.save_screenshot(str(tmp_path / "explorer-map-click.png"))
