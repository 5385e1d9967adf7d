"""How fast the explorer's page answers, measured in a real browser (headless chromium).

Run ``python benchmarks/explorer.py`` (about a minute; needs the ``explore`` extra, selenium,
and Debian's ``chromium`` + ``chromium-driver``). It writes its section of
``benchmarks/RESULTS.md`` (the section "Explorer (issue 12)", replaced in place; the other
sections are left as they are) and, with ``--screenshots DIR``, the guide's screenshots.

The explorer is started as a user starts it, ``kirchtaylor explore --port N`` in a
subprocess on a free port, and everything is read over HTTP from the page's Bokeh models
(the fields, the status, the hidden ``meta`` and ``timings``): nothing here reaches into
the server's process. Measured, on the default page (48 orbits x 300 periods, fixed points
on), compile cache warm (the page has loaded once):

* change -> map shown: from setting omega/omega0 in the page (as typing it and pressing Enter
  does) to the browser holding all 48 x 301 points of the new map;
* click -> seeded orbit shown: from the pointer going down on the map to the browser holding
  the orbit's 301 points;
* the page's own cost: the server's time in the document updates that stream the map
  (building and serialising each change, as the page's ``timings`` report it) against the
  integration time of the same map (as its status reports it), and the end-to-end time minus
  the integration (which also holds the browser's share and the fixed-point job running
  beside the map);
* the same map and orbit by direct `kt.strobe` calls in this process (the page's rod and
  initial points read back from the page), the page idle: the machine's speed at the time.

Targets (issue 12): map < 3 s, seeded orbit < 0.5 s, update cost < 20 % of the computation.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Final

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.actions.action_builder import ActionBuilder

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

if str(ROOT / "tests") not in sys.path:
    sys.path.insert(0, str(ROOT / "tests"))

from _browser import STOP_AND_TIME  # noqa: E402  (the page's Stop, timed; shared with the test)

import kirchtaylor as kt  # noqa: E402
from benchmarks._bench import write_section  # noqa: E402

HERE = Path(__file__).resolve().parent
SECTION = "Explorer (issue 12)"
#: The strobe method the explorer uses for its maps and seeded orbits (the package's bulk
#: method), for the direct calls it is compared with.
METHOD: Final = "grid"

_WATCH = """
const [name, key, want, done] = [arguments[0], arguments[1], arguments[2], arguments[3]];
const src = Bokeh.documents[0].get_model_by_name(name);
const old = src.data[key].length ? src.data[key][src.data[key].length - 1] : null;
window._kt = {t0: null, t1: null};
const tick = () => {
  const col = src.data[key];
  if (window._kt.t0 !== null && col.length === want && col[col.length - 1] !== old) {
    window._kt.t1 = performance.now();
  } else { setTimeout(tick, 2); }
};
tick();
"""


@contextmanager
def explorer(src: Path | None = None) -> Iterator[str]:
    """``kirchtaylor explore --port N`` in a subprocess on a free port, as a user starts it
    (the package found first in ``src`` if given: another checkout, for a before/after);
    yields the URL it prints and stops it with Ctrl-C (SIGINT) at the end."""
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    if src is not None:
        env["PYTHONPATH"] = str(src)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with tempfile.TemporaryDirectory() as tmp:
        out, err = Path(tmp) / "stdout", Path(tmp) / "stderr"
        with out.open("w") as fo, err.open("w") as fe:
            # (SIGINT at its default in the child: a shell's background job ignores it, and
            # Python then never turns it into the KeyboardInterrupt that stops the server)
            proc = subprocess.Popen([sys.executable, "-m", "kirchtaylor", "explore", "--port",
                                     str(port)], stdout=fo, stderr=fe,
                                    env=env, cwd=tmp,  # (not this tree's directory:
                                    # ``-m`` puts the working directory first on the path)
                                    preexec_fn=lambda: signal.signal(signal.SIGINT,
                                                                     signal.SIG_DFL))
        try:
            end = time.monotonic() + 60
            while not (m := re.search(r"http://\S+/", out.read_text())):
                if proc.poll() is not None or time.monotonic() > end:
                    raise RuntimeError("kirchtaylor explore did not start: "
                                       + err.read_text()[-500:])
                time.sleep(0.1)
            yield m.group(0)
        finally:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(30)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


def _read(drv: webdriver.Chrome, js: str, *args: Any) -> Any:
    return drv.execute_script("const doc = Bokeh.documents[0];" + js, *args)


def _text(drv: webdriver.Chrome, name: str) -> str:
    return str(_read(drv, "return doc.get_model_by_name(arguments[0]).text;", name))


def _integration(status: str) -> float:
    """The seconds of integration a map's final status reports."""
    m = re.search(r"\(([0-9.]+) s of integration\)", status)
    if m is None:
        raise RuntimeError(f"no integration time in the status {status!r}")
    return float(m.group(1))


