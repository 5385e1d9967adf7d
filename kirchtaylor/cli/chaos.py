"""The ``chaos`` subcommand: an FLI / MEGNO / Lyapunov map over a (theta, P_theta) grid,
streamed to HDF5 (resumable) with a PNG beside it, optionally on a dask cluster."""

from __future__ import annotations

import argparse
import contextlib
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from .args import add_progress_option, add_rod_options, count, grid, positive, real, rod_from


def add_parsers(sub: Any) -> None:
    p = sub.add_parser(
        "chaos", help="chaos-indicator map over a (theta, P_theta) grid: HDF5 plus PNG",
        description="Fast Lyapunov indicator, MEGNO and Lyapunov exponent of every orbit"
        " started on a (theta, P_theta) grid, streamed chunk by chunk to an HDF5 file"
        " (resumable with --resume), with a PNG of the map beside it.")
    add_rod_options(p, omega_ratio=1.0)
    p.add_argument("--grid", type=grid, default=(100, 100), metavar="NTxNP",
                   help="grid size, theta x P_theta (default 100x100)")
    p.add_argument("--theta-range", type=real, nargs=2, default=(0.1, 3.0),
                   metavar=("MIN", "MAX"), help="theta range (default 0.1 3.0)")
    p.add_argument("--p-range", type=real, nargs=2, default=(-0.5, 0.5),
                   metavar=("MIN", "MAX"), help="P_theta range (default -0.5 0.5)")
    p.add_argument("--periods", type=count, default=argparse.SUPPRESS,
                   help="periods (default 1000; with --resume the file's, or a new total)")
    p.add_argument("--renorm", type=count, default=10,
                   help="periods between renormalisations of the tangent vector (default 10)")
    p.add_argument("--chunk", type=count, default=None,
                   help="periods per committed chunk, a multiple of --renorm (default ~N/20)")
    p.add_argument("--tol", type=positive, default=None,
                   help="Taylor tolerance (default machine epsilon)")
    p.add_argument("--indicator", choices=("fli", "megno", "lyapunov"), default="fli",
                   help="what the PNG shows (all three are stored; default fli)")
    p.add_argument("--out", default="fli.h5", help="HDF5 path; the PNG goes beside it")
    p.add_argument("--resume", nargs="?", const=True, default=False, metavar="FILE",
                   help="continue the run in FILE (or --out) with the settings stored in it"
                   " (--periods may give a new total); settings given as well are checked"
                   " against the file, and a resume with other settings is refused")
    p.add_argument("--overwrite", action="store_true", help="replace an existing --out")
    p.add_argument("--threads", type=count, default=None,
                   help="heyoka threads in this process (default all cores)")
    p.add_argument("--workers", type=count, default=None,
                   help="start a local dask cluster with N worker processes")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="use the dask scheduler at ADDRESS (e.g. tcp://host:8786)")
    add_progress_option(p)
    # NOTE: the settings' defaults are wrapped, so that a resume can tell an option given
    # on the command line (even at its default value) from one left out (issue 21: the
    # default of --periods replaced the file's n_periods).
    for a in p._actions:
        if a.dest in _SETTINGS:
            a.default = Default(a.default)
    p.set_defaults(func=_chaos)


#: Options that fix a run's numbers (a resume takes them from the file).
_SETTINGS = ("omega_ratio", "alpha", "p_psi", "p_phi", "force", "reading", "grid",
             "theta_range", "p_range", "renorm", "chunk", "tol")


class Default:
    """An option's default, marked as not given (``str`` shows the value in --help)."""

    def __init__(self, value: Any) -> None:
        self.value = value

    def __str__(self) -> str:
        return str(self.value)

    __repr__ = __str__


def _given(args: argparse.Namespace) -> list[str]:
    """The settings given on the command line; the others are set to their defaults."""
    given = []
    for k in _SETTINGS:
        v = getattr(args, k, None)
        if isinstance(v, Default):
            setattr(args, k, v.value)
        else:
            given.append(k)
    return given


