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
        const fig = doc.get_model_by_name("map");
        // from the frame's box and the ranges: the frame's scales can lag a re-layout
        // (seen: a 341 px frame's scale on a 321 px frame after the overlay arrived)
        const r = view.canvas_view.events_el.getBoundingClientRect();
        const f = view.frame.bbox, xr = fig.x_range, yr = fig.y_range;
        return [r.left + f.left + (arguments[0] - xr.start) / (xr.end - xr.start) * f.width,
                r.top + f.top + (yr.end - arguments[1]) / (yr.end - yr.start) * f.height];""",
                              theta, p)
    return round(x), round(y)


def _scale_pixel(drv: Any, theta: float, p: float) -> tuple[int, int]:
    """Where the frame's own scales put ``(theta, p)`` (what a click or a box select is
    read with), in the page's CSS pixels."""
    x, y = drv.execute_script("""
        const view = Bokeh.index.find_one(Bokeh.documents[0].get_model_by_name("map"));
        const r = view.canvas_view.events_el.getBoundingClientRect();
        return [r.left + view.frame.x_scale.compute(arguments[0]),
                r.top + view.frame.y_scale.compute(arguments[1])];""", theta, p)
    return round(x), round(y)


def settle(drv: Any) -> None:
    """Wait until the map's place and ranges have held still for a moment and the frame's
    scales agree with its box: the page may still be laying out (status lines, the
    fixed-point overlay arriving) when the map's points are in, and an aim taken then
    lands off by several pixels, or a box select is read with the scales of the frame's
    former size (CI: a 0.2-tall box zoomed to 0.211). Scales that never catch up fail."""
    deadline = time.monotonic() + 30.0
    last = pixel(drv, 2.0, 0.0)
    while time.monotonic() < deadline:
        time.sleep(0.3)
        now = pixel(drv, 2.0, 0.0)
        corners = [(pixel(drv, *c), _scale_pixel(drv, *c)) for c in ((1.0, 0.2), (2.5, -0.2))]
        if now == last and all(abs(a - b) <= 1 for pb, ps in corners
                               for a, b in zip(pb, ps, strict=True)):
            return
        last = now
    raise AssertionError(f"the map's frame and its scales never agreed: {corners}")


def click_data(drv: Any, theta: float, p: float) -> None:
    from selenium.webdriver.common.actions.action_builder import ActionBuilder

    settle(drv)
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
    t0, t1, p0, p1 = ex.FULL_VIEW  # the overlay shows those in view
    want = [o.theta for o in kt.find_fixed_points(rod) if o.converged
            and t0 <= o.theta <= t1 and p0 <= o.p_theta <= p1]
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


def png_text(data: bytes) -> dict[str, str]:
    """The tEXt chunks of a PNG, each CRC checked (zlib's CRC-32, not the page's)."""
    import struct
    import zlib

    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    out, i = {}, 8
    while i < len(data):
        (n,) = struct.unpack(">I", data[i:i + 4])
        kind, body = data[i + 4:i + 8], data[i + 8:i + 8 + n]
        (crc,) = struct.unpack(">I", data[i + 8 + n:i + 12 + n])
        assert zlib.crc32(kind + body) == crc, kind
        if kind == b"tEXt":
            key, _, value = body.partition(b"\0")
            out[key.decode("latin-1")] = value.decode("latin-1")
        i += 12 + n
    return out


