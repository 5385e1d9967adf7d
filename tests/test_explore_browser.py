"""End-to-end tests of the explorer in a real browser: headless chromium driven by selenium.

Debian's ``chromium`` and ``chromium-driver`` (``.ci/run`` installs them). In CI (``CI=true``)
a missing browser fails; elsewhere these tests skip with the reason.
"""

from __future__ import annotations

import os
import shutil
import time
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
import pytest

import kirchtaylor as kt

pytest.importorskip("bokeh")
from kirchtaylor.jobs import explore as ex  # noqa: E402

SETTINGS = {"periods": "40", "orbits": "8"}
N_MAP = 8 * 41


def _browser() -> tuple[str, str]:
    chrome = shutil.which("chromium") or "/usr/bin/chromium"
    driver = shutil.which("chromedriver") or "/usr/bin/chromedriver"
    missing = [p for p in (chrome, driver) if not os.path.exists(p)]
    reason = ""
    try:
        import selenium  # noqa: F401
    except ImportError:
        reason = "selenium is not installed (pip install '.[test]')"
    if missing:
        reason = (f"no browser: {', '.join(missing)} missing (apt-get install chromium"
                  " chromium-driver)")
    if reason:
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(reason)
        pytest.skip(reason)
    return chrome, driver


@pytest.fixture(scope="module")
def driver() -> Iterator[Any]:
    chrome, path = _browser()
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = chrome
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
              "--window-size=1600,1000", "--disable-gpu"):
        opts.add_argument(a)
    drv = webdriver.Chrome(service=Service(path), options=opts)
    try:
        yield drv
    finally:
        drv.quit()


@pytest.fixture(scope="module")
def url() -> Iterator[str]:
    with ex.BackgroundServer(settings=SETTINGS) as u:
        yield u


def until(fn: Callable[[], Any], timeout: float = 30.0, what: str = "") -> Any:
    end = time.monotonic() + timeout
    while True:
        try:
            v = fn()
        except Exception:  # the page may still be loading
            v = None
        if v:
            return v
        if time.monotonic() > end:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.1)


_COLUMNS = """const doc = Bokeh.documents[0];
const src = doc.get_model_by_name(arguments[0]);
return Object.fromEntries(arguments[1].map((k) => [k, Array.from(src.data[k])]));"""


def columns(drv: Any, source: str, *keys: str) -> dict[str, list[Any]]:
    return drv.execute_script(_COLUMNS, source, list(keys))


def open_page(drv: Any, url: str) -> None:
    drv.get(url)
    until(lambda: len(columns(drv, "map_points", "theta")["theta"]) == N_MAP, what="the map")


def set_field(drv: Any, name: str, text: str) -> None:
    from selenium.webdriver.common.keys import Keys

    # Bokeh renders each widget in a shadow root: reach the input through the model's view
    box = drv.execute_script("""
        const doc = Bokeh.documents[0];
        const view = Bokeh.index.find_one(doc.get_model_by_name(arguments[0]));
        return view.input_el;""", name)
    box.clear()
    box.send_keys(text, Keys.ENTER)


def pixel(drv: Any, theta: float, p: float) -> tuple[int, int]:
    """Where the map shows the data point ``(theta, p)``, in the page's CSS pixels."""
    x, y = drv.execute_script("""
        const doc = Bokeh.documents[0];
        const view = Bokeh.index.find_one(doc.get_model_by_name("map"));
        const r = view.canvas_view.el.getBoundingClientRect();
        return [r.left + view.frame.x_scale.compute(arguments[0]),
                r.top + view.frame.y_scale.compute(arguments[1])];""", theta, p)
    return round(x), round(y)


def click_data(drv: Any, theta: float, p: float) -> None:
    from selenium.webdriver.common.actions.action_builder import ActionBuilder

    actions = ActionBuilder(drv)
    actions.pointer_action.move_to_location(*pixel(drv, theta, p)).click()
    actions.perform()


def test_click_seeds_the_orbit_that_strobe_computes(driver, url):
    open_page(driver, url)
    click_data(driver, 2.3, 0.05)
    seeds = until(lambda: (c := columns(driver, "seed_points", "theta", "p_theta"))
                  and len(c["theta"]) == 41 and c, what="the seeded orbit")
    pts = np.c_[seeds["theta"], seeds["p_theta"]]
    # the click lands within a pixel or two of the aimed point (0.004 in theta, 0.002 in P)
    assert abs(pts[0, 0] - 2.3) < 0.01 and abs(pts[0, 1] - 0.05) < 0.005
    rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    want = kt.strobe(rod, [pts[0]], 40, method=ex.BULK_METHOD).points[0]
    np.testing.assert_allclose(pts, want, rtol=0, atol=1e-12)
    rod_pts = until(lambda: len(columns(driver, "rod_points", "u")["u"]), what="the rod")
    assert rod_pts == ex.ROD_SAMPLES