def _check_against_file(args: argparse.Namespace, given: list[str], out: Path,
                        info: dict[str, Any]) -> None:
    """Refuse a resume whose given settings differ from the file's (each named)."""
    import numpy as np

    from ..io.runfile import open_run
    from ..model.rod import _reference_omega
    from ..results import Provenance

    rod = Provenance.from_dict(info["provenance"]).rod()
    with open_run(out, "indicators", check=False) as f:
        th, pp = f["grid_theta"][()], f["grid_p_theta"][()]
    settings, ident = info["settings"], info["identity"]
    omega = None if rod.modulus is None else rod.modulus.omega
    stored: dict[str, Any] = {
        "p_psi": rod.params.p_psi, "p_phi": rod.params.p_phi, "force": rod.params.force,
        "alpha": getattr(rod.modulus, "alpha", None), "grid": (th.size, pp.size),
        "theta_range": (float(th[0]), float(th[-1])), "p_range": (float(pp[0]), float(pp[-1])),
        "renorm": settings.get("renorm"), "chunk": settings.get("chunk"),
        "tol": ident.get("tol")}
    if "omega_ratio" in given and omega is not None:
        stored["omega_ratio"] = omega / _reference_omega(rod.params, args.reading)

    def same(a: Any, b: Any) -> bool:
        if isinstance(a, (tuple, list)) and isinstance(b, (tuple, list)):
            return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
        if a is None or b is None:
            return a is b
        return bool(np.isclose(float(a), float(b), rtol=1e-12, atol=0.0))

    bad = []
    for k in given:
        if k not in stored:  # --reading alone: how --omega-ratio is read
            continue
        mine = getattr(args, k)
        if not same(mine, stored[k]):
            opt = "--" + k.replace("_", "-")
            shown = "x".join(map(str, stored[k])) if k == "grid" else (
                " ".join(f"{x:.12g}" for x in stored[k]) if isinstance(stored[k], tuple)
                else stored[k] if not isinstance(stored[k], float) else f"{stored[k]:.12g}")
            given_shown = "x".join(map(str, mine)) if k == "grid" else (
                " ".join(map(str, mine)) if isinstance(mine, (tuple, list)) else mine)
            bad.append(f"{opt} {given_shown} (the file has {shown})")
    if bad:
        raise ValueError(f"refusing to resume {out}: it was written with other settings:"
                         f" {'; '.join(bad)}. Leave these options out to take the file's")


def _quiet_dask_logs() -> None:
    """Keep only critical records of dask's and tornado's loggers in this process.

    On Ctrl-C the cluster's shutdown logs CancelledError tracebacks from every worker, and
    a block's result still being gathered when the client closes ends in a CommClosedError
    that tornado logs as "Exception in callback" (51 lines), all before the one-line
    message. distributed sets levels on some child loggers of its own (tornado.application
    at ERROR, distributed.client at WARNING), which a level on their parents does not
    override: every logger of the two families that exists once distributed is imported
    is set here.
    """
    import logging

    import distributed  # noqa: F401 - its import configures the loggers set below

    names = {"distributed", "tornado"} | {
        name for name in logging.root.manager.loggerDict
        if name.split(".", 1)[0] in ("distributed", "tornado")}
    for name in names:
        logging.getLogger(name).setLevel(logging.CRITICAL)


@contextlib.contextmanager
def _dask_executor(workers: int | None, scheduler: str | None) -> Iterator[Any]:
    """A dask.distributed executor, or None when neither option is given."""
    if workers is None and scheduler is None:
        yield None
        return
    if workers is not None and scheduler is not None:
        raise ValueError("give --workers or --scheduler, not both")
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ValueError("--workers/--scheduler need dask.distributed, which is not"
                         " installed (pip install 'kirchtaylor[dask]')") from None
    _quiet_dask_logs()
    if scheduler is not None:
        with Client(scheduler) as client:
            yield client.get_executor()
    else:
        import os
        import signal

        # NOTE: a Ctrl-C reaches the whole process group; workers that took it too printed
        # their own KeyboardInterrupt tracebacks. They start with SIGINT ignored (kept
        # across exec, and Python then installs no handler), and this process shuts the
        # cluster down.
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
        # the workers' own loggers (their processes read dask's settings from here)
        os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "error")
        try:
            # NOTE: without a dashboard the scheduler still serves HTTP (health, metrics),
            # on port 8787 unless told otherwise; with 8787 taken (a user's own dask
            # cluster, a second run) distributed warned on stderr. Port 0: any free port,
            # on the loopback interface, and still no dashboard (dashboard_address=":0"
            # turned the bokeh dashboard on and served it on 0.0.0.0, every interface)
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None,
                                   scheduler_kwargs={"dashboard_address": "127.0.0.1:0"})
        finally:
            signal.signal(signal.SIGINT, previous)
        with cluster, Client(cluster) as client:
            yield client.get_executor()