def test_downloads_carry_every_parameter_and_are_named_after_them(driver, url, tmp_path):
    import json

    driver.execute_cdp_cmd("Browser.setDownloadBehavior",
                           {"behavior": "allow", "downloadPath": str(tmp_path)})
    open_page(driver, url)
    stem = "kirchtaylor_w0.6_a0.1_ppsi0.086_pphi0.043_frequency_N40"
    press(driver, "csv")
    csv = until(lambda: (f := tmp_path / f"{stem}.csv").exists() and f, what="the CSV")
    rows = until(lambda: (r := csv.read_text().splitlines()) and len(r) > N_MAP and r,
                 what="the whole CSV")
    header = [r for r in rows if r.startswith("#")]
    body = [r for r in rows if not r.startswith("#")]
    rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    text = "\n".join(header)
    for want in ("omega_ratio=0.6", "alpha=0.1", "p_psi=0.086", "p_phi=0.043",
                 "reading='frequency'", f"period_T={rod.period!r}", "periods=40",
                 "units:", "radians"):
        assert want in text, (want, text)
    assert body[0] == "kind,orbit,k,s,theta,p_theta" and len(body) == N_MAP + 1
    d = columns(driver, "map_points", "theta", "p_theta", "k")
    kind, orbit, k, s, theta, p = body[2].split(",")
    assert kind == "map" and int(k) == d["k"][1] == 1
    assert float(s) == rod.period and float(theta) == d["theta"][1]
    press(driver, "png")
    png = until(lambda: (f := tmp_path / f"{stem}.png").exists() and f
                and f.stat().st_size > 10_000 and f, what="the PNG")
    meta = png_text(png.read_bytes())
    assert "omega/omega0 = 0.6, alpha = 0.1" in meta["Title"] and "N = 40" in meta["Title"]
    pars = json.loads(meta["Parameters"])
    assert pars["period_T"] == rod.period and pars["periods"] == 40 and pars["orbits"] == 8
    assert "radians" in meta["Units"]


def drag_box(drv: Any, a: tuple[float, float], b: tuple[float, float]) -> None:
    from selenium.webdriver.common.actions.action_builder import ActionBuilder

    drv.execute_script("""const fig = Bokeh.documents[0].get_model_by_name("map");
        fig.toolbar.tools.find((t) => t.type == "BoxSelectTool").active = true;""")
    settle(drv)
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
        # NOTE: to 15% of the box's size, not 1%: the page may still move between the aim
        # and the drag (after "back" the frame is 6% shorter; CI once zoomed a 0.2-tall box
        # to 0.211, the x range within 1e-3). The zoom's place and size are what is checked.
        np.testing.assert_allclose(box, [1.8, 2.4, -0.1, 0.1], atol=0.15 * 0.2)

        def seeds_in_box(box=box) -> bool:  # the new map's orbits start inside the box
            d = columns(driver, "map_points", "theta", "p_theta")
            if len(d["theta"]) != N_MAP:
                return False
            th, p = np.array(d["theta"])[::41], np.array(d["p_theta"])[::41]
            return bool(((th > box[0]) & (th < box[1]) & (p > box[2]) & (p < box[3])).all())
        until(seeds_in_box, what="the map of the box")
        press(driver, button)
        until(lambda: driver.execute_script(rng) == list(ex.FULL_VIEW), what=button)


_SHOWN = """const doc = Bokeh.documents[0];
    const view = Bokeh.index.find_one(doc.get_model_by_name(arguments[0]));
    return view.markup_el.textContent;"""


def shown(drv: Any, name: str) -> str:
    """The text a Div's view shows (in its shadow root)."""
    return str(drv.execute_script(_SHOWN, name))


def test_stop_cancels_a_pathological_map_within_a_second(driver, url):
    # issue 25: this rod's first chunk kept the old map for 15 s and could not be cancelled
    driver.get(url + "?omega_ratio=1e-9&alpha=0.999999&fixed=0&periods=300")
    until(lambda: "computing map" in shown(driver, "status"), what="the computing state")
    time.sleep(0.5)  # inside the first chunk (of 100 periods: a million steps per orbit)
    assert "computing map: 0/300 periods" in shown(driver, "status")
    from _browser import STOP_AND_TIME

    took = driver.execute_async_script(STOP_AND_TIME)
    print(f"stop -> 'stopped' shown (the worker free again): {took:.3f} s")
    # NOTE: not a timing test (benchmarks/explorer.py measures the stop: median 0.52 s); the
    # chunk runs ~15 s, so a stop seen within 5 s was cancelled inside it, even under load
    assert took < 5.0, took
    assert columns(driver, "map_points", "theta")["theta"] == []  # no half chunk shown
    driver.get(url + "?fixed=0")  # the page answers the next request at once
    until(lambda: len(columns(driver, "map_points", "theta")["theta"]) == N_MAP,
          timeout=60, what="the next map after the stop")


