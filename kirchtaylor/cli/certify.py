"""The ``certify`` subcommand: computer-assisted proofs of the symmetric periodic orbits."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from .args import add_rod_options, count, positive, real, rod_from


def add_parsers(sub: Any) -> None:
    p = sub.add_parser("certify", help="prove existence, uniqueness and stability of every"
                       " symmetric period-k orbit at one omega (interval arithmetic)")
    add_rod_options(p, omega_ratio=1.6)
    p.add_argument("--order", type=count, default=1, metavar="K",
                   help="period k of the orbits, in strobe periods (default 1)")
    p.add_argument("--theta-min", type=real, default=0.3)
    p.add_argument("--theta-max", type=real, default=2.9,
                   help="theta window of the search (default 0.3 to 2.9: the orbits piled up"
                        " against the poles need thousands of steps each)")
    p.add_argument("--taylor-order", type=count, default=20,
                   help="order of the rigorous Taylor steps (default 20)")
    p.add_argument("--radius", type=positive, default=None,
                   help="half-width of the boxes (default: automatic, from 1e-12)")
    p.add_argument("--max-steps", type=count, default=20_000,
                   help="Taylor steps allowed per period and orbit (default 20000)")
    p.set_defaults(func=_certify)


def _certify(args: argparse.Namespace) -> int:
    from ..interval.certify import _flint, certify
    from ..periodic.fixed_points import find_fixed_points

    try:
        _flint()
    except ImportError as exc:
        print(f"kirchtaylor certify: error: {exc}", file=sys.stderr)
        return 2
    rod = rod_from(args)
    orbits = find_fixed_points(rod, args.order, theta_range=(args.theta_min, args.theta_max))
    print(f"# {rod.describe()}")
    print(f"# symmetric period-{args.order} orbits with theta in [{args.theta_min:g},"
          f" {args.theta_max:g}]: {len(orbits)}")
    print(f"{'theta':>18} {'trace':>12} {'proved':>6} {'width':>8} {'trace interval':>33}"
          f" {'stability':>10} {'time':>6}")
    n_proved = 0
    for po in orbits:
        c = certify(po, radius=args.radius, taylor_order=args.taylor_order,
                    max_steps=args.max_steps)
        n_proved += c.proved
        interval = "-" if c.trace is None else f"[{c.trace[0]:.10f}, {c.trace[1]:.10f}]"
        print(f"{float(po.theta):18.14f} {po.trace:12.6f} {'yes' if c.proved else 'no':>6}"
              f" {c.width:8.1e} {interval:>33} {c.stability or '-':>10} {c.elapsed:5.1f}s"
              + ("" if c.proved else f"  {c.status}: {c.message}"))
    print(f"# proved {n_proved} of {len(orbits)}")
    return 0 if n_proved == len(orbits) else 1