def _page_rod(drv: webdriver.Chrome) -> kt.Rod:
    """The rod of the page's fields (as the page builds it), checked against the period the
    page reports for its map."""
    v = {k: _read(drv, "return doc.get_model_by_name(arguments[0]).value;", k)
         for k in ("omega_ratio", "alpha", "p_psi", "p_phi", "reading")}
    rod = kt.Rod.paper(omega_ratio=float(v["omega_ratio"]), alpha=float(v["alpha"]),
                       params=kt.RodParameters(p_psi=float(v["p_psi"]),
                                               p_phi=float(v["p_phi"])),
                       reading=v["reading"])
    if rod.period != json.loads(_text(drv, "meta"))["period_T"]:
        raise RuntimeError("the rod rebuilt from the page's fields is not the page's")
    return rod


def _starts(drv: webdriver.Chrome, source: str, orbit: int | None = None) -> list[list[float]]:
    """The initial points (period 0) of the orbits in ``source`` (only ``orbit``'s if
    given), in orbit order."""
    rows = _read(drv, """const d = doc.get_model_by_name(arguments[0]).data, out = [];
        for (let i = 0; i < d.k.length; i++) {
          if (d.k[i] === 0 && (arguments[1] === null || d.orbit[i] === arguments[1])) {
            out.push([d.orbit[i], d.theta[i], d.p_theta[i]]);
          }
        }
        return out;""", source, orbit)
    return [[float(t), float(q)] for _, t, q in sorted(rows)]


def _driver() -> webdriver.Chrome:
    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
              "--window-size=1600,940", "--disable-gpu"):
        opts.add_argument(a)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)


def _wait(drv: webdriver.Chrome, timeout: float = 60.0) -> float:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        t = drv.execute_script("return window._kt.t1 === null ? null :"
                               " window._kt.t1 - window._kt.t0")
        if t is not None:
            return float(t) / 1000
        time.sleep(0.01)
    raise RuntimeError("the page did not update in time")


def _n(drv: webdriver.Chrome, name: str) -> int:
    return int(drv.execute_script(
        "return Bokeh.documents[0].get_model_by_name(arguments[0]).data.theta.length", name))


def _pixel(drv: webdriver.Chrome, theta: float, p: float) -> tuple[int, int]:
    x, y = drv.execute_script("""
        const view = Bokeh.index.find_one(Bokeh.documents[0].get_model_by_name("map"));
        const r = view.canvas_view.el.getBoundingClientRect();
        return [r.left + view.frame.x_scale.compute(arguments[0]),
                r.top + view.frame.y_scale.compute(arguments[1])];""", theta, p)
    return round(x), round(y)


def _click(drv: webdriver.Chrome, theta: float, p: float) -> None:
    actions = ActionBuilder(drv)
    actions.pointer_action.move_to_location(*_pixel(drv, theta, p)).click()
    actions.perform()


