"""Server-level tests of the explorer: the page's callbacks without a browser."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import urllib.request
from concurrent.futures import Executor, Future

import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor import cli

pytest.importorskip("bokeh")
from bokeh.document import Document  # noqa: E402

from kirchtaylor.jobs import explore as ex  # noqa: E402

SMALL = {"periods": "20", "orbits": "6"}


class Inline(Executor):
    """Runs each job at submission: the tests see the page after every job has run."""

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[override]
        f: Future = Future()
        f.set_result(fn(*args, **kwargs))
        return f


class Deferred(Executor):
    """Keeps the jobs until `run` (in a chosen order), to test cancellation."""

    def __init__(self) -> None:
        self.jobs: list = []

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[override]
        f: Future = Future()
        self.jobs.append((f, fn, args, kwargs))
        return f

    def run(self, reverse: bool = False) -> None:
        jobs, self.jobs = self.jobs, []
        for f, fn, args, kwargs in reversed(jobs) if reverse else jobs:
            f.set_result(fn(*args, **kwargs))


def page(executor: Executor | None = None, query=None, **settings: str) -> ex.Explorer:
    return ex.Explorer(Document(), executor=executor or Inline(), post=lambda fn: fn(),
                       settings={**SMALL, **settings}, query=query)


def map_points(e: ex.Explorer) -> np.ndarray:
    """The page's map orbit by orbit (chunks arrive period-major), shape (m, 2)."""
    d = e.map_source.data
    order = np.argsort(d["orbit"], kind="stable")
    return np.c_[d["theta"], d["p_theta"]][order]


def direct_map(rod: kt.Rod, view, n: int, periods: int) -> np.ndarray:
    pts = kt.strobe(rod, ex.seed_grid(view, n), periods, method=ex.BULK_METHOD).points
    return pts[np.isfinite(pts).all(axis=2)]


def test_map_streams_the_strobe_map_of_the_settings():
    e = page(periods="250")  # three chunks of CHUNK = 100 periods
    rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    # chunks of the verb's own size: the same numbers as one strobe call
    np.testing.assert_array_equal(map_points(e), direct_map(rod, ex.FULL_VIEW, 6, 250))
    assert np.array_equal(np.unique(e.map_source.data["orbit"]), np.arange(6))
    assert "250/250" in e.status.text and e.message.text == ""


def test_the_page_reports_its_server_timings():
    # read over HTTP by benchmarks/explorer.py: the map's integration and update seconds
    e = page()
    shown = __import__("json").loads(e.timings_div.text)
    assert all(shown[k] == e.timings[k] > 0 for k in ("map", "map_update", "map_cpu")), shown
    assert f"({shown['map']:.3f} s of integration)" in e.status.text


def test_a_change_recomputes_and_bad_input_keeps_everything():
    e = page()
    e.inputs["omega_ratio"].value = "0.9"
    rod = kt.Rod.paper(omega_ratio=0.9, alpha=0.1)
    np.testing.assert_array_equal(map_points(e), direct_map(rod, ex.FULL_VIEW, 6, 20))
    e.seed(2.0, 0.02)
    before = map_points(e).copy()
    seeds_before = np.asarray(e.seed_source.data["theta"]).copy()
    fixed_before = list(e.fixed_source.data["theta"])
    for field, text, match in [("alpha", "2", r"alpha must satisfy 0 <= alpha < 1"),
                               ("alpha", "1", r"alpha must satisfy"),
                               ("omega_ratio", "-0.5", r"omega_ratio must be positive"),
                               ("omega_ratio", "fast", r"omega/omega0: 'fast' is not a number"),
                               ("periods", "2.5", r"periods per orbit: must be a whole"),
                               ("orbits", "0", r"orbits in the map: must be a whole")]:
        good = e.inputs[field].value
        e.inputs[field].value = text
        assert re.search(match, e.message.text), (text, e.message.text)
        assert e.rod == rod
        np.testing.assert_array_equal(map_points(e), before)
        np.testing.assert_array_equal(e.seed_source.data["theta"], seeds_before)
        assert list(e.fixed_source.data["theta"]) == fixed_before
        e.inputs[field].value = good
        assert e.message.text == ""
    e.inputs["alpha"].value = "0.2"  # a good value again computes, for the new rod
    assert e.rod.modulus.alpha == 0.2
    assert not np.array_equal(map_points(e), before)


