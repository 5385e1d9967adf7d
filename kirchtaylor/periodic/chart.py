"""The resonance chart: the loci of folds, period doublings and the 1:3 / 1:4 resonances of
the symmetric period-1 orbits in the (omega/omega0, alpha) plane, shaded by how far the
helix-born orbit departs from the helix.
"""

from __future__ import annotations

import csv
import io
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import (
    BadTypeError,
    check_choice,
    check_finite,
    check_flag,
    check_instance,
    check_range,
    short_repr,
)
from ..engine.compiled import checkout, pack_pars, spec_for
from ..engine.fp import resolve_fp
from ..io.atomic import write_text, write_with
from ..model.rod import Rod
from .branches import Bifurcation, Branch, continuation, period_doubling_branch
from .fixed_points import find_fixed_points
from .loci import LOCUS_KINDS, Locus, locus, resonance_points

__all__ = ["Chart", "HarmonicResonance", "axis_roots", "chart", "max_deviation",
           "resonance_table"]

#: omega/omega0 of the paper's nine panels of Fig. 1 (marked on the line alpha = 0.1).
PAPER_RATIOS = (0.60, 0.82, 0.85, 0.90, 0.92, 1.00, 1.20, 1.60, 2.00)
_THETA_WINDOW = (0.3, 2.75)  # orbits nearer the poles swing too fast to follow cheaply


def axis_roots(omega_range: tuple[float, float] = (0.2, 5.0)) -> dict[str, list[float]]:
    """Where the helix's tongues are rooted on the ``alpha = 0`` axis, by kind.

    At ``alpha = 0`` the strobe map is the flow over one period ``T = 2 pi/omega`` of the
    homogeneous rod, whose helix oscillates at omega0: its monodromy has the trace ``2
    cos(2 pi omega0/omega)``. The trace is 2 at ``omega/omega0 = 1/n`` (the direct forcing
    resonates with the n-th harmonic: the primary resonance n = 1 and the superharmonic
    ones), -2 at ``2/(2n + 1)`` (parametric resonances, 2 omega0/n for odd n), -1 at
    ``3/(3n + 1)`` and ``3/(3n + 2)``, and 0 at ``4/(2n + 1)``.
    """
    lo, hi = check_range("omega_range", omega_range)
    if not lo > 0:
        raise ValueError(f"omega_range must be (low, high) with 0 < low < high, but it is"
                         f" {omega_range!r}")
    out: dict[str, list[float]] = {k: [] for k in ("fold", "period-doubling", "1:3", "1:4")}
    for n in range(0, 200):
        for kind, ws in (("fold", [1 / n] if n else []),
                         ("period-doubling", [2 / (2 * n + 1)]),
                         ("1:3", [3 / (3 * n + 1), 3 / (3 * n + 2)]),
                         ("1:4", [4 / (2 * n + 1)])):
            out[kind] += [w for w in ws if lo <= w <= hi]
    return {k: sorted(set(v)) for k, v in out.items()}


@dataclass(frozen=True)
class HarmonicResonance:
    """One harmonic of a profile beside the chart's nearest root (`resonance_table`).

    Attributes
    ----------
    k : int
        The harmonic (frequency ``k omega``).
    amplitude : float
        ``sqrt(c_k^2 + d_k^2)``: its share of the variation of E.
    ratio : float
        ``k omega / omega0``.
    kind : str
        The kind of the nearest root of the chart on the axis alpha = 0 (`axis_roots`):
        "fold" (``omega0 / n``), "period-doubling" (``2 omega0 / (2n + 1)``), ...
    root : float
        That root, in units of omega0.
    distance : float
        ``ratio / root - 1``: how far the harmonic is from it, relatively.
    """

    k: int
    amplitude: float
    ratio: float
    kind: str
    root: float
    distance: float