def test_omega_changes_the_fixed_point_overlay(driver, url):
    open_page(driver, url)
    first = until(lambda: columns(driver, "fixed_points", "theta")["theta"],
                  what="fixed points")
    set_field(driver, "omega_ratio", "1.2")
    rod = kt.Rod.paper(omega_ratio=1.2, alpha=0.1)
    want = [o.theta for o in kt.find_fixed_points(rod) if o.converged]
    got = until(lambda: (t := columns(driver, "fixed_points", "theta")["theta"]) != first
                and t, what="the new fixed points")
    np.testing.assert_allclose(got, want)


def test_alpha_2_shows_a_message_and_keeps_the_map(driver, url, tmp_path):
    open_page(driver, url)
    before = columns(driver, "map_points", "theta")["theta"]
    set_field(driver, "alpha", "2")
    # what the page shows: the text rendered by the message's view (in its shadow root)
    shown = """const doc = Bokeh.documents[0];
        const view = Bokeh.index.find_one(doc.get_model_by_name('message'));
        return view.markup_el.textContent;"""
    msg = until(lambda: (t := driver.execute_script(shown)) and "alpha must" in t and t,
                what="the message")
    assert "alpha must satisfy 0 <= alpha < 1, but it is 2.0" in msg
    time.sleep(0.5)
    assert columns(driver, "map_points", "theta")["theta"] == before
    shot = tmp_path / "explorer.png"
    assert driver.save_screenshot(str(shot))
    assert shot.stat().st_size > 20_000
    # the page carries on: a good value clears the message and computes its map
    set_field(driver, "alpha", "0.2")
    until(lambda: driver.execute_script(shown) == "", what="the message to clear")
    until(lambda: (t := columns(driver, "map_points", "theta")["theta"]) != before
          and len(t) == N_MAP, what="the map of alpha = 0.2")


def press(drv: Any, name: str) -> None:
    drv.execute_script("""const doc = Bokeh.documents[0];
        Bokeh.index.find_one(doc.get_model_by_name(arguments[0])).button_el.click();""", name)


def test_downloads_csv_of_the_points_and_png_of_the_map(driver, url, tmp_path):
    driver.execute_cdp_cmd("Browser.setDownloadBehavior",
                           {"behavior": "allow", "downloadPath": str(tmp_path)})
    open_page(driver, url)
    press(driver, "csv")
    csv = until(lambda: (f := tmp_path / "kirchtaylor_points.csv").exists() and f,
                what="the CSV")
    rows = until(lambda: (r := csv.read_text().splitlines()) and len(r) == N_MAP + 1 and r,
                 what="the whole CSV")
    assert rows[0] == "kind,orbit,theta,p_theta"
    d = columns(driver, "map_points", "theta", "p_theta")
    kind, orbit, theta, p = rows[1].split(",")
    assert kind == "map" and float(theta) == d["theta"][0] and float(p) == d["p_theta"][0]
    press(driver, "png")
    png = until(lambda: (f := tmp_path / "kirchtaylor_map.png").exists() and f
                and f.stat().st_size > 10_000 and f, what="the PNG")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def drag_box(drv: Any, a: tuple[float, float], b: tuple[float, float]) -> None:
    from selenium.webdriver.common.actions.action_builder import ActionBuilder

    drv.execute_script("""const fig = Bokeh.documents[0].get_model_by_name("map");
        fig.toolbar.tools.find((t) => t.type == "BoxSelectTool").active = true;""")
    actions = ActionBuilder(drv)
    (actions.pointer_action.move_to_location(*pixel(drv, *a)).pointer_down()
     .move_to_location(*pixel(drv, *b)).pointer_up())
    actions.perform()


def test_box_select_zooms_in_and_back_and_reset_return(driver, url):
    open_page(driver, url)
    rng = """const f = Bokeh.documents[0].get_model_by_name("map");
        return [f.x_range.start, f.x_range.end, f.y_range.start, f.y_range.end];"""
    for button in ("back", "reset"):
        drag_box(driver, (1.8, 0.1), (2.4, -0.1))
        box = until(lambda: (r := driver.execute_script(rng))[0] > 1 and r, what="the zoom")
        np.testing.assert_allclose(box, [1.8, 2.4, -0.1, 0.1], atol=0.01)

        def seeds_in_box(box=box) -> bool:  # the new map's orbits start inside the box
            d = columns(driver, "map_points", "theta", "p_theta")
            if len(d["theta"]) != N_MAP:
                return False
            th, p = np.array(d["theta"])[::41], np.array(d["p_theta"])[::41]
            return bool(((th > box[0]) & (th < box[1]) & (p > box[2]) & (p < box[3])).all())
        until(seeds_in_box, what="the map of the box")
        press(driver, button)
        until(lambda: driver.execute_script(rng) == list(ex.FULL_VIEW), what=button)
