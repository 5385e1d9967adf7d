"""The interactive explorer: a Bokeh server page over the public verbs.

``kirchtaylor explore`` serves it (see `serve`). A page is an `Explorer`: the rod's settings
as inputs, the strobe map streaming in chunk by chunk, orbits seeded by a click, the
symmetric fixed points, FLI / MEGNO colouring, the selected orbit's rod in 3D and its
theta(s), rectangle zoom with back / reset, and CSV / PNG downloads.

Bokeh is imported here only, and this module only when the explorer is used, so
``import kirchtaylor`` does not need the ``explore`` extra.

Threading: every computation runs on the page's executor, never on the server's event loop.
Each kind of job ("map", "seeds", "fixed", "indicators", "rod") has a generation counter; a
new request bumps it, so an older job of that kind stops at its next chunk and its pending
updates are dropped. Updates reach the document through ``post`` (``add_next_tick_callback``
under a server), the only place a worker touches the page.
"""

from __future__ import annotations

import math
import socket
import threading
import time
from collections.abc import Callable
from concurrent.futures import Executor, ThreadPoolExecutor
from functools import partial
from typing import Any

import numpy as np

from ..chaos.indicators import indicators
from ..maps.orbit import orbit
from ..maps.strobe import BULK_METHOD, DEFAULT_RESTART, strobe
from ..model.params import RodParameters
from ..model.rod import READINGS, Rod
from ..periodic.fixed_points import find_fixed_points

__all__ = ["DEFAULTS", "Explorer", "make_server", "parse_settings", "serve"]

#: Field values of a new page (as typed in the inputs).
DEFAULTS: dict[str, str] = {
    "omega_ratio": "0.6", "alpha": "0.1", "p_psi": "0.086", "p_phi": "0.043",
    "reading": "frequency", "periods": "300", "orbits": "48",
}
_LABELS = {"omega_ratio": "omega/omega0", "alpha": "alpha", "p_psi": "P_psi",
           "p_phi": "P_phi", "periods": "periods per orbit", "orbits": "orbits in the map"}
#: (theta_min, theta_max, p_min, p_max) of the full map.
FULL_VIEW = (0.15, math.pi - 0.15, -0.3, 0.3)
#: Periods integrated between two updates of the page.
# NOTE: the strobe verb's own restart interval (100 periods): it restarts the integrators at
# s = 0 there anyway, so a map streamed in chunks of this size is bit-identical to one
# `strobe` call over all periods.
CHUNK = DEFAULT_RESTART
# NOTE: each update re-renders the map in the browser (about 0.1-0.3 s for 15k points in
# headless chromium on a loaded machine): updates of a fast job are merged, which took a
# seeded orbit of 300 periods from 0.95 s to the figure below (benchmarks/explorer.py).
SEND_EVERY = 0.25  # seconds between two updates of one job
ROD_PERIODS = 10  # the 3D rod and theta(s) of the selected orbit span this many periods
ROD_SAMPLES = 1200
MAX_PERIODS = 100_000
MAX_ORBITS = 2000
_KINDS = ("map", "seeds", "fixed", "indicators", "rod")
# the browser saves a blob as a download (no round trip to the server)
_SAVE_JS = """
function save(blob, name) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a); a.click(); a.remove();
}
"""
_SEED_COLOURS = ("#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
                 "#e377c2", "#17becf", "#bcbd22", "#000000")
_STABILITY_COLOUR = {"elliptic": "#2ca02c", "hyperbolic": "#d62728", "flip": "#9467bd",
                     "parabolic": "#ff7f0e"}
_STABILITY_MARKER = {"elliptic": "circle", "hyperbolic": "x", "flip": "triangle",
                     "parabolic": "square"}


