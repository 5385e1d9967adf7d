"""Subcommands over the periodic-orbit verbs: fixed-points and continuation."""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from .args import add_rod_options, count, positive, real, rod_from

#: Bounds on the work one continuation command may ask for.
MAX_SEEDS = 1000
MAX_STEPS = 100_000


def add_parsers(sub: Any) -> None:
    p = sub.add_parser("fixed-points",
                       help="the symmetric period-k orbits (island centres) at one omega")
    add_rod_options(p, omega_ratio=0.82)
    p.add_argument("--order", "--period", dest="order", type=count, default=1,
                   help="the orbits' order k (--period is its old name)")
    p.add_argument("--theta-min", type=real, default=0.05)
    p.add_argument("--theta-max", type=real, default=math.pi - 0.05)
    p.add_argument("--grid", type=count, default=1000, help="theta grid points (default 1000)")
    p.add_argument("--method", choices=("symmetric", "grid"), default="symmetric",
                   help="symmetric: reversible 1-D search (even profiles); grid: Newton from a"
                        " grid of seeds")
    p.set_defaults(func=_fixed_points)

    p = sub.add_parser("continuation",
                       help="branches of island centres against omega/omega0 (Fig. 5): PNG,"
                            " .npz and a .csv of bifurcations")
    add_rod_options(p, omega_ratio=0.6)
    p.add_argument("--to", type=positive, default=2.2,
                   help="last omega/omega0 (default 2.2; --omega-ratio is the first)")
    p.add_argument("--steps", type=count, default=140,
                   help="omega steps across the range: bounds the step (default 140)")
    p.add_argument("--order", "--period", dest="order", type=count, default=1,
                   help="the orbits' order k (--period is its old name)")
    p.add_argument("--start", type=real, action="append", default=None, metavar="THETA",
                   help="theta of a starting orbit at --omega-ratio (repeatable); default:"
                        " every symmetric orbit in the theta window at --seeds omegas")
    p.add_argument("--seeds", type=count, default=5,
                   help=f"omegas across the range searched for starting orbits (each a"
                   f" 400-point search; at most {MAX_SEEDS})")
    p.add_argument("--theta-min", type=real, default=0.3)
    p.add_argument("--theta-max", type=real, default=2.75)
    p.add_argument("--out", default="continuation.png",
                   help="PNG path; .npz data and _bifurcations.csv beside it")
    p.set_defaults(func=_continuation)


def _fixed_points(args: argparse.Namespace) -> int:
    import warnings

    from ..periodic.fixed_points import find_fixed_points

    rod = rod_from(args)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # printed below instead
        orbits = find_fixed_points(rod, args.order,
                                   theta_range=(args.theta_min, args.theta_max),
                                   n_grid=args.grid, method=args.method)
    print(f"# {rod.describe()}")
    print(f"# symmetric period-{args.order} orbits with theta in [{args.theta_min:g},"
          f" {args.theta_max:g}] ({args.method} search): {len(orbits)}")
    print(f"{'theta':>18} {'p_theta':>12} {'trace':>12} {'stability':>10} {'residual':>9}"
          f"  line")
    for po in orbits:
        print(f"{float(po.theta):18.14f} {float(po.p_theta):12.4e} {po.trace:12.6f}"
              f" {po.stability:>10} {po.residual:9.2e}  {po.symmetry or '-'}"
              + ("" if po.converged else f"  NOT CONVERGED: {po.message}"))
    for line in orbits.failures:
        print(f"# INCOMPLETE: {line}")
    return 0 if orbits.complete and all(po.converged for po in orbits) else 1


def _on_branch(branches: list[Any], theta: float, w: float, tol: float) -> bool:
    """Whether (theta, w) lies within ``tol`` of a computed branch (a polyline)."""
    p = np.array([theta, w])
    for br in branches:
        y = np.c_[br.theta, br.omega_ratio]
        if len(y) == 0:
            continue
        if len(y) == 1:
            if np.linalg.norm(y[0] - p) < tol:
                return True
            continue
        a, d = y[:-1], np.diff(y, axis=0)
        tau = np.clip(((p - a) * d).sum(1) / np.maximum((d * d).sum(1), 1e-300), 0, 1)
        if np.min(np.linalg.norm(a + tau[:, None] * d - p, axis=1)) < tol:
            return True
    return False


def _both_ways(rod: Any, start: Any, w: float, lo: float, hi: float, step: float,
               order: int, reading: str) -> list[Any]:
    """The branch through ``start`` at ``w``, followed up to ``hi`` and down to ``lo``."""
    from ..periodic.branches import continuation

    out = []
    for target in (hi, lo):
        if target == w:
            continue
        grid = np.linspace(w, target, max(2, int(round(abs(target - w) / step)) + 1))
        out.append(continuation(rod, start, grid, order=order, reading=reading))
    return out