def test_a_click_seeds_an_orbit_in_its_own_colour_with_its_rod():
    e = page(periods="30")
    e.seed(2.3, 0.04)
    e.seed(1.2, 0.0)
    d = e.seed_source.data
    rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    for sid, xy in enumerate([(2.3, 0.04), (1.2, 0.0)]):
        mine = np.asarray(d["orbit"]) == sid
        got = np.c_[np.asarray(d["theta"])[mine], np.asarray(d["p_theta"])[mine]]
        want = kt.strobe(rod, [xy], 30, method=ex.BULK_METHOD).points[0]
        np.testing.assert_array_equal(got, want)
        assert len(set(np.asarray(d["colour"])[mine])) == 1
    assert set(d["colour"]) == {ex._SEED_COLOURS[0], ex._SEED_COLOURS[1]}
    assert [k for k, _ in e.orbit_list.options] == ["0", "1"] and e.selected == 1
    assert e.orbit_list.value == "1"
    # the selected orbit's rod and theta(s): kt.orbit over ROD_PERIODS periods
    o = kt.orbit(rod, (1.2, 0.0), ex.ROD_PERIODS * rod.period, ex.ROD_SAMPLES)
    np.testing.assert_allclose(e.theta_source.data["theta"], o.theta)
    assert len(e.rod_source.data["u"]) == ex.ROD_SAMPLES
    u0 = np.asarray(e.rod_source.data["u"]).copy()
    e.azimuth.value = 120  # rotating redraws the projection
    assert not np.allclose(e.rod_source.data["u"], u0)
    e.select(0)
    np.testing.assert_allclose(e.theta_source.data["s"][-1], ex.ROD_PERIODS * rod.period)
    e.remove_selected()
    assert set(e.seed_source.data["orbit"]) == {1} and list(e.seeds) == [1]
    e.clear_seeds()
    assert len(e.seed_source.data["theta"]) == 0 and e.orbit_list.options == []
    e.seed(-0.1, 0.0)  # beyond the pole: a message, no orbit
    assert "seed: theta must be in (0, pi), but it is -0.1" in e.message.text
    assert e.seeds == {}
    assert len(e.rod_source.data["u"]) == 0


def test_projection_is_a_rotation():
    rng = np.random.default_rng(1)
    xyz = rng.normal(size=(50, 3))
    u, v, w = ex.project(xyz, 37.0, -21.0)
    np.testing.assert_allclose(u**2 + v**2 + w**2, (xyz**2).sum(axis=1))
    u, v, _ = ex.project(xyz, 0.0, 0.0)  # looking along x: y across, z up
    np.testing.assert_allclose(np.c_[u, v], xyz[:, 1:])


def test_a_newer_request_cancels_an_older_one():
    pool = Deferred()
    e = page(pool)
    pool.run()
    e.inputs["omega_ratio"].value = "0.7"
    e.inputs["omega_ratio"].value = "0.8"
    pool.run(reverse=True)  # the newest job first: the stale one must post nothing
    rod = kt.Rod.paper(omega_ratio=0.8, alpha=0.1)
    np.testing.assert_array_equal(map_points(e), direct_map(rod, ex.FULL_VIEW, 6, 20))
    np.testing.assert_allclose(e.fixed_source.data["theta"], fixed_in_view(rod, ex.FULL_VIEW))


def fixed_in_view(rod, view, key="theta"):
    t0, t1, p0, p1 = view
    return [getattr(o, key) for o in kt.find_fixed_points(rod) if o.converged
            and t0 <= o.theta <= t1 and p0 <= o.p_theta <= p1]