def parse_settings(values: dict[str, str]) -> tuple[Rod, int, int]:
    """The rod, periods per orbit and map orbits that the page's fields describe.

    Parameters
    ----------
    values : dict of str to str
        The fields as typed: keys of `DEFAULTS`.

    Returns
    -------
    rod : Rod
        ``Rod.paper(omega_ratio, alpha, params=RodParameters(p_psi, p_phi), reading=...)``.
    periods, orbits : int

    Raises
    ------
    ValueError
        Naming the field, for text that is not a number, a count out of range, or a value
        the rod rejects (alpha outside [0, 1), omega/omega0 <= 0, ...).
    """
    num: dict[str, float] = {}
    for key in ("omega_ratio", "alpha", "p_psi", "p_phi", "periods", "orbits"):
        text = str(values.get(key, DEFAULTS[key])).strip()
        try:
            num[key] = float(text)
        except ValueError:
            raise ValueError(f"{_LABELS[key]}: {text!r} is not a number") from None
        if not math.isfinite(num[key]):
            raise ValueError(f"{_LABELS[key]}: must be finite, but it is {text!r}")
    counts = {}
    for key, top in (("periods", MAX_PERIODS), ("orbits", MAX_ORBITS)):
        v = num[key]
        if v != int(v) or not 1 <= v <= top:
            raise ValueError(f"{_LABELS[key]}: must be a whole number from 1 to {top}, but it"
                             f" is {values.get(key)!r}")
        counts[key] = int(v)
    reading = values.get("reading", DEFAULTS["reading"])
    if reading not in READINGS:
        raise ValueError(f"reading: must be one of {READINGS}, but it is {reading!r}")
    try:
        params = RodParameters(p_psi=num["p_psi"], p_phi=num["p_phi"])
        rod = Rod.paper(omega_ratio=num["omega_ratio"], alpha=num["alpha"], params=params,
                        reading=reading)  # type: ignore[arg-type]
    except ValueError as exc:
        raise ValueError(f"rod: {exc}") from None
    return rod, counts["periods"], counts["orbits"]