def measure(reps: int, shots: Path | None, src: Path | None = None
            ) -> dict[str, list[float]]:
    out: dict[str, list[float]] = {"map": [], "integration": [], "update": [], "seed": [],
                                   "direct": [], "direct_seed": [], "load": [], "cpu": [],
                                   "direct_cpu": [], "stop": []}
    with explorer(src) as url:
        drv = _driver()
        try:
            drv.get(url)
            n_map = 48 * 301
            _until(lambda: _n(drv, "map_points") == n_map, 120, "the first map")
            time.sleep(2.0)  # let the first fixed-point search finish
            # this process compiles its own integrator once (the server's cache is its own)
            kt.strobe(_page_rod(drv), _starts(drv, "map_points"), 300, method=METHOD)
            for k in range(reps):
                omega = f"{0.62 + 0.04 * k:.2f}"
                drv.execute_script(_WATCH, "map_points", "theta", n_map, True)
                drv.execute_script("""window._kt.t0 = performance.now();
                    Bokeh.documents[0].get_model_by_name("omega_ratio").value = arguments[0];
                    """, omega)
                out["map"].append(_wait(drv))
                status = _until(lambda: (t := _text(drv, "status")).startswith(
                    "map: 48 orbits, 300/300 periods") and t, 10, "the map's final status")
                out["integration"].append(_integration(status))
                timings = json.loads(_text(drv, "timings"))
                out["update"].append(timings["map_update"])
                # the server process's CPU during the strobe calls (not in older checkouts)
                out["cpu"].append(timings.get("map_cpu", float("nan")))
                time.sleep(1.5)  # the fixed points of this omega
                # the same map by one direct call, the page idle: the machine's speed now
                rod, starts = _page_rod(drv), _starts(drv, "map_points")
                t, cpu = time.perf_counter(), time.process_time()
                kt.strobe(rod, starts, 300, method=METHOD)
                out["direct"].append(time.perf_counter() - t)
                out["direct_cpu"].append(time.process_time() - cpu)
                out["load"].append(os.getloadavg()[0])
            for k in range(reps):
                target = (2.2 + 0.03 * k, 0.02 * k)
                want = 301 * (k + 1)
                drv.execute_script(_WATCH, "seed_points", "theta", want, True)
                drv.execute_script("""window.addEventListener("pointerdown",
                    () => { window._kt.t0 = performance.now(); },
                    {capture: true, once: true});""")
                _click(drv, *target)
                out["seed"].append(_wait(drv))
                newest = int(_read(drv, "return Math.max(...doc.get_model_by_name("
                                        "'seed_points').data.orbit);"))
                rod, start = _page_rod(drv), _starts(drv, "seed_points", newest)
                t = time.perf_counter()
                kt.strobe(rod, start, 300, method=METHOD)
                out["direct_seed"].append(time.perf_counter() - t)
                time.sleep(0.5)
            if shots is not None:
                _screenshots(drv, shots)
            for _ in range(reps):  # the stop button on issue 25's pathological rod
                drv.get(url + "?omega_ratio=1e-9&alpha=0.999999&fixed=0")
                _until(lambda: "computing map" in drv.execute_script(_TEXT, "status"), 120,
                       "the computing state")
                time.sleep(1.0)
                out["stop"].append(float(drv.execute_async_script(STOP_AND_TIME)))
        finally:
            drv.quit()
    return out


def _screenshots(drv: webdriver.Chrome, shots: Path) -> None:
    shots.mkdir(parents=True, exist_ok=True)
    drv.execute_script('Bokeh.documents[0].get_model_by_name("omega_ratio").value = "0.6";')
    time.sleep(3)
    drv.execute_script("""Bokeh.index.find_one(Bokeh.documents[0].get_model_by_name("clear"))
        .button_el.click();""")
    time.sleep(0.5)
    for xy in ((2.45, 0.0), (1.2, 0.0), (0.6, 0.13)):
        _click(drv, *xy)
        time.sleep(0.8)
    time.sleep(2)
    drv.save_screenshot(str(shots / "explorer.png"))
    drv.execute_script('Bokeh.documents[0].get_model_by_name("colour").active = 1;')
    _until(lambda: "FLI and MEGNO of" in drv.execute_script(_TEXT, "note"), 60,
           "the indicators")
    time.sleep(1)
    drv.save_screenshot(str(shots / "explorer_fli.png"))