def test_clicks_in_quick_succession_keep_every_orbit():
    pool = Deferred()
    e = page(pool)
    pool.run()
    e.seed(2.3, 0.04)
    e.seed(1.2, 0.0)  # before the first click's job has started
    pool.run()
    assert set(e.seed_source.data["orbit"]) == {0, 1}
    assert len(e.seed_source.data["theta"]) == 2 * 21
    rod = e.rod
    o = kt.orbit(rod, (1.2, 0.0), ex.ROD_PERIODS * rod.period, ex.ROD_SAMPLES)
    np.testing.assert_allclose(e.theta_source.data["theta"], o.theta)  # the newest's rod


def test_box_zoom_back_and_reset():
    e = page()
    rod = e.rod
    box = (1.8, 2.4, -0.05, 0.06)
    e.zoom(*box)
    d = e.map_source.data
    starts = np.c_[d["theta"], d["p_theta"]][::21][:6]  # each orbit's row starts at its seed
    np.testing.assert_array_equal(d["orbit"][:6 * 21:21], np.arange(6))
    assert ((starts[:, 0] > 1.8) & (starts[:, 0] < 2.4)).all()
    assert ((starts[:, 1] > -0.05) & (starts[:, 1] < 0.06)).all()
    np.testing.assert_array_equal(map_points(e), direct_map(rod, box, 6, 20))
    assert (e.map_figure.x_range.start, e.map_figure.y_range.end) == (1.8, 0.06)
    e.zoom(2.0, 2.1, 0.0, 0.01)
    e.back()
    assert e.views[-1] == box
    e.reset()
    assert e.views == [ex.FULL_VIEW] and e.map_figure.x_range.start == ex.FULL_VIEW[0]
    np.testing.assert_array_equal(map_points(e), direct_map(rod, ex.FULL_VIEW, 6, 20))
    e.zoom(2.0, 2.0, 0.0, 0.1)  # a degenerate box is ignored
    assert e.views == [ex.FULL_VIEW]


def test_fixed_points_overlay_with_stability():
    e = page(omega_ratio="1.2")
    rod = kt.Rod.paper(omega_ratio=1.2, alpha=0.1)
    d = e.fixed_source.data
    # the fixed points in view only: the legend lists the kinds shown
    np.testing.assert_allclose(d["theta"], fixed_in_view(rod, ex.FULL_VIEW))
    assert d["stability"] == fixed_in_view(rod, ex.FULL_VIEW, "stability")
    box = (1.8, 2.6, -0.1, 0.1)
    e.zoom(*box)
    np.testing.assert_allclose(e.fixed_source.data["theta"], fixed_in_view(rod, box))
    e.back()
    assert {"elliptic", "hyperbolic"} <= set(d["stability"])
    assert d["marker"][d["stability"].index("hyperbolic")] == "x"
    e.show_fixed(False)
    assert not e.fixed_renderer.visible
    e.show_fixed(True)
    assert e.fixed_renderer.visible


@pytest.mark.parametrize("mode", ["fli", "megno"])
def test_colouring_by_chaos_indicator(mode):
    e = page()
    e.colour_by(mode)
    res = kt.indicators(e.rod, ex.seed_grid(ex.FULL_VIEW, 6), 20)
    orbit = np.asarray(e.map_source.data["orbit"])
    np.testing.assert_allclose(e.map_source.data["c"], getattr(res, mode)[orbit])
    assert e.colorbar.visible and e.colorbar.title == mode.upper()
    # a fixed scale, not the map's percentiles: the regular reference is on it
    lo, hi, marks = ex.indicator_scale(mode, 20)
    assert (e.mapper.low, e.mapper.high) == (lo, hi)
    reference = 2.0 if mode == "megno" else np.log(20)
    assert any(abs(k - reference) < 1e-12 and "regular" in v for k, v in marks.items())
    assert set(e.colorbar.ticker.ticks) == set(marks)
    e.colour_by("orbit")
    np.testing.assert_allclose(e.map_source.data["c"], orbit / 5)
    assert not e.colorbar.visible
    with pytest.raises(ValueError, match="mode must be"):
        e.colour_by("lyapunov")


