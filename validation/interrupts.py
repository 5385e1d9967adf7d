"""Ctrl-C at random moments: every command must end with exit status 130 and exactly one
line on stderr, whenever the interrupt arrives (while the package is imported, while a
heyoka callback runs, in a worker thread's wait, while HDF5 is written, at shutdown).

Each trial starts a command in its own session and sends SIGINT to its whole process group
(as a terminal does) after a delay drawn uniformly from (0, T), T the command's measured
uninterrupted run time. A trial whose command had already finished when the signal was due
is drawn again (it tests nothing); the table counts them.

``python -m validation --only interrupts`` writes ``results/interrupts.md`` and ``.png``.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from ._common import Report, figure

#: The long commands and the arguments that make each one a few seconds long here.
LONG: dict[str, list[str]] = {
    "chaos": ["chaos", "--grid", "4x4", "--periods", "200", "--chunk", "20",
              "--out", "{d}/fli.h5", "--no-progress"],
    "strobe": ["strobe", "--orbits", "12", "--periods", "300", "--out", "{d}/strobe.png",
               "--no-progress"],
    "reproduce --quick": ["reproduce", "--quick", "--out", "{d}/out", "--workers", "2",
                          "--no-progress"],
}
#: Every other command once over, with short settings (their interrupts take the same path).
SHORT: dict[str, list[str]] = {
    "appendix": ["appendix", "--dps", "2000"],
    "orbit": ["orbit", "--periods", "200", "--out", "{d}/shape.png", "--save", "{d}/o.h5"],
    "fixed-points": ["fixed-points"],
    "continuation": ["continuation", "--out", "{d}/branch.png"],
    "certify": ["certify"],
    "chart": ["chart", "--quick", "--out", "{d}/chart.png"],
}


@dataclass(frozen=True)
class Trial:
    command: str
    delay: float
    returncode: int
    stderr: str

    @property
    def lines(self) -> list[str]:
        return self.stderr.strip().splitlines()

    @property
    def good(self) -> bool:
        return (self.returncode == 130 and len(self.lines) == 1
                and self.lines[0].endswith("interrupted"))

    @property
    def in_interpreter_start(self) -> bool:
        """The signal came before any code of the package ran: CPython's default handler
        (death by SIGINT, no output), the interpreter's import of `site` ("Fatal Python
        error: init_import_site"), or a KeyboardInterrupt whose traceback has no frame of
        the launcher or the package (the console-script wrapper's own imports)."""
        if self.good:
            return False
        if self.returncode == -signal.SIGINT and not self.stderr.strip():
            return True
        if "init_import_site" in self.stderr:
            return True
        return ("KeyboardInterrupt" in self.stderr and "_kirchtaylor_launcher" not in self.stderr
                and "kirchtaylor/" not in self.stderr)


def command_line(args: Sequence[str], d: Path) -> list[str]:
    """The console script's command (its launcher module, as `kirchtaylor` runs it)."""
    return [sys.executable, "-m", "_kirchtaylor_launcher",
            *[a.replace("{d}", str(d)) for a in args]]


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def run_once(args: Sequence[str], d: Path, delay: float | None, timeout: float = 600.0
             ) -> tuple[int, str, bool]:
    """Run ``args`` in ``d``; SIGINT its process group after ``delay`` seconds (None: never).

    Returns the exit status, stderr, and whether the signal was sent before the command
    ended by itself.
    """
    env = dict(os.environ, PYTHONUNBUFFERED="1", MPLBACKEND="Agg")
    # NOTE: the command starts with SIGINT at its default disposition, as from a terminal:
    # a harness started in the background (nohup, `&` in a script) ignores SIGINT, its
    # children inherit that, and the command then rightly ignores Ctrl-C too
    proc = subprocess.Popen(command_line(args, d), cwd=d, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, env=env,
                            start_new_session=True, preexec_fn=_default_sigint)
    sent = False
    try:
        if delay is not None:
            try:
                proc.wait(timeout=delay)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGINT)
                sent = True
        _, err = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:  # pragma: no cover - a hang: the trial fails, nothing leaks
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            err = "(hung: killed)"
    # a worker of the group still alive after the leader ended would leak
    try:
        os.killpg(proc.pid, 0)
        time.sleep(1.0)
        os.killpg(proc.pid, 0)
        err += "\n(process group still alive after exit)"
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    return proc.returncode, err, sent


def measure(args: Sequence[str]) -> float:
    """The uninterrupted run time of ``args`` (the scale of the random delays)."""
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        rc, err, _ = run_once(args, Path(tmp), None)
        dt = time.perf_counter() - t0
    if rc not in (0, 1):
        raise RuntimeError(f"{args[0]} failed without an interrupt (exit {rc}): {err[-500:]}")
    return dt


