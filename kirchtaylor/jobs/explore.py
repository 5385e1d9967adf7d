"""The interactive explorer: a Bokeh server page over the public verbs.

``kirchtaylor explore`` serves it (see `serve`). A page is an `Explorer`: the rod's settings
as inputs, the strobe map streaming in chunk by chunk with its progress and a stop button,
orbits seeded by a click or typed in, the symmetric fixed points, FLI / MEGNO colouring on
fixed scales, the selected orbit's rod in 3D and its theta(s), the branches of the fixed
points against omega/omega0 or alpha (a click there sets the parameter), rectangle zoom with
back / reset, the cursor's position, and CSV / PNG downloads that carry every parameter.
The page's state (fields, view, seeds, colouring) is kept in its URL: a reload or a shared
link restores it.

Bokeh is imported here only, and this module only when the explorer is used, so
``import kirchtaylor`` does not need the ``explore`` extra.

Threading: every computation runs on the page's executor, never on the server's event loop.
Each kind of job ("map", "seeds", "fixed", "indicators", "rod", "branches") has a generation
counter and a stop flag; a new request bumps the counter and sets the older job's flag, and
so does the stop button. A flagged job ends within about 0.1 s of CPU
(`kirchtaylor.engine.runner.cancellable`), not at the end of its chunk, and its pending
updates are dropped. Updates reach the document through ``post`` (``add_next_tick_callback``
under a server), the only place a worker touches the page.
"""

from __future__ import annotations

import json
import logging
import math
import socket
import threading
import time
from collections.abc import Callable, Mapping
from concurrent.futures import Executor, ThreadPoolExecutor
from functools import partial
from typing import Any, Literal
from urllib.parse import urlencode

import numpy as np

from ..chaos.indicators import default_threshold, indicators
from ..engine.runner import cancellable
from ..maps.orbit import orbit
from ..maps.strobe import BULK_METHOD, DEFAULT_RESTART, strobe
from ..model.params import RodParameters
from ..model.profiles import FourierModulus
from ..model.rod import READINGS, Rod, _reference_omega
from ..model.sequence import sequence_profile
from ..model.units import Units
from ..periodic.branches import continuation
from ..periodic.fixed_points import find_fixed_points

__all__ = ["DEFAULTS", "Explorer", "make_server", "parse_profile", "parse_query",
           "parse_settings", "read_samples", "serve"]

#: Field values of a new page (as typed in the inputs).
DEFAULTS: dict[str, str] = {
    "omega_ratio": "0.6", "alpha": "0.1", "p_psi": "0.086", "p_phi": "0.043",
    "reading": "frequency", "periods": "300", "orbits": "48",
    "repeat": "", "profile_file": "", "force_pN": "20",
}
FIELDS = tuple(DEFAULTS)
_LABELS = {"omega_ratio": "omega/omega0", "alpha": "alpha", "p_psi": "P_psi",
           "p_phi": "P_phi", "periods": "periods per orbit", "orbits": "orbits in the map",
           "repeat": "DNA repeat", "profile_file": "profile file", "force_pN": "force (pN)"}
#: The text fields of the profile (besides the cosine's omega/omega0 and alpha).
PROFILE_FIELDS = ("repeat", "profile_file", "force_pN")
_TIPS = {
    "omega_ratio": "Frequency omega of the stiffness E(s) = 1 + alpha cos(omega s), in units of"
                   " omega0, the small-oscillation frequency of theta about the homogeneous"
                   " rod's helix angle theta0. 1 is the main resonance.",
    "alpha": "Amplitude of the stiffness modulation, 0 <= alpha < 1 (0: homogeneous rod).",
    "p_psi": "Conserved moment P_psi (the paper's scaled units).",
    "p_phi": "Conserved moment P_phi (the paper's scaled units).",
    "reading": "How omega0 is read: 'frequency' omega0 = sqrt(V''(theta0)) (reproduces the"
               " paper); 'eq5' omega0 = V''(theta0), the paper's eq. (5) as printed.",
    "periods": "Strobe points per orbit: s = 2 pi k / omega for k = 0..N (at most 100000).",
    "orbits": "Orbits of the map, started on a grid over the view (at most 2000).",
    "repeat": "A DNA tandem repeat unit (A, C, G, T, e.g. CA): the profile is its step"
              " stiffness from the Olson et al. (1998) table, E(s) = B(s)/<B>, and omega"
              " comes from its length in the units of the force below (persistence length"
              " 50 nm). Empty: the cosine profile of omega/omega0 and alpha.",
    "profile_file": "A file of one period of a sampled stiffness (one number a line, or the"
                    " first column of a CSV; # comments): its Fourier series at the current"
                    " omega/omega0 is the profile. Empty: the cosine profile.",
    "force_pN": "The tension in pN that the scaled force stands for (with a 50 nm"
                " persistence length): it fixes the unit of length, hence a repeat's omega.",
}
#: (theta_min, theta_max, p_min, p_max) of the full map.
FULL_VIEW = (0.15, math.pi - 0.15, -0.3, 0.3)
#: Periods integrated between two updates of the page.
# NOTE: the strobe verb's own restart interval (100 periods): it restarts the integrators at
# s = 0 there anyway, so a map streamed in chunks of this size is bit-identical to one
# `strobe` call over all periods. A chunk no longer bounds the reaction time: the stop flag
# ends an integration within `kirchtaylor.engine.runner.SLICE_SECONDS` of CPU.
CHUNK = DEFAULT_RESTART
# NOTE: each update re-renders the map in the browser (about 0.1-0.3 s for 15k points in
# headless chromium on a loaded machine): updates of a fast job are merged, which took a
# seeded orbit of 300 periods from 0.95 s to the figure below (benchmarks/explorer.py).
SEND_EVERY = 0.25  # seconds between two updates of one job
#: A map (or seeded orbit) of more points than this reaches the page thinned: the first point
#: in each cell of a grid of about the map's pixels (`THIN_CELLS` across the view), over the
#: view and one view-size around it (points beyond are not sent). What the page draws is the
#: same at screen resolution; the status says how many points were sent.
# NOTE: drawing every point stalled the tab at ~29k points of a 100000-period orbit (issue
# 25); thinned, a regular orbit of 1e5 periods is a few thousand points. WebGL was no help in
# headless chromium (software GL: 20 frames of 100k points took > 120 s, canvas 0.85 s per
# frame, at a load of 28 on 2 cores), so the map stays on canvas and the thinning bounds it.
THIN_ABOVE = 20_000
THIN_CELLS = (1000, 600)
ROD_PERIODS = 10  # the 3D rod and theta(s) of the selected orbit span this many periods
ROD_SAMPLES = 1200
MAX_PERIODS = 100_000
MAX_ORBITS = 2000
#: The colour scales of the indicators: fixed, not fitted to the map. MEGNO from 0 to 8 with
#: the regular value 2 and the chaos threshold 4 marked; FLI from 0 to twice its chaos
#: threshold 2 log N + log 10, with log N (a regular orbit's growth) marked.
MEGNO_SCALE = (0.0, 8.0)
MEGNO_REGULAR = 2.0
#: Branch panel: fixed points in the view continued (elliptic first), at most this many.
MAX_BRANCHES = 5
BRANCH_SPAN = {"omega_ratio": 0.3, "alpha": 0.3}  # each way from the current value
#: The branch panel's choices; "off" (the default) computes no branches (each costs 0.1 to
#: a few seconds of continuation, after every change of the rod).
BRANCH_CHOICES = ("off", "omega_ratio", "alpha")
BRANCH_STEPS = 30  # continuation steps per unit span (each way: span * steps)
SWITCH_INTERVAL = 2e-4  # seconds: the GIL switch interval of an explorer's server process
_KINDS = ("map", "seeds", "fixed", "indicators", "rod", "branches")
_BUSY_TEXT = {"fixed": "fixed points: searching", "indicators": "FLI and MEGNO: computing",
              "rod": "rod: integrating", "seeds": "seeded orbit: integrating",
              "branches": "branches: continuing"}