def resonance_table(rod: Rod, *, kinds: tuple[str, ...] = ("fold", "period-doubling"),
                    ) -> list[HarmonicResonance]:
    """Each harmonic of ``rod``'s profile, its frequency in units of omega0 and the
    nearest root of the resonance chart among ``kinds`` (keys of `axis_roots`).

    A cosine profile of frequency ``w`` is the chart's setting: its tongues are rooted at
    ``w / omega0`` in the roots of `axis_roots`. Each harmonic of a Fourier profile is
    such a cosine, of amplitude ``sqrt(c_k^2 + d_k^2)``, so a harmonic with a sizeable
    amplitude next to a root marks a resonance of the profile (a fold at ``omega0 / n``,
    a period doubling at ``2 omega0 / (2n + 1)``).

    Raises
    ------
    ValueError
        For a homogeneous rod or an unknown kind.
    """
    from ..model.profiles import CosineModulus

    check_instance("rod", rod, Rod, "a Rod")
    known = tuple(axis_roots((0.5, 1.0)))  # every kind (the range only selects roots)
    if isinstance(kinds, (str, bytes)) or not isinstance(kinds, (tuple, list)):
        raise BadTypeError(f"kinds must be a tuple of names among {known}, but it is"
                           f" {short_repr(kinds, 60)} instead")
    if not kinds:
        raise ValueError(f"kinds must name at least one of {known}, but it is empty")
    for kind in kinds:
        check_choice("kinds", kind, known)
    m = rod.modulus
    if m is None:
        raise ValueError("rod must have a profile: a homogeneous rod has no harmonics")
    if isinstance(m, CosineModulus):
        amps = [m.alpha]
    else:
        amps = [math.hypot(c, d) for c, d in zip(m.cos_coeffs, m.sin_coeffs, strict=True)]
    rows = []
    for k, amp in enumerate(amps, 1):
        ratio = k * m.omega / rod.omega0
        roots = axis_roots((1e-9, max(3 * ratio, 5.0)))
        cands = [(abs(r / ratio - 1), kind, r) for kind in kinds for r in roots[kind]]
        _, kind, r = min(cands)
        rows.append(HarmonicResonance(k, amp, ratio, kind, r, ratio / r - 1))
    return rows


def max_deviation(rod: Rod, theta_line: float, line: str = "0", order: int = 1, *,
                  n_samples: int = 200, tol: float | None = None) -> float:
    """``max over s of |theta(s) - theta0|`` on the symmetric orbit through ``(theta_line,
    0)`` at ``s = 0`` (line "0") or ``s = T/2``: half of the orbit's period is enough, the
    other half is its mirror image."""
    fp = resolve_fp(float)
    spec = spec_for(rod, "map", fp, tol)
    if rod.period is None:
        raise ValueError("a homogeneous rod has no period")
    s0 = 0.0 if line == "0" else rod.period / 2
    grid = s0 + np.linspace(0.0, order * rod.period / 2, n_samples)
    with checkout(spec, s0, [theta_line, 0.0], pack_pars(rod, rod.omega)) as ta:
        res = ta.propagate_grid(grid, max_steps=200_000)
    th = np.asarray(res[-1])[:, 0]
    if len(th) < n_samples:
        return math.nan
    return float(np.abs(th - rod.theta0).max())