def _continuation(args: argparse.Namespace) -> int:
    from ..periodic.fixed_points import find_fixed_points
    from ..present.figures import figure, plot_branches, save

    rod = rod_from(args)
    lo, hi = sorted((args.omega_ratio, args.to))
    if lo == hi:
        raise ValueError(f"--to must differ from --omega-ratio, but both are {args.to:g}")
    if not 0 < args.theta_min < args.theta_max < math.pi:
        raise ValueError("the theta window must satisfy 0 < --theta-min < --theta-max < pi,"
                         f" but it is [{args.theta_min:g}, {args.theta_max:g}]")
    if args.seeds > MAX_SEEDS:
        raise ValueError(f"--seeds must be at most {MAX_SEEDS} (each is a 400-point orbit"
                         f" search, about a second), but it is {args.seeds}")
    if args.steps > MAX_STEPS:
        raise ValueError(f"--steps must be at most {MAX_STEPS}, but it is {args.steps}")
    step = (hi - lo) / args.steps
    branches: list[Any] = []
    if args.start:
        seeds = [(args.omega_ratio, t) for t in args.start]
    else:
        seeds = []
        for w in np.linspace(lo, hi, args.seeds):
            rw = rod.with_omega_ratio(w, reading=args.reading)
            seeds += [(w, po) for po in find_fixed_points(
                rw, args.order, theta_range=(args.theta_min, args.theta_max), n_grid=400)
                if po.converged]
    for w, start in seeds:
        th = float(start) if isinstance(start, float) else float(start.theta)
        if _on_branch(branches, th, w, step / 2):
            continue
        branches += _both_ways(rod, start, w, lo, hi, step, args.order, args.reading)
    out = Path(args.out)
    _write_data(out, branches, rod, args)
    fig = figure(figsize=(7, 5))
    ax = fig.add_subplot()
    plot_branches(ax, branches, rod.theta0, (args.theta_min, args.theta_max))
    ax.set_title(f"symmetric period-{args.order} orbits, alpha = {args.alpha:g}"
                 f" ({args.reading} reading of omega0)")
    files = save(fig, out)
    bifs = sorted({(b.kind, round(b.omega_ratio, 9), round(b.theta, 6))
                   for br in branches for b in br.bifurcations}, key=lambda t: t[1])
    print(f"{'kind':>16} {'omega/omega0':>14} {'theta':>10}")
    for kind, w, th in bifs:
        print(f"{kind:>16} {w:14.9f} {th:10.6f}")
    bad = [br.message for br in branches if br.status not in ("ok", "closed")]
    for m in bad:
        print(f"note: {m}")
    print(f"{len(branches)} branch pieces; wrote {files[0]}, {out.with_suffix('.npz')} and"
          f" {_csv_path(out)}")
    return 0


def _csv_path(out: Path) -> Path:
    return out.with_name(out.stem + "_bifurcations.csv")


def _write_data(out: Path, branches: list[Any], rod: Any, args: argparse.Namespace) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    ids = np.concatenate([np.full(len(b.omega_ratio), i) for i, b in enumerate(branches)]) \
        if branches else np.zeros(0, int)

    def cat(name: str) -> np.ndarray:
        return np.concatenate([np.asarray(getattr(b, name)) for b in branches]) if branches \
            else np.zeros(0)

    prov = branches[0].provenance.to_dict() if branches and branches[0].provenance else {}
    from ..io.atomic import write_text, write_with

    arrays = {"branch": ids, "omega_ratio": cat("omega_ratio"), "theta": cat("theta"),
              "p_theta": cat("p_theta"), "trace": cat("trace"),
              "stability": cat("stability").astype(str), "theta0": rod.theta0,
              "provenance": json.dumps(prov, default=str)}
    write_with(out.with_suffix(".npz"), lambda tmp: np.savez_compressed(tmp, **arrays))
    fh = io.StringIO(newline="")
    w = csv.writer(fh)
    w.writerow(["branch", "kind", "omega_ratio", "theta", "p_theta", "trace", "refined"])
    for i, b in enumerate(branches):
        for bif in b.bifurcations:
            w.writerow([i, bif.kind, f"{bif.omega_ratio:.12g}", f"{bif.theta:.12g}",
                        f"{bif.p_theta:.6g}", f"{bif.trace:.12g}", bif.refined])
    write_text(_csv_path(out), fh.getvalue())


