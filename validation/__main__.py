"""Run every validation script: ``python -m validation [--quick] [--only NAME ...]``.

Prints a summary and exits non-zero if any script reported a failed check, raised, or is
missing its ``main``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
import traceback

from . import SCRIPTS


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
    return 1 if bad else 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m validation", description=__doc__)
    ap.add_argument("--quick", action="store_true", help="the short variants (as in CI)")
    ap.add_argument("--only", nargs="+", choices=SCRIPTS, help="run only these scripts")
    args = ap.parse_args(argv)
    return run(list(args.only or SCRIPTS), args.quick)


if __name__ == "__main__":
    sys.exit(main())