def _ratio(r: dict[str, list[float]], a: str, b: str) -> float:
    """The median over the repetitions of ``a / b`` (each pair measured one after the
    other, so a change of the machine's load cancels)."""
    return statistics.median(x / y for x, y in zip(r[a], r[b], strict=True))


def _or_na(text: str) -> str:
    return "n/a (not reported)" if "nan" in text else text


def _section(r: dict[str, list[float]], base: dict[str, list[float]] | None = None,
             base_label: str = "") -> str:
    med = {k: statistics.median(v) for k, v in r.items()}
    top = {k: max(v) for k, v in r.items()}
    reps = len(r["map"])
    share = med["update"] / med["integration"]
    e2e = (med["map"] - med["integration"]) / med["integration"]
    lines = [
        "`python benchmarks/explorer.py`: the default page (48 orbits x 300 periods, fixed"
        " points on) in headless Debian chromium on this machine (2 cores shared with other"
        f" work), compile cache warm; median and worst of {reps} changes / clicks.", "",
        "| measure | median | worst | target |", "| --- | --- | --- | --- |",
        f"| change of omega -> new map in the browser | {med['map']:.2f} s |"
        f" {top['map']:.2f} s | < 3 s |",
        f"| click -> seeded orbit (300 periods) in the browser | {med['seed']:.3f} s |"
        f" {top['seed']:.3f} s | < 0.5 s |",
        f"| integration of the map (strobe calls in the page), wall | {med['integration']:.2f}"
        f" s | {top['integration']:.2f} s | |",
        f"| the same map by one direct kt.strobe call, page idle, wall | {med['direct']:.2f} s |"
        f" {top['direct']:.2f} s | |",
        f"| integration of the map in the page, CPU of the server process | {med['cpu']:.2f} s"
        f" | {top['cpu']:.2f} s | |",
        f"| the same direct call, CPU | {med['direct_cpu']:.2f} s | {top['direct_cpu']:.2f} s"
        " | |",
        f"| page updates on the server (build + serialise) | {med['update'] * 1e3:.1f} ms |"
        f" {top['update'] * 1e3:.1f} ms | |",
        f"| the same orbit by one direct kt.strobe call | {med['direct_seed']:.3f} s |"
        f" {top['direct_seed']:.3f} s | |",
        f"| stop -> the page says 'stopped', rod omega/omega0 = 1e-9, alpha = 0.999999 |"
        f" {med['stop']:.3f} s | {top['stop']:.3f} s | < 1 s (issue 25) |",
        f"| page updates / integration | {share:.1%} | | < 20 % |",
        f"| integration in the page / direct call, wall | {_ratio(r, 'integration', 'direct'):.2f}"
        " | | |",
        f"| integration in the page / direct call, CPU | {_ratio(r, 'cpu', 'direct_cpu'):.2f}"
        " | | |",
        f"| (change -> map) / direct call | {med['map'] / med['direct']:.2f} | | |",
        f"| (end-to-end - integration) / integration | {e2e:.1%} | | |", "",
        "The ratios to the direct call are medians of the ratios of each change to the direct"
        " call made right after it. The row before last is an upper bound on the page's cost:"
        " it also holds the message from"
        " the browser, the rod's construction and the browser's decoding; the fixed-point"
        " search queues behind the map (one lane), the seeded orbits use the other lane."
        f" Load average (1 min) during the runs: {min(r['load']):.1f} to {max(r['load']):.1f}"
        " on 2 cores: the times scale with it (compare the direct call with its 0.5 s on an"
        " idle machine).", ""]
    if base is not None:
        lines += [
            f"Before and after in the same run: the page served from {base_label} first, then"
            " from this tree, the direct calls from this tree's process both times (load"
            f" {min(base['load']):.1f} to {max(base['load']):.1f} during the first).", "",
            "| median | before | after |", "| --- | --- | --- |",
            *(f"| {name} | {f(base)} | {f(r)} |" for name, f in (
                ("change of omega -> new map in the browser",
                 lambda x: f"{statistics.median(x['map']):.2f} s"),
                ("integration of the map in the page, wall",
                 lambda x: f"{statistics.median(x['integration']):.2f} s"),
                ("the same map by one direct call, wall",
                 lambda x: f"{statistics.median(x['direct']):.2f} s"),
                ("integration in the page / direct call, wall",
                 lambda x: f"{_ratio(x, 'integration', 'direct'):.2f}"),
                ("integration in the page, CPU",
                 lambda x: _or_na(f"{statistics.median(x['cpu']):.2f} s")),
                ("integration in the page / direct call, CPU",
                 lambda x: _or_na(f"{_ratio(x, 'cpu', 'direct_cpu'):.2f}")),
                ("click -> seeded orbit in the browser",
                 lambda x: f"{statistics.median(x['seed']):.3f} s"),
                ("stop -> 'stopped' on the pathological rod",
                 lambda x: f"{statistics.median(x['stop']):.3f} s"))), ""]
    lines += [
        "Since issue 22 the explorer runs as a user starts it, `kirchtaylor explore --port N`"
        " in a process of its own, and every number is read over HTTP from the page: the"
        " integration from its status, the page updates and the integration's CPU from its"
        " hidden `timings` (server timers), the rod and initial points of the direct calls"
        " from its fields and map. The direct calls run in the benchmark's process, after one"
        " untimed call that compiles its integrator.", ""]
    return "\n".join(lines)


