"""Run every validation script: ``python -m validation [--quick] [--only NAME ...]``.

A full run rewrites every table and figure under validation/results/ on the installed
version; each file stamps the date, the kirchtaylor version and commit it was made with.
Prints a summary and exits non-zero if any script reported a failed check, raised, or is
missing its ``main``. ``--stale`` only lists the results that are out of date (missing, no
stamp, another kirchtaylor version, or older than their script's last commit) and exits
non-zero when there is one; every run ends with that list too.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
import traceback

from . import SCRIPTS
from ._common import RESULTS, result_stamp, staleness


def stale_report(names: list[str]) -> int:
    """Print each result's stamp and whether it is current; return how many are stale."""
    n = 0
    print(f"[validation] results in {RESULTS}:")
    for name in names:
        why = staleness(name)
        stamp = result_stamp(RESULTS / f"{name}.md")
        n += why is not None
        made = (f"{stamp.get('date (UTC)', '-')}, kirchtaylor {stamp.get('kirchtaylor', '-')}"
                + (" (quick)" if stamp.get("quick") == "yes" else ""))
        print(f"  {name:22s} {made:40s} {'STALE: ' + why if why else 'current'}")
    return n


def run(names: list[str], quick: bool) -> int:
    summary: list[tuple[str, str, float]] = []
    for name in names:
        t0 = time.perf_counter()
        try:
            mod = importlib.import_module(f"validation.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"validation.{name}":
                print(f"[validation] NOTICE: validation/{name}.py is not there yet; skipped")
                summary.append((name, "skipped (missing)", 0.0))
                continue
            raise
        print(f"[validation] running {name}{' (quick)' if quick else ''}")
        try:
            rc = int(mod.main(quick=quick))
            verdict = "ok" if rc == 0 else f"FAILED checks (exit {rc})"
        except Exception:
            traceback.print_exc()
            verdict = "CRASHED"
        summary.append((name, verdict, time.perf_counter() - t0))
    print("\n[validation] summary" + (" (quick)" if quick else ""))
    for name, verdict, dt in summary:
        print(f"  {name:22s} {verdict:28s} {dt:7.1f} s")
    bad = [s for s in summary if s[1] not in ("ok",) and not s[1].startswith("skipped")]
    print(f"[validation] {'all passed' if not bad else f'{len(bad)} script(s) failed'}")
    if not quick:
        stale_report(list(SCRIPTS))
    return 1 if bad else 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m validation", description=__doc__)
    ap.add_argument("--quick", action="store_true", help="the short variants (as in CI)")
    ap.add_argument("--only", nargs="+", choices=SCRIPTS, help="run only these scripts")
    ap.add_argument("--stale", action="store_true",
                    help="only list the results that are out of date (exit 1 if any)")
    args = ap.parse_args(argv)
    if args.stale:
        return 1 if stale_report(list(args.only or SCRIPTS)) else 0
    return run(list(args.only or SCRIPTS), args.quick)


if __name__ == "__main__":
    sys.exit(main())