@dataclass(frozen=True)
class Chart:
    """The resonance chart (see `chart`).

    Attributes
    ----------
    loci : tuple of Locus
        Each followed in (omega/omega0, alpha) from a bifurcation on the line ``alpha_line``.
    seeds : tuple of Bifurcation
        The one-parameter bifurcations and resonance points found on that line.
    branches : tuple of Branch
        The omega branches on the line that the seeds came from.
    shade_omega, shade_alpha : ndarray, shapes (n_w,), (n_a,)
        The shading grid.
    shade : ndarray, shape (n_a, n_w)
        max |theta - theta0| along the rod on the helix-born orbit (followed in alpha from
        the helix at alpha = 0); NaN where it has met a fold in alpha and is gone.
    alpha_line : float
        The line the seeds were found on.
    omega_range, alpha_range : (float, float)
        The chart's window.
    rod : Rod
        The rod of the chart (its alpha and omega are the axes).
    timings : dict
        Seconds per stage.
    status, message
        "ok", or "partial" when some locus ended early (its message says why).
    """

    rod: Rod = field(repr=False)
    alpha_line: float
    omega_range: tuple[float, float]
    alpha_range: tuple[float, float]
    seeds: tuple[Bifurcation, ...]
    loci: tuple[Locus, ...]
    branches: tuple[Branch, ...] = field(repr=False)
    shade_omega: np.ndarray = field(repr=False)
    shade_alpha: np.ndarray = field(repr=False)
    shade: np.ndarray = field(repr=False)
    timings: dict[str, float]
    status: str
    message: str

    @property
    def ok(self) -> bool:
        """Every locus ended well."""
        return self.status == "ok"

    def crossings(self, alpha: float) -> list[tuple[str, float, float]]:
        """``(kind, omega/omega0, theta_line)`` where the loci cross ``alpha``, refined on
        the bordered system (`Locus.at`)."""
        out = [(loc.kind, w, t) for loc in self.loci for w, t, _ in loc.at(alpha)]
        return sorted(out, key=lambda p: p[1])

    def plot(self, ax: Any = None) -> Any:
        """Draw the chart on ``ax`` (a new figure when None); returns the axes."""
        from ..present.figures import plot_chart

        return plot_chart(self, ax, marks=PAPER_RATIOS, roots=axis_roots(self.omega_range))

    def save(self, path: str | Path) -> list[Path]:
        """Write the figure (``path`` with .png and .pdf) and its data (.npz, and
        ``_loci.csv`` / ``_codim2.csv`` beside it); returns the paths."""
        from ..present.figures import figure, save

        p = Path(path)
        fig = figure(figsize=(10, 7))
        self.plot(fig.add_subplot(111))
        out = save(fig, p, pdf=True, dpi=150)
        arrays: dict[str, Any] = {"shade_omega": self.shade_omega,
                                  "shade_alpha": self.shade_alpha, "shade": self.shade}
        for i, loc in enumerate(self.loci):
            arrays[f"locus{i}_{loc.kind}"] = np.c_[loc.omega_ratio, loc.values, loc.theta,
                                                   loc.trace]
        write_with(p.with_suffix(".npz"), lambda tmp: np.savez_compressed(tmp, **arrays))
        out.append(p.with_suffix(".npz"))
        rows = [(i, loc.kind, f"{w:.10g}", f"{a:.10g}", f"{t:.10g}", f"{tr:.12g}")
                for i, loc in enumerate(self.loci)
                for w, a, t, tr in zip(loc.omega_ratio, loc.values, loc.theta, loc.trace,
                                       strict=True)]
        out.append(_csv(p.with_name(p.stem + "_loci.csv"),
                        ("locus", "kind", "omega_ratio", "alpha", "theta_line", "trace"), rows))
        rows2 = [(i, loc.kind, c.kind, f"{c.omega_ratio:.12g}", f"{c.value:.12g}",
                  f"{c.theta:.12g}", f"{c.residual:.3g}", c.status)
                for i, loc in enumerate(self.loci) for c in loc.codim2]
        out.append(_csv(p.with_name(p.stem + "_codim2.csv"),
                        ("locus", "locus_kind", "kind", "omega_ratio", "alpha", "theta_line",
                         "residual", "status"), rows2))
        return out


def _csv(path: Path, header: tuple[str, ...], rows: list[Any]) -> Path:
    fh = io.StringIO(newline="")
    w = csv.writer(fh)
    w.writerow(header)
    w.writerows(rows)
    return write_text(path, fh.getvalue())  # under a temporary name, then renamed


