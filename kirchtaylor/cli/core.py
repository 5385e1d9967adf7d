"""Subcommands over the core verbs: reproduce (the main job), appendix, orbit, strobe."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import check_fits
from ..io.atomic import write_with
from .args import add_progress_option, add_rod_options, count, positive, rod_from


def add_parsers(sub: Any) -> None:
    p = sub.add_parser("reproduce", help="regenerate the paper's results into ./kirchtaylor-out")
    p.add_argument("--out", default="kirchtaylor-out", help="output folder")
    p.add_argument("--quick", action="store_true", help="a reduced smoke run")
    add_progress_option(p)
    p.add_argument("--workers", type=count, default=None,
                   help="worker processes for independent stages (default: one per core)")
    p.set_defaults(func=_reproduce)

    p = sub.add_parser("appendix", help="theta0, omega0 and the Taylor coefficients of V",
                       description="The Appendix's expansion of V about the helix, every"
                       " number to --dps digits. The rod's constants are read as exact"
                       " decimals (not rounded to doubles).")
    p.add_argument("--order", type=int, default=6, help="expansion order")
    p.add_argument("--dps", type=int, default=30, help="decimal digits")
    p.add_argument("--p-psi", default="0.086", help="P_psi (an exact decimal)")
    p.add_argument("--p-phi", default="0.043", help="P_phi (an exact decimal)")
    how = p.add_mutually_exclusive_group()
    how.add_argument("--force", default=None,
                     help="scaled force (default: the one that puts the helix at --theta0)")
    how.add_argument("--theta0", default="2.043",
                     help="helix angle the force is inferred from")
    p.set_defaults(func=_appendix)

    p = sub.add_parser("strobe", help="a stroboscopic map: PNG plus .npz data")
    add_rod_options(p)
    p.add_argument("--orbits", type=count, default=40, help="orbits started on P_theta = 0")
    p.add_argument("--periods", type=count, default=500, help="strobe periods")
    p.add_argument("--theta-min", type=float, default=0.3, help="first theta(0)")
    p.add_argument("--theta-max", type=float, default=2.8, help="last theta(0)")
    p.add_argument("--method", choices=("event", "grid"), default="event",
                   help="strobe by event detection or on a time grid")
    p.add_argument("--out", default="strobe.png", help="PNG path; data beside it (.npz)")
    add_progress_option(p)
    p.set_defaults(func=_strobe)

    p = sub.add_parser("orbit", help="one orbit and its 3D rod: PNG plus .npz data")
    add_rod_options(p)
    p.add_argument("--theta", type=float, default=None,
                   help="theta(0); None: the helix angle theta0")
    p.add_argument("--p-theta", type=float, default=0.0, help="P_theta(0)")
    p.add_argument("--periods", type=positive, default=20.0, help="length in periods")
    p.add_argument("--samples", type=count, default=4001, help="samples along the rod")
    p.add_argument("--out", default="shape.png",
                   help="PNG path (rod and theta - theta0); the orbit's .npz beside it")
    p.add_argument("--save", nargs="+", default=[], metavar="PATH",
                   help="also write the orbit to these files (.csv .npz .h5 .vtp by suffix)")
    p.set_defaults(func=_orbit)


def _out_path(text: str) -> Path:
    """The output path, its folder created before any work is done."""
    out = Path(text)
    out.parent.mkdir(parents=True, exist_ok=True)
    return out


def _appendix(args: argparse.Namespace) -> int:
    from .. import homogeneous
    from ..present.appendix import MAX_ORDER, appendix_report

    if not 0 <= args.order <= MAX_ORDER:
        raise ValueError(f"--order must be between 0 and {MAX_ORDER}, but it is {args.order}")
    if not 15 <= args.dps <= 10_000:
        raise ValueError(f"--dps must be between 15 and 10000, but it is {args.dps}")
    force = args.force
    if force is None:
        force = homogeneous.force_for_theta0((args.p_psi, args.p_phi), args.theta0,
                                             dps=args.dps + 5)
    params = homogeneous.ExactParameters(args.p_psi, args.p_phi, force)
    print(appendix_report(params, order=args.order, dps=args.dps))
    return 0


def _strobe(args: argparse.Namespace) -> int:
    from ..maps.strobe import strobe
    from ..present.figures import figure, plot_strobe, save

    rod = rod_from(args)
    out = _out_path(args.out)
    check_fits(f"--orbits {args.orbits} x --periods {args.periods}",
               3 * 16.0 * args.orbits * (args.periods + 1))
    theta = np.linspace(args.theta_min, args.theta_max, args.orbits)
    sm = strobe(rod, np.c_[theta, np.zeros_like(theta)], args.periods, method=args.method,
                progress=not args.no_progress)
    arrays: dict[str, Any] = {"points": sm.points.astype(float),
                              "status": sm.status.astype(str),
                              "provenance": json.dumps(sm.provenance.to_dict())}
    write_with(out.with_suffix(".npz"), lambda tmp: np.savez_compressed(tmp, **arrays))
    fig = figure(figsize=(6, 5))
    plot_strobe(fig.add_subplot(), sm.points,
                title=f"strobe map, omega/omega0 = {rod.omega_ratio:.3g}, alpha = {args.alpha:g}")
    files = save(fig, out)
    print(f"{sm.message}; wrote {files[0]} and {out.with_suffix('.npz')}")
    return 0 if sm.ok else 1


def _orbit(args: argparse.Namespace) -> int:
    from ..io.export import check_path
    from ..maps.orbit import orbit
    from ..present.figures import plot_rod_figure, save_rod_figure

    rod = rod_from(args)
    out = _out_path(args.out)
    for p in args.save:  # a bad suffix fails before the work
        check_path(p)
    theta = rod.theta0 if args.theta is None else args.theta
    o = orbit(rod, (theta, args.p_theta), args.periods * rod.period, args.samples)
    arrays: dict[str, Any] = {
        "s": o.s.astype(float), "theta": o.theta.astype(float),
        "p_theta": o.p_theta.astype(float), "psi": o.psi.astype(float),
        "xyz": o.xyz.astype(float), "provenance": json.dumps(o.provenance.to_dict())}
    write_with(out.with_suffix(".npz"), lambda tmp: np.savez_compressed(tmp, **arrays))
    saved = [o.save(p) for p in args.save]
    fig = plot_rod_figure([(f"omega/omega0 = {rod.omega_ratio:.3g}, alpha = {args.alpha:g},"
                            f" theta(0) = {theta:.6g}", o)], rod.theta0)
    files = save_rod_figure(fig, out) + saved
    print(f"{o.status} ({o.message}); max |theta - theta0| ="
          f" {o.max_deviation(rod.theta0):.4g}; wrote {', '.join(map(str, files))}")
    return 0 if o.ok else 1


def _reproduce(args: argparse.Namespace) -> int:
    from ..jobs.reproduce import reproduce

    job = reproduce(args.out, quick=args.quick, progress=not args.no_progress,
                    workers=args.workers)
    width = max(len(k) for k in job.timings)
    print("\n".join(f"  {k:<{width}}  {v:7.1f} s" for k, v in job.timings.items()))
    verdicts = [s.verdict for s in job.statements]
    print(f"{verdicts.count('agrees')} of {len(verdicts)} statements of the paper agree;"
          f" report: {job.out / 'report.md'} (and report.html)")
    return 0
