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


def page(executor: Executor | None = None, **settings: str) -> ex.Explorer:
    return ex.Explorer(Document(), executor=executor or Inline(), post=lambda fn: fn(),
                       settings={**SMALL, **settings})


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
    want = [o.theta for o in kt.find_fixed_points(rod) if o.converged]
    np.testing.assert_allclose(e.fixed_source.data["theta"], want)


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
    found = [o for o in kt.find_fixed_points(rod) if o.converged]
    d = e.fixed_source.data
    np.testing.assert_allclose(d["theta"], [o.theta for o in found])
    assert d["stability"] == [o.stability for o in found]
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