SECTION_25 = "Explorer: stop, long orbits (issue 25)"
_TEXT = """const v = Bokeh.index.find_one(Bokeh.documents[0].get_model_by_name(arguments[0]));
    return v.markup_el.textContent;"""
_FRAMES = """window._kt = {frames: [], run: true};
    const fig = Bokeh.documents[0].get_model_by_name("map");
    let last = performance.now(), j = 0;
    const frame = (t) => {
      window._kt.frames.push(t - last); last = t;
      const d = 0.002 * Math.sin(j++ / 10);
      fig.x_range.setv({start: 0.15 + d, end: Math.PI - 0.15 + d});
      if (window._kt.run) requestAnimationFrame(frame);
    };
    requestAnimationFrame(frame);"""


def _until(fn: Any, timeout: float, what: str) -> Any:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            v = fn()
        except Exception:  # still loading
            v = None
        if v:
            return v
        time.sleep(0.05)
    raise RuntimeError(f"timed out waiting for {what}")


def measure_25(reps: int, periods: int, shots: Path | None) -> dict[str, Any]:
    """Stop latency on the pathological rod, and a ``periods``-period orbit streamed into
    the page while it pans every frame: frame times and round trips."""
    import numpy as np

    out: dict[str, Any] = {"stop": [], "load": [os.getloadavg()[0]]}
    with explorer() as url:
        drv = _driver()
        drv.set_script_timeout(600)
        try:
            for _ in range(reps):
                drv.get(url + "?omega_ratio=1e-9&alpha=0.999999&fixed=0")
                _until(lambda: "computing map" in drv.execute_script(_TEXT, "status"), 120,
                       "the computing state")
                time.sleep(1.0)
                out["stop"].append(float(drv.execute_async_script(STOP_AND_TIME)))
            drv.get(url + "?orbits=1&fixed=0")
            _until(lambda: drv.execute_script(_TEXT, "status").startswith("map:"), 120,
                   "the page")
            t0 = time.monotonic()
            drv.execute_script(_FRAMES)  # drawing; then the long orbit is asked for
            drv.execute_script("""const doc = Bokeh.documents[0];
                doc.get_model_by_name("periods").value = arguments[0];""", str(periods))
            # (a short orbit may be done before the first look: its final status then)
            _until(lambda: re.search(f"computing|{periods}/{periods} periods",
                                     drv.execute_script(_TEXT, "status")), 120,
                   "the long orbit")
            trips = []
            while time.monotonic() - t0 < 3600:
                t = time.perf_counter()
                text = drv.execute_script(_TEXT, "status")
                trips.append(time.perf_counter() - t)
                if text.startswith("map:"):
                    break
                time.sleep(0.5)
            time.sleep(1.0)
            frames = np.array(drv.execute_script(
                "window._kt.run = false; return window._kt.frames;")[1:]) / 1000
            out.update(long_wall=time.monotonic() - t0, long_status=text, trips=trips,
                       frames=frames, shown=_n(drv, "map_points"),
                       integration=_integration(text))
            out["load"].append(os.getloadavg()[0])
            if shots is not None:
                _shots_25(drv, url, shots)
        finally:
            drv.quit()
    return out


