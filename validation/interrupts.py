"""Ctrl-C at random moments: every command must end with exit status 130 and exactly one
line on stderr, whenever the interrupt arrives (while the package is imported, while a
heyoka callback runs, in a worker's wait, while HDF5 is written, at shutdown), and leave
no process of its group alive.

Each trial starts a command in its own session and sends SIGINT to its whole process group
(as a terminal does) after a delay drawn uniformly from (0, T), T the command's measured
uninterrupted run time. The console script writes the moments its handler is armed and
disarmed (`_kirchtaylor_launcher.STAMPS`, one monotonic clock with this process): a signal
sent before "armed" meets CPython's own start-up, one sent after "disarmed" meets a
command that has already ended (its exit status stands). Those trials, and those whose
command had finished before the signal was due, are drawn again; the table counts them.
Between the two stamps, every trial must be exit 130 and one line (``explore``: exit 0
once it serves, Ctrl-C being its normal end).

``python -m validation --only interrupts`` writes ``results/interrupts.md`` and ``.png``.
Batches can be run apart and reported together::

    python -m validation.interrupts --run "reproduce --quick" --trials 50 --log runs.jsonl
    python -m validation.interrupts --report runs.jsonl
"""

from __future__ import annotations

import argparse
import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import asdict, dataclass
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
#: Every other command, with short settings.
SHORT: dict[str, list[str]] = {
    "appendix": ["appendix", "--dps", "2000"],
    "orbit": ["orbit", "--periods", "200", "--out", "{d}/shape.png", "--save", "{d}/o.h5"],
    "fixed-points": ["fixed-points"],
    "continuation": ["continuation", "--out", "{d}/branch.png"],
    "certify": ["certify"],
    "chart": ["chart", "--quick", "--out", "{d}/chart.png"],
    "sequence": ["sequence", "CA", "--out", "{d}/seq"],
    "bvp --quick": ["bvp", "--quick", "--out", "{d}/bvp"],
    "explore": ["explore"],
}
#: Commands that run until Ctrl-C: their span T (s) is set, not measured.
UNTIL_CTRL_C: dict[str, float] = {"explore": 12.0}
#: How long a process of the group may outlive the end of the command's output (s).
#: NOTE: a stage worker is killed by the kernel when its parent dies (PR_SET_PDEATHSIG)
#: and polls its parent every 0.5 s as a second line; the resource tracker exits when
#: the last holder of its pipe has. 1 s is two of those polls. A dead process that its
#: new parent (PID 1 here) has not yet reaped is a zombie, not alive: it holds no memory
#: and no file, and this machine's PID 1 reaps them in ~1.5 s (measured).
LINGER = 1.0


@dataclass(frozen=True)
class Trial:
    command: str
    delay: float
    returncode: int
    stderr: str
    stdout: str = ""
    #: "start-up" (sent before the handler was armed), "command", or "ended" (sent after
    #: the command had disarmed it, at its very end)
    window: str = "command"
    #: seconds from the start to the handler being armed (nan: never)
    armed_after: float = float("nan")
    #: seconds a live process of the group outlived the end of the output
    lingered: float = 0.0
    #: the group's live processes still there after LINGER (their command lines)
    left_alive: str = ""

    @property
    def lines(self) -> list[str]:
        return self.stderr.strip().splitlines()

    @property
    def one_line(self) -> bool:
        return (self.returncode == 130 and len(self.lines) == 1
                and self.lines[0].endswith("interrupted"))

    @property
    def good(self) -> bool:
        """Exit 130 and one line (``explore`` serving: exit 0, silent), nothing left."""
        ended = (self.command in UNTIL_CTRL_C and self.returncode == 0 and not self.lines
                 and "explorer stopped" in self.stdout)
        return (self.one_line or ended) and not self.left_alive

    @property
    def outcome(self) -> str:
        return (f"exit {self.returncode}, {len(self.lines)} line(s)"
                + (", group left alive" if self.left_alive else ""))