# the browser saves a blob as a download (no round trip to the server); a PNG gets the
# parameters as tEXt chunks after its header chunk
_SAVE_JS = """
function save(blob, name) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a); a.click(); a.remove();
}
function crc32(bytes) {
  let c, crc = 0xffffffff;
  for (let n = 0; n < bytes.length; n++) {
    c = (crc ^ bytes[n]) & 0xff;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    crc = (crc >>> 8) ^ c;
  }
  return (crc ^ 0xffffffff) >>> 0;
}
function text_chunk(key, value) {
  const body = new TextEncoder().encode("tEXt" + key + "\\0" + value);
  const out = new Uint8Array(body.length + 8);
  const dv = new DataView(out.buffer);
  dv.setUint32(0, body.length - 4);
  out.set(body, 4);
  dv.setUint32(body.length + 4, crc32(body));
  return out;
}
async function png_with_text(blob, meta) {
  const buf = new Uint8Array(await blob.arrayBuffer());
  const head = 8 + 25;  // the signature and the IHDR chunk
  const parts = [buf.slice(0, head)];
  for (const [k, v] of Object.entries(meta)) parts.push(text_chunk(k, String(v)));
  parts.push(buf.slice(head));
  return new Blob(parts, {type: "image/png"});
}
"""
_SEED_COLOURS = ("#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
                 "#e377c2", "#17becf", "#bcbd22", "#000000")
_STABILITY_COLOUR = {"elliptic": "#2ca02c", "hyperbolic": "#d62728", "flip": "#9467bd",
                     "parabolic": "#ff7f0e"}
_STABILITY_MARKER = {"elliptic": "circle", "hyperbolic": "x", "flip": "triangle",
                     "parabolic": "square"}
_HELP = """<div style="font-size: 12px; line-height: 1.35">
<b>The strobe map.</b> Each point is one orbit's (theta, P_theta) at the arc lengths
s = 2&pi;k/&omega;, k = 0, 1, ..., N: the stiffness E(s) = 1 + &alpha; cos(&omega;s) repeats
every T = 2&pi;/&omega;, so the points of one orbit are its successive images under the
one-period map. Closed curves are regular (quasi-periodic) orbits, scattered clouds chaotic
ones, and the symmetric fixed points (circles elliptic, crosses hyperbolic) are the period-T
orbits. <b>omega0</b> is the small-oscillation frequency of theta about the homogeneous rod's
helix angle theta0, so omega/omega0 = 1 is the main resonance. theta in radians, P_theta and
s in the paper's scaled units. Click the map to seed an orbit (or type its coordinates), drag
with box select to zoom, click the branch panel to set omega/omega0 or alpha.</div>"""


def parse_settings(values: Mapping[str, str]) -> tuple[Rod, int, int]:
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
    modulus = parse_profile(values, rod)
    if modulus is not None:
        rod = Rod(params, modulus)
    return rod, counts["periods"], counts["orbits"]


def read_samples(path: str) -> np.ndarray:
    """One period of samples from a text file: one number a line, or the first column of a
    CSV / white-space table; blank lines and ``#`` comments are skipped, and so is a first
    line that is not a number (a header)."""
    from pathlib import Path

    try:
        text = Path(path).expanduser().read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"profile file: cannot read {path!r}"
                         f" ({type(exc).__name__}: {exc.strerror or exc})"
                         if isinstance(exc, OSError) else
                         f"profile file: {path!r} is not a text file") from None
    vals: list[float] = []
    first = True
    for n, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        token = line.replace(",", " ").replace(";", " ").split()[0]
        try:
            vals.append(float(token))
        except ValueError:
            if not first:
                raise ValueError(f"profile file: line {n} of {path!r} is not a number:"
                                 f" {token!r}") from None
        first = False
    if len(vals) < 2:
        raise ValueError(f"profile file: {path!r} must hold at least 2 samples (one period),"
                         f" but it has {len(vals)}")
    return np.array(vals)


def parse_profile(values: Mapping[str, str], rod: Rod) -> FourierModulus | None:
    """The profile the fields ``repeat`` / ``profile_file`` / ``force_pN`` describe: None
    (both empty: the cosine of ``rod``), `sequence_profile` of the repeat (omega from its
    length in the units of ``force_pN``), or `FourierModulus.from_samples` of the file at
    ``rod``'s omega. A ValueError names the field."""
    repeat = str(values.get("repeat", "")).strip()
    path = str(values.get("profile_file", "")).strip()
    if repeat and path:
        raise ValueError("profile: give a DNA repeat or a profile file, not both")
    if repeat:
        text = str(values.get("force_pN", DEFAULTS["force_pN"])).strip()
        try:
            force = float(text)
        except ValueError:
            raise ValueError(f"force (pN): {text!r} is not a number") from None
        if not (math.isfinite(force) and force > 0):
            raise ValueError(f"force (pN): must be positive and finite, but it is {text!r}")
        try:
            return sequence_profile(repeat, "olson1998", units=Units.dna(force_pN=force))
        except ValueError as exc:
            raise ValueError(f"DNA repeat: {exc}") from None
    if path:
        assert rod.modulus is not None
        try:
            return FourierModulus.from_samples(read_samples(path), rod.modulus.omega)
        except ValueError as exc:
            msg = str(exc)
            raise ValueError(msg if msg.startswith("profile file:")
                             else f"profile file: {msg}") from None
    return None


def profile_label(values: Mapping[str, str]) -> str:
    """The profile in words, for titles and downloads: "cosine", "repeat CA (olson1998,
    20 pN)" or "file PATH"."""
    repeat = "".join(str(values.get("repeat", "")).split()).upper()
    path = str(values.get("profile_file", "")).strip()
    if repeat:
        return f"repeat {repeat} (olson1998, {values.get('force_pN', DEFAULTS['force_pN'])} pN)"
    if path:
        return f"file {path}"
    return "cosine"


def _floats(text: str, n: int | None, what: str) -> list[float]:
    try:
        vals = [float(t) for t in text.split(",")]
    except ValueError:
        raise ValueError(f"{what}: {text!r} is not a list of numbers") from None
    if (n is not None and len(vals) != n) or not all(math.isfinite(v) for v in vals):
        raise ValueError(f"{what}: {text!r} must be {n} finite numbers")
    return vals


def parse_query(arguments: Mapping[str, Any]) -> tuple[dict[str, Any], list[str]]:
    """The page state that a URL's query holds, and a message per entry that was ignored.

    Parameters
    ----------
    arguments : mapping of str to str, bytes or a list of them
        The query (Tornado's ``request.arguments``: lists of bytes; the last value counts).
        Keys: the fields of `DEFAULTS`; ``view`` ``theta0,theta1,p0,p1``; ``seeds``
        ``theta,p;theta,p;...``; ``colour`` ``orbit|fli|megno``; ``fixed`` ``0|1``;
        ``branch`` ``off|omega_ratio|alpha``; ``sel`` the selected seed's place in ``seeds``.

    Returns
    -------
    state : dict
        ``settings`` (dict of str, only the fields given), ``view`` (tuple or None),
        ``seeds`` (list of (theta, p)), ``colour``, ``fixed`` (bool), ``branch``, ``sel``
        (int or None).
    problems : list of str
        One line per ignored entry (the page shows them); the others are used.
    """
    def last(key: str) -> str | None:
        v = arguments.get(key)
        if v is None:
            return None
        if isinstance(v, list | tuple):
            if not v:
                return None
            v = v[-1]
        return v.decode() if isinstance(v, bytes) else str(v)

    state: dict[str, Any] = {"settings": {}, "view": None, "seeds": [], "colour": "orbit",
                             "fixed": True, "branch": "off", "sel": None}
    problems: list[str] = []
    for key in FIELDS:
        v = last(key)
        if v is not None:
            state["settings"][key] = v
    try:
        parse_settings({**DEFAULTS, **state["settings"]})
    except ValueError as exc:
        problems.append(f"URL: {exc} (the defaults are used)")
        state["settings"] = {}
    if (v := last("view")) is not None:
        try:
            t0, t1, p0, p1 = _floats(v, 4, "view")
            if not (t1 > t0 and p1 > p0):
                raise ValueError(f"view: {v!r} must be theta0 < theta1, p0 < p1")
            state["view"] = (t0, t1, p0, p1)
        except ValueError as exc:
            problems.append(f"URL: {exc}")
    if v := last("seeds"):
        for item in v.split(";"):
            try:
                t, p = _floats(item, 2, "seeds")
                if not 0 < t < math.pi:
                    raise ValueError(f"seeds: theta must be in (0, pi), but it is {t!r}")
                state["seeds"].append((t, p))
            except ValueError as exc:
                problems.append(f"URL: {exc}")
    for key, allowed in (("colour", ("orbit", "fli", "megno")), ("fixed", ("0", "1")),
                         ("branch", BRANCH_CHOICES)):
        if (v := last(key)) is not None:
            if v in allowed:
                state[key] = v == "1" if key == "fixed" else v
            else:
                problems.append(f"URL: {key} must be one of {allowed}, but it is {v!r}")
    if (v := last("sel")) is not None:
        if v.isdigit() and int(v) < len(state["seeds"]):
            state["sel"] = int(v)
        else:
            problems.append(f"URL: sel must be the place of a seed, but it is {v!r}")
    return state, problems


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