def test_url_round_trip_restores_the_page(driver, url):
    driver.get(url + "?fixed=0")
    until(lambda: len(columns(driver, "map_points", "theta")["theta"]) == N_MAP, what="map")
    set_field(driver, "alpha", "0.15")
    drag_box(driver, (1.8, 0.1), (2.4, -0.1))
    until(lambda: "view=1.8" in driver.current_url, what="the view in the URL")
    click_data(driver, 2.1, 0.02)
    href = until(lambda: "seeds=" in (u := driver.current_url) and u, what="seeds in the URL")
    rng = """const f = Bokeh.documents[0].get_model_by_name("map");
        return [f.x_range.start, f.x_range.end, f.y_range.start, f.y_range.end];"""
    box = driver.execute_script(rng)
    seed = until(lambda: (c := columns(driver, "seed_points", "theta", "p_theta"))
                 and len(c["theta"]) == 41 and c, what="the seeded orbit")
    driver.get(href)  # a reload, or the link opened elsewhere
    again = until(lambda: (c := columns(driver, "seed_points", "theta", "p_theta"))
                  and len(c["theta"]) == 41 and c, what="the seed after the reload")
    assert again == seed  # the same point, bit for bit, and its orbit
    assert driver.execute_script(rng) == box
    value = """return Bokeh.documents[0].get_model_by_name(arguments[0]).value;"""
    assert driver.execute_script(value, "alpha") == "0.15"
    assert driver.current_url == href


def test_a_long_orbit_keeps_the_page_answering(driver, url):
    """One orbit of 20000 periods (thinned as a 100000-period one is; the benchmark runs
    that one, benchmarks/explorer.py --issue25) streamed in while the view pans every frame:
    the page's frame times and round trips to it, measured."""
    periods = 20_000
    driver.get(url + "?orbits=1&fixed=0")
    until(lambda: shown(driver, "status").startswith("map: 1 orbits, 40/40"), what="the page")
    driver.execute_script("""
        window._kt = {frames: [], run: true};
        const fig = Bokeh.documents[0].get_model_by_name("map");
        let last = performance.now(), j = 0;
        const frame = (t) => {
          window._kt.frames.push(t - last); last = t;
          const d = 0.002 * Math.sin(j++ / 10);  // pan a little: every frame redraws
          fig.x_range.setv({start: 0.15 + d, end: Math.PI - 0.15 + d});
          if (window._kt.run) requestAnimationFrame(frame);
        };
        requestAnimationFrame(frame);""")
    set_field(driver, "periods", str(periods))  # the page loaded and drawing: now the orbit
    until(lambda: "computing" in shown(driver, "status"), what="the computing state")
    trips = []
    end = time.monotonic() + 300
    while time.monotonic() < end:
        t = time.perf_counter()
        text = shown(driver, "status")
        trips.append(time.perf_counter() - t)
        if text.startswith("map:"):
            break
        time.sleep(0.3)
    time.sleep(1.0)  # frames with every point drawn
    frames = driver.execute_script("window._kt.run = false; return window._kt.frames;")
    frames = np.array(frames[1:]) / 1000
    n = len(columns(driver, "map_points", "k")["k"])
    print(f"{text}; {len(frames)} frames: median {np.median(frames) * 1e3:.1f} ms, 95th"
          f" percentile {np.percentile(frames, 95) * 1e3:.1f} ms, worst"
          f" {frames.max() * 1e3:.0f} ms; round trips median {np.median(trips):.3f} s, worst"
          f" {max(trips):.3f} s")
    assert f"{periods}/{periods} periods" in text and f"of {periods + 1} points shown" in text
    assert n < (periods + 1) / 2  # thinned to one point per screen cell
    # the stall of issue 25 lasted until the tab was given up: every frame under 2 s. (The
    # round trips are printed, not bounded: a page redrawn on every frame, as here, lets
    # chromium's webdriver scripts wait behind the frames on a loaded machine.)
    assert len(frames) > 10 and frames.max() < 2.0