def _shots_25(drv: webdriver.Chrome, url: str, shots: Path) -> None:
    shots.mkdir(parents=True, exist_ok=True)
    drv.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                        {"width": 1280, "height": 720, "deviceScaleFactor": 1,
                         "mobile": False})
    for name, colour, branch in (("explorer.png", "megno", "omega_ratio"),
                                 ("explorer_fli.png", "fli", "off")):
        drv.get(url + f"?seeds=2.45,0.0;1.2,0.0&colour={colour}&branch={branch}")
        _until(lambda: _n(drv, "map_points") == 48 * 301, 600, "the map")
        _until(lambda: "FLI and MEGNO of" in drv.execute_script(_TEXT, "note"), 600,
               "the indicators")
        _until(lambda: not drv.execute_script(_TEXT, "status").startswith("\u23f3"), 600,
               "the page idle")
        time.sleep(2)
        drv.save_screenshot(str(shots / name))
    drv.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})


def _section_25(r: dict[str, Any], periods: int) -> str:
    import numpy as np

    f = r["frames"]
    return "\n".join([
        f"Produced by `python benchmarks/explorer.py --issue25`: headless Debian chromium, load"
        f" average (1 min) {r['load'][0]:.1f} at start, {r['load'][1]:.1f} at end, on 2 cores.",
        "",
        "| measure | value |", "| --- | --- |",
        "| stop -> the page says 'stopped' (worker free), pathological rod omega/omega0 = 1e-9,"
        f" alpha = 0.999999, {len(r['stop'])} runs | median {statistics.median(r['stop']):.3f}"
        f" s, worst {max(r['stop']):.3f} s |",
        f"| one orbit of {periods} periods: integration in the page | {r['integration']:.1f} s"
        f" (wall {r['long_wall']:.1f} s) |",
        f"| points sent to the page (one per screen cell) | {r['shown']} of {periods + 1} |",
        f"| frame interval while it streams and the view pans every frame ({len(f)} frames) |"
        f" median {np.median(f) * 1e3:.0f} ms, 95th percentile"
        f" {np.percentile(f, 95) * 1e3:.0f} ms, worst {f.max() * 1e3:.0f} ms |",
        f"| round trip to the page (webdriver script) meanwhile | median"
        f" {statistics.median(r['trips']) * 1e3:.0f} ms, worst {max(r['trips']) * 1e3:.0f} ms |",
        "",
        f"Final status: {r['long_status']}", ""])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--issue25", action="store_true",
                    help="measure stop latency and a long orbit instead (issue 25)")
    ap.add_argument("--long-periods", type=int, default=100_000)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--screenshots", type=Path, default=None, help="write the guide's PNGs here")
    ap.add_argument("--out", type=Path, default=HERE / "RESULTS.md")
    ap.add_argument("--baseline", type=Path, default=None,
                    help="first measure the page served from the package in this checkout"
                         " (a before/after in one run)")
    ap.add_argument("--baseline-label", default="", help="its name in the table")
    args = ap.parse_args()
    if args.issue25:
        r25 = measure_25(args.reps, args.long_periods, args.screenshots)
        text = _section_25(r25, args.long_periods)
        print(text)
        write_section(SECTION_25, text, args.out)
        return 0 if max(r25["stop"]) < 1.0 else 1
    base = None
    if args.baseline is not None:
        base = measure(args.reps, None, args.baseline)
    r = measure(args.reps, args.screenshots)
    text = _section(r, base, args.baseline_label or str(args.baseline))
    print(text)
    write_section(SECTION, text, args.out)
    ok = (max(r["map"]) < 3 and max(r["seed"]) < 0.5
          and statistics.median(r["update"]) < 0.2 * statistics.median(r["integration"]))
    print("targets met" if ok else "TARGETS MISSED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