class Thinner:
    """Keeps the first point that falls in each cell of a grid over ``view`` (``cells``
    across it) and one view-size around it; drops the others and those beyond the grid."""

    def __init__(self, view: tuple[float, float, float, float],
                 cells: tuple[int, int] | None = None) -> None:
        t0, t1, p0, p1 = view
        cells = THIN_CELLS if cells is None else cells
        self.d = ((t1 - t0) / cells[0], (p1 - p0) / cells[1])
        self.lo = (t0 - (t1 - t0), p0 - (p1 - p0))
        self.n = (3 * cells[0], 3 * cells[1])
        self.seen = np.zeros(self.n[0] * self.n[1], dtype=bool)
        self.offered = self.kept = 0

    def keep(self, theta: np.ndarray, p: np.ndarray) -> np.ndarray:
        """Mask of the points (in order) that land in a cell no earlier point took."""
        ix = np.floor((theta - self.lo[0]) / self.d[0])
        iy = np.floor((p - self.lo[1]) / self.d[1])
        inside = np.flatnonzero((ix >= 0) & (ix < self.n[0]) & (iy >= 0) & (iy < self.n[1]))
        cell = iy[inside].astype(np.int64) * self.n[0] + ix[inside].astype(np.int64)
        uniq, first = np.unique(cell, return_index=True)
        new = ~self.seen[uniq]
        self.seen[uniq[new]] = True
        mask = np.zeros(theta.shape, dtype=bool)
        mask[inside[first[new]]] = True
        self.offered += theta.size
        self.kept += int(new.sum())
        return mask


def indicator_scale(mode: str, periods: int) -> tuple[float, float, dict[float, str]]:
    """The fixed colour scale of ``mode`` ("fli" or "megno") after ``periods`` periods:
    ``(low, high, marks)``, marks the labelled ticks (the regular reference among them)."""
    thr = default_threshold(mode, periods)  # type: ignore[arg-type]
    if mode == "megno":
        return (*MEGNO_SCALE, {0.0: "0", MEGNO_REGULAR: "2 regular", thr: "4 chaos",
                               MEGNO_SCALE[1]: "8"})
    if mode == "fli":
        reg = math.log(periods)
        return 0.0, 2 * thr, {0.0: "0", reg: f"{reg:.1f} = log N regular",
                              thr: f"{thr:.1f} chaos", 2 * thr: f"{2 * thr:.1f}"}
    raise ValueError(f"mode must be 'fli' or 'megno', but it is {mode!r}")


def project(xyz: np.ndarray, azimuth: float, elevation: float) -> tuple[np.ndarray, ...]:
    """Orthographic view of points ``xyz`` (n, 3) from azimuth / elevation in degrees:
    screen coordinates ``(u, v)`` and the depth along the line of sight, each shape (n,)."""
    a, e = math.radians(azimuth), math.radians(elevation)
    x, y, z = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    u = -math.sin(a) * x + math.cos(a) * y
    v = -math.sin(e) * (math.cos(a) * x + math.sin(a) * y) + math.cos(e) * z
    depth = math.cos(e) * (math.cos(a) * x + math.sin(a) * y) + math.sin(e) * z
    return u, v, depth


def _short(x: float) -> str:
    return f"{x:.6g}"


def describe(rod: Rod, periods: int, reading: str, profile: str = "cosine"
             ) -> dict[str, Any]:
    """The parameters of a map as the downloads carry them (JSON-able); ``profile`` names
    the profile (`profile_label`), and a Fourier profile adds its coefficients."""
    mod = rod.modulus
    assert mod is not None and rod.period is not None
    w0 = _reference_omega(rod.params, reading)
    d = {"profile": profile, "omega_ratio": mod.omega / w0,
         "alpha": getattr(mod, "alpha", None),  # None (JSON null) for a Fourier profile
         "p_psi": rod.params.p_psi, "p_phi": rod.params.p_phi, "force": rod.params.force,
         "reading": reading,
         "omega0": w0, "omega": mod.omega, "period_T": rod.period, "periods": periods}
    if isinstance(mod, FourierModulus):
        d["n_harmonics"] = mod.n_harmonics
        d["cos_coeffs"] = list(mod.cos_coeffs)
        d["sin_coeffs"] = list(mod.sin_coeffs)
    return d


