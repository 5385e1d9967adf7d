"""The ``chart`` subcommand: the resonance chart in the (omega/omega0, alpha) plane."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from .args import count, positive


def add_parsers(sub: Any) -> None:
    p = sub.add_parser("chart",
                       help="the resonance chart: fold, period-doubling, 1:3 and 1:4 loci of"
                            " the helix's orbits in the (omega/omega0, alpha) plane")
    p.add_argument("--quick", action="store_true",
                   help="fewer seeds, larger steps, coarse shading (seconds, not minutes)")
    p.add_argument("--omega-min", type=positive, default=0.2)
    p.add_argument("--omega-max", type=positive, default=5.0)
    p.add_argument("--alpha-max", type=positive, default=0.66,
                   help="top of the chart (default 0.66, the largest DNA value)")
    p.add_argument("--alpha-line", type=positive, default=0.1,
                   help="where the loci are seeded (default 0.1, the paper's line)")
    p.add_argument("--shade", type=count, nargs=2, default=None, metavar=("N_OMEGA", "N_ALPHA"),
                   help="shading grid (default 60 34, --quick 16 10)")
    p.add_argument("--out", default="chart.png",
                   help="PNG path; .pdf, .npz, _loci.csv and _codim2.csv beside it")
    p.set_defaults(func=_chart)


def _chart(args: argparse.Namespace) -> int:
    from ..periodic.chart import chart

    out = Path(args.out)
    if out.suffix.lower() != ".png":
        raise ValueError(f"--out must end in .png, but it is {args.out!r}")
    t0 = time.perf_counter()
    ch = chart(omega_range=(args.omega_min, args.omega_max), alpha_range=(0.0, args.alpha_max),
               alpha_line=args.alpha_line, quick=args.quick, progress=True,
               shade_grid=tuple(args.shade) if args.shade else None)
    paths = ch.save(out)
    total = time.perf_counter() - t0
    print(f"{len(ch.loci)} loci from {len(ch.seeds)} bifurcations on alpha = {ch.alpha_line:g}"
          f" in {total:.1f} s ({', '.join(f'{k} {v:.1f} s' for k, v in ch.timings.items())})")
    for kind, w, theta in ch.crossings(ch.alpha_line):
        print(f"  {kind:16s} omega/omega0 = {w:.9f}  theta = {theta:.6f}")
    n2 = sum(len(loc.codim2) for loc in ch.loci)
    print(f"{n2} codim-2 points (roots on alpha = 0, cusps, turns); status {ch.status}"
          + ("" if ch.ok else f": {ch.message}"))
    for p in paths:
        print(f"wrote {p}")
    return 0