def seed_grid(view: tuple[float, float, float, float], n: int) -> np.ndarray:
    """``n`` initial points on a grid over ``view``, shape (n, 2), about as many columns
    per unit of theta as rows per unit of the view's P_theta span scaled to its aspect."""
    t0, t1, p0, p1 = view
    cols = max(1, round(math.sqrt(2 * n)))  # the map is about twice as wide as it is tall
    rows = -(-n // cols)
    th = t0 + (t1 - t0) * (np.arange(cols) + 0.5) / cols
    pp = p0 + (p1 - p0) * (np.arange(rows) + 0.5) / rows
    tt, qq = np.meshgrid(th, pp)
    return np.c_[tt.ravel(), qq.ravel()][:n]


def project(xyz: np.ndarray, azimuth: float, elevation: float) -> tuple[np.ndarray, ...]:
    """Orthographic view of points ``xyz`` (n, 3) from azimuth / elevation in degrees:
    screen coordinates ``(u, v)`` and the depth along the line of sight, each shape (n,)."""
    a, e = math.radians(azimuth), math.radians(elevation)
    x, y, z = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    u = -math.sin(a) * x + math.cos(a) * y
    v = -math.sin(e) * (math.cos(a) * x + math.sin(a) * y) + math.cos(e) * z
    depth = math.cos(e) * (math.cos(a) * x + math.sin(a) * y) + math.sin(e) * z
    return u, v, depth


class Explorer:
    """One page of the explorer: its Bokeh models, its state and its callbacks.

    Parameters
    ----------
    doc : bokeh.document.Document
        The page; the layout is added to it.
    executor : concurrent.futures.Executor, optional
        Where computations run; default two threads of this page, one for the map, fixed
        points and indicators, one for seeded orbits and the rod (shut down with the
        session).
    post : callable, optional
        ``post(fn)`` runs ``fn()`` where the document may be changed; default
        ``doc.add_next_tick_callback`` (the server's event loop). Tests pass a direct call.
    settings : dict of str to str, optional
        Initial field values overriding `DEFAULTS`.

    Notes
    -----
    The handlers (`apply_settings`, `seed`, `zoom`, `back`, `reset`, `remove_selected`,
    `clear_seeds`, `show_fixed`, `colour_by`, `select`) are what the widgets call; they
    return at once and leave the work to the executor.
    """

    def __init__(self, doc: Any, *, executor: Executor | None = None,
                 post: Callable[[Callable[[], None]], Any] | None = None,
                 settings: dict[str, str] | None = None) -> None:
        self.doc = doc
        self._own_pool = executor is None
        # NOTE: two lanes of one thread each (heyoka threads each strobe call itself): the map
        # and what follows it (fixed points, indicators) queue behind one another instead of
        # sharing the cores (side by side, the fixed-point search slowed the map 2-3x), and
        # a click never waits behind the map.
        self.executor = ThreadPoolExecutor(1) if executor is None else executor
        self._quick = ThreadPoolExecutor(1) if executor is None else executor
        self._post = doc.add_next_tick_callback if post is None else post
        self._lock = threading.Lock()
        self._gen = dict.fromkeys(_KINDS, 0)
        self.timings: dict[str, float] = {}  # seconds of computation of the last jobs
        self.initial = {**DEFAULTS, **(settings or {})}
        self.rod, self.periods, self.n_orbits = parse_settings(self.initial)
        self.views: list[tuple[float, float, float, float]] = [FULL_VIEW]
        self.seeds: dict[int, tuple[float, float]] = {}
        self._next_id = 0
        self.selected: int | None = None
        self.colour = "orbit"  # or "fli", "megno"
        self._indicator_values: dict[str, np.ndarray] | None = None
        self._build()
        self.recompute()

    # ---------------------------------------------------------------- layout
    def _build(self) -> None:
        from bokeh import models
        from bokeh.layouts import column, row
        from bokeh.palettes import Viridis256
        from bokeh.plotting import figure

        bm: Any = models  # Bokeh's stubs do not list the widgets it exports

        # greys for the map's own orbits, so that the seeded ones stand out in colour
        greys = tuple(f"#{v:02x}{v:02x}{v:02x}" for v in np.linspace(60, 175, 32).astype(int))
        self._palettes = {"orbit": greys, "fli": Viridis256, "megno": Viridis256}
        self.inputs = {key: bm.TextInput(title=_LABELS[key], value=self.initial[key],
                                         name=key, width=140)
                       for key in ("omega_ratio", "alpha", "p_psi", "p_phi", "periods",
                                   "orbits")}
        self.inputs["reading"] = bm.Select(title="omega0 reading", options=list(READINGS),
                                           value=self.initial["reading"], name="reading",
                                           width=140)
        for w in self.inputs.values():
            w.on_change("value", lambda attr, old, new: self.apply_settings())
        self.message = bm.Div(text="", name="message", width=300,
                              styles={"color": "#b00020", "font-weight": "bold"})
        self.status = bm.Div(text="", name="status", width=300)
        self.note = bm.Div(text="", name="note", width=300)  # the indicators' progress

        self.map_source = bm.ColumnDataSource(
            {"theta": [], "p_theta": [], "orbit": [], "c": []}, name="map_points")
        self.seed_source = bm.ColumnDataSource(
            {"theta": [], "p_theta": [], "orbit": [], "colour": []}, name="seed_points")
        self.fixed_source = bm.ColumnDataSource(
            {"theta": [], "p_theta": [], "stability": [], "colour": [], "marker": []},
            name="fixed_points")
        self.rod_source = bm.ColumnDataSource({"u": [], "v": [], "s": []}, name="rod_points")
        self.theta_source = bm.ColumnDataSource({"s": [], "theta": []}, name="theta_points")

        t0, t1, p0, p1 = FULL_VIEW
        p: Any = figure(name="map", width=760, height=480, x_range=bm.Range1d(t0, t1),
                        y_range=bm.Range1d(p0, p1), tools="tap,pan,wheel_zoom,save",
                        x_axis_label="theta", y_axis_label="P_theta",
                        title="strobe map: click seeds an orbit, box select zooms in",
                        output_backend="canvas")
        p.add_tools(bm.BoxSelectTool(dimensions="both"))
        p.toolbar.active_drag = None
        p.toolbar.logo = None
        self.mapper = bm.LinearColorMapper(palette=self._palettes["orbit"], low=0, high=1,
                                           nan_color="#c8c8c8")
        self.map_renderer = p.scatter(
            "theta", "p_theta", source=self.map_source, size=1.6, line_color=None,
            fill_color={"field": "c", "transform": self.mapper}, fill_alpha=0.8)
        seeds = p.scatter("theta", "p_theta", source=self.seed_source, size=3.5,
                          color="colour", name="seeds")
        self.fixed_renderer = p.scatter(
            "theta", "p_theta", source=self.fixed_source, size=11, marker="marker",
            line_color="colour", fill_color=None, line_width=2.5, legend_field="stability",
            name="fixed")
        for rend in (self.map_renderer, seeds, self.fixed_renderer):
            # taps and boxes are commands here, not selections: nothing fades
            rend.selection_glyph = rend.nonselection_glyph = None
        p.legend.location = "top_left"
        p.legend.background_fill_alpha = 0.6
        self.colorbar = bm.ColorBar(color_mapper=self.mapper, width=10, visible=False,
                                    title="FLI")
        p.add_layout(self.colorbar, "right")
        p.on_event("tap", lambda ev: self.seed(ev.x, ev.y))
        p.on_event("selectiongeometry", self._on_box)
        self.map_figure = p

        self.fixed_toggle = bm.Checkbox(label="symmetric fixed points", active=True,
                                        name="fixed")
        self.fixed_toggle.on_change("active", lambda a, o, n: self.show_fixed(n))
        self.colour_choice = bm.RadioButtonGroup(labels=["orbit", "FLI", "MEGNO"], active=0,
                                                 name="colour")
        self.colour_choice.on_change(
            "active", lambda a, o, n: self.colour_by(("orbit", "fli", "megno")[n]))
        self.back_button = bm.Button(label="back", name="back", width=70)
        self.back_button.on_click(self.back)
        self.reset_button = bm.Button(label="reset", name="reset", width=70)
        self.reset_button.on_click(self.reset)
        self.orbit_list = bm.Select(title="seeded orbits", options=[], name="orbits_list",
                                    width=300)
        self.orbit_list.on_change(
            "value", lambda a, o, n: self.select(int(n) if n else None))
        remove = bm.Button(label="remove", name="remove", width=90)
        remove.on_click(self.remove_selected)
        clear = bm.Button(label="clear", name="clear", width=90)
        clear.on_click(self.clear_seeds)

        csv = bm.Button(label="download CSV", name="csv", width=140)
        csv.js_on_click(bm.CustomJS(args={"m": self.map_source, "s": self.seed_source},
                                    code=_SAVE_JS + """
            const rows = ["kind,orbit,theta,p_theta"];
            for (const [kind, src] of [["map", m], ["seeded", s]]) {
              const d = src.data;
              for (let i = 0; i < d.theta.length; i++)
                rows.push(`${kind},${d.orbit[i]},${d.theta[i]},${d.p_theta[i]}`);
            }
            save(new Blob([rows.join("\\n") + "\\n"], {type: "text/csv"}),
                 "kirchtaylor_points.csv");
        """))
        png = bm.Button(label="download PNG", name="png", width=140)
        png.js_on_click(bm.CustomJS(args={"fig": p}, code=_SAVE_JS + """
            Bokeh.index.find_one(fig).export("png").to_blob()
              .then((blob) => save(blob, "kirchtaylor_map.png"));
        """))

        r = figure(name="rod", width=380, height=380, match_aspect=True,
                   title="selected orbit's rod (orthographic view)", tools="pan,wheel_zoom,save",
                   output_backend="canvas")
        r.toolbar.logo = None
        self.rod_mapper = bm.LinearColorMapper(palette=Viridis256, low=0, high=1)
        r.line("u", "v", source=self.rod_source, color="#999999", line_width=1)
        r.scatter("u", "v", source=self.rod_source, size=3, line_color=None,
                  fill_color={"field": "s", "transform": self.rod_mapper})
        r.xaxis.visible = r.yaxis.visible = False
        self.rod_figure = r
        self.azimuth = bm.Slider(title="azimuth (deg)", start=-180, end=180, value=30,
                                 step=1, name="azimuth", width=380)
        self.elevation = bm.Slider(title="elevation (deg)", start=-90, end=90, value=20,
                                   step=1, name="elevation", width=380)
        for s in (self.azimuth, self.elevation):
            s.on_change("value", lambda a, o, n: self._draw_rod())
        th = figure(name="theta_s", width=380, height=220, x_axis_label="s",
                    y_axis_label="theta", title="theta(s) of the selected orbit",
                    tools="pan,wheel_zoom,save")
        th.toolbar.logo = None
        th.line("s", "theta", source=self.theta_source, color="#1f77b4")
        self._rod_xyz: np.ndarray | None = None

        i = self.inputs
        settings = column(
            bm.Div(text="<b>rod</b>"), row(i["omega_ratio"], i["alpha"]),
            row(i["p_psi"], i["p_phi"]), row(i["reading"], i["periods"]), i["orbits"],
            self.message, self.status, self.note, bm.Div(text="<b>map</b>"), self.fixed_toggle,
            bm.Div(text="colour by"), self.colour_choice,
            row(self.back_button, self.reset_button), self.orbit_list, row(remove, clear),
            row(csv, png))
        self.layout = row(settings, p, column(r, self.azimuth, self.elevation, th),
                          name="explorer")
        self.doc.add_root(self.layout)
        self.doc.title = "kirchtaylor explorer"
        if self._own_pool:
            self.doc.on_session_destroyed(lambda ctx: self.close())

    def close(self) -> None:
        """Cancel every job and release the page's threads."""
        with self._lock:
            for k in _KINDS:
                self._gen[k] += 1
        if self._own_pool:
            self.executor.shutdown(wait=False, cancel_futures=True)
            self._quick.shutdown(wait=False, cancel_futures=True)

    # ------------------------------------------------------------- plumbing
    def _submit(self, kind: str, fn: Callable[..., None], *args: Any,
                cancel: bool = True) -> None:
        """Run ``fn(kind, gen, *args)`` on the executor; ``cancel``: as the newest job of
        ``kind``, which makes the older ones stop (else beside them)."""
        with self._lock:
            self._gen[kind] += cancel
            gen = self._gen[kind]
        lane = self._quick if kind in ("seeds", "rod") else self.executor
        lane.submit(self._guard, kind, gen, fn, *args)

    def _current(self, kind: str, gen: int) -> bool:
        return self._gen[kind] == gen

    def _guard(self, kind: str, gen: int, fn: Callable[..., None], *args: Any) -> None:
        """Run a job; a numerical or unexpected failure becomes a message in the page."""
        if not self._current(kind, gen):  # overtaken while queued
            return
        try:
            fn(kind, gen, *args)
        except Exception as exc:  # the page must survive any failure of one job
            msg = f"{kind}: {type(exc).__name__}: {exc}"
            self._update(kind, gen, lambda: self._say(msg))

    def _update(self, kind: str, gen: int, fn: Callable[[], None]) -> None:
        """Hand ``fn`` to the document's thread unless a newer job of ``kind`` started."""
        if self._current(kind, gen):
            self._post(lambda: fn() if self._current(kind, gen) else None)

    def _say(self, error: str) -> None:
        self.message.text = error

    # ------------------------------------------------------------- handlers
    def apply_settings(self) -> None:
        """Read the fields; on bad input show the message and keep everything computed."""
        values = {k: w.value for k, w in self.inputs.items()}
        try:
            rod, periods, n = parse_settings(values)
        except ValueError as exc:
            self._say(str(exc))
            return
        self._say("")
        if (rod, periods, n) == (self.rod, self.periods, self.n_orbits):
            return
        self.rod, self.periods, self.n_orbits = rod, periods, n
        self.recompute()

    def recompute(self) -> None:
        """Everything that depends on the rod: map, seeded orbits, fixed points."""
        self._start_map()
        self._submit("seeds", self._seeds_job, self.rod, self.periods, dict(self.seeds))
        if self.selected is not None:
            self._submit("rod", self._rod_job, self.rod, self.seeds[self.selected])
        if self.fixed_toggle.active:
            self._submit("fixed", self._fixed_job, self.rod)

    def seed(self, theta: float, p_theta: float) -> None:
        """Seed an orbit at ``(theta, P_theta)``: it gets its own colour and is selected."""
        if not (math.isfinite(theta) and math.isfinite(p_theta)):
            return
        if not 0 < theta < math.pi:  # a panned view can show the poles and beyond
            self._say(f"seed: theta must be in (0, pi), but it is {theta:.6g}")
            return
        sid = self._next_id
        self._next_id += 1
        self.seeds[sid] = (float(theta), float(p_theta))
        self.selected = sid
        xy = self.seeds[sid]
        with self._lock:  # this rod replaces the one shown or being computed
            self._gen["rod"] += 1
            rod_gen = self._gen["rod"]

        # NOTE: the rod after the strobe points, in the same job: computed and drawn beside
        # them it delayed the points in the browser from 0.2 s to 0.5-0.6 s (300 periods).
        def points_then_rod(kind: str, gen: int, rod: Rod, periods: int) -> None:
            self._seeds_job(kind, gen, rod, periods, {sid: xy})
            # the list after the points too: its re-layout in the browser delayed them
            self._update(kind, gen, partial(self._refresh_list, sid))
            if self._current("rod", rod_gen):
                self._rod_job("rod", rod_gen, rod, xy)
        # one more seed does not cancel those in flight (a new rod does)
        self._submit("seeds", points_then_rod, self.rod, self.periods, cancel=False)

    def remove_selected(self) -> None:
        """Remove the selected seeded orbit."""
        sid = self.selected
        if sid is None or sid not in self.seeds:
            return
        del self.seeds[sid]
        d = self.seed_source.data
        keep = np.asarray(d["orbit"]) != sid
        self.seed_source.data = {k: np.asarray(v)[keep] for k, v in d.items()}
        self.selected = None
        self._refresh_list()
        if self.seeds:
            self.select(max(self.seeds))
        else:
            self._clear_rod()

    def clear_seeds(self) -> None:
        """Remove every seeded orbit."""
        with self._lock:
            self._gen["seeds"] += 1
            self._gen["rod"] += 1
        self.seeds.clear()
        self.selected = None
        self.seed_source.data = {"theta": [], "p_theta": [], "orbit": [], "colour": []}
        self._refresh_list()
        self._clear_rod()

    def select(self, sid: int | None) -> None:
        """Show seeded orbit ``sid``'s rod in 3D and its theta(s)."""
        if sid is None or sid not in self.seeds or sid == self.selected:
            return
        self.selected = sid
        self.orbit_list.value = str(sid)
        self._submit("rod", self._rod_job, self.rod, self.seeds[sid])

    def zoom(self, theta0: float, theta1: float, p0: float, p1: float) -> None:
        """Recompute the map in the box ``[theta0, theta1] x [p0, p1]`` (same number of
        orbits in a smaller region: higher density); `back` returns."""
        t0, t1 = sorted((float(theta0), float(theta1)))
        q0, q1 = sorted((float(p0), float(p1)))
        if not (t1 - t0 > 1e-9 and q1 - q0 > 1e-9):
            return
        self.views.append((t0, t1, q0, q1))
        self._start_map()

    def back(self) -> None:
        """The view before the last zoom."""
        if len(self.views) > 1:
            self.views.pop()
            self._start_map()

    def reset(self) -> None:
        """The full map."""
        self.views = [FULL_VIEW]
        self._start_map()

    def show_fixed(self, on: bool) -> None:
        """Overlay the symmetric period-1 points with their stability, or hide them."""
        self.fixed_renderer.visible = bool(on)
        if on:
            self._submit("fixed", self._fixed_job, self.rod)
        else:
            with self._lock:
                self._gen["fixed"] += 1

    def colour_by(self, mode: str) -> None:
        """Colour the map by ``"orbit"``, ``"fli"`` or ``"megno"`` (computed on demand)."""
        if mode not in ("orbit", "fli", "megno"):
            raise ValueError(f"mode must be 'orbit', 'fli' or 'megno', but it is {mode!r}")
        self.colour = mode
        if mode != "orbit" and self._indicator_values is None:
            self._start_indicators()
        self._recolour()

    def _start_indicators(self) -> None:
        self.note.text = "FLI and MEGNO: computing"
        self._submit("indicators", self._indicators_job, self.rod, self.periods,
                     self._map_seeds)

    # ------------------------------------------------------------- document side
    def _on_box(self, event: Any) -> None:
        g = event.geometry
        if event.final and g.get("type") == "rect":
            for src in (self.map_source, self.seed_source, self.fixed_source):
                src.selected.indices = []
            self.zoom(g["x0"], g["x1"], g["y0"], g["y1"])

    def _refresh_list(self, shown: int | None = None) -> None:
        self.orbit_list.options = [
            (str(k), f"{k}: theta={t:.5f}, P_theta={q:+.5f}") for k, (t, q) in self.seeds.items()]
        if not self.seeds:
            self.orbit_list.value = ""
        elif shown is not None and shown == self.selected:
            self.orbit_list.value = str(shown)

    def _clear_rod(self) -> None:
        self._rod_xyz = None
        self.rod_source.data = {"u": [], "v": [], "s": []}
        self.theta_source.data = {"s": [], "theta": []}

    def _start_map(self) -> None:
        view = self.views[-1]
        fig = self.map_figure
        fig.x_range.start, fig.x_range.end, fig.y_range.start, fig.y_range.end = view
        self._map_seeds = seed_grid(view, self.n_orbits)
        self._indicator_values = None
        self._submit("map", self._map_job, self.rod, self.periods, self._map_seeds)
        if self.colour != "orbit":
            self._start_indicators()

    def _colour_values(self, orbit_ids: np.ndarray) -> np.ndarray:
        if self.colour == "orbit":
            return orbit_ids / max(1, self.n_orbits - 1)
        if self._indicator_values is None:
            return np.full(orbit_ids.shape, np.nan)
        return self._indicator_values[self.colour][orbit_ids]

    def _recolour(self) -> None:
        by_orbit = self.colour == "orbit"
        self.mapper.palette = self._palettes[self.colour]
        if by_orbit:
            self.mapper.low, self.mapper.high = 0, 1
        elif self._indicator_values is not None:
            v = self._indicator_values[self.colour]
            if np.isfinite(v).any():
                lo, hi = np.nanpercentile(v, [2, 98])
                self.mapper.low, self.mapper.high = float(lo), float(max(hi, lo + 1e-9))
        self.colorbar.visible = not by_orbit
        self.colorbar.title = {"orbit": "", "fli": "FLI", "megno": "MEGNO"}[self.colour]
        ids = np.asarray(self.map_source.data["orbit"], dtype=int)
        self.map_source.data["c"] = self._colour_values(ids)

    def _map_chunk(self, first: bool, block: dict[str, np.ndarray], text: str) -> None:
        t = time.perf_counter()
        block["c"] = self._colour_values(block["orbit"])
        if first:
            self.timings["map_update"] = 0.0
            self.map_source.data = block
        else:
            self.map_source.stream(block)
        self.status.text = text
        # the page's own cost: building and serialising the change (sent after this returns)
        self.timings["map_update"] += time.perf_counter() - t

    def _seed_chunk(self, sid: int, first: bool, block: dict[str, np.ndarray]) -> None:
        if sid not in self.seeds:
            return
        block["colour"] = np.full(block["orbit"].shape, _SEED_COLOURS[sid % len(_SEED_COLOURS)])
        if first:  # a recomputation for a new rod: this seed's old points go
            d = self.seed_source.data
            keep = np.asarray(d["orbit"]) != sid
            self.seed_source.data = {k: np.concatenate([np.asarray(d[k])[keep], block[k]])
                                     for k in block}
        else:
            self.seed_source.stream(block)

    def _draw_rod(self) -> None:
        if self._rod_xyz is None:
            return
        u, v, _ = project(self._rod_xyz, self.azimuth.value, self.elevation.value)
        self.rod_source.data = {"u": u, "v": v, "s": self._rod_s}

    # ------------------------------------------------------------- jobs (executor side)
    def _chunks(self, kind: str, gen: int, rod: Rod, x0: np.ndarray,
                periods: int) -> Any:
        """Strobe ``x0`` (n, 2) chunk by chunk while the job is current. Yields the periods
        done, the new points as flat columns (NaN-free; the first block starts with the
        seeds), whether the block is the first, and how many orbits have stopped (a pole,
        the step budget: see `strobe`), at most every `SEND_EVERY` seconds."""
        ids = np.arange(len(x0))
        x = np.asarray(x0, dtype=float)
        k, first, sent = 0, True, time.perf_counter()
        held: list[dict[str, np.ndarray]] = []
        while k < periods and ids.size and self._current(kind, gen):
            m = min(CHUNK, periods - k)
            t = time.perf_counter()
            sm = strobe(rod, x, m, first_period=k, method=BULK_METHOD)
            self.timings[kind] = self.timings.get(kind, 0.0) + time.perf_counter() - t
            pts = np.asarray(sm.points, dtype=float)
            block = pts if k == 0 else pts[:, 1:]
            th, q = block[..., 0].ravel(), block[..., 1].ravel()
            good = np.isfinite(th) & np.isfinite(q)
            orb = np.repeat(ids, block.shape[1])
            held.append({"theta": th[good], "p_theta": q[good], "orbit": orb[good]})
            alive = sm.status == "ok"
            ids, x = ids[alive], pts[alive, -1]
            k += m
            if k == periods or not ids.size or time.perf_counter() - sent >= SEND_EVERY:
                merged = {c: np.concatenate([h[c] for h in held]) for c in held[0]}
                yield k, merged, first, len(x0) - ids.size
                first, sent, held = False, time.perf_counter(), []

    def _map_job(self, kind: str, gen: int, rod: Rod, periods: int, seeds: np.ndarray) -> None:
        self.timings[kind] = 0.0
        for k, block, first, stopped in self._chunks(kind, gen, rod, seeds, periods):
            text = f"map: {len(seeds)} orbits, {k}/{periods} periods"
            if stopped:
                text += f", {stopped} stopped early"
            if k == periods or stopped == len(seeds):
                text += f" ({self.timings[kind]:.3f} s of integration)"
            self._update(kind, gen, partial(self._map_chunk, first, block, text))

    def _seeds_job(self, kind: str, gen: int, rod: Rod, periods: int,
                   seeds: dict[int, tuple[float, float]]) -> None:
        for sid, xy in seeds.items():
            self.timings[kind] = 0.0
            for _, block, first, _ in self._chunks(kind, gen, rod, np.array([xy]), periods):
                block["orbit"] = np.full(block["orbit"].shape, sid)
                self._update(kind, gen, partial(self._seed_chunk, sid, first, block))

    def _fixed_job(self, kind: str, gen: int, rod: Rod) -> None:
        t = time.perf_counter()
        found = [o for o in find_fixed_points(rod, 1) if o.converged]
        self.timings[kind] = time.perf_counter() - t
        data = {"theta": [float(o.theta) for o in found],
                "p_theta": [float(o.p_theta) for o in found],
                "stability": [o.stability for o in found],
                "colour": [_STABILITY_COLOUR[o.stability] for o in found],
                "marker": [_STABILITY_MARKER[o.stability] for o in found]}

        def show() -> None:
            self.fixed_source.data = data
        self._update(kind, gen, show)

    def _indicators_job(self, kind: str, gen: int, rod: Rod, periods: int,
                        seeds: np.ndarray) -> None:
        t = time.perf_counter()
        res = indicators(rod, seeds, periods)
        self.timings[kind] = time.perf_counter() - t
        values = {"fli": np.asarray(res.fli, dtype=float),
                  "megno": np.asarray(res.megno, dtype=float)}

        text = f"FLI and MEGNO of {len(seeds)} orbits over {periods} periods" \
            f" ({self.timings[kind]:.3f} s)"

        def show() -> None:
            self._indicator_values = values
            self.note.text = text
            self._recolour()
        # a newer map has other seeds: the values belong to the map they were computed for
        if self._map_seeds is seeds:
            self._update(kind, gen, show)

    def _rod_job(self, kind: str, gen: int, rod: Rod, xy: tuple[float, float]) -> None:
        assert rod.period is not None
        o = orbit(rod, xy, ROD_PERIODS * rod.period, ROD_SAMPLES)
        good = np.isfinite(o.xyz).all(axis=1) & np.isfinite(o.theta)
        xyz = o.xyz[good] - np.nanmean(o.xyz[good], axis=0)
        s, theta = o.s[good], o.theta[good]

        def show() -> None:
            self._rod_xyz, self._rod_s = xyz, s
            self.rod_mapper.low, self.rod_mapper.high = float(s[0]), float(s[-1])
            self.theta_source.data = {"s": s, "theta": theta}
            self._draw_rod()
            if not o.ok:
                self._say(f"rod: {o.message}")
        if good.any():
            self._update(kind, gen, show)


# ---------------------------------------------------------------------- the server
def _free_port(address: str) -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((address, 0))
        return int(s.getsockname()[1])


def make_server(port: int = 0, *, io_loop: Any = None,
                settings: dict[str, str] | None = None,
                on_page: Callable[[Explorer], None] | None = None) -> Any:
    """A Bokeh server with the explorer at ``/`` on 127.0.0.1 (not started).

    Parameters
    ----------
    port : int
        0 (default): a free port.
    io_loop : tornado.ioloop.IOLoop, optional
        Default the current thread's.
    settings : dict of str to str, optional
        Initial field values of every page (see `Explorer`).
    on_page : callable, optional
        Called with each new page's `Explorer` (benchmarks read its ``timings``).

    Returns
    -------
    bokeh.server.server.Server
        Its ``port`` is the port it listens on. BokehJS is served by the server itself
        (no CDN), so the page works offline.
    """
    from bokeh.application import Application
    from bokeh.application.handlers.function import FunctionHandler
    from bokeh.server.server import Server

    address = "127.0.0.1"
    if port == 0:
        port = _free_port(address)
    def page(doc: Any) -> None:
        e = Explorer(doc, settings=settings)
        if on_page is not None:
            on_page(e)
    app = Application(FunctionHandler(page))
    origins = [f"127.0.0.1:{port}", f"localhost:{port}"]
    kw = {} if io_loop is None else {"io_loop": io_loop}
    return Server({"/": app}, address=address, port=port, allow_websocket_origin=origins,
                  **kw)


def serve(port: int = 0, *, open_browser: bool = False,
          say: Callable[[str], None] = print) -> None:
    """Serve the explorer until Ctrl-C: prints the URL, optionally opens a browser."""
    import webbrowser

    server = make_server(port)
    server.start()
    url = f"http://127.0.0.1:{server.port}/"
    say(f"kirchtaylor explorer at {url} (Ctrl-C stops it)")
    if open_browser:
        try:
            webbrowser.get()
        except webbrowser.Error:
            say("no browser found: open the URL by hand")
        else:
            server.io_loop.add_callback(webbrowser.open, url)
    try:
        server.io_loop.start()
    except KeyboardInterrupt:
        say("explorer stopped")
    finally:
        server.stop()


class BackgroundServer:
    """The explorer served from a thread of its own, for tests, benchmarks and notebooks.

    Examples
    --------
    >>> with BackgroundServer() as url:            # doctest: +SKIP
    ...     print(url)
    http://127.0.0.1:PORT/
    """

    def __init__(self, port: int = 0, *, settings: dict[str, str] | None = None) -> None:
        self.port = port
        self.settings = settings
        self.pages: list[Explorer] = []  # every page served, newest last
        self.url = ""
        self._ready = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._error: BaseException | None = None

    def _run(self) -> None:
        import asyncio

        from tornado.ioloop import IOLoop

        asyncio.set_event_loop(asyncio.new_event_loop())
        try:
            self._loop = IOLoop.current()
            self.server = make_server(self.port, io_loop=self._loop, settings=self.settings,
                                      on_page=self.pages.append)
            self.server.start()
            self.url = f"http://127.0.0.1:{self.server.port}/"
        except BaseException as exc:  # reported to the starting thread
            self._error = exc
            self._ready.set()
            return
        self._ready.set()
        self._loop.start()
        self.server.stop()
        self._loop.close(all_fds=True)

    def __enter__(self) -> str:
        self._thread.start()
        self._ready.wait(30)
        if self._error is not None:
            raise self._error
        return self.url

    def __exit__(self, *exc: Any) -> None:
        self._loop.add_callback(self._loop.stop)
        self._thread.join(30)