class Explorer:
    """One page of the explorer: its Bokeh models, its state and its callbacks.

    Parameters
    ----------
    doc : bokeh.document.Document
        The page; the layout is added to it.
    executor : concurrent.futures.Executor, optional
        Where computations run; default two threads of this page, one for the map, fixed
        points, indicators and branches, one for seeded orbits and the rod (shut down with
        the session).
    post : callable, optional
        ``post(fn)`` runs ``fn()`` where the document may be changed; default
        ``doc.add_next_tick_callback`` (the server's event loop). Tests pass a direct call.
    settings : dict of str to str, optional
        Initial field values overriding `DEFAULTS`.
    query : mapping, optional
        A URL's query (see `parse_query`): fields, view, seeds, colouring; it overrides
        ``settings``. Entries it cannot use are shown as a message.

    Notes
    -----
    The handlers (`apply_settings`, `seed`, `zoom`, `back`, `reset`, `stop`,
    `remove_selected`, `clear_seeds`, `show_fixed`, `colour_by`, `select`, `set_parameter`)
    are what the widgets call; they return at once and leave the work to the executor.
    """

    def __init__(self, doc: Any, *, executor: Executor | None = None,
                 post: Callable[[Callable[[], None]], Any] | None = None,
                 settings: dict[str, str] | None = None,
                 query: Mapping[str, Any] | None = None) -> None:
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
        self._flags = {k: threading.Event() for k in _KINDS}
        self._busy: dict[str, str] = {}  # kind -> progress text, doc side
        self._done_text = ""  # what the map's last job said when it ended
        self.timings: dict[str, float] = {}  # seconds of computation of the last jobs
        state, problems = parse_query(query or {})
        self.initial = {**DEFAULTS, **(settings or {}), **state["settings"]}
        try:
            self.rod, self.periods, self.n_orbits = parse_settings(self.initial)
        except ValueError as exc:  # a bad profile file given on the command line, say
            problems.append(f"{exc} (the defaults are used)")
            self.initial = dict(DEFAULTS)
            self.rod, self.periods, self.n_orbits = parse_settings(self.initial)
        self.profile = profile_label(self.initial)
        self.views: list[tuple[float, float, float, float]] = [FULL_VIEW]
        if state["view"] is not None and state["view"] != FULL_VIEW:
            self.views.append(state["view"])
        self.seeds: dict[int, tuple[float, float]] = {}
        self._next_id = 0
        self.selected: int | None = None
        self.colour = state["colour"]
        self.branch_parameter = state["branch"]
        self._indicator_values: dict[str, np.ndarray] | None = None
        self._fixed_found: list[Any] = []
        self.thinned = False
        self._build(state["fixed"])
        self._lock_profile_fields(self.initial)
        self._say("; ".join(problems))
        self.recompute()
        sel = len(state["seeds"]) - 1 if state["sel"] is None else state["sel"]
        for place, xy in enumerate(state["seeds"]):
            self.seed(*xy, select=place == sel)
        if self.colour != "orbit":
            self._recolour()
        self._sync()

    # ---------------------------------------------------------------- layout
    def _build(self, fixed_on: bool) -> None:
        from bokeh import models
        from bokeh.layouts import column, row
        from bokeh.palettes import Viridis256
        from bokeh.plotting import figure

        bm: Any = models  # Bokeh's stubs do not list the widgets it exports

        # greys for the map's own orbits, so that the seeded ones stand out in colour
        greys = tuple(f"#{v:02x}{v:02x}{v:02x}" for v in np.linspace(60, 175, 32).astype(int))
        self._palettes = {"orbit": greys, "fli": Viridis256, "megno": Viridis256}
        self.inputs = {key: bm.TextInput(title=_LABELS[key], value=self.initial[key],
                                         name=key, width=128, description=_TIPS[key])
                       for key in ("omega_ratio", "alpha", "p_psi", "p_phi", "periods",
                                   "orbits", *PROFILE_FIELDS)}
        self.inputs["profile_file"].width = 263
        self.inputs["reading"] = bm.Select(title="omega0 reading", options=list(READINGS),
                                           value=self.initial["reading"], name="reading",
                                           width=128, description=_TIPS["reading"])
        for w in self.inputs.values():
            w.on_change("value", lambda attr, old, new: self.apply_settings())
        self.message = bm.Div(text="", name="message", width=265,
                              styles={"color": "#b00020", "font-weight": "bold"})
        self.status = bm.Div(text="", name="status", width=265)
        self.note = bm.Div(text="", name="note", width=265)  # the indicators' last run
        self.stop_button = bm.Button(label="stop", name="stop", width=70,
                                     button_type="danger", disabled=True)
        self.stop_button.on_click(self.stop)
        # hidden: the page's state as a URL query, and the parameters the downloads carry
        self.url_state = bm.Div(text="", name="url_state", visible=False)
        self.url_state.js_on_change("text", bm.CustomJS(code="""
            history.replaceState(null, "", "?" + cb_obj.text);"""))
        self.meta = bm.Div(text="{}", name="meta", visible=False)
        # hidden: the server's seconds of the last jobs (`timings`, JSON), for a benchmark
        # that drives the page over HTTP (benchmarks/explorer.py)
        self.timings_div = bm.Div(text="{}", name="timings", visible=False)

        self.map_source = bm.ColumnDataSource(
            {"theta": [], "p_theta": [], "orbit": [], "k": [], "c": []}, name="map_points")
        self.seed_source = bm.ColumnDataSource(
            {"theta": [], "p_theta": [], "orbit": [], "k": [], "colour": []},
            name="seed_points")
        self.fixed_source = bm.ColumnDataSource(
            {"theta": [], "p_theta": [], "stability": [], "colour": [], "marker": []},
            name="fixed_points")
        self.rod_source = bm.ColumnDataSource({"u": [], "v": [], "s": []}, name="rod_points")
        self.theta_source = bm.ColumnDataSource({"s": [], "theta": []}, name="theta_points")
        self.branch_source = bm.ColumnDataSource(
            {"x": [], "theta": [], "colour": [], "stability": [], "branch": []},
            name="branch_points")

        t0, t1, p0, p1 = self.views[-1]
        p: Any = figure(name="map", height=430, min_width=460, sizing_mode="stretch_width",
                        x_range=bm.Range1d(t0, t1), y_range=bm.Range1d(p0, p1),
                        tools="tap,pan,wheel_zoom,save", x_axis_label="theta (rad)",
                        y_axis_label="P_theta", output_backend="canvas")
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
        # the legend below the frame: it never covers data, and it lists the kinds of the
        # fixed points in view only (the source holds those)
        legend = p.legend[0]
        legend.orientation = "horizontal"
        legend.location = "center"
        legend.border_line_color = None
        legend.padding = legend.margin = 2
        p.add_layout(legend, "below")
        self.colorbar = bm.ColorBar(color_mapper=self.mapper, width=10, visible=False,
                                    title="FLI", ticker=bm.FixedTicker(ticks=[]))
        p.add_layout(self.colorbar, "right")
        p.on_event("tap", lambda ev: self.seed(ev.x, ev.y))
        p.on_event("selectiongeometry", self._on_box)
        self.map_figure = p
        self.readout = bm.Div(text="cursor: move over the map", name="readout", width=330,
                              styles={"font-family": "monospace", "font-size": "12px"})
        p.js_on_event("mousemove", bm.CustomJS(args={"out": self.readout}, code="""
            if (window._kt_pending) return;
            window._kt_pending = true;
            const [x, y] = [cb_obj.x, cb_obj.y];
            requestAnimationFrame(() => {
              window._kt_pending = false;
              out.text = `cursor: theta = ${x.toFixed(5)}, P_theta = ${y.toFixed(5)}`;
            });"""))

        self.fixed_toggle = bm.Checkbox(label="symmetric fixed points", active=fixed_on,
                                        name="fixed")
        self.fixed_renderer.visible = fixed_on
        self.fixed_toggle.on_change("active", lambda a, o, n: self.show_fixed(n))
        self.colour_choice = bm.RadioButtonGroup(
            labels=["orbit", "FLI", "MEGNO"], name="colour",
            active=("orbit", "fli", "megno").index(self.colour))
        self.colour_choice.on_change(
            "active", lambda a, o, n: self.colour_by(("orbit", "fli", "megno")[n]))
        self.back_button = bm.Button(label="back", name="back", width=55)
        self.back_button.on_click(self.back)
        self.reset_button = bm.Button(label="reset", name="reset", width=55)
        self.reset_button.on_click(self.reset)
        self.seed_theta = bm.TextInput(title="seed theta", name="seed_theta", width=85,
                                       value="", description="theta of an orbit to seed"
                                       " (radians, in (0, pi))")
        self.seed_p = bm.TextInput(title="seed P_theta", name="seed_p", width=85, value="",
                                   description="P_theta of the orbit to seed")
        seed_button = bm.Button(label="seed", name="seed", width=60)
        seed_button.on_click(self.seed_typed)
        self.orbit_list = bm.Select(title="seeded orbits", options=[], name="orbits_list",
                                    width=265)
        self.orbit_list.on_change(
            "value", lambda a, o, n: self.select(int(n) if n else None))
        remove = bm.Button(label="remove", name="remove", width=80)
        remove.on_click(self.remove_selected)
        clear = bm.Button(label="clear", name="clear", width=80)
        clear.on_click(self.clear_seeds)

        csv = bm.Button(label="CSV", name="csv", width=50)
        csv.js_on_click(bm.CustomJS(
            args={"m": self.map_source, "s": self.seed_source, "meta": self.meta},
            code=_SAVE_JS + """
            const md = JSON.parse(meta.text);
            const rows = md.header.map((line) => "# " + line);
            rows.push("kind,orbit,k,s,theta,p_theta");
            for (const [kind, src] of [["map", m], ["seeded", s]]) {
              const d = src.data;
              for (let i = 0; i < d.theta.length; i++)
                rows.push(`${kind},${d.orbit[i]},${d.k[i]},${d.k[i] * md.period_T},` +
                          `${d.theta[i]},${d.p_theta[i]}`);
            }
            save(new Blob([rows.join("\\n") + "\\n"], {type: "text/csv"}), md.stem + ".csv");
        """))
        png = bm.Button(label="PNG", name="png", width=50)
        png.js_on_click(bm.CustomJS(args={"fig": p, "meta": self.meta}, code=_SAVE_JS + """
            const md = JSON.parse(meta.text);
            Bokeh.index.find_one(fig).export("png").to_blob()
              .then((blob) => png_with_text(blob, md.png_text))
              .then((blob) => save(blob, md.stem + ".png"));
        """))

        r = figure(name="rod", width=315, height=235, match_aspect=True,
                   title="selected orbit's rod, 10 periods", tools="pan,wheel_zoom,save",
                   output_backend="canvas", x_axis_label="u (scaled length)",
                   y_axis_label="v")
        r.toolbar.logo = None
        self.rod_mapper = bm.LinearColorMapper(palette=Viridis256, low=0, high=1)
        r.line("u", "v", source=self.rod_source, color="#999999", line_width=1)
        r.scatter("u", "v", source=self.rod_source, size=3, line_color=None,
                  fill_color={"field": "s", "transform": self.rod_mapper})
        r.add_layout(bm.ColorBar(color_mapper=self.rod_mapper, width=8, title="s",
                                 name="rod_colorbar"), "right")
        self.rod_figure = r
        self.azimuth = bm.Slider(title="azimuth (deg)", start=-180, end=180, value=30,
                                 step=1, name="azimuth", width=150)
        self.elevation = bm.Slider(title="elevation (deg)", start=-90, end=90, value=20,
                                   step=1, name="elevation", width=150)
        for s in (self.azimuth, self.elevation):
            s.on_change("value", lambda a, o, n: self._draw_rod())
        th = figure(name="theta_s", width=315, height=135, x_axis_label="s",
                    y_axis_label="theta", title="theta(s) of the selected orbit",
                    tools="pan,wheel_zoom,save")
        th.toolbar.logo = None
        th.line("s", "theta", source=self.theta_source, color="#1f77b4")
        self._rod_xyz: np.ndarray | None = None

        b: Any = figure(name="branches", height=210, min_width=460,
                        sizing_mode="stretch_width", tools="tap,pan,wheel_zoom",
                        y_axis_label="theta",
                        title="branches of the fixed points in view (continuation): a click"
                              " sets the parameter")
        b.toolbar.logo = None
        b.scatter("x", "theta", source=self.branch_source, size=3.5, color="colour")
        b.xaxis.axis_label = _LABELS.get(self.branch_parameter, "")
        self.branch_span = bm.Span(location=None, dimension="height", line_color="#444444",
                                   line_dash="dashed")
        b.add_layout(self.branch_span)
        b.on_event("tap", lambda ev: self.set_parameter(ev.x))
        self.branch_figure = b
        self.branch_choice = bm.RadioButtonGroup(
            labels=["off", "omega/omega0", "alpha"], name="branch",
            active=BRANCH_CHOICES.index(self.branch_parameter))
        self.branch_choice.on_change("active", lambda a, o, n: self.branches_in(
            BRANCH_CHOICES[n]))

        i = self.inputs
        help_div = bm.Div(text=_HELP, width=265, name="help")
        settings = column(
            bm.Div(text="<b>kirchtaylor explorer</b>: the rod"),
            row(i["omega_ratio"], i["alpha"]), row(i["p_psi"], i["p_phi"]),
            row(i["reading"], i["periods"]), row(i["orbits"], self.stop_button),
            self.status, self.message, self.note,
            bm.Div(text="<b>profile</b> (empty: the cosine of omega/omega0 and alpha)"),
            row(i["repeat"], i["force_pN"]), i["profile_file"], help_div, width=275)
        tools = column(
            self.fixed_toggle, row(bm.Div(text="colour by", width=60), self.colour_choice),
            row(self.back_button, self.reset_button, bm.Div(text="download", width=60), csv,
                png),
            row(self.seed_theta, self.seed_p, seed_button), self.orbit_list,
            row(remove, clear), width=315)
        middle = column(p, row(self.readout, bm.Div(text="branches in", width=75),
                               self.branch_choice), b, sizing_mode="stretch_width")
        right = column(tools, r, row(self.azimuth, self.elevation), th, width=320)
        self.layout = row(settings, middle, right, self.url_state, self.meta,
                          self.timings_div, name="explorer", sizing_mode="stretch_width")
        self.doc.add_root(self.layout)
        self.doc.title = "kirchtaylor explorer"
        # the URL holds the state from the start (a page opened bare gets the defaults')
        self.doc.js_on_event("document_ready", bm.CustomJS(args={"u": self.url_state}, code="""
            history.replaceState(null, "", "?" + u.text);"""))
        if self._own_pool:
            self.doc.on_session_destroyed(lambda ctx: self.close())

    def close(self) -> None:
        """Cancel every job and release the page's threads."""
        with self._lock:
            for k in _KINDS:
                self._gen[k] += 1
                self._flags[k].set()
        if self._own_pool:
            self.executor.shutdown(wait=False, cancel_futures=True)
            self._quick.shutdown(wait=False, cancel_futures=True)

    # ------------------------------------------------------------- plumbing
    def _submit(self, kind: str, fn: Callable[..., None], *args: Any,
                cancel: bool = True) -> None:
        """Run ``fn(kind, gen, *args)`` on the executor; ``cancel``: as the newest job of
        ``kind``, which stops the older ones at their next step (else beside them)."""
        with self._lock:
            if cancel or self._flags[kind].is_set():
                self._gen[kind] += 1
                self._flags[kind].set()
                self._flags[kind] = threading.Event()
            gen, flag = self._gen[kind], self._flags[kind]
        self._busy[kind] = self._busy.get(kind) or _BUSY_TEXT.get(kind, f"{kind}: computing")
        self._show_status()
        lane = self._quick if kind in ("seeds", "rod") else self.executor
        lane.submit(self._guard, kind, gen, flag, fn, *args)

    def _current(self, kind: str, gen: int) -> bool:
        return self._gen[kind] == gen and not self._flags[kind].is_set()

    def _guard(self, kind: str, gen: int, flag: threading.Event, fn: Callable[..., None],
               *args: Any) -> None:
        """Run a job (cancellable by its flag); a numerical or unexpected failure becomes a
        message in the page; its end (done, or stopped) is reported to the page."""
        try:
            if self._current(kind, gen):  # else overtaken while queued
                with cancellable(flag):
                    fn(kind, gen, *args)
        except Exception as exc:  # the page must survive any failure of one job
            msg = f"{kind}: {type(exc).__name__}: {exc}"
            self._update(kind, gen, lambda: self._say(msg))
        stopped = flag.is_set()
        # posted even when stopped: the page learns that the thread is free again
        self._post(lambda: self._finished(kind, gen, stopped))

    def _finished(self, kind: str, gen: int, stopped: bool) -> None:
        if self._gen[kind] != gen:  # a newer job of this kind owns the status
            return
        text = self._busy.pop(kind, "")
        if stopped and kind == "map":
            self._done_text = f"stopped: {text.replace('computing ', '')}".rstrip(": ")
            self.map_renderer.glyph.fill_alpha = 0.8
        elif stopped:
            self._done_text = (self._done_text + f"; {kind} stopped").lstrip("; ")
        self._show_status()

    def _update(self, kind: str, gen: int, fn: Callable[[], None]) -> None:
        """Hand ``fn`` to the document's thread unless a newer job of ``kind`` started."""
        if self._current(kind, gen):
            self._post(lambda: fn() if self._current(kind, gen) else None)

    def _progress(self, kind: str, text: str, done: float | None = None) -> None:
        self._busy[kind] = text
        self._show_status(done)

    def _show_status(self, done: float | None = None) -> None:
        bar = ""
        if done is not None:
            bar = ('<div style="width:250px;height:6px;background:#ddd">'
                   f'<div style="width:{100 * done:.0f}%;height:6px;background:#1f77b4">'
                   '</div></div>')
        busy = "<br>".join(f"&#9203; {t}" for t in self._busy.values())
        self.status.text = (busy + bar) if busy else self._done_text
        self.stop_button.disabled = not self._busy

    def _say(self, error: str) -> None:
        self.message.text = error

    def _sync(self) -> None:
        """The URL's query and the downloads' metadata from the page's state."""
        seeds = ";".join(f"{t!r},{q!r}" for t, q in self.seeds.values())
        values = {k: str(w.value) for k, w in self.inputs.items()}
        query = {**values, "view": ",".join(repr(v) for v in self.views[-1]),
                 "colour": self.colour, "fixed": "1" if self.fixed_toggle.active else "0",
                 "branch": self.branch_parameter}
        if seeds:
            query["seeds"] = seeds
            if self.selected in self.seeds:
                query["sel"] = str(list(self.seeds).index(self.selected))
        self.url_state.text = urlencode(query, safe=",;")
        d = describe(self.rod, self.periods, values["reading"], self.profile)
        view = self.views[-1]
        if self.profile == "cosine":
            stem = ("kirchtaylor_w{}_a{}_ppsi{}_pphi{}_{}_N{}".format(
                *(_short(d[k]) for k in ("omega_ratio", "alpha", "p_psi", "p_phi")),
                d["reading"], self.periods))
            header = [
                "kirchtaylor explorer: strobe map of Rod.paper(omega_ratio, alpha,"
                " params=RodParameters(p_psi, p_phi), reading)",
                ", ".join(f"{k}={d[k]!r}" for k in ("omega_ratio", "alpha", "p_psi", "p_phi",
                                                    "force", "reading")),
                f"omega0={d['omega0']!r}, omega={d['omega']!r}, period_T={d['period_T']!r}"
                " (E(s) = 1 + alpha cos(omega s), T = 2 pi / omega)"]
        else:
            tag = ("repeat" + "".join(values["repeat"].split()).upper()[:40]
                   if values["repeat"].strip() else "file")
            stem = "kirchtaylor_{}_w{}_ppsi{}_pphi{}_{}_N{}".format(
                tag, *(_short(d[k]) for k in ("omega_ratio", "p_psi", "p_phi")),
                d["reading"], self.periods)
            source = (f"kt.sequence_profile({values['repeat'].strip()!r}, table='olson1998',"
                      f" units=kt.Units.dna(force_pN={values['force_pN'].strip()}))"
                      if values["repeat"].strip() else
                      f"kt.FourierModulus.from_samples(<{values['profile_file'].strip()}>,"
                      " omega)")
            header = [
                f"kirchtaylor explorer: strobe map of Rod(RodParameters(p_psi, p_phi), {source})",
                f"profile={d['profile']!r}, n_harmonics={d['n_harmonics']}, "
                + ", ".join(f"{k}={d[k]!r}" for k in ("omega_ratio", "p_psi", "p_phi",
                                                      "force", "reading")),
                f"omega0={d['omega0']!r}, omega={d['omega']!r}, period_T={d['period_T']!r}"
                " (E(s) = 1 + sum_k a_k cos(k omega s) + b_k sin(k omega s),"
                " T = 2 pi / omega)",
                f"cos_coeffs a_k={d['cos_coeffs']!r}, sin_coeffs b_k={d['sin_coeffs']!r}"]
        header += [
            f"periods={self.periods}, map orbits={self.n_orbits} on a grid over view"
            f" theta in [{view[0]!r}, {view[1]!r}], P_theta in [{view[2]!r}, {view[3]!r}];"
            + (" map points thinned to one per screen cell (see the status)" if self.thinned
               else " every map point"),
            "units: k the period index (point k at s = k T), s the paper's scaled arc length,"
            " theta in radians, P_theta in the paper's scaled units",
        ]
        png_text = {"Title": self.map_figure.title.text, "Software": "kirchtaylor explorer",
                    "Parameters": json.dumps({**d, "orbits": self.n_orbits,
                                              "view": list(view), "thinned": self.thinned}),
                    "Units": header[-1]}
        self.meta.text = json.dumps({"stem": stem, "period_T": d["period_T"],
                                     "header": header, "png_text": png_text, **d})

    def rod_value(self, parameter: str) -> float | None:
        """The current rod's ``omega_ratio`` or ``alpha`` (as the branch panel reads it);
        None for "off"."""
        return float(self.inputs[parameter].value) if parameter in BRANCH_SPAN else None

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
        profile = profile_label(values)
        self._lock_profile_fields(values)
        if (rod, periods, n, profile) == (self.rod, self.periods, self.n_orbits, self.profile):
            return
        self.rod, self.periods, self.n_orbits, self.profile = rod, periods, n, profile
        self.recompute()
        self._sync()

    def _lock_profile_fields(self, values: Mapping[str, str]) -> None:
        """A repeat sets omega and the profile (omega/omega0 and alpha are not used); a
        profile file takes omega/omega0 but not alpha."""
        repeat, path = values["repeat"].strip(), values["profile_file"].strip()
        self.inputs["omega_ratio"].disabled = bool(repeat)
        self.inputs["alpha"].disabled = bool(repeat or path)

    def recompute(self) -> None:
        """Everything that depends on the rod: map, seeded orbits, fixed points, branches."""
        d = describe(self.rod, self.periods, self.inputs["reading"].value, self.profile)
        what = (f"alpha = {_short(d['alpha'])}" if self.profile == "cosine" else
                f"{self.profile}, {d['n_harmonics']} harmonics")
        self.map_figure.title.text = (
            f"omega/omega0 = {_short(d['omega_ratio'])}, {what},"
            f" P_psi = {_short(d['p_psi'])}, P_phi = {_short(d['p_phi'])}"
            f" ({d['reading']} reading)\nN = {self.periods} periods: points at s = 2 pi k/omega,"
            f" k = 0..N, T = {_short(d['period_T'])}")
        self.branch_span.location = self.rod_value(self.branch_parameter)
        self._start_map()
        if self.seeds:
            self._submit("seeds", self._seeds_job, self.rod, self.periods, dict(self.seeds))
        if self.selected is not None:
            self._submit("rod", self._rod_job, self.rod, self.seeds[self.selected])
        if self.fixed_toggle.active:
            self._submit("fixed", self._fixed_job, self.rod)
        else:
            self._cancel("fixed", "branches")

    def _cancel(self, *kinds: str) -> None:
        with self._lock:
            for kind in kinds:
                self._gen[kind] += 1
                self._flags[kind].set()
                self._busy.pop(kind, None)
        self._show_status()

    def stop(self) -> None:
        """Stop every computation at its next step; what was shown stays."""
        with self._lock:
            for kind in _KINDS:
                self._flags[kind].set()
        self._show_status()

    def seed(self, theta: float, p_theta: float, *, select: bool = True) -> None:
        """Seed an orbit at ``(theta, P_theta)``: it gets its own colour and (``select``) is
        selected."""
        if not (math.isfinite(theta) and math.isfinite(p_theta)):
            return
        if not 0 < theta < math.pi:  # a panned view can show the poles and beyond
            self._say(f"seed: theta must be in (0, pi), but it is {theta:.6g}")
            return
        sid = self._next_id
        self._next_id += 1
        self.seeds[sid] = (float(theta), float(p_theta))
        xy = self.seeds[sid]
        rod_gen, rod_flag = None, self._flags["rod"]
        if select:
            self.selected = sid
            with self._lock:  # this rod replaces the one shown or being computed
                self._gen["rod"] += 1
                self._flags["rod"].set()
                self._flags["rod"] = rod_flag = threading.Event()
                rod_gen = self._gen["rod"]

        # NOTE: the rod after the strobe points, in the same job: computed and drawn beside
        # them it delayed the points in the browser from 0.2 s to 0.5-0.6 s (300 periods).
        def points_then_rod(kind: str, gen: int, rod: Rod, periods: int) -> None:
            self._seeds_job(kind, gen, rod, periods, {sid: xy})
            # the list after the points too: its re-layout in the browser delayed them
            self._update(kind, gen, partial(self._refresh_list, sid))
            if rod_gen is not None and self._current("rod", rod_gen):
                with cancellable(rod_flag):
                    self._rod_job("rod", rod_gen, rod, xy)
        # one more seed does not cancel those in flight (a new rod does)
        self._submit("seeds", points_then_rod, self.rod, self.periods, cancel=False)
        self._sync()

    def seed_typed(self) -> None:
        """Seed the orbit whose coordinates are typed in the seed fields."""
        try:
            t = float(self.seed_theta.value)
            q = float(self.seed_p.value)
        except ValueError:
            self._say(f"seed: theta and P_theta must be numbers, but they are"
                      f" {self.seed_theta.value!r} and {self.seed_p.value!r}")
            return
        if not (math.isfinite(t) and math.isfinite(q)):
            self._say("seed: theta and P_theta must be finite")
            return
        self._say("")
        self.seed(t, q)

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
        self._sync()

    def clear_seeds(self) -> None:
        """Remove every seeded orbit."""
        self._cancel("seeds", "rod")
        self.seeds.clear()
        self.selected = None
        self.seed_source.data = {"theta": [], "p_theta": [], "orbit": [], "k": [],
                                 "colour": []}
        self._refresh_list()
        self._clear_rod()
        self._sync()

    def select(self, sid: int | None) -> None:
        """Show seeded orbit ``sid``'s rod in 3D and its theta(s)."""
        if sid is None or sid not in self.seeds or sid == self.selected:
            return
        self.selected = sid
        self.orbit_list.value = str(sid)
        self._submit("rod", self._rod_job, self.rod, self.seeds[sid])
        self._sync()

    def zoom(self, theta0: float, theta1: float, p0: float, p1: float) -> None:
        """Recompute the map in the box ``[theta0, theta1] x [p0, p1]`` (same number of
        orbits in a smaller region: higher density); `back` returns."""
        t0, t1 = sorted((float(theta0), float(theta1)))
        q0, q1 = sorted((float(p0), float(p1)))
        if not (t1 - t0 > 1e-9 and q1 - q0 > 1e-9):
            return
        self.views.append((t0, t1, q0, q1))
        self._new_view()

    def back(self) -> None:
        """The view before the last zoom."""
        if len(self.views) > 1:
            self.views.pop()
            self._new_view()

    def reset(self) -> None:
        """The full map."""
        self.views = [FULL_VIEW]
        self._new_view()

    def _new_view(self) -> None:
        self._start_map()
        self._show_fixed_in_view()
        if self.fixed_toggle.active and self._fixed_found:
            self._start_branches()  # of the fixed points in the new view
        self._sync()

    def show_fixed(self, on: bool) -> None:
        """Overlay the symmetric period-1 points with their stability (and their branches),
        or hide them."""
        self.fixed_renderer.visible = bool(on)
        if on:
            self._submit("fixed", self._fixed_job, self.rod)
        else:
            self._cancel("fixed", "branches")
            self.branch_source.data = {k: [] for k in self.branch_source.data}
        self._sync()

    def colour_by(self, mode: str) -> None:
        """Colour the map by ``"orbit"``, ``"fli"`` or ``"megno"`` (computed on demand, on
        the fixed scales of `indicator_scale`)."""
        if mode not in ("orbit", "fli", "megno"):
            raise ValueError(f"mode must be 'orbit', 'fli' or 'megno', but it is {mode!r}")
        self.colour = mode
        if mode != "orbit" and self._indicator_values is None:
            self._start_indicators()
        self._recolour()
        self._sync()

    def branches_in(self, parameter: str) -> None:
        """Show the branches against ``"omega_ratio"`` or ``"alpha"``, or none (``"off"``)."""
        if parameter not in BRANCH_CHOICES:
            raise ValueError(f"parameter must be one of {BRANCH_CHOICES}, but it is"
                             f" {parameter!r}")
        self.branch_parameter = parameter
        self.branch_figure.xaxis.axis_label = _LABELS.get(parameter, "")
        self.branch_span.location = self.rod_value(parameter)
        self.branch_source.data = {k: [] for k in self.branch_source.data}
        if parameter == "off":
            self._cancel("branches")
        elif self.fixed_toggle.active and self._fixed_found:
            self._start_branches()
        self._sync()

    def set_parameter(self, value: float) -> None:
        """Set the branch panel's parameter (omega/omega0 or alpha) to ``value`` (a click
        there): the map and everything else are recomputed for it."""
        if not math.isfinite(value) or self.branch_parameter not in BRANCH_SPAN:
            return
        self.inputs[self.branch_parameter].value = f"{value:.6g}"

    def _start_indicators(self) -> None:
        self._submit("indicators", self._indicators_job, self.rod, self.periods,
                     self._map_seeds)

    def _start_branches(self) -> None:
        if self.branch_parameter not in BRANCH_SPAN:
            return
        if self.profile != "cosine" and (self.branch_parameter == "alpha"
                                         or self.profile.startswith("repeat")):
            self._say(f"branches in {_LABELS[self.branch_parameter]}: not for a"
                      f" {self.profile.split()[0]} profile (its field does not set the rod)")
            return
        t0, t1, _, _ = self.views[-1]
        inside = [o for o in self._fixed_found if t0 <= float(o.theta) <= t1]
        # island centres first, then the saddles, those nearest the view's middle first
        mid = (t0 + t1) / 2
        inside.sort(key=lambda o: (o.stability != "elliptic", abs(float(o.theta) - mid)))
        self.branch_source.data = {k: [] for k in self.branch_source.data}
        self._submit("branches", self._branches_job, self.rod, self.branch_parameter,
                     self.rod_value(self.branch_parameter), inside[:MAX_BRANCHES])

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
        self.thinned = self.n_orbits * (self.periods + 1) > THIN_ABOVE
        self._indicator_values = None
        self.map_renderer.glyph.fill_alpha = 0.25  # the old map, faded, until the new one
        self._done_text = ""
        self._progress("map", f"computing map: 0/{self.periods} periods", 0.0)
        self._submit("map", self._map_job, self.rod, self.periods, self._map_seeds,
                     Thinner(view) if self.thinned else None)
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
        else:
            lo, hi, marks = indicator_scale(self.colour, self.periods)
            self.mapper.low, self.mapper.high = lo, hi
            self.colorbar.ticker.ticks = list(marks)
            self.colorbar.major_label_overrides = {float(k): v for k, v in marks.items()}
        self.colorbar.visible = not by_orbit
        self.colorbar.title = {"orbit": "", "fli": "FLI", "megno": "MEGNO"}[self.colour]
        ids = np.asarray(self.map_source.data["orbit"], dtype=int)
        self.map_source.data["c"] = self._colour_values(ids)

    def _map_chunk(self, first: bool, block: dict[str, np.ndarray], k: int, text: str,
                   final: bool) -> None:
        t = time.perf_counter()
        block["c"] = self._colour_values(block["orbit"])
        if first:
            self.timings["map_update"] = 0.0
            self.map_source.data = block
            self.map_renderer.glyph.fill_alpha = 0.8
        else:
            self.map_source.stream(block)
        if final:
            self._busy.pop("map", None)
            self._done_text = text
            self._show_status()
        else:
            self._progress("map", text, k / self.periods)
        # the page's own cost: building and serialising the change (sent after this returns)
        self.timings["map_update"] += time.perf_counter() - t
        if final:
            self.timings_div.text = json.dumps(self.timings)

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

    def _show_fixed_in_view(self) -> None:
        t0, t1, p0, p1 = self.views[-1]
        found = [o for o in self._fixed_found
                 if t0 <= float(o.theta) <= t1 and p0 <= float(o.p_theta) <= p1]
        self.fixed_source.data = {
            "theta": [float(o.theta) for o in found],
            "p_theta": [float(o.p_theta) for o in found],
            "stability": [o.stability for o in found],
            "colour": [_STABILITY_COLOUR[o.stability] for o in found],
            "marker": [_STABILITY_MARKER[o.stability] for o in found]}

    # ------------------------------------------------------------- jobs (executor side)
    def _chunks(self, kind: str, gen: int, rod: Rod, x0: np.ndarray,
                periods: int, thin: Thinner | None = None) -> Any:
        """Strobe ``x0`` (n, 2) chunk by chunk while the job is current. Yields the periods
        done, the new points as flat columns (NaN-free; the first block starts with the
        seeds; those ``thin`` keeps, if given), whether the block is the first,
        and how many orbits have stopped (a pole, the step budget: see `strobe`), at most
        every `SEND_EVERY` seconds."""
        ids = np.arange(len(x0))
        x = np.asarray(x0, dtype=float)
        k, first, sent = 0, True, time.perf_counter()
        held: list[dict[str, np.ndarray]] = []
        while k < periods and ids.size and self._current(kind, gen):
            m = min(CHUNK, periods - k)
            t, cpu = time.perf_counter(), time.process_time()
            sm = strobe(rod, x, m, first_period=k, method=BULK_METHOD)
            self.timings[kind] = self.timings.get(kind, 0.0) + time.perf_counter() - t
            # the process's CPU (every thread: the integration's, and the server's meanwhile)
            self.timings[f"{kind}_cpu"] = (self.timings.get(f"{kind}_cpu", 0.0)
                                           + time.process_time() - cpu)
            if not self._current(kind, gen):  # stopped inside the chunk: its points are cut
                return
            pts = np.asarray(sm.points, dtype=float)
            ks = np.arange(k, k + m + 1)
            if k > 0:
                pts, ks = pts[:, 1:], ks[1:]
            th, q = pts[..., 0].ravel(), pts[..., 1].ravel()
            good = np.isfinite(th) & np.isfinite(q)
            if thin is not None:
                good &= thin.keep(th, q)
            orb = np.repeat(ids, pts.shape[1])
            kk = np.tile(ks, ids.size)
            held.append({"theta": th[good], "p_theta": q[good], "orbit": orb[good],
                         "k": kk[good]})
            alive = sm.status == "ok"
            ids, x = ids[alive], np.asarray(sm.points, dtype=float)[alive, -1]
            k += m
            if k == periods or not ids.size or time.perf_counter() - sent >= SEND_EVERY:
                merged = {c: np.concatenate([h[c] for h in held]) for c in held[0]}
                yield k, merged, first, len(x0) - ids.size
                first, sent, held = False, time.perf_counter(), []

    def _map_job(self, kind: str, gen: int, rod: Rod, periods: int, seeds: np.ndarray,
                 thin: Thinner | None = None) -> None:
        self.timings[kind] = self.timings[f"{kind}_cpu"] = 0.0
        for k, block, first, stopped in self._chunks(kind, gen, rod, seeds, periods, thin):
            final = k == periods or stopped == len(seeds)
            text = f"map: {len(seeds)} orbits, {k}/{periods} periods"
            if not final:
                text = "computing " + text
            if thin is not None:
                text += f", {thin.kept} of {thin.offered} points shown (one per screen cell)"
            if stopped:
                text += f", {stopped} stopped early"
            if final:
                text += f" ({self.timings[kind]:.3f} s of integration)"
            self._update(kind, gen, partial(self._map_chunk, first, block, k, text, final))

    def _seeds_job(self, kind: str, gen: int, rod: Rod, periods: int,
                   seeds: dict[int, tuple[float, float]]) -> None:
        for sid, xy in seeds.items():
            self.timings[kind] = self.timings[f"{kind}_cpu"] = 0.0
            thin = Thinner(self.views[-1]) if periods + 1 > THIN_ABOVE else None
            for k, block, first, _ in self._chunks(kind, gen, rod, np.array([xy]), periods,
                                                   thin):
                block["orbit"] = np.full(block["orbit"].shape, sid)
                self._update(kind, gen, partial(self._seed_chunk, sid, first, block))
                text = f"seeded orbit {sid}: {k}/{periods} periods"
                if thin is not None:
                    text += f", {thin.kept} of {thin.offered} points shown"
                self._update(kind, gen, partial(self._progress, kind, text))

    def _fixed_job(self, kind: str, gen: int, rod: Rod) -> None:
        t = time.perf_counter()
        # a profile with sine terms (a repeat, say) has no reversing symmetry: Newton from
        # a grid of seeds instead of the symmetric search
        method: Literal["symmetric", "grid"] = "symmetric" if rod.is_even else "grid"
        found = [o for o in find_fixed_points(rod, 1, method=method) if o.converged]
        self.timings[kind] = time.perf_counter() - t

        def show() -> None:
            self._fixed_found = found
            self._show_fixed_in_view()
            self._start_branches()
        self._update(kind, gen, show)

    def _branches_job(self, kind: str, gen: int, rod: Rod, parameter: str, value: float,
                      starts: list[Any]) -> None:
        span = BRANCH_SPAN[parameter]
        lo, hi = value - span, value + span
        if parameter == "omega_ratio":
            lo = max(lo, 0.05)
        else:
            lo, hi = max(lo, 0.0), min(hi, 0.95)
        t = time.perf_counter()
        for j, start in enumerate(starts):
            for end in (lo, hi):
                if not self._current(kind, gen) or abs(end - value) < 1e-9:
                    continue
                br = continuation(rod, start, [value, end], parameter=parameter,
                                  max_step=span / BRANCH_STEPS)
                if not self._current(kind, gen):
                    return
                xs = np.asarray(br.omega_ratio if parameter == "omega_ratio" else br.values,
                                dtype=float)
                data = {"x": xs, "theta": np.asarray(br.theta, dtype=float),
                        "colour": [_STABILITY_COLOUR.get(str(s), "#777777")
                                   for s in br.stability],
                        "stability": [str(s) for s in br.stability],
                        "branch": np.full(xs.shape, j)}
                self._update(kind, gen, partial(self.branch_source.stream, data))
            text = f"branches: {j + 1} of {len(starts)} fixed points continued"
            self._update(kind, gen, partial(self._progress, kind, text, (j + 1) / len(starts)))
        self.timings[kind] = time.perf_counter() - t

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