def test_a_failing_job_is_a_message_not_a_dead_page(monkeypatch):
    e = page()

    def broken(*args, **kwargs):
        raise RuntimeError("integrator exploded")
    monkeypatch.setattr(ex, "find_fixed_points", broken)
    e.inputs["omega_ratio"].value = "0.7"
    assert "fixed: RuntimeError: integrator exploded" in e.message.text
    assert len(e.map_source.data["theta"]) == 6 * 21


def test_orbits_that_stop_are_counted_and_keep_their_points(monkeypatch):
    real = kt.strobe

    def tight(*args, **kwargs):  # a step budget that stops every orbit after a few periods
        return real(*args, max_steps=60, **kwargs)
    monkeypatch.setattr(ex, "strobe", tight)
    e = page()
    assert "6 stopped early" in e.status.text, e.status.text
    want = kt.strobe(e.rod, ex.seed_grid(ex.FULL_VIEW, 6), 20, max_steps=60,
                     method=ex.BULK_METHOD).points
    np.testing.assert_array_equal(map_points(e), want[np.isfinite(want).all(axis=2)])
    assert 6 < len(e.map_source.data["theta"]) < 6 * 21


def test_parse_settings_builds_the_rod():
    rod, periods, n = ex.parse_settings({**ex.DEFAULTS, "p_psi": "0.09", "reading": "eq5",
                                         "omega_ratio": "0.5"})
    want = kt.Rod.paper(omega_ratio=0.5, alpha=0.1, reading="eq5",
                        params=kt.RodParameters(p_psi=0.09, p_phi=0.043))
    assert rod == want and (periods, n) == (300, 48)
    with pytest.raises(ValueError, match="reading: must be one of"):
        ex.parse_settings({**ex.DEFAULTS, "reading": "other"})
    with pytest.raises(ValueError, match="alpha: 'inf'|alpha: must be finite"):
        ex.parse_settings({**ex.DEFAULTS, "alpha": "inf"})


def test_import_kirchtaylor_does_not_import_bokeh():
    code = "import sys, kirchtaylor.cli; print('bokeh' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