def command_line(args: Sequence[str], d: Path) -> list[str]:
    """The console script's command (its launcher module, as `kirchtaylor` runs it)."""
    return [sys.executable, "-m", "_kirchtaylor_launcher",
            *[a.replace("{d}", str(d)) for a in args]]


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def live_members(pgid: int) -> list[str]:
    """The command lines of the live (not zombie) processes of process group ``pgid``."""
    if not Path("/proc/self/stat").exists():  # pragma: no cover - not Linux
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return []
        return [f"group {pgid}"]
    out = []
    for p in Path("/proc").iterdir():
        if not p.name.isdigit():
            continue
        try:
            stat = (p / "stat").read_text()
            state, _, pgrp = stat[stat.rindex(")") + 2:].split()[:3]
            if int(pgrp) != pgid or state in "ZX":
                continue
            cmd = (p / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except (OSError, ValueError):  # it ended meanwhile
            continue
        out.append(f"{p.name} {state} {cmd.strip()[:160]}")
    return out


def _stamps(path: Path) -> dict[str, int]:
    got: dict[str, int] = {}
    try:
        for line in path.read_text().splitlines():
            word, ns = line.split()
            got.setdefault(word, int(ns))
    except (OSError, ValueError):
        pass
    return got


def run_once(name: str, args: Sequence[str], d: Path, delay: float | None,
             timeout: float = 600.0) -> tuple[Trial, bool]:
    """Run ``args`` in ``d``; SIGINT its process group after ``delay`` seconds (None: never).

    Returns the trial and whether the signal was sent before the command ended by itself.
    """
    stamps = d / ".interrupt-stamps"
    env = dict(os.environ, PYTHONUNBUFFERED="1", MPLBACKEND="Agg",
               KIRCHTAYLOR_INTERRUPT_STAMPS=str(stamps))
    # NOTE: the command starts with SIGINT at its default disposition, as from a terminal:
    # a harness started in the background (nohup, `&` in a script) ignores SIGINT, its
    # children inherit that, and the command then rightly ignores Ctrl-C too
    start = time.monotonic_ns()
    proc = subprocess.Popen(command_line(args, d), cwd=d, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env,
                            start_new_session=True, preexec_fn=_default_sigint)
    sent = False
    t0 = t1 = 0
    try:
        if delay is not None:
            try:
                proc.wait(timeout=delay)
            except subprocess.TimeoutExpired:
                t0 = time.monotonic_ns()
                os.killpg(proc.pid, signal.SIGINT)
                t1 = time.monotonic_ns()
                sent = True
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:  # a hang: the trial fails, nothing leaks
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        err += "\n(hung: killed)"
    # every holder of stdout and stderr has closed them: a process still alive now (a
    # worker that closed them) would leak
    end = time.monotonic()
    alive = live_members(proc.pid)
    gone_late = bool(alive)
    while alive and time.monotonic() - end < LINGER:
        time.sleep(0.02)
        alive = live_members(proc.pid)
    lingered = time.monotonic() - end if gone_late else 0.0
    if alive:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    st = _stamps(stamps)
    armed, disarmed = st.get("armed"), st.get("disarmed")
    window = "command"
    if sent and (armed is None or armed >= t0):
        window = "start-up"  # the handler may not have been there yet
    elif sent and disarmed is not None and disarmed <= t1:
        window = "ended"  # the signal may have come after the command's last check
    trial = Trial(name, delay if delay is not None else float("nan"), proc.returncode, err,
                  out, window, (armed - start) / 1e9 if armed is not None else float("nan"),
                  lingered, "; ".join(alive))
    return trial, sent


def measure(name: str, args: Sequence[str]) -> float:
    """The uninterrupted run time of ``args`` (the scale of the random delays)."""
    if name in UNTIL_CTRL_C:
        return UNTIL_CTRL_C[name]
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        t, _ = run_once(name, args, Path(tmp), None)
        dt = time.perf_counter() - t0
    if t.returncode not in (0, 1):
        raise RuntimeError(f"{name} failed without an interrupt (exit {t.returncode}):"
                           f" {t.stderr[-500:]}")
    return dt


def interpreter_start() -> float:
    """Seconds CPython takes to start (``python -c pass``) on this machine now."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], check=True)
    return time.perf_counter() - t0


@dataclass
class Batch:
    """``n`` trials of one command in the window, and the draws that fell outside it."""

    command: str
    span: float
    trials: list[Trial]
    #: draws the command had finished before (it ran uninterrupted)
    finished: int = 0
    #: trials whose signal came before the handler was armed, or after it was disarmed
    outside: tuple[Trial, ...] = ()

    @property
    def bad(self) -> list[Trial]:
        return [t for t in self.trials if not t.good]


def trials(name: str, args: Sequence[str], n: int, rng: random.Random,
           span: float | None = None, lo: float = 0.0, log: Path | None = None) -> Batch:
    """``n`` interrupted runs of ``args`` in the window, at uniform random delays in
    (lo, span); ``log``: append each trial (JSON lines) as it ends."""
    span = measure(name, args) if span is None else span
    batch = Batch(name, span, [])
    outside: list[Trial] = []
    while len(batch.trials) < n and batch.finished + len(outside) < 5 * n:
        delay = rng.uniform(lo, span)
        with tempfile.TemporaryDirectory() as tmp:
            t, sent = run_once(name, args, Path(tmp), delay)
        if log is not None:
            with log.open("a") as f:
                f.write(json.dumps({"span": span, **asdict(t),
                                    **({} if sent else {"window": "finished"})}) + "\n")
        if not sent:
            batch.finished += 1
            continue
        (batch.trials if t.window == "command" else outside).append(t)
    batch.outside = tuple(outside)
    return batch


def _plan(quick: bool) -> list[tuple[str, list[str], int]]:
    if quick:
        return [("chaos", LONG["chaos"], 2), ("strobe", LONG["strobe"], 2)]
    return ([(k, v, 50) for k, v in LONG.items()]
            + [(k, v, 10) for k, v in SHORT.items()])


def _args(name: str) -> list[str]:
    return {**LONG, **SHORT}[name]


def load_log(path: Path) -> list[Batch]:
    """The batches of a log written by `trials` (in the order first seen)."""
    batches: dict[str, Batch] = {}
    for line in path.read_text().splitlines():
        rec = json.loads(line)
        span = rec.pop("span")
        t = Trial(**rec)
        b = batches.setdefault(t.command, Batch(t.command, span, []))
        if t.window == "finished":
            b.finished += 1
        elif t.window == "command":
            b.trials.append(t)
        else:
            b.outside += (t,)
    return list(batches.values())


def report(batches: Sequence[Batch], quick: bool = False, started: float | None = None,
           note: str = "", t0: float | None = None) -> int:
    rep = Report("interrupts", "Ctrl-C at random moments: exit 130 and one line",
                 "every command interrupted by SIGINT to its process group at a uniform random"
                 " moment of its run; the outcome (exit status, stderr, the processes of its"
                 " group) against the contract of the command line (exit 130, one line"
                 " ending in 'interrupted', no process left)", quick=quick)
    if t0 is not None:  # the run time stated is the trials' too
        rep._t0 = t0
    if note:
        rep.para(note)
    rows = []
    for b in batches:
        good = sum(t.good for t in b.trials)
        early = [t for t in b.outside if t.window == "start-up"]
        late = [t for t in b.outside if t.window == "ended"]
        kinds = Counter(t.outcome for t in b.trials)
        linger = max((t.lingered for t in b.trials), default=0.0)
        rows.append((b.command, len(b.trials), f"{b.span:.1f}", b.finished, len(early),
                     len(late), good, f"{linger:.2f}",
                     "; ".join(f"{k}: {v}" for k, v in sorted(kinds.items()))))
        rep.check(f"{b.command}: every interrupt is exit 130 with one line"
                  + (" (or, once it serves, exit 0 and silent)" if b.command in UNTIL_CTRL_C
                     else "") + ", no process left", good == len(b.trials) > 0,
                  f"{good} of {len(b.trials)}")
        for t in b.bad:
            rep.para(f"`{b.command}` interrupted at {t.delay:.2f} s: {t.outcome}, stderr:"
                     f"\n\n```\n{t.stderr.strip()[-800:]}\n```"
                     + (f"\n\nleft alive: `{t.left_alive}`" if t.left_alive else ""))
    everything = [t for b in batches for t in (*b.trials, *b.outside)]
    ended = [t for t in everything if t.window == "ended"]
    rep.check("a signal at the command's very end: exit 130 and one line, or its own"
              " status (exit 0, silent)",
              all(t.good or (t.returncode == 0 and not t.lines) for t in ended),
              f"{len(ended)} such trial(s): "
              + (", ".join(sorted({t.outcome for t in ended})) or "none"))
    armed = sorted(t.armed_after for t in everything if t.armed_after == t.armed_after)
    if armed:
        rep.check("the handler is armed early in every run (< 2 s after the start)",
                  armed[-1] < 2.0, f"median {armed[len(armed) // 2]:.2f} s, max"
                  f" {armed[-1]:.2f} s over {len(armed)} runs"
                  + (f"; `python -c pass` takes {started:.2f} s now" if started else ""))
    rep.table(["command", "trials", "run time T (s)", "draws after the end (redrawn)",
               "sent before the handler was armed (redrawn)",
               "sent after it was disarmed (redrawn)", "as the contract says",
               "longest a process outlived the output (s)", "outcomes"], rows,
              caption="Delays uniform in (0, T); SIGINT to the process group. A signal"
              " sent before the launcher armed its handler meets CPython's own start-up"
              " (its default handler: death by SIGINT; or 'Fatal Python error:"
              " init_import_site'), before any code of the package runs; one sent after"
              " the command disarmed it (its status decided, the mask set) meets a command"
              " that has ended. The launcher's stamps tell those apart from the trials"
              " (one clock); they are drawn again. `explore` runs until Ctrl-C: its span"
              " is set, and exit 0 once it serves ('explorer stopped') is its normal end."
              f" A process of the group may outlive the output by {LINGER:.0f} s at most"
              " (zombies awaiting PID 1 are dead, not counted).")
    outside = Counter(f"{t.command}: {t.window}, {t.outcome}" for t in everything
                      if t.window != "command")
    if outside:
        rep.table(["redrawn trials: command, window, outcome", "trials"],
                  sorted(outside.items()))
    lines = Counter(t.lines[0] if len(t.lines) == 1 else f"({len(t.lines)} lines)"
                    for b in batches for t in b.trials)
    rep.table(["the one stderr line", "trials"], sorted(lines.items()))

    fig = figure(figsize=(7.5, 1.2 + 0.45 * len(batches)))
    ax = fig.add_subplot()
    for i, b in enumerate(batches):
        ax.scatter([t.delay / b.span for t in b.trials], [i] * len(b.trials), marker="|",
                   s=200, c=["tab:green" if t.good else "tab:red" for t in b.trials])
        ax.scatter([t.delay / b.span for t in b.outside], [i] * len(b.outside), marker="x",
                   s=30, c="tab:grey")
    ax.set_yticks(range(len(batches)), [f"{b.command} (T = {b.span:.0f} s)" for b in batches])
    ax.set_ylim(len(batches) - 0.5, -0.5)
    ax.set_xlim(0, 1)
    ax.set_xlabel("moment of the SIGINT / uninterrupted run time T\n(green: exit 130, one"
                  " line; red: anything else; grey x: before the handler or after the end)")
    ax.set_title("Ctrl-C at random moments")
    return rep.write(fig)


def main(quick: bool = False, plan: list[tuple[str, list[str], int]] | None = None,
         log: Path | None = None) -> int:
    t0 = time.perf_counter()
    rng = random.Random(20261220)
    started = interpreter_start()
    batches = [trials(name, args, n, rng, log=log) for name, args, n in (plan or _plan(quick))]
    return report(batches, quick, started, t0=t0)


def _cli(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m validation.interrupts")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--run", nargs="+", metavar="COMMAND", help="only these commands, logged"
                    " to --log (no report)", choices=[*LONG, *SHORT])
    ap.add_argument("--trials", type=int, default=None, help="trials per command")
    ap.add_argument("--seed", type=int, default=20261220)
    ap.add_argument("--span", type=float, default=None,
                    help="with one --run command: its run time T (s), not measured")
    ap.add_argument("--log", type=Path, default=None, help="append every trial here (JSONL)")
    ap.add_argument("--report", type=Path, nargs="+", metavar="LOG",
                    help="write the report from these logs (no new trials)")
    ap.add_argument("--note", default="", help="with --report: a paragraph on how the"
                    " logs were made")
    a = ap.parse_args(argv)
    if a.report:
        batches: dict[str, Batch] = {}
        for path in a.report:
            for b in load_log(path):
                if b.command in batches:
                    batches[b.command].trials += b.trials
                    batches[b.command].outside += b.outside
                    batches[b.command].finished += b.finished
                else:
                    batches[b.command] = b
        order = [*LONG, *SHORT]
        return report(sorted(batches.values(), key=lambda b: order.index(b.command)),
                      a.quick, interpreter_start(), a.note)
    if a.run:
        rng = random.Random(a.seed)
        for name in a.run:
            b = trials(name, _args(name), a.trials or 10, rng, span=a.span, log=a.log)
            print(f"[interrupts] {name}: {len(b.trials) - len(b.bad)} of {len(b.trials)} good,"
                  f" {b.finished} finished first, {len(b.outside)} outside the window",
                  flush=True)
            for t in b.bad:
                print(f"  BAD at {t.delay:.2f} s: {t.outcome}: {t.stderr.strip()[-300:]!r}"
                      f" {t.left_alive}", flush=True)
        return 0
    plan = None
    if a.trials:
        plan = [(k, v, a.trials) for k, v, _ in _plan(a.quick)]
    return main(a.quick, plan, a.log)


if __name__ == "__main__":
    sys.exit(_cli())