def interpreter_start() -> float:
    """Seconds CPython takes to start (``python -c pass``) on this machine now."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], check=True)
    return time.perf_counter() - t0


def trials(name: str, args: Sequence[str], n: int, rng: random.Random,
           span: float | None = None, lo: float = 0.0) -> tuple[list[Trial], int, float]:
    """``n`` interrupted runs of ``args`` at uniform random delays in (lo, span).

    Returns the trials, how many draws came too late (the command had finished), and span.
    """
    span = measure(args) if span is None else span
    out: list[Trial] = []
    late = 0
    while len(out) < n and late < 5 * n:
        delay = rng.uniform(lo, span)
        with tempfile.TemporaryDirectory() as tmp:
            rc, err, sent = run_once(args, Path(tmp), delay)
        if not sent:
            late += 1
            continue
        out.append(Trial(name, delay, rc, err))
    return out, late, span


def main(quick: bool = False) -> int:
    rep = Report("interrupts", "Ctrl-C at random moments: exit 130 and one line",
                 "every command interrupted by SIGINT to its process group at a uniform random"
                 " moment of its run; the outcome (exit status, stderr) against the contract"
                 " of the command line (exit 130, one line ending in 'interrupted')",
                 quick=quick)
    rng = random.Random(20261220)
    plan: list[tuple[str, list[str], int]] = []
    if quick:
        plan = [("chaos", LONG["chaos"], 2), ("strobe", LONG["strobe"], 2)]
    else:
        # NOTE: reproduce --quick runs ~90 s on this shared machine (load ~20): 6 trials
        # of it; 50 of chaos and strobe; 3 of every other command
        plan = ([("chaos", LONG["chaos"], 50), ("strobe", LONG["strobe"], 50),
                 ("reproduce --quick", LONG["reproduce --quick"], 6)]
                + [(k, v, 3) for k, v in SHORT.items()])
    rows = []
    everything: list[Trial] = []
    start = interpreter_start()
    for name, args, n in plan:
        got, late, span = trials(name, args, n, rng)
        everything += got
        good = sum(t.good for t in got)
        early = [t for t in got if t.in_interpreter_start]
        kinds = Counter(f"exit {t.returncode}, {len(t.lines)} line(s)" for t in got)
        rows.append((name, n, f"{span:.1f}", late, good, len(early),
                     f"{max((t.delay for t in early), default=0):.2f}",
                     "; ".join(f"{k}: {v}" for k, v in sorted(kinds.items()))))
        rep.check(f"{name}: every interrupt after the interpreter's start is exit 130 with one"
                  " line", good + len(early) == len(got) == n,
                  f"{good} of {len(got) - len(early)} (and {len(early)} in CPython's start-up)")
        for t in got:
            if not t.good:
                rep.para(f"`{name}` interrupted at {t.delay:.2f} s: exit {t.returncode}"
                         f"{' (CPython start-up)' if t.in_interpreter_start else ''},"
                         f" stderr:\n\n```\n{t.stderr.strip()[-800:]}\n```")
    early_all = [t for t in everything if t.in_interpreter_start]
    rep.check("the interrupts classed as CPython's start-up all came within 1 s of the"
              " start", all(t.delay < 1.0 for t in early_all),
              f"latest {max((t.delay for t in early_all), default=0):.2f} s; `python -c pass`"
              f" takes {start:.2f} s now")
    rep.table(["command", "trials", "run time T (s)", "draws after the end (redrawn)",
               "exit 130 + one line", "in CPython's start-up", "latest such delay (s)",
               "outcomes"], rows,
              caption="Delays uniform in (0, T); SIGINT to the process group. An interrupt"
              " before the interpreter has started (its default handler: death by SIGINT,"
              " no output; or during its import of `site`: 'Fatal Python error:"
              " init_import_site', exit 1) comes before any code of the package runs, and"
              " no package can change it; those trials are counted apart.")
    lines = Counter(t.lines[0] if t.lines else "" for t in everything)
    rep.table(["the one stderr line", "trials"], sorted(lines.items()))

    fig = figure(figsize=(7, 1 + 0.5 * len(plan)))
    ax = fig.add_subplot()
    names = [p[0] for p in plan]
    spans = {r[0]: float(r[2]) for r in rows}
    for i, name in enumerate(names):
        ts = [t for t in everything if t.command == name]
        ax.scatter([t.delay / spans[name] for t in ts], [i] * len(ts), marker="|", s=200,
                   c=["tab:green" if t.good else "tab:red" for t in ts])
    ax.set_yticks(range(len(names)), names)
    ax.set_xlim(0, 1)
    ax.set_xlabel("moment of the SIGINT / uninterrupted run time (green: exit 130, one line;"
                  " red: anything else)")
    ax.set_title("Ctrl-C at random moments")
    return rep.write(fig)


if __name__ == "__main__":
    sys.exit(main(quick="--quick" in sys.argv))