def test_explore_without_bokeh_is_one_line(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "bokeh", None)
    assert cli.main(["explore"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == ("kirchtaylor explore: error: the explorer needs Bokeh: pip install"
                   " 'kirchtaylor[explore]'")


def test_server_serves_the_page_and_bokehjs_itself():
    with ex.BackgroundServer(settings=SMALL) as url:
        assert url.startswith("http://127.0.0.1:")
        html = urllib.request.urlopen(url, timeout=30).read().decode()
        assert "cdn.bokeh.org" not in html
        js = re.findall(r'src="([^"]*static/js/bokeh[^"]*\.js[^"]*)"', html)
        assert js, html[:500]
        for src in js:
            full = src if src.startswith("http") else url.rstrip("/") + src
            assert full.startswith(url.rstrip("/"))
            assert urllib.request.urlopen(full, timeout=30).status == 200


def test_cli_prints_the_url_and_stops_on_ctrl_c():
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "kirchtaylor", "explore"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        url = re.search(r"http://127\.0\.0\.1:\d+/", line)
        assert url, line
        assert urllib.request.urlopen(url.group(0), timeout=30).status == 200
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert "explorer stopped" in out and "Traceback" not in err


def test_port_option_is_checked(capsys):
    with pytest.raises(SystemExit):
        cli.main(["explore", "--port", "70000"])
    assert "must be from 0 to 65535" in capsys.readouterr().err


def test_megno_scale_is_the_same_for_every_map():
    a = page(omega_ratio="0.6", query={"fixed": ["0"]})
    a.colour_by("megno")
    b = page(omega_ratio="1.0", alpha="0.3", query={"fixed": ["0"]})
    b.colour_by("megno")
    assert (a.mapper.low, a.mapper.high) == (b.mapper.low, b.mapper.high) == ex.MEGNO_SCALE
    assert ex.indicator_scale("fli", 300)[1] == 2 * kt.default_threshold("fli", 300)


def test_stop_ends_a_running_integration_at_its_next_step():
    """The pathological rod of issue 25 (its chunk took 15 s): stopped after 0.5 s."""
    import threading
    import time

    from kirchtaylor.engine.runner import cancellable

    bad = kt.Rod.paper(omega_ratio=1e-9, alpha=0.999999)
    flag = threading.Event()
    timer = threading.Timer(0.5, flag.set)
    t = time.perf_counter()
    timer.start()
    with cancellable(flag):
        sm = kt.strobe(bad, ex.seed_grid(ex.FULL_VIEW, 8), 100, method=ex.BULK_METHOD)
    took = time.perf_counter() - t
    assert set(sm.status) == {"stopped (taylor_outcome.cb_stop)"}, set(sm.status)
    print(f"stopped {took - 0.5:.3f} s after the flag")
    assert took < 5  # generous: the bound is one Taylor step, far below a chunk's 15 s
    # an unset flag changes nothing, bit for bit
    x = ex.seed_grid(ex.FULL_VIEW, 5)
    rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    with cancellable(threading.Event()):
        got = kt.strobe(rod, x, 20, method=ex.BULK_METHOD).points
    np.testing.assert_array_equal(got, kt.strobe(rod, x, 20, method=ex.BULK_METHOD).points)


@pytest.mark.parametrize("method, batch", [("grid", None), ("grid", False),
                                           ("event", None)])
def test_a_stoppable_run_past_its_slice_is_redone_with_the_same_numbers(monkeypatch, method,
                                                                        batch):
    """A cancellable propagation runs first without the per-step stop callback, for about
    `SLICE_SECONDS` of steps; one unfinished by then is done again from its start with the
    callback. Forced here (a slice of 1000 steps, ~2000 are needed): the points, statuses
    and step statistics equal an uncancellable run bit for bit."""
    import threading

    from kirchtaylor.engine import runner

    rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    x = ex.seed_grid(ex.FULL_VIEW, 9)
    plain = kt.strobe(rod, x, 30, method=method, batch=batch)
    tries: list[int] = []
    attempts = runner._attempts
    monkeypatch.setattr(runner, "SLICE_SECONDS", 0.0)  # the floor: 1000 steps
    monkeypatch.setattr(runner, "_attempts",
                        lambda *a: tries.append(len(r := attempts(*a))) or r)
    measured: list[int] = []
    measure = runner._measured
    monkeypatch.setattr(runner, "_measured",
                        lambda spec, cpu, steps: measured.append(steps) or measure(spec, cpu,
                                                                                   steps))
    with runner.cancellable(threading.Event()):
        got = kt.strobe(rod, x, 30, method=method, batch=batch)
    # each had a slice, some ran out of it (1000 steps) and were redone
    assert set(tries) == {2} and 1000 in measured and len(measured) > len(tries)
    np.testing.assert_array_equal(got.points, plain.points)
    for name in ("status", "steps", "min_step", "max_step"):
        np.testing.assert_array_equal(getattr(got, name), getattr(plain, name))


def test_stop_button_keeps_what_was_shown_and_says_where_it_stopped():
    pool = Deferred()
    e = page(pool, query={"fixed": ["0"]})
    pool.run()
    shown = map_points(e).copy()
    e.inputs["omega_ratio"].value = "0.7"
    assert "computing map: 0/20 periods" in e.status.text and not e.stop_button.disabled
    assert e.map_renderer.glyph.fill_alpha < 0.5  # the old map faded while the new computes
    e.stop()
    pool.run()
    np.testing.assert_array_equal(map_points(e), shown)
    assert e.status.text.startswith("stopped: map"), e.status.text
    assert e.stop_button.disabled and e.map_renderer.glyph.fill_alpha == 0.8
    e.inputs["omega_ratio"].value = "0.8"  # and the next request runs
    pool.run()
    rod = kt.Rod.paper(omega_ratio=0.8, alpha=0.1)
    np.testing.assert_array_equal(map_points(e), direct_map(rod, ex.FULL_VIEW, 6, 20))


def query_of(e: ex.Explorer) -> dict:
    from urllib.parse import parse_qs

    return parse_qs(e.url_state.text)


def test_url_round_trip_restores_fields_view_seeds_and_colouring():
    e = page(alpha="0.15", query={"fixed": ["0"]})
    e.zoom(1.8, 2.4, -0.05, 0.06)
    e.seed(2.1, 0.01)
    e.seed(2.2, -0.02)
    e.select(0)
    e.colour_by("megno")
    q = query_of(e)
    assert q["alpha"] == ["0.15"] and q["colour"] == ["megno"] and q["sel"] == ["0"]
    f = page(query=q)
    assert f.rod == e.rod and f.views[-1] == e.views[-1] and f.colour == "megno"
    assert list(f.seeds.values()) == list(e.seeds.values())
    assert f.selected == list(f.seeds)[0]
    np.testing.assert_array_equal(map_points(f), map_points(e))
    np.testing.assert_array_equal(f.seed_source.data["theta"], e.seed_source.data["theta"])
    assert f.url_state.text == e.url_state.text


def test_bad_url_entries_are_a_message_and_the_rest_is_used():
    state, problems = ex.parse_query({"alpha": [b"2"], "view": [b"1,0,0,1"],
                                      "seeds": [b"2.0,0.1;-1,0;x"], "colour": [b"red"]})
    assert state["seeds"] == [(2.0, 0.1)] and state["view"] is None
    assert state["settings"] == {} and state["colour"] == "orbit"
    text = " | ".join(problems)
    for want in ("alpha must satisfy", "view:", "theta must be in (0, pi)", "colour must be"):
        assert want in text, text
    e = page(query={"alpha": ["2"], "fixed": ["0"]})
    assert "URL: rod: alpha must satisfy" in e.message.text and e.rod.modulus.alpha == 0.1


def test_downloads_metadata_names_every_parameter():
    import json

    e = page(omega_ratio="0.65", p_psi="0.09", query={"fixed": ["0"]})
    md = json.loads(e.meta.text)
    assert md["stem"] == "kirchtaylor_w0.65_a0.1_ppsi0.09_pphi0.043_frequency_N20"
    rod = kt.Rod.paper(omega_ratio=0.65, alpha=0.1, params=kt.RodParameters(p_psi=0.09))
    assert md["period_T"] == rod.period and md["omega"] == rod.modulus.omega
    assert abs(md["omega_ratio"] - 0.65) < 1e-12 and md["periods"] == 20
    header = "\n".join(md["header"])
    for word in ("omega_ratio=", "alpha=0.1", "p_psi=0.09", "p_phi=0.043", "reading=",
                 "period_T=", "periods=20", "units:", "radians", "s = k T"):
        assert word in header, word
    assert "alpha = 0.1" in e.map_figure.title.text and "N = 20" in e.map_figure.title.text
    assert json.loads(md["png_text"]["Parameters"])["omega_ratio"] == md["omega_ratio"]


def test_long_maps_reach_the_page_one_point_per_screen_cell(monkeypatch):
    monkeypatch.setattr(ex, "THIN_ABOVE", 100)
    monkeypatch.setattr(ex, "THIN_CELLS", (40, 30))
    e = page(periods="250", query={"fixed": ["0"]})  # 6 x 251 points: thinned
    assert e.thinned and "points shown (one per screen cell)" in e.status.text
    d = e.map_source.data
    pts = kt.strobe(e.rod, ex.seed_grid(ex.FULL_VIEW, 6), 250, method=ex.BULK_METHOD).points
    orbit, k = np.asarray(d["orbit"]), np.asarray(d["k"])
    got = np.c_[d["theta"], d["p_theta"]]
    np.testing.assert_array_equal(got, pts[orbit, k])  # every point shown is a strobe point
    # one point per cell, and every cell of the grid that the map visits has one
    t0, t1, p0, p1 = ex.FULL_VIEW
    dx, dy = (t1 - t0) / 40, (p1 - p0) / 30

    def cells(xy):
        ix = np.floor((xy[:, 0] - (t0 - (t1 - t0))) / dx)
        iy = np.floor((xy[:, 1] - (p0 - (p1 - p0))) / dy)
        ok = (ix >= 0) & (ix < 120) & (iy >= 0) & (iy < 90)
        return set(zip(ix[ok].astype(int), iy[ok].astype(int), strict=True))
    shown = cells(got)
    assert len(shown) == len(got)
    assert shown == cells(pts.reshape(-1, 2))
    assert len(got) < 6 * 251 / 2


def test_typed_seed_and_its_errors():
    e = page(query={"fixed": ["0"]})
    e.seed_theta.value, e.seed_p.value = "2.25", "0.03"
    e.seed_typed()
    assert list(e.seeds.values()) == [(2.25, 0.03)]
    e.seed_theta.value = "abc"
    e.seed_typed()
    assert "seed: theta and P_theta must be numbers" in e.message.text
    assert len(e.seeds) == 1


def test_branch_panel_shows_the_continuation_and_a_click_sets_omega(monkeypatch):
    monkeypatch.setattr(ex, "MAX_BRANCHES", 1)
    monkeypatch.setattr(ex, "BRANCH_SPAN", {"omega_ratio": 0.05, "alpha": 0.05})
    e = page(omega_ratio="0.6")
    assert len(e.branch_source.data["x"]) == 0  # off by default: no cost
    e.branches_in("omega_ratio")
    elliptic = [o for o in kt.find_fixed_points(e.rod) if o.converged
                and o.stability == "elliptic" and ex.FULL_VIEW[0] <= o.theta <= ex.FULL_VIEW[1]]
    start = min(elliptic, key=lambda o: abs(o.theta - sum(ex.FULL_VIEW[:2]) / 2))
    want = [kt.continuation(e.rod, start, [0.6, end], max_step=0.05 / ex.BRANCH_STEPS)
            for end in (0.55, 0.65)]
    d = e.branch_source.data
    np.testing.assert_array_equal(d["x"], np.concatenate([b.omega_ratio for b in want]))
    np.testing.assert_array_equal(d["theta"], np.concatenate([b.theta for b in want]))
    assert e.branch_span.location == 0.6
    assert query_of(e)["branch"] == ["omega_ratio"]
    e.set_parameter(0.62)
    assert e.inputs["omega_ratio"].value == "0.62" and e.rod == kt.Rod.paper(0.62, 0.1)
    assert e.branch_span.location == 0.62


def test_a_dna_repeat_is_the_profile_of_map_seeds_and_rod():
    import json

    e = page(repeat="CA", force_pN="20", query={"fixed": ["0"]})
    m = kt.sequence_profile("CA", table="olson1998", units=kt.Units.dna(force_pN=20))
    rod = kt.Rod(kt.RodParameters(), m)
    assert e.rod == rod and e.message.text == ""
    assert e.inputs["omega_ratio"].disabled and e.inputs["alpha"].disabled
    np.testing.assert_array_equal(map_points(e), direct_map(rod, ex.FULL_VIEW, 6, 20))
    e.seed(2.0, 0.05)
    seeded = kt.strobe(rod, np.array([[2.0, 0.05]]), 20, method=ex.BULK_METHOD).points[0]
    np.testing.assert_array_equal(e.seed_source.data["theta"], seeded[:, 0])
    assert len(e.rod_source.data["u"]) > 0  # the rod panel, of the repeat's rod
    assert "repeat CA" in e.map_figure.title.text
    md = json.loads(e.meta.text)  # valid JSON (no NaN for the absent alpha)
    assert md["profile"] == "repeat CA (olson1998, 20 pN)" and md["alpha"] is None
    assert md["stem"].startswith("kirchtaylor_repeatCA_") and md["omega"] == m.omega
    header = "\n".join(md["header"])
    assert "sequence_profile('CA'" in header and "cos_coeffs" in header
    assert json.loads(md["png_text"]["Parameters"])["profile"] == md["profile"]
    # the URL restores it
    q = query_of(e)
    assert q["repeat"] == ["CA"] and q["force_pN"] == ["20"]
    f = page(query=q)
    assert f.rod == e.rod and f.url_state.text == e.url_state.text
    # the force sets the units, hence omega; back to the cosine with an empty repeat
    e.inputs["force_pN"].value = "5"
    assert e.rod.modulus == kt.sequence_profile("CA", units=kt.Units.dna(force_pN=5))
    assert e.rod.modulus.omega != m.omega
    e.inputs["repeat"].value = ""
    assert e.rod == kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    assert not e.inputs["omega_ratio"].disabled


def test_a_sampled_profile_file_at_the_current_omega(tmp_path):
    path = tmp_path / "profile.csv"
    path.write_text("# one period\nstiffness\n1.2\n0.9\n1.0\n0.9\n")
    e = page(profile_file=str(path), omega_ratio="0.7", query={"fixed": ["0"]})
    w = 0.7 * kt.Rod.paper().omega0
    m = kt.FourierModulus.from_samples([1.2, 0.9, 1.0, 0.9], w)
    assert e.rod.modulus.cos_coeffs == m.cos_coeffs and e.message.text == ""
    assert abs(e.rod.modulus.omega - w) < 1e-15 * w
    assert e.inputs["alpha"].disabled and not e.inputs["omega_ratio"].disabled
    np.testing.assert_array_equal(map_points(e), direct_map(e.rod, ex.FULL_VIEW, 6, 20))
    assert f"file {path}" in e.map_figure.title.text
    assert "from_samples" in "\n".join(__import__("json").loads(e.meta.text)["header"])
    e.inputs["omega_ratio"].value = "0.8"  # the file's profile follows omega
    assert abs(e.rod.modulus.omega - 0.8 * kt.Rod.paper().omega0) < 1e-12


@pytest.mark.parametrize(("field", "value", "want"), [
    ("repeat", "CAX", "DNA repeat: repeat must hold only the letters A, C, G, T"),
    ("repeat", "A", "DNA repeat: repeat must be at least 2 bases"),
    ("force_pN", "-3", "force (pN): must be positive"),
    ("profile_file", "/no/such/file.csv", "profile file: cannot read"),
    ("profile_file", "BADFILE", "profile file: line 3"),
    ("profile_file", "NEGFILE", "profile file: values must be positive"),
])
def test_bad_profile_input_is_one_line_and_keeps_the_map(tmp_path, field, value, want):
    bad = tmp_path / "bad.txt"
    bad.write_text("1.0\n2.0\nx\n")
    neg = tmp_path / "neg.txt"
    neg.write_text("1.0\n-2.0\n")
    value = {"BADFILE": str(bad), "NEGFILE": str(neg)}.get(value, value)
    e = page(query={"fixed": ["0"]})
    if field == "force_pN":
        e.inputs["repeat"].value = "CA"
    before = e.rod, e.map_source.data["theta"]
    e.inputs[field].value = value
    assert e.message.text.startswith(want), e.message.text
    assert "\n" not in e.message.text and "Traceback" not in e.message.text
    assert e.rod == before[0] and e.map_source.data["theta"] is before[1]
    both = page(repeat="CA", profile_file=str(neg), query={"fixed": ["0"]})
    assert "give a DNA repeat or a profile file, not both" in both.message.text
    assert both.rod == kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    state, problems = ex.parse_query({"repeat": [b"CQ"]})
    assert state["settings"] == {} and "URL: DNA repeat:" in problems[0]