def test_layout_fits_1280_by_720(driver, url, tmp_path):
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                           {"width": 1280, "height": 720, "deviceScaleFactor": 1,
                            "mobile": False})
    try:
        open_page(driver, url)
        size = driver.execute_script("""return [document.documentElement.scrollWidth,
            window.innerWidth, window.innerHeight];""")
        assert size[0] <= size[1] == 1280, size
        # every widget and figure inside the window's width; the map and the fields whole
        boxes = driver.execute_script("""
            const out = {};
            for (const m of Bokeh.documents[0].all_models) {
              if (!m.name || !m.visible) continue;
              const v = Bokeh.index.find_one(m);
              if (!v || !v.el || !v.el.getBoundingClientRect) continue;
              const r = v.el.getBoundingClientRect();
              if (r.width > 0) out[m.name] = [r.left, r.top, r.right, r.bottom];
            }
            return out;""")
        for name, (left, _, right, _) in boxes.items():
            assert left >= 0 and right <= 1280.5, (name, left, right)
        for name in ("map", "omega_ratio", "alpha", "periods", "stop", "status", "csv",
                     "png", "colour", "rod"):
            assert boxes[name][3] <= 720.5, (name, boxes[name])
        shot = tmp_path / "explorer_1280x720.png"
        assert driver.save_screenshot(str(shot))
    finally:
        driver.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})


def test_a_dna_repeat_in_the_url_is_the_page_profile(driver, url):
    shown = """const doc = Bokeh.documents[0];
        const view = Bokeh.index.find_one(doc.get_model_by_name('message'));
        return view.markup_el.textContent;"""
    open_page(driver, url + "?repeat=CA&fixed=0")
    rod = kt.Rod(kt.RodParameters(), kt.sequence_profile("CA"))
    got = columns(driver, "map_points", "theta", "p_theta", "orbit")
    want = kt.strobe(rod, ex.seed_grid(ex.FULL_VIEW, 8), 40, method=ex.BULK_METHOD).points
    order = np.argsort(got["orbit"], kind="stable")
    np.testing.assert_allclose(np.c_[got["theta"], got["p_theta"]][order],
                               want.reshape(-1, 2), rtol=0, atol=1e-12)
    assert "repeat=CA" in driver.current_url
    title = """return Bokeh.documents[0].get_model_by_name('map').title.text;"""
    assert "repeat CA (olson1998, 20 pN)" in driver.execute_script(title)
    from selenium.webdriver.common.keys import Keys

    # a letter typed after CA (set_field's clear() would first send an empty repeat, that
    # is the cosine)
    box = driver.execute_script("""return Bokeh.index.find_one(
        Bokeh.documents[0].get_model_by_name('repeat')).input_el;""")
    box.send_keys(Keys.END, "X", Keys.ENTER)
    msg = until(lambda: (t := driver.execute_script(shown)) and "DNA repeat" in t and t,
                what="the message")
    assert msg.startswith("DNA repeat: repeat must hold only the letters A, C, G, T, but it"
                          " has 'X' at position 2")
    time.sleep(0.3)
    assert "repeat CA" in driver.execute_script(title)  # what was computed stays
    assert columns(driver, "map_points", "theta")["theta"] == got["theta"]
    assert driver.save_screenshot(os.environ.get("KT_SHOT", "/tmp/kt_explorer_repeat.png"))