class _OneLineWebsocketErrors(logging.Filter):
    """A websocket connection refused in Bokeh's handshake (a malformed or forged session
    token, a missing subprotocol) is one log line, not tornado's traceback: anyone who can
    reach the port can send one, and the server stays up either way."""

    def filter(self, record: logging.LogRecord) -> bool:
        if record.exc_info and str(record.msg).startswith("Uncaught exception") and any(
                "/ws" in str(a) for a in (record.args or ())):
            exc = record.exc_info[1]
            record.msg = "refused a websocket connection: bad session token or handshake (%s: %s)"
            record.args = (type(exc).__name__, str(exc).splitlines()[0] if str(exc) else "")
            record.exc_info = None
            record.exc_text = None
        return True


def _quiet_websocket_errors() -> None:
    log = logging.getLogger("tornado.application")
    if not any(isinstance(f, _OneLineWebsocketErrors) for f in log.filters):
        log.addFilter(_OneLineWebsocketErrors())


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

    A page's URL query sets its state (see `parse_query`), and the page keeps its URL up to
    date, so a reload or a copied link shows the same map, view and seeds.

    Returns
    -------
    bokeh.server.server.Server
        Its ``port`` is the port it listens on. BokehJS is served by the server itself
        (no CDN), so the page works offline.
    """
    import sys

    from bokeh.application import Application
    from bokeh.application.handlers.function import FunctionHandler
    from bokeh.server.server import Server

    # NOTE: past its first slice (`kirchtaylor.engine.runner.SLICE_SECONDS`, never reached
    # by a 100-period chunk of an ordinary map) the stop flag is read by a Python step
    # callback, so a long propagation (a pathological rod) takes the GIL at every Taylor
    # step. When every propagation did (before the slice), with CPython's default 5 ms
    # switch interval the server's event loop waited up to 5 ms for each of its many GIL
    # acquisitions, and a page opened during a 100000-period orbit was shown only when the
    # orbit had ended (85 s at a load of 19 on 2 cores); at 0.2 ms it was shown after 8.6 s.
    # Process-wide: the explorer's server is the process's work.
    sys.setswitchinterval(min(sys.getswitchinterval(), SWITCH_INTERVAL))
    address = "127.0.0.1"
    _quiet_websocket_errors()
    if port == 0:
        port = _free_port(address)
    def page(doc: Any) -> None:
        ctx = doc.session_context
        query = ctx.request.arguments if ctx is not None and ctx.request is not None else {}
        e = Explorer(doc, settings=settings, query=query)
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

    pages: list[Explorer] = []
    server = make_server(port, on_page=pages.append)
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
        # running integrations end at their next step, so the worker threads (joined at
        # exit) let the process go at once
        for e in pages:
            e.close()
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
        for e in self.pages:
            e.close()
        self._loop.add_callback(self._loop.stop)
        self._thread.join(30)
