"""The main job: regenerate the paper's Figs. 1-5 and the Appendix, and a report that sets
each of the paper's statements beside the computed value.

Work that several figures share is computed once: the island centres at the nine
frequencies of Fig. 1 feed Figs. 1, 2, 3 and the report; the continuation branches feed
Fig. 5 and the report.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import homogeneous
from .._checks import check_count
from ..engine.runner import progress_bar
from ..io.atomic import write_text, write_with
from ..maps.orbit import Orbit, orbit
from ..maps.strobe import BULK_METHOD, StrobeMap, strobe
from ..model.rod import Rod
from ..periodic.branches import Branch, continuation
from ..periodic.fixed_points import PeriodicOrbit, find_fixed_points, fixed_point
from ..present.appendix import appendix_report, appendix_rows
from ..present.figures import figure, plot_rod_figure, plot_strobe, save, save_rod_figure
from ..present.report_html import cell, markdown_to_html
from ..present.viewer import viewer_html

__all__ = ["FIG1_RATIOS", "INCOMPLETE", "Settings", "reproduce"]

#: The marker file a running (or killed) reproduction leaves in its folder.
INCOMPLETE = "INCOMPLETE"

#: omega/omega0 of the nine panels of Fig. 1.
FIG1_RATIOS = (0.60, 0.82, 0.85, 0.90, 0.92, 1.00, 1.20, 1.60, 2.00)
FIG2_RATIOS = (0.60, 0.82, 0.85, 0.92)  # centre of the main island
FIG3_RATIOS = (0.82, 0.85, 1.00, 1.60)  # centre of the left island
FIG4_ALPHAS = (0.0, 0.001, 0.01)  # at omega = omega0
ALPHA = 0.1
#: omega/omega0 taken as "far from resonance" for the Appendix's max |theta - theta0|.
FAR_RATIOS = (0.2, 0.3, 4.0, 5.0)
#: where a symmetric fixed point counts as a centre of an island of the figures; the
#: resonances piled up against the poles (trace ~ 2) are not islands one can see.
THETA_WINDOW = (0.3, 2.9)


@dataclass(frozen=True)
class Settings:
    """How much work each stage does (`quick` is a smoke run)."""

    map_orbits: int = 48
    map_periods: int = 300
    shape_length: float = 300.0  # arc length of the rods of Figs. 2-4
    shape_samples: int = 3001
    branch_step: float = 0.01
    evidence_ratios: tuple[float, ...] = (0.6, 1.0, 2.0)
    # NOTE: the quick chart's window still holds the paper's nine ratios (0.6 to 2); below
    # 0.5 the periods are long and the branches turn often: (0.2, 5) costs 4.9 s warm and
    # (0.5, 2.5) 2.7 s
    chart_omega: tuple[float, float] = (0.2, 5.0)  # omega/omega0 window of the chart

    @classmethod
    def quick(cls) -> Settings:
        return cls(map_orbits=10, map_periods=30, shape_length=150.0, shape_samples=401,
                   branch_step=0.05, evidence_ratios=(1.0,), chart_omega=(0.5, 2.5))


@dataclass
class Statement:
    """One statement of the paper beside the computed value."""

    key: str
    paper: str
    computed: str
    agrees: bool
    note: str = ""

    @property
    def verdict(self) -> str:
        return "agrees" if self.agrees else "differs"


@dataclass
class Job:
    """Everything the job computed, and the timing of each stage."""

    out: Path
    settings: Settings
    rod0: Rod
    centres: dict[float, list[PeriodicOrbit]] = field(default_factory=dict)
    maps: dict[float, StrobeMap] = field(default_factory=dict)
    evidence: dict[float, StrobeMap] = field(default_factory=dict)
    evidence_centres: dict[float, list[PeriodicOrbit]] = field(default_factory=dict)
    branches: dict[str, Branch] = field(default_factory=dict)
    # keyed by (family, value): ("helix", 0), ("main" or "left", omega/omega0),
    # ("resonant", alpha), ("far", omega/omega0)
    shapes: dict[tuple[str, float], Orbit] = field(default_factory=dict)
    deviations: dict[tuple[str, float], float] = field(default_factory=dict)
    statements: list[Statement] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    files: list[Path] = field(default_factory=list)
    chart: Any = None


#: What each stage of the main job reads from earlier stages (the rest are independent).
STAGE_NEEDS: dict[str, tuple[str, ...]] = {
    "appendix": (),
    "island centres": (),
    "Fig. 1 strobe maps": ("island centres",),
    "Fig. 5 branches": ("island centres",),
    "Fig. 2 shapes": ("island centres", "Fig. 5 branches"),
    "Fig. 3 shapes": ("island centres", "Fig. 5 branches"),
    "Fig. 4 shapes": (),
    "omega0 reading": (),
    "resonance chart": (),
}


#: Rough seconds of each stage on a cold heyoka cache (2 workers on 2 cores, quick and full
#: job), by which free workers pick the next stage (`kirchtaylor.jobs.stages.run_stages`).
STAGE_COSTS: dict[str, dict[str, float]] = {
    "quick": {"appendix": 0.1, "island centres": 3.8, "Fig. 1 strobe maps": 2.4,
              "Fig. 5 branches": 1.2, "Fig. 2 shapes": 2.1, "Fig. 3 shapes": 1.9,
              "Fig. 4 shapes": 2.7, "omega0 reading": 2.4, "resonance chart": 7.1},
    "full": {"appendix": 0.1, "island centres": 3.5, "Fig. 1 strobe maps": 3.9,
             "Fig. 5 branches": 1.4, "Fig. 2 shapes": 2.4, "Fig. 3 shapes": 1.9,
             "Fig. 4 shapes": 2.2, "omega0 reading": 9.3, "resonance chart": 8.3},
}


def reproduce(out: str | Path = "kirchtaylor-out", *, quick: bool = False,
              progress: bool = True, workers: int | None = None) -> Job:
    """Run the main job into ``out`` and return what it computed.

    Parameters
    ----------
    out : path
        Output folder (created).
    quick : bool
        A reduced smoke run: fewer orbits and periods, coarser continuation.
    progress : bool
        One progress bar over the stages, and the timings printed at the end.
    workers : int, optional
        Worker processes for the stages that do not depend on each other (default: one per
        core; 1 runs every stage in this process, one after the other). The results are
        the same either way; ``timings`` then gives each stage's own time.

    Returns
    -------
    Job
        The computed objects, the statements with their verdicts, the files written and
        the time of each stage.
    """
    settings = Settings.quick() if quick else Settings()
    job = Job(Path(out), settings, Rod.paper(omega_ratio=1.0, alpha=ALPHA))
    job.out.mkdir(parents=True, exist_ok=True)
    # NOTE: every file is written under a temporary name and renamed; this marker says the
    # folder may still mix files of this run and an earlier one until the run ends.
    marker = job.out / INCOMPLETE
    write_text(marker, f"kirchtaylor reproduce (pid {os.getpid()}) started"
               f" {time.strftime('%Y-%m-%d %H:%M:%S')} and has not finished: the files here"
               " may mix this run and an earlier one\n")
    stages: list[tuple[str, Callable[[Job], None]]] = [
        ("appendix", _appendix),
        ("island centres", _centres),
        ("Fig. 1 strobe maps", _fig1),
        ("Fig. 5 branches", _fig5),
        ("Fig. 2 shapes", _fig2),
        ("Fig. 3 shapes", _fig3),
        ("Fig. 4 shapes", _fig4),
        ("omega0 reading", _evidence),
        ("resonance chart", _chart),
        ("report", _report),
    ]
    bar = progress_bar(progress, len(stages), unit="stage")
    t_start = time.perf_counter()
    workers = (os.cpu_count() or 1) if workers is None else check_count("workers", workers, 1)
    if workers > 1:
        from .stages import run_stages

        # every stage but the report in worker processes, each once what it reads exists
        # (a stage not in STAGE_NEEDS waits for all the stages listed before it)
        names = [n for n, _ in stages]
        side = [(n, f, STAGE_NEEDS.get(n, tuple(names[:i])))
                for i, (n, f) in enumerate(stages) if n != "report"]
        run_stages(job, side, workers, on_done=lambda _: bar.update(1),
                   costs=STAGE_COSTS["quick" if quick else "full"])
        stages = [(n, f) for n, f in stages if n == "report"]
    for name, stage in stages:
        bar.set_description(name)
        with _timed(job, name):
            stage(job)
        bar.update(1)
    bar.close()
    job.timings["total"] = time.perf_counter() - t_start
    _write_timings(job)
    marker.unlink()
    return job


@contextmanager
def _timed(job: Job, name: str) -> Iterator[None]:
    t0 = time.perf_counter()
    yield
    job.timings[name] = time.perf_counter() - t0


def _add(job: Job, paths: list[Path]) -> None:
    job.files.extend(paths)


def _save_arrays(job: Job, name: str, arrays: dict[str, Any]) -> None:
    write_with(job.out / name, lambda tmp: np.savez_compressed(tmp, **arrays))
    _add(job, [job.out / name])


# ------------------------------------------------------------------------------- stages


def _appendix(job: Job) -> None:
    text = appendix_report()
    write_text(job.out / "appendix.txt", text + "\n")
    rows = appendix_rows()
    write_text(job.out / "appendix.json", json.dumps(rows, indent=1, default=str) + "\n")
    _add(job, [job.out / "appendix.txt", job.out / "appendix.json"])
    coeffs = [r for r in rows if r["name"].startswith("c") and r["paper"] is not None]
    worst = max(coeffs, key=lambda r: abs(float(r["difference"])))
    job.statements.append(Statement(
        "appendix-coefficients",
        "V about theta0: c2..c6 = 0.0205, 0.0227, 0.0235, 0.0257, 0.0275",
        ", ".join(f"{float(r['computed']):.4f}" for r in coeffs),
        all(bool(r["agrees"]) for r in coeffs),
        f"largest difference {float(worst['difference']):+.1e} ({worst['name']}), within the"
        " printed rounding of 0.5e-4",
    ))
    th0 = job.rod0.theta0
    job.statements.append(Statement(
        "appendix-theta0", "theta0 ~ 2.043", f"{th0:.6f}", abs(th0 - 2.043) < 5e-4,
        "by construction: the force is inferred from this value",
    ))


def _in_window(po: PeriodicOrbit) -> bool:
    return THETA_WINDOW[0] < float(po.theta) < THETA_WINDOW[1]


def _centres(job: Job) -> None:
    for r in FIG1_RATIOS:
        rod = Rod.paper(omega_ratio=r, alpha=ALPHA)
        job.centres[r] = [po for po in find_fixed_points(rod) if _in_window(po)]
    lines = ["omega/omega0,theta,p_theta,trace,stability,residual"]
    for r, pos in job.centres.items():
        lines += [f"{r:.2f},{float(p.theta):.12g},{float(p.p_theta):.3g},{float(p.trace):.9g},"
                  f"{p.stability},{float(p.residual):.2g}" for p in pos]
    path = job.out / "fixed_points.csv"
    write_text(path, "\n".join(lines) + "\n")
    _add(job, [path])


def _map_initial(n: int) -> np.ndarray:
    # NOTE: orbits started nearer the poles take up to 30 times more steps per period
    # (fast bounces off the potential walls) and add nothing the figures show
    theta = np.linspace(0.2, 2.85, n)
    return np.c_[theta, np.zeros(n)]


def _fig1(job: Job) -> None:
    st = job.settings
    x0 = _map_initial(st.map_orbits)
    for r in FIG1_RATIOS:
        job.maps[r] = strobe(Rod.paper(omega_ratio=r, alpha=ALPHA), x0, st.map_periods,
                             method=BULK_METHOD)
    fig = figure(figsize=(13, 12), layout="constrained")
    for i, r in enumerate(FIG1_RATIOS):
        ax = fig.add_subplot(3, 3, i + 1)
        plot_strobe(ax, job.maps[r].points, fixed_points=job.centres[r],
                    title=f"({'abcdefghi'[i]}) omega/omega0 = {r:.2f}")
        ax.set_xlim(0, math.pi)
        ax.set_ylim(-0.4, 0.4)
    fig.suptitle(f"Fig. 1: strobe maps at s = 2 pi k / omega, alpha = {ALPHA}; circles:"
                 " elliptic, crosses: hyperbolic, squares: flip-unstable fixed points")
    _add(job, save(fig, job.out / "fig1_strobe_maps", pdf=True))
    _save_arrays(job, "fig1_strobe_maps.npz",
                 {f"points_{r:.2f}": m.points.astype(float) for r, m in job.maps.items()})


def _main_centre(job: Job, r: float) -> PeriodicOrbit | None:
    """Centre of the main island: on the branch continued from theta ~ 2.08 at 0.6."""
    return _on_branch(job, "main", r)


def _left_centre(job: Job, r: float) -> PeriodicOrbit | None:
    return _on_branch(job, "left", r)


def _on_branch(job: Job, name: str, r: float) -> PeriodicOrbit | None:
    br = job.branches.get(name)
    if br is None:
        return None
    found = [po for po in br.at(r) if po.stability == "elliptic" or name == "left"]
    if not found:
        return None
    # the branch can cross omega_ratio = r more than once (it turns at folds): the island
    # centre is the elliptic crossing
    found.sort(key=lambda po: po.stability != "elliptic")
    return found[0]


def _fig5(job: Job) -> None:
    """Both branches over omega/omega0, their bifurcations, and theta0."""
    st = job.settings
    main_start = _nearest(job.centres[0.60], 2.08)
    left_start = _nearest(job.centres[0.82], 0.7)
    grid_up = np.arange(0.5, 2.2 + 1e-9, st.branch_step)
    if main_start is not None:
        job.branches["main"] = continuation(job.rod0, main_start,
                                            np.r_[0.60, grid_up[grid_up > 0.6]])
    if left_start is not None:
        # down from 0.82 the branch meets its fold (the island's birth) and turns back as
        # the hyperbolic partner; up from 0.82 it is the island centre
        job.branches["left-birth"] = continuation(job.rod0, left_start,
                                                  [0.82, 0.82 - 8 * st.branch_step])
        job.branches["left"] = continuation(job.rod0, left_start,
                                            np.r_[0.82, grid_up[grid_up > 0.82]])
    fig = figure(figsize=(8, 5), layout="constrained")
    ax = fig.add_subplot()
    styles = {"main": ("o", "tab:blue", "main island (circles)"),
              "left": ("s", "tab:orange", "left island (squares)"),
              "left-birth": ("s", "tab:orange", None)}  # "left" continued the other way
    for name, br in job.branches.items():
        marker, colour, label = styles[name]
        ell = br.stability == "elliptic"
        ax.plot(br.omega_ratio, br.theta, "-", color=colour, lw=0.8, alpha=0.5)
        ax.plot(br.omega_ratio[ell], br.theta[ell], marker, color=colour, ms=3,
                label=None if label is None else label + ", elliptic")
        ax.plot(br.omega_ratio[~ell], br.theta[~ell], marker, color=colour, ms=3, mfc="none",
                label=None if label is None else label + ", unstable")
        for j, b in enumerate(br.bifurcations):
            ax.plot(b.omega_ratio, b.theta, "k*" if b.kind == "fold" else "kD", ms=7)
            ax.annotate(f"{b.kind} {b.omega_ratio:.4f}", (b.omega_ratio, b.theta),
                        textcoords="offset points", xytext=(6, 6 if j % 2 else -12),
                        fontsize=7)
    ax.axhline(job.rod0.theta0, ls=":", color="k", label=r"$\theta_0$ (homogeneous helix)")
    ax.set_xlabel(r"$\omega/\omega_0$")
    ax.set_ylabel(r"$\theta$ of the fixed point at $s = 0$ (rad)")
    ax.set_title(f"Fig. 5: island centres against omega/omega0, alpha = {ALPHA}")
    ax.legend(fontsize=7)
    _add(job, save(fig, job.out / "fig5_branches", pdf=True))
    _save_arrays(job, "fig5_branches.npz",
                 {f"{name}_{k}": np.asarray(getattr(br, k), dtype=float)
                  for name, br in job.branches.items()
                  for k in ("omega_ratio", "theta", "p_theta", "trace")})


def _nearest(pos: list[PeriodicOrbit], theta: float) -> PeriodicOrbit | None:
    """The elliptic orbit of ``pos`` nearest ``theta``."""
    cands = [p for p in pos if p.stability == "elliptic"]
    if not cands:
        return None
    return min(cands, key=lambda p: abs(float(p.theta) - theta))


def _shape_of(job: Job, po: PeriodicOrbit) -> Orbit:
    st = job.settings
    return orbit(po.rod, (po.theta, po.p_theta), st.shape_length, st.shape_samples)


def _shape_items(job: Job) -> list[tuple[tuple[str, float], Orbit]]:
    """The rods by figure (the shape stages may end in any order)."""
    families = ("helix", "main", "left", "resonant")
    return sorted(job.shapes.items(), key=lambda kv: (families.index(kv[0][0]), kv[0][1]))


def _helix(job: Job) -> Orbit:
    """The homogeneous rod's helix, the reference panel of every shape figure (computed by
    the first shape stage that needs it in this process)."""
    orb = job.shapes.get(("helix", 0.0))
    if orb is None:
        st = job.settings
        orb = orbit(Rod(job.rod0.params), (job.rod0.theta0, 0.0), st.shape_length,
                    st.shape_samples)
        job.shapes["helix", 0.0] = orb
    return orb


def _rod_figure(job: Job, name: str, title: str, cells: list[tuple[str, Orbit | None]],
                amp: str) -> None:
    fig = plot_rod_figure(cells, job.rod0.theta0, suptitle=f"{title} (rod length"
                          f" {job.settings.shape_length:g}{amp}; red stripe: material"
                          " direction d1)")
    _add(job, save_rod_figure(fig, job.out / f"{name}_shapes", pdf=True))
    for k, o in job.shapes.items():
        if k not in job.deviations:
            job.deviations[k] = o.max_deviation(job.rod0.theta0)


def _island_shapes(job: Job, name: str, family: str, ratios: tuple[float, ...],
                   centre: Callable[[Job, float], PeriodicOrbit | None], title: str) -> None:
    cells: list[tuple[str, Orbit | None]] = [("homogeneous helix", _helix(job))]
    for r in ratios:
        po = centre(job, r)
        if po is not None:
            job.shapes[family, r] = _shape_of(job, po)
        cells.append((f"omega/omega0 = {r:.2f}", job.shapes.get((family, r))))
    _rod_figure(job, name, title, cells, f", alpha = {ALPHA}")


def _fig2(job: Job) -> None:
    _island_shapes(job, "fig2", "main", FIG2_RATIOS, _main_centre,
                   "Fig. 2: centre of the main island")


def _fig3(job: Job) -> None:
    _island_shapes(job, "fig3", "left", FIG3_RATIOS, _left_centre,
                   "Fig. 3: centre of the left island")


def _fig4(job: Job) -> None:
    """The resonant rods at omega0 for small alpha, and the deviations far from it."""
    th0 = job.rod0.theta0
    cells: list[tuple[str, Orbit | None]] = []
    for a in FIG4_ALPHAS:
        key = ("resonant", a)
        if a == 0:
            job.shapes[key] = _helix(job)
        else:
            po = fixed_point(Rod.paper(omega_ratio=1.0, alpha=a), (th0, 0.0))
            if po.converged:
                job.shapes[key] = _shape_of(job, po)
        cells.append((f"alpha = {a:g}", job.shapes.get(key)))
    _rod_figure(job, "fig4", "Fig. 4: omega = omega0, centre island for small alpha", cells,
                "")
    for r in FAR_RATIOS:
        po = fixed_point(Rod.paper(omega_ratio=r, alpha=ALPHA), (th0, 0.0))
        if po.converged:
            job.deviations["far", r] = _shape_of(job, po).max_deviation(th0)


def _evidence(job: Job) -> None:
    """Maps under the literal reading of eq. (5) (omega0 = V''(theta0))."""
    st = job.settings
    x0 = _map_initial(st.map_orbits)
    for r in st.evidence_ratios:
        rod = Rod.paper(omega_ratio=r, alpha=ALPHA, reading="eq5")
        # the literal reading's periods are five times longer: a third of the periods
        job.evidence[r] = strobe(rod, x0, max(st.map_periods // 3, 10), method=BULK_METHOD)
        job.evidence_centres[r] = [po for po in find_fixed_points(rod) if _in_window(po)]
    n = len(st.evidence_ratios)
    fig = figure(figsize=(4.3 * n, 4.6), layout="constrained")
    for i, r in enumerate(st.evidence_ratios):
        ax = fig.add_subplot(1, n, i + 1)
        plot_strobe(ax, job.evidence[r].points, fixed_points=job.evidence_centres[r],
                    title=f"omega = {r:g} x V''(theta0)\n(eq. (5) read literally)")
        ax.set_xlim(0, math.pi)
        ax.set_ylim(-0.4, 0.4)
    _add(job, save(fig, job.out / "omega0_reading_eq5", pdf=True))


def _chart(job: Job) -> None:
    """Beyond the paper: the coarse resonance chart (`kirchtaylor.chart`, quick)."""
    from ..periodic.chart import chart

    # NOTE: the longest stage (~9 s cold in the full job), so it starts first, beside the
    # others; the full chart is `kirchtaylor chart`
    job.chart = chart(job.rod0, alpha_line=ALPHA, quick=True,
                      omega_range=job.settings.chart_omega)
    _add(job, job.chart.save(job.out / "chart.png"))


# ------------------------------------------------------------------------------- report


def _fmt(po: PeriodicOrbit | None) -> str:
    if po is None:
        return "none found"
    return f"theta = {float(po.theta):.4f} ({po.stability}, trace {float(po.trace):+.3f})"


def _statements(job: Job) -> None:
    add = job.statements.append
    main = _main_centre(job, 0.60)
    add(Statement("fig1a-main-island", "omega = 0.60 omega0: large island around a fixed"
                  " point near theta ~ 2.08, P_theta = 0", _fmt(main),
                  main is not None and abs(float(main.theta) - 2.08) < 0.01))
    small = _small_island(job)
    add(Statement("fig1a-small-island", "omega = 0.60 omega0: a small island near"
                  " theta ~ 0.5", "; ".join(f"period {p.order}: {_fmt(p)}" for p in small) or
                  "no elliptic symmetric orbit of period 1-3 within 0.2 of theta = 0.5",
                  bool(small), "the island around the lowest-period elliptic orbit crossing"
                  " P_theta = 0 near theta = 0.5; the paper does not give its period"))
    br_main = job.branches.get("main")
    end = _first(br_main, "fold")
    add(Statement("main-island-ends", "the large island shrinks and is gone by omega ~ omega0",
                  "fold of the main branch at omega/omega0 = " + (f"{end.omega_ratio:.6f}"
                                                                  if end else "none found"),
                  end is not None and 0.9 <= end.omega_ratio <= 1.05))
    born = _first(job.branches.get("left-birth"), "fold")
    add(Statement("left-island-born", "a second island is born just above omega = 0.81"
                  " omega0", "fold of the left branch at omega/omega0 = "
                  + (f"{born.omega_ratio:.6f}" if born else "none found"),
                  born is not None and 0.80 <= born.omega_ratio <= 0.82))
    lefts = [(r, _left_centre(job, r)) for r in FIG3_RATIOS]
    thetas = [float(p.theta) for _, p in lefts if p is not None]
    add(Statement("left-island-moves-right", "the new island moves to larger theta as omega"
                  " grows", ", ".join(f"{r:.2f}: {float(p.theta):.4f}" for r, p in lefts
                                      if p is not None),
                  len(thetas) >= 2 and bool(np.all(np.diff(thetas) > 0))))
    pd = [(name, b) for name, br in job.branches.items() for b in br.period_doublings]
    near2 = [b for _, b in pd if abs(b.omega_ratio - 2.0) < 0.1]
    add(Statement("period-doubling", "omega = 2 omega0: the island centre period-doubles",
                  "; ".join(f"{name} branch: trace through -2 at omega/omega0 ="
                            f" {b.omega_ratio:.6f}" for name, b in pd) or
                  "no period doubling found", bool(near2),
                  "" if len(near2) < 2 else "the centre is flip-unstable between"
                  f" {near2[0].omega_ratio:.4f} and {near2[1].omega_ratio:.4f}"))
    for fig, name, ratios, trend, text in (
            ("fig2", "main", FIG2_RATIOS, 1, "Fig. 2: the main island's rod departs more and"
             " more from the helix as omega grows"),
            ("fig3", "left", FIG3_RATIOS, -1, "Fig. 3: the left island's rod uncoils back"
             " towards the helix as omega grows")):
        devs = [job.deviations.get((name, r)) for r in ratios]
        ok = all(d is not None for d in devs) and bool(
            np.all(trend * np.diff(np.asarray(devs, dtype=float)) > 0))
        add(Statement(f"{fig}-trend", text, ", ".join(
            f"{r:.2f}: {d:.3f}" if d is not None else f"{r:.2f}: none"
            for r, d in zip(ratios, devs, strict=True)), ok,
            "max |theta - theta0| along the rod"))
    far = {r: v for (fam, r), v in job.deviations.items() if fam == "far"}
    far_txt = ", ".join(f"{r:g} omega0: {v:.3f}" for r, v in far.items())
    add(Statement("deviation-far", "far from resonance max|theta - theta0| ~ 0.03",
                  far_txt or "not computed", bool(far) and max(far.values()) < 0.06))
    res = job.deviations.get(("left", 1.00))
    add(Statement("deviation-resonant", "at omega = omega0 max|theta - theta0| ~ 0.5",
                  "none found" if res is None else f"{res:.3f} (centre of the island at"
                  " omega0)", res is not None and 0.3 <= res <= 0.8))
    small_a = [job.deviations.get(("resonant", a)) for a in FIG4_ALPHAS[1:]]
    add(Statement("fig4-small-alpha", "at resonance even alpha = 0.001 and 0.01 move the"
                  " rod visibly away from the helix",
                  ", ".join(f"alpha = {a:g}: {d:.3f}" if d is not None else f"alpha = {a:g}:"
                            " none" for a, d in zip(FIG4_ALPHAS[1:], small_a, strict=True)),
                  all(d is not None and d > 0.05 for d in small_a)))


def _small_island(job: Job) -> list[PeriodicOrbit]:
    """The lowest-period elliptic symmetric orbits through theta ~ 0.5 at 0.6 omega0."""
    rod = Rod.paper(omega_ratio=0.60, alpha=ALPHA)
    for k in (1, 2, 3):
        found = [p for p in find_fixed_points(rod, order=k, theta_range=(0.3, 0.7))
                 if p.stability == "elliptic" and abs(float(p.p_theta)) < 1e-9]
        if found:
            return found
    return []


def _eq5_verdict(job: Job) -> str:
    """What the centre near theta0 does under the literal reading, in words."""
    th0 = job.rod0.theta0
    at = {r: _nearest_centre(pos, th0) for r, pos in job.evidence_centres.items()}
    words = []
    if 1.0 in at:
        c = at[1.0]
        alive = c is not None and c.stability == "elliptic" and abs(float(c.theta) - th0) < 0.1
        words.append("is still an elliptic centre at omega0" if alive else
                     "is gone at omega0")
    if 2.0 in at:
        c = at[2.0]
        flip = c is not None and float(c.trace) < -2
        words.append("is flip-unstable at 2 omega0" if flip else
                     "has not period-doubled at 2 omega0")
    return " and ".join(words) or "was not computed"


def _nearest_centre(pos: list[PeriodicOrbit], theta: float) -> PeriodicOrbit | None:
    """The island centre (elliptic or flip-unstable, trace away from +2) nearest theta."""
    cands = [p for p in pos if p.stability in ("elliptic", "flip") and float(p.trace) < 1.99]
    return min(cands, key=lambda p: abs(float(p.theta) - theta)) if cands else None


def _first(br: Branch | None, kind: str) -> Any:
    if br is None:
        return None
    found = [b for b in br.bifurcations if b.kind == kind]
    return found[0] if found else None


def _report(job: Job) -> None:
    _save_arrays(job, "shapes.npz", {f"{fam}_{v:g}": o.xyz.astype(float)
                                     for (fam, v), o in _shape_items(job)})
    _statements(job)
    p = job.rod0.params
    w_freq = homogeneous.omega0(p)
    w_eq5 = homogeneous.omega0_eq5(p)
    lines = [
        "# kirchtaylor reproduction report",
        "",
        "da Fonseca, Malta and de Aguiar, *Resonant helical deformations in nonhomogeneous"
        " Kirchhoff filaments*: every statement checked here, with the computed value.",
        "",
        f"- parameters: P_psi = {p.p_psi}, P_phi = {p.p_phi}, alpha = {ALPHA}",
        f"- force F = {p.force:.10g} in scaled units, **inferred** from the Appendix's"
        " theta0 = 2.043 (the paper's '20 pN' comes without its conversion factor)",
        f"- omega0 = sqrt(V''(theta0)) = {w_freq:.10g} (the reading used); the paper's eq. (5)"
        f" read literally gives {w_eq5:.10g} = V''(theta0), the square",
        f"- run: {'quick' if job.settings == Settings.quick() else 'full'};"
        f" {job.settings.map_orbits} orbits x {job.settings.map_periods} periods per map",
        "",
        "| statement | paper | computed | verdict | note |",
        "|---|---|---|---|---|",
    ]
    for s in job.statements:
        lines.append(f"| {cell(s.key)} | {cell(s.paper)} | {cell(s.computed)} |"
                     f" **{cell(s.verdict)}** | {cell(s.note)} |")
    lines += ["", "## The omega0 reading", "",
              "The paper's eq. (5) equals V''(theta0), the square of the small-oscillation"
              " frequency. The statements above are checked with omega0 = sqrt(V'') (a"
              " frequency). Read literally (omega = ratio x V''(theta0), five times lower),"
              f" the centre of the island near theta0 {_eq5_verdict(job)} (maps in"
              " omega0_reading_eq5.png):", "",
              "| omega/omega0 | centre nearest theta0, frequency reading |"
              " centre nearest theta0, eq. (5) read literally |", "|---|---|---|"]
    for r, pos in job.evidence_centres.items():
        freq = _nearest_centre(job.centres.get(r, []), job.rod0.theta0)
        lines.append(f"| {r:g} | {_fmt(freq)} | {_fmt(_nearest_centre(pos, job.rod0.theta0))}"
                     " |")
    if job.chart is not None:
        ch = job.chart
        lines += ["", "## Beyond the paper: the resonance chart", "",
                  f"The folds, period doublings and 1:3 / 1:4 points of the symmetric period-1"
                  f" orbits on the line alpha = {ALPHA} followed in the (omega/omega0, alpha)"
                  f" plane, omega/omega0 from {ch.omega_range[0]:g} to {ch.omega_range[1]:g}"
                  f" ({len(ch.loci)} loci, a coarse chart computed in"
                  f" {sum(ch.timings.values()):.0f} s; `kirchtaylor chart` draws the full"
                  " one). Where the folds and period doublings cross the paper's line:", "",
                  "| kind | omega/omega0 | theta on the symmetry line |", "|---|---|---|"]
        lines += [f"| {k} | {w:.9f} | {t:.6f} |" for k, w, t in ch.crossings(ALPHA)
                  if k in ("fold", "period-doubling")]
        roots = sorted({round(c.omega_ratio, 4) for loc in ch.loci for c in loc.codim2
                        if c.kind == "root"})
        lines += ["", f"The loci reach alpha = 0 at omega/omega0 = {', '.join(map(str, roots))}:"
                  " the helix's resonances (omega0/n for folds, 2 omega0/(2n+1) for period"
                  " doublings, ...) and 0.8022, the smallest oscillation frequency of the"
                  " homogeneous rod, where the paper's left island is born. Status:"
                  f" {ch.status}" + ("" if ch.ok else f" ({ch.message})") + "."]
    lines += _certified_section(job)
    lines += ["", "## Figures", ""]
    for f in job.files:
        if f.suffix == ".png":
            lines.append(f"![{f.stem}]({f.name})")
    lines += ["", "## Timings (s)", ""]
    lines += [f"- {k}: {v:.1f}" for k, v in job.timings.items()]
    md = "\n".join(lines) + "\n"
    write_text(job.out / "report.md", md)
    write_text(job.out / "report.html", markdown_to_html(md, job.out).replace(
        "<h2>Figures</h2>", viewer_html(_shape_labels(job)) + "<h2>Figures</h2>", 1))
    _add(job, [job.out / "report.md", job.out / "report.html"])


def _shape_labels(job: Job) -> dict[str, tuple[str, Orbit]]:
    """The rods of Figs. 2-4 with a label each, for the 3D viewer."""
    names = {"helix": "homogeneous helix (E = 1)", "main": "Fig. 2, main island",
             "left": "Fig. 3, left island", "resonant": "Fig. 4, omega = omega0"}
    out = {}
    for (kind, value), o in _shape_items(job):
        what = "" if kind == "helix" else (", alpha = " if kind == "resonant"
                                           else ", omega/omega0 = ") + f"{value:g}"
        out[f"{kind}_{value:g}"] = (names[kind] + what, o)
    return out


def _certified_section(job: Job) -> list[str]:
    """The island centres with the "certified" column: interval proofs (kt.certify) cached
    with their logs by ``python -m validation.certify``, matched to this run's centres."""
    from ..interval.certify import cached_certificates, match_certificate

    entries = cached_certificates()
    rows = [(r, po) for r, pos in job.centres.items() for po in pos]
    rows += [(0.60, po) for po in _small_island(job)]
    lines = ["", "## Certified island centres", "",
             "Existence, uniqueness in the box and stability proved by interval arithmetic"
             " (Krawczyk test on arb-ball Taylor enclosures of the strobe map, kt.certify);"
             " cached with their proof logs in kirchtaylor/certified_centres.json by"
             " `python -m validation.certify`, and matched to this run's centre (same rod,"
             " centre inside the proved box).", "",
             "| omega/omega0 | order k | theta | trace | certified | proved trace interval |"
             " proved stability |", "|---|---|---|---|---|---|---|"]
    for r, po in rows:
        e = match_certificate(entries, Rod.paper(omega_ratio=r, alpha=ALPHA), po)
        if e is None:
            cert, tr, stab = "not in cache", "-", "-"
        elif e["proved"]:
            width = max(hi - lo for lo, hi in e["box"])
            cert = f"yes (box width {width:.1e})"
            tr = "-" if e["trace"] is None else f"[{e['trace'][0]:.9f}, {e['trace'][1]:.9f}]"
            stab = e["stability"] or "not proved"
        else:
            cert, tr, stab = f"no ({e['status']})", "-", "-"
        lines.append(f"| {r:.2f} | {po.order} | {float(po.theta):.6f} | {float(po.trace):.6f}"
                     f" | {cert} | {tr} | {stab} |")
    return lines


def _write_timings(job: Job) -> None:
    path = job.out / "timings.json"
    write_text(path, json.dumps(job.timings, indent=1) + "\n")