def _chaos(args: argparse.Namespace) -> int:
    import numpy as np

    from .._checks import check_fits
    from ..chaos.runs import read_info, resume_run, run_indicators

    out = Path(args.out if args.resume in (False, True) else args.resume)
    if out.suffix.lower() == ".png":
        raise ValueError(f"--out {out} ends in .png, but it names the HDF5 run file (the PNG"
                         f" is written beside it): use e.g. {out.with_suffix('.h5')}")
    progress = not args.no_progress
    periods = getattr(args, "periods", None)
    given = _given(args)
    if args.resume is not False:
        # every setting left out comes from the file; one given must agree with it
        if not out.exists():
            raise ValueError(f"nothing to resume: {out} does not exist")
        info = read_info(out)
        if info["kind"] != "indicators" or not info["grid"]:
            what = "a strobe run" if info["kind"] == "strobe" else "an indicator run without a grid"
            raise ValueError(f"{out} holds {what}, not a chaos map: chaos --resume continues"
                             " files written by kirchtaylor chaos")
        _check_against_file(args, given, out, info)
        with _dask_executor(args.workers, args.scheduler) as executor:
            summary = resume_run(out, n_periods=periods, threads=args.threads,
                                 executor=executor, progress=progress)
        return _finish(args, out, summary)
    periods = 1000 if periods is None else periods
    rod = rod_from(args)
    nt, npp = args.grid
    # the grid's points, initial tangents and per-orbit state, ~40 doubles an orbit
    check_fits(f"--grid {nt}x{npp}", 8.0 * 40 * nt * npp)
    (t0, t1), (p0, p1) = args.theta_range, args.p_range
    if not 0 <= t0 < t1 <= math.pi:
        raise ValueError(f"--theta-range must satisfy 0 <= MIN < MAX <= pi, but it is"
                         f" {t0} {t1}")
    if not p0 < p1:
        raise ValueError(f"--p-range must have MIN < MAX, but it is {p0} {p1}")
    theta = np.linspace(t0, t1, nt)
    p_theta = np.linspace(p0, p1, npp)
    with _dask_executor(args.workers, args.scheduler) as executor:
        summary = run_indicators(out, rod, None, periods, grid=(theta, p_theta),
                                 chunk=args.chunk, renorm=args.renorm, tol=args.tol,
                                 overwrite=args.overwrite, threads=args.threads,
                                 executor=executor, progress=progress)
    return _finish(args, out, summary)


def _finish(args: argparse.Namespace, out: Path, summary: Any) -> int:
    """The PNG and the printed summary of the run just made, read back from its file."""
    from ..chaos.indicators import chaotic_fraction
    from ..chaos.runs import load_map, read_info
    from ..present.figures import figure, plot_indicator_map, save

    def check_mine() -> None:
        if read_info(out)["run_id"] != summary.run_id:
            raise OSError(f"{out} was replaced by another run while this one finished: its"
                          " contents are not this run's results")

    check_mine()
    imap = load_map(out)
    check_mine()
    rod = imap.provenance.rod()
    fig = figure(figsize=(6.4, 5))
    ax = fig.add_subplot()
    im = plot_indicator_map(ax, imap, indicator=args.indicator,
                            title=f"{args.indicator.upper()} after {imap.n_periods} periods,"
                            f" omega/omega0 = {rod.omega_ratio:.3g}, alpha ="
                            f" {getattr(rod.modulus, 'alpha', args.alpha):g}")
    fig.colorbar(im, ax=ax, label=args.indicator)
    png = save(fig, out.with_suffix(".png"))[0]
    frac = chaotic_fraction(imap)
    bad = {k: v for k, v in summary.status.items() if k != "ok"}
    failed = f"; failed orbits: {bad}" if bad else ""
    print(f"{summary.n_orbits} orbits x {summary.completed} periods in"
          f" {summary.seconds:.1f} s; chaotic fraction (MEGNO > 4) {frac:.3f}{failed};"
          f" wrote {out} and {png}")
    return 0 if summary.ok else 1