def _on_branches(branches: list[Branch], w: float, theta: float) -> bool:
    """Whether (w, theta) lies on one of the branches already followed."""
    for br in branches:
        ws, ts = br.omega_ratio, br.theta_line
        for i in range(len(ws) - 1):
            if (ws[i] - w) * (ws[i + 1] - w) <= 0 and ws[i] != ws[i + 1]:
                t = ts[i] + (ts[i + 1] - ts[i]) * (w - ws[i]) / (ws[i + 1] - ws[i])
                if abs(t - theta) < 1e-3:
                    return True
    return False


def seed_branches(rod: Rod, seed_ratios: list[float], omega_range: tuple[float, float],
                   max_step: float) -> list[Branch]:
    branches: list[Branch] = []
    for w in seed_ratios:
        r = rod.with_omega_ratio(w)
        for po in find_fixed_points(r, theta_range=_THETA_WINDOW, n_grid=300):
            if not po.converged or po.theta_line is None:
                continue
            if _on_branches(branches, w, float(po.theta_line)):
                continue
            for end in omega_range:
                branches.append(continuation(r, po, [w, end], max_step=max_step))
    return branches


def _period2_seeds(branches: list[Branch], kinds: tuple[str, ...],
                   omega_range: tuple[float, float], max_step: float) -> list[Bifurcation]:
    """Folds and period doublings of the period-2 branches born at the period doublings."""
    out: list[Bifurcation] = []
    done: list[Bifurcation] = []
    for br in branches:
        for pd in br.period_doublings:
            if any(abs(pd.omega_ratio - q.omega_ratio) < 1e-7 for q in done):
                continue
            done.append(pd)
            w = pd.omega_ratio
            rng = [max(omega_range[0], 0.75 * w), min(omega_range[1], 1.3 * w)]
            d = period_doubling_branch(br, pd, rng, max_step=max_step * w / 2)
            out += [b for b in d.bifurcations
                    if b.kind in kinds and b.kind in ("fold", "period-doubling")]
    return out


def _dedupe(bifs: list[Bifurcation]) -> list[Bifurcation]:
    kept: list[Bifurcation] = []
    for b in bifs:
        if not any(b.kind == q.kind and b.order == q.order
                   and abs(b.omega_ratio - q.omega_ratio) < 1e-7
                   and abs(b.theta_line - q.theta_line) < 1e-5 for q in kept):
            kept.append(b)
    return sorted(kept, key=lambda b: b.omega_ratio)


def _shading(rod: Rod, ws: np.ndarray, alphas: np.ndarray) -> np.ndarray:
    """max |theta - theta0| of the helix-born orbit on the grid: each column followed in
    alpha from the helix at alpha = 0 until its first fold in alpha."""
    out = np.full((len(alphas), len(ws)), np.nan)
    a_hi = float(alphas.max())
    for j, w in enumerate(ws):
        r0 = rod.with_omega_ratio(float(w)).with_alpha(0.0)
        br = continuation(r0, rod.theta0, [0.0, a_hi], parameter="alpha",
                          max_step=0.05, max_points=400)
        v = br.values
        if len(v) < 2:
            continue
        # the part of the branch before alpha first turns back
        stop = np.nonzero(np.diff(v) <= 0)[0]
        n = int(stop[0]) + 1 if len(stop) else len(v)
        dev = np.array([max_deviation(br.rod_at(float(a)), float(t))
                        for a, t in zip(v[:n], br.theta_line[:n], strict=True)])
        inside = alphas <= v[n - 1]
        out[inside, j] = np.interp(alphas[inside], v[:n], dev)
    return out


