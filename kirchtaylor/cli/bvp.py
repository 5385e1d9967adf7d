"""The ``bvp`` subcommand: an equilibrium of a finite rod held at its ends, and optionally
its branch as an end condition changes."""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import Any

from .args import count, positive, real


def add_parsers(sub: Any) -> None:
    p = sub.add_parser(
        "bvp", help="a finite rod held at its ends (clamped, magnetic tweezers, ring):"
        " its equilibrium, stability and branch in an end condition")
    p.add_argument("--ends", choices=("clamped", "tweezers", "ring"), default="tweezers")
    p.add_argument("--length", type=positive, default=4.0, help="rod length L (scaled)")
    p.add_argument("--position", type=real, nargs=3, default=None, metavar=("X", "Y", "Z"),
                   help="clamped: the end's position in the start's frame (default: a"
                        " buckled column, (0, 0, 0.9 L), parallel end frame)")
    p.add_argument("--force", type=real, default=1.0,
                   help="tweezers: the tension along e3 (negative: compression)")
    p.add_argument("--turns", type=real, default=0.0, help="tweezers: the end's turns")
    p.add_argument("--link", type=int, default=1, help="ring: the linking number")
    p.add_argument("--gamma0", type=positive, default=1.0, help="twist/bend stiffness C/B")
    p.add_argument("--alpha", type=real, default=0.0,
                   help="profile E(s) = 1 + alpha cos(omega s) (0: homogeneous)")
    p.add_argument("--omega", type=positive, default=1.0, help="the profile's frequency")
    p.add_argument("--segments", type=count, default=None,
                   help="shooting segments (default ceil(L / 10))")
    p.add_argument("--continue", dest="parameter", default=None,
                   choices=("turns", "force", "distance", "end_angle", "end_twist", "alpha"),
                   help="follow the branch in this parameter")
    p.add_argument("--to", type=real, default=None, help="the parameter's other end")
    p.add_argument("--max-points", type=count, default=200)
    p.add_argument("--quick", action="store_true",
                   help="a short run in seconds: 60 branch points at most, 41 samples")
    p.add_argument("--out", default="kirchtaylor-bvp", help="output folder")
    p.set_defaults(func=_bvp)


def _rod(args: argparse.Namespace) -> Any:
    from ..model.params import RodParameters
    from ..model.profiles import CosineModulus
    from ..model.rod import Rod

    params = RodParameters(gamma0=args.gamma0)
    mod = CosineModulus(alpha=args.alpha, omega=args.omega) if args.alpha else None
    return Rod(params, mod)


def _bvp(args: argparse.Namespace) -> int:
    from ..finite import Clamped, Ring, Tweezers, bvp, bvp_continuation
    from ..finite.figures import plot_branch, plot_shape

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rod = _rod(args)
    length = args.length
    guess = None
    if args.ends == "clamped":
        if args.position is None:
            # the first buckled mode of a column shortened by 10%: F ~ 4 pi^2 / L^2
            ends: Any = Clamped(position=(0.0, 0.0, 0.9 * length))
            f = 4 * math.pi**2 / length**2
            guess = ((0.0, 0.0, -1.1 * f), (0.0, 1.3 * math.sqrt(f), 0.0))
        else:
            ends = Clamped(position=args.position)
    elif args.ends == "tweezers":
        ends = Tweezers(force=args.force, turns=args.turns)
    else:
        ends = Ring(args.link)
    n_samples = 41 if args.quick else 201
    t0 = time.perf_counter()
    eq = bvp(rod, length, ends, guess, segments=args.segments, n_samples=n_samples)
    dt = time.perf_counter() - t0
    print(f"{args.ends} rod, L = {length:g}: {eq.status} ({eq.message}) in {dt:.2f} s;"
          f" residual {eq.residual:.3g}; {eq.stability_message}")
    print(f"  force {eq.force.round(12).tolist()}, extension {eq.extension:.12g}, end torque"
          f" {eq.end_torque:.12g}, Lk {eq.linking_number:.9g}")
    paths = [eq.save(out / "equilibrium.csv"), eq.save(out / "equilibrium.vtp")]
    from ..present.figures import figure, save

    fig = figure(figsize=(9, 4.5))
    plot_shape(eq, fig.add_subplot(1, 2, 1), plane="xz")
    plot_shape(eq, fig.add_subplot(1, 2, 2), plane="yz")
    paths += save(fig, out / "equilibrium.png", dpi=120)
    if args.parameter is not None:
        if args.to is None:
            raise ValueError("--continue needs --to (the parameter's other end)")
        if not eq.ok:
            raise ValueError(f"the start did not converge ({eq.message}): nothing to follow")
        start = {"turns": getattr(ends, "turns", 0.0), "force": getattr(ends, "force", 0.0),
                 "distance": float(sum(x * x for x in getattr(ends, "position", [0.0]))
                                   ** 0.5), "end_angle": 0.0, "end_twist": 0.0,
                 "alpha": args.alpha}
        t0 = time.perf_counter()
        br = bvp_continuation(eq, args.parameter, [start[args.parameter], args.to],
                              max_points=60 if args.quick else args.max_points,
                              n_samples=n_samples)
        dt = time.perf_counter() - t0
        print(f"branch in {args.parameter}: {len(br.values)} points in {dt:.1f} s, status"
              f" {br.status} ({br.message})")
        for sp in (*br.folds, *br.bifurcations):
            print(f"  {sp.kind:12s} {args.parameter} = {sp.value:.12g}  extension"
                  f" {sp.extension:.9g}  end torque {sp.end_torque:.9g}")
        paths.append(br.save(out / "branch.csv"))
        paths += save(plot_branch(br), out / "branch.png", dpi=120)
    for p in paths:
        print(f"wrote {p}")
    return 0 if eq.ok else 1