def chart(rod: Rod | None = None, *, omega_range: tuple[float, float] = (0.2, 5.0),
          alpha_range: tuple[float, float] = (0.0, 0.66), alpha_line: float = 0.1,
          quick: bool = False, kinds: tuple[str, ...] = ("fold", "period-doubling", "1:3",
                                                         "1:4"),
          shade_grid: tuple[int, int] | None = None, period2: bool | None = None,
          progress: bool = False) -> Chart:
    """The resonance chart of the symmetric period-1 orbits in the (omega/omega0, alpha)
    plane.

    Parameters
    ----------
    rod : Rod, optional
        Constants and a cosine profile (default: the paper's, ``Rod.paper``); its alpha and
        omega are replaced.
    omega_range, alpha_range : (float, float)
        The plane covered (alpha from 0 to 0.66, the largest DNA value the paper quotes).
    alpha_line : float
        Where the loci are seeded: every symmetric period-1 orbit found (theta in (0.3,
        2.75)) at a few frequencies on this line is continued in omega across the range,
        and every fold, period doubling and 1:3 / 1:4 point met is followed as a locus.
    quick : bool
        Fewer seeds, larger steps and a coarse shading grid (a preview in seconds).
    kinds : tuple of str
        Which loci (among `kirchtaylor.LOCUS_KINDS`).
    shade_grid : (int, int), optional
        ``(n_omega, n_alpha)`` of the shading (default (60, 34), quick (16, 10)).
    period2 : bool, optional
        Also the fold and period-doubling loci of the period-2 orbits born at each period
        doubling on the seed line (`kirchtaylor.period_doubling_branch`); default: not in
        quick mode.
    progress : bool
        Print one line per stage.

    Returns
    -------
    Chart
        ``.save(path)`` writes the figure with its data; ``status`` is "partial" when a
        locus ended early (a pole, the corrector failing), with its message.

    Notes
    -----
    Loci not met on the seed line (a tongue entirely above or below it, a family of orbits
    outside the theta window) are not on the chart; the brute-force grid of
    validation/chart.py checks what the seeds miss. Where the loci reach ``alpha = 0`` they
    end on the roots of `axis_roots` (the primary resonance at omega0, the parametric ones
    at ``2 omega0/n``, ...), or on orbits far from the helix whose oscillation frequency
    matches omega.

    Examples
    --------
    >>> ch = chart(quick=True, omega_range=(0.8, 1.0), kinds=("fold",),
    ...            shade_grid=(2, 2))                                    # doctest: +SKIP
    """
    if rod is None:
        rod = Rod.paper(alpha=check_finite("alpha_line", alpha_line))
    check_instance("rod", rod, Rod, "a Rod or None")
    w_lo, w_hi = check_range("omega_range", omega_range)
    a_lo, a_hi = check_range("alpha_range", alpha_range)
    alpha_line = check_finite("alpha_line", alpha_line)
    quick, progress = check_flag("quick", quick), check_flag("progress", progress)
    if period2 is not None:
        period2 = check_flag("period2", period2)
    if isinstance(kinds, (str, bytes)) or not hasattr(kinds, "__iter__"):
        raise BadTypeError(f"kinds must be a tuple of names among {LOCUS_KINDS}, but it is"
                           f" {short_repr(kinds, 60)}")
    for k in kinds:
        check_choice("kinds", k, LOCUS_KINDS)
    if not 0 < w_lo < w_hi:
        raise ValueError(f"omega_range must be (low, high) with 0 < low < high, but it is"
                         f" {omega_range!r}")
    if not 0 <= a_lo < a_hi < 1:
        raise ValueError(f"alpha_range must be (low, high) with 0 <= low < high < 1, but it"
                         f" is {alpha_range!r}")
    if not a_lo <= alpha_line <= a_hi:
        raise ValueError(f"alpha_line must lie in alpha_range, but it is {alpha_line!r}")
    for k in kinds:
        if k not in LOCUS_KINDS:
            raise ValueError(f"kinds must be among {LOCUS_KINDS}, but it holds {k!r}")
    nw, na = shade_grid if shade_grid is not None else ((16, 10) if quick else (60, 34))
    rod = rod.with_alpha(alpha_line)
    timings: dict[str, float] = {}

    def say(text: str) -> None:
        if progress:
            print(f"[chart] {text}", flush=True)

    # NOTE: the shading first: it needs only the alpha-continuation and map integrators,
    # so on a cold cache the periodic-orbit integrators the seeds need are compiled by the
    # time they are needed, or already in heyoka's disk cache when a process beside this
    # one (the main job's island centres) compiles them at the same moment
    t0 = time.perf_counter()
    ws = np.geomspace(w_lo, w_hi, nw) * (1 + 1e-3)  # off the exact resonances 1/n, 2/n
    ws = ws[ws < w_hi]
    alphas = np.linspace(a_lo, a_hi, na)
    shade = _shading(rod, ws, alphas)
    timings["shading"] = time.perf_counter() - t0
    say(f"shading {len(ws)} x {na} ({timings['shading']:.1f} s)")
    t0 = time.perf_counter()
    seeds_w = [w for w in ((0.6, 0.85, 1.6) if quick else
                           (0.3, 0.45, 0.6, 0.82, 0.9, 1.2, 1.6, 2.5, 4.0))
               if w_lo < w < w_hi] or [math.sqrt(w_lo * w_hi)]
    branches = seed_branches(rod, seeds_w, (w_lo, w_hi), 0.05 if quick else 0.02)
    bifs = [b for br in branches for b in br.bifurcations if b.kind in kinds]
    if period2 if period2 is not None else not quick:
        bifs += _period2_seeds(branches, kinds, (w_lo, w_hi), 0.05 if quick else 0.02)
    res_kinds = tuple(k for k in ("1:3", "1:4") if k in kinds)
    if res_kinds:
        bifs += [b for br in branches for b in resonance_points(br, res_kinds)]
    seeds = [b for b in _dedupe(bifs) if w_lo <= b.omega_ratio <= w_hi]
    timings["seed branches"] = time.perf_counter() - t0
    say(f"{len(branches)} branches on alpha = {alpha_line:g}, {len(seeds)} seeds"
        f" ({timings['seed branches']:.1f} s)")

    t0 = time.perf_counter()
    loci: list[Locus] = []
    for b in seeds:
        # a locus that crosses the line twice (e.g. the two folds joined by a cusp) is met
        # from both seeds: follow it once
        if any(_passes(loc, b, alpha_line) for loc in loci):
            continue
        loci.append(locus(b, "alpha", (a_lo, a_hi), omega_range=(w_lo, w_hi),
                          max_step=0.05 if quick else 0.02, max_points=600))
    timings["loci"] = time.perf_counter() - t0
    say(f"{len(loci)} loci ({timings['loci']:.1f} s)")

    bad = [loc for loc in loci if not loc.ok]
    status = "ok" if not bad else "partial"
    msg = "every locus left the chart" if not bad else "; ".join(
        f"{loc.kind} locus: {loc.message}" for loc in bad)
    return Chart(rod, alpha_line, (w_lo, w_hi), (a_lo, a_hi), tuple(seeds), tuple(loci),
                 tuple(branches), ws, alphas, shade, timings, status, msg)


def _passes(loc: Locus, b: Bifurcation, alpha: float) -> bool:
    """Whether ``loc`` crosses ``alpha`` at the seed ``b`` (same kind and orbit), the
    crossing refined on the bordered system."""
    if loc.kind != b.kind or loc.line != b.line or loc.order != b.order:
        return False
    if b.kind == "period-doubling":
        # each edge of a tongue is its own locus: the seed's vanishing factor says which
        j = np.asarray(b.half_jacobian, dtype=float)
        if loc.condition != ("a" if abs(j[0, 0]) <= abs(j[1, 1]) else "d"):
            return False
    return any(abs(w - b.omega_ratio) < 1e-7 and abs(t - b.theta_line) < 1e-6
               for w, t, _ in loc.at(alpha, omega_ratio=b.omega_ratio))
