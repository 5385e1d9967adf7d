"""Issue 21, items 4 and 5 beyond the fuzz: Ctrl-C at random moments, output folders checked
before the work, the CLI's help agreeing with its checks, the explorer's handshake errors,
and the examples the issue names (each a regression test)."""

from __future__ import annotations

import math
import random
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor import homogeneous
from kirchtaylor.cli import main

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


# ----------------------------------------------------------------------------- interrupts


@pytest.mark.parametrize("name", ["chaos", "strobe"])
def test_ctrl_c_at_random_moments_is_exit_130_and_one_line(name: str) -> None:
    # issue 21: Ctrl-C during `chaos` exited 0 with a KeyboardInterrupt traceback in 2 of 8
    # trials; the 50-trial run per command is validation/interrupts.py
    from validation.interrupts import LONG, interpreter_start, trials

    # NOTE: CI cost. The commands are made long (10x the periods) so that they are still
    # running when the signal comes, drawn in the first 3 s after CPython's own start-up:
    # the import, the compilation and the first chunks. On a loaded machine a signal may
    # still come before the launcher has armed its handler, or after the command has
    # ended (CI once: exit 0, silent); the launcher's stamps tell those moments apart
    # exactly, and those draws are made again (at most 5 per trial).
    args = [str(10 * int(a)) if prev == "--periods" else a
            for prev, a in zip(["", *LONG[name][:-1]], LONG[name], strict=True)]
    lo = interpreter_start()
    got = trials(name, args, 3, random.Random(len(name)), span=lo + 3.0, lo=lo)
    assert len(got.trials) == 3, (got.finished, [(t.window, t.outcome) for t in got.outside])
    bad = [(t.delay, t.outcome, t.stderr[-400:], t.left_alive) for t in got.bad]
    assert not bad, f"{name} (T = {got.span:.1f} s): {bad}"


@pytest.mark.parametrize("case", ["swallowed", "after the end"])
def test_the_harness_tells_a_lost_interrupt_from_one_after_the_end(
        case: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # both end with exit 0 and nothing on stderr; only the first is a failure of the
    # command. A stand-in command: it arms the handler, then either loses Ctrl-C for 2 s
    # (as a library that swallows it would) or disarms it and takes 2 s to exit
    from validation import interrupts

    script = tmp_path / "stand_in.py"
    script.write_text(
        "import os, signal, sys, time\n"
        "import _kirchtaylor_launcher as L\n"
        "signal.signal(signal.SIGINT, L._on_sigint); L._stamp('armed')\n"  # one thread
        + ("signal.signal(signal.SIGINT, signal.SIG_IGN)\n" if case == "swallowed" else
           "L._stamp('disarmed'); signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})\n")
        + "time.sleep(2.0)\n"
        "os._exit(0)\n")
    monkeypatch.setattr(interrupts, "command_line", lambda args, d: [sys.executable, str(script)])
    monkeypatch.setenv("PYTHONPATH", str(ROOT))
    t, sent = interrupts.run_once("stand-in", [], tmp_path, 1.0)
    assert sent and t.returncode == 0 and not t.lines, t
    assert t.window == ("command" if case == "swallowed" else "ended"), t
    assert not t.good if case == "swallowed" else True
    assert 0 < t.armed_after < 1.0, t


def test_the_harness_counts_a_zombie_of_the_group_as_dead() -> None:
    # a finished `reproduce` was "still alive 1 s after exit" in 6 of 6 trials: its
    # resource tracker, dead but not yet reaped by PID 1 (a zombie for ~1.5 s here)
    import os

    from validation.interrupts import live_members

    if not Path("/proc/self/stat").exists():
        pytest.skip("reads /proc")
    code = ("import os, time\n"
            "pid = os.fork()\n"
            "if pid == 0: os._exit(0)\n"
            "os.waitid(os.P_PID, pid, os.WEXITED | os.WNOWAIT)\n"  # dead, left unreaped
            "print(flush=True); time.sleep(30)\n")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                            start_new_session=True)
    try:
        assert proc.stdout is not None
        proc.stdout.readline()
        states = []
        for p in Path("/proc").iterdir():
            try:
                stat = (p / "stat").read_text()
            except OSError:
                continue
            rest = stat[stat.rindex(")") + 2:].split()
            if p.name.isdigit() and int(rest[2]) == proc.pid:
                states.append(rest[0])
        assert len(states) == 2 and states.count("Z") == 1, states  # the leader, its child
        alive = live_members(proc.pid)
        assert len(alive) == 1 and alive[0].startswith(f"{proc.pid} "), alive
    finally:
        os.killpg(proc.pid, 9)
        proc.wait()


def _launch(code: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """Run ``code`` (which uses the launcher) in a fresh interpreter."""
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60, cwd=cwd)


def _is_130_and_one_line(out: subprocess.CompletedProcess[str]) -> None:
    assert out.returncode == 130, out
    assert out.stderr.strip().splitlines() == ["kirchtaylor: interrupted"], out.stderr


def test_an_interrupt_python_ignores_is_delivered_again(tmp_path: Path) -> None:
    # the mechanism of issue 21's "exit 0 with a traceback": a KeyboardInterrupt that lands
    # in a __del__ (or h5py's Cython dealloc) is printed as "Exception ignored" and lost
    code = (
        "import _kirchtaylor_launcher as L, signal, sys, time\n"
        "L.install()\n"
        "class A:\n"
        "    def __del__(self):\n"
        "        signal.raise_signal(signal.SIGINT); sum(range(10))\n"
        "try:\n"
        "    a = A(); del a\n"
        "    for _ in range(100): time.sleep(0.01)\n"
        "    print('not interrupted')\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted')\n")
    out = _launch(code, tmp_path)
    assert out.stdout.strip() == "interrupted", out
    assert "Exception ignored" not in out.stderr and "Traceback" not in out.stderr, out.stderr


def test_an_interrupt_in_a_finaliser_at_the_very_end_is_exit_130(tmp_path: Path) -> None:
    # CI's `strobe` trial that exited 0 without a word: the interrupt landed in a finaliser
    # as the command returned, and the shutdown was over before it could be raised again
    code = (
        "import _kirchtaylor_launcher as L\n"
        "L.install()\n"
        "class A:\n"
        "    def __del__(self):\n"
        "        raise KeyboardInterrupt\n"
        "a = A(); del a\n"
        "L._finish(0)\n")
    _is_130_and_one_line(_launch(code, tmp_path))


def test_an_interrupt_at_shutdown_is_exit_130_and_one_line(tmp_path: Path) -> None:
    # after the work, while threads are joined: exit 0 with "Exception ignored in: <module
    # 'threading'>" (or, later, a silent death by SIGINT) before
    code = (
        "import _kirchtaylor_launcher as L, signal, threading, time\n"
        "L.install()\n"
        "threading.Thread(target=time.sleep, args=(0.5,)).start()\n"
        "threading.Timer(0.2, signal.raise_signal, (signal.SIGINT,)).start()\n"
        "L._finish(0)\n")
    _is_130_and_one_line(_launch(code, tmp_path))


_STAGES = """\
import os, signal, sys, time
from kirchtaylor.engine.runner import progress_bar

def _note(folder, text):
    with open(os.path.join(os.environ[folder], str(os.getpid())), "w") as f:
        f.write(text)

def stage(job):
    progress_bar(False, 1, "x").close()  # tqdm's first bar in this worker
    ignored = signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    blocked = signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, [])
    _note("KT_READY", "ignored" if ignored and not blocked else "caught")
    time.sleep(120)

if __name__ == "__mp_main__":  # a worker starting, before its initializer has run
    _note("KT_START", "held" if signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, [])
          or signal.getsignal(signal.SIGINT) is signal.SIG_IGN else "caught")

if __name__ == "__main__":
    import dataclasses
    import _kirchtaylor_launcher as L
    L.install()
    from kirchtaylor.jobs.stages import run_stages
    import kt_stages
    try:
        run_stages(kt_stages.Job(), [("a", kt_stages.stage, ()), ("b", kt_stages.stage, ())], 2)
    except KeyboardInterrupt:
        print("stages: interrupted", file=sys.stderr)
        L._finish(130)
    L._finish(0)
else:
    import dataclasses

    @dataclasses.dataclass
    class Job:
        timings: dict = dataclasses.field(default_factory=dict)
"""


def test_an_interrupted_reproduce_is_one_line_and_its_workers_leave_ctrl_c_to_it(
        tmp_path: Path) -> None:
    # `reproduce` interrupted: after its one line the resource tracker wrote "There appear
    # to be 2 leaked semaphore objects to clean up at shutdown" (three lines): tqdm's
    # multiprocessing lock, made at the first bar in each spawned worker, was never
    # unregistered by a worker its parent stopped. And a worker waiting for its next
    # stage printed a KeyboardInterrupt traceback of its own: the parent stops the
    # workers (`run_stages`), so they ignore Ctrl-C; and from their first instant: one
    # that got it while it started, before its initializer had run, printed a traceback
    # (1 of 50 interrupted `reproduce` runs).
    import os
    import signal
    import time

    (tmp_path / "kt_stages.py").write_text(_STAGES)
    ready, start = tmp_path / "ready", tmp_path / "start"
    ready.mkdir()
    start.mkdir()
    env = dict(os.environ, KT_READY=str(ready), KT_START=str(start),
               PYTHONPATH=os.pathsep.join([str(tmp_path), str(ROOT)]))
    proc = subprocess.Popen([sys.executable, "kt_stages.py"], cwd=tmp_path, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        t_end = time.monotonic() + 240
        while len(list(ready.iterdir())) < 2 and time.monotonic() < t_end:
            time.sleep(0.05)
        time.sleep(0.1)  # the files written
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=240)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert sorted(f.read_text() for f in start.iterdir()) == ["held", "held"]
    assert sorted(f.read_text() for f in ready.iterdir()) == ["ignored", "ignored"]
    assert proc.returncode == 130, err
    assert err.strip().splitlines() == ["stages: interrupted"], err


# --------------------------------------------------------------------- the command line


@pytest.mark.parametrize("argv", [
    ["strobe", "--out", "{f}/sub/x.png"],
    ["orbit", "--out", "{f}/x.png"],
    ["orbit", "--out", "{d}/x.png", "--save", "{f}/o.csv"],
    ["chaos", "--out", "{f}/x.h5"],
    ["continuation", "--out", "{f}/x.png"],
    ["chart", "--quick", "--out", "{f}/x.png"],
    ["reproduce", "--quick", "--out", "{f}/out"],
])
def test_output_folders_are_checked_before_the_work(argv: list[str], tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]
                                                    ) -> None:
    # a folder that cannot be made (its parent is a file; root writes anywhere else)
    f = tmp_path / "a_file"
    f.write_text("x")
    rc = main([a.replace("{f}", str(f)).replace("{d}", str(tmp_path)) for a in argv])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, err
    assert "cannot write in the folder" in err and str(f) in err


def test_alpha_help_agrees_with_the_check(capsys: pytest.CaptureFixture[str]) -> None:
    # issue 21: --alpha's help said |alpha| < 1, but -0.001 was refused
    with pytest.raises(SystemExit):
        main(["strobe", "--help"])
    assert "0 <= alpha < 1" in capsys.readouterr().out
    rc = main(["strobe", "--alpha", "-0.001", "--out", "/nonexistent-kt/x.png"])
    assert rc == 2
    assert "0 <= alpha < 1" in capsys.readouterr().err


def test_explorer_logs_one_line_for_a_malformed_websocket_token() -> None:
    pytest.importorskip("bokeh")
    import asyncio
    import logging

    from tornado.httpclient import HTTPRequest
    from tornado.websocket import websocket_connect

    from kirchtaylor.jobs.explore import BackgroundServer

    records: list[logging.LogRecord] = []

    class Keep(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            records.append(record)

    h = Keep(level=logging.WARNING)
    logging.getLogger("tornado").addHandler(h)
    try:
        with BackgroundServer() as url:
            async def connect(token: str) -> None:
                req = HTTPRequest(url.replace("http", "ws") + "ws",
                                  headers={"Origin": url.rstrip("/")})
                try:
                    c = await websocket_connect(req, subprotocols=["bokeh", token])
                    await asyncio.sleep(0.2)
                    c.close()
                except Exception:  # noqa: BLE001 - the client side may see a closed socket
                    pass

            for token in ("garbage", "a.b.c", "eyJ4IjoxfQ", "%%%"):
                asyncio.run(connect(token))
            import urllib.request

            assert urllib.request.urlopen(url, timeout=30).status == 200  # still up
    finally:
        logging.getLogger("tornado").removeHandler(h)
    assert records, "no handshake error was logged at all"
    for r in records:
        assert r.exc_info is None and "\n" not in r.getMessage(), r.getMessage()


# ------------------------------------------------------------ the issue's named examples


def _refused(fn, arg: str, kind: type[Exception] = ValueError) -> str:
    with pytest.raises(kind) as e:
        fn()
    msg = str(e.value)
    assert arg in msg and "\n" not in msg, msg
    return msg


def test_the_issues_examples_are_refused_at_the_door(rod06: kt.Rod) -> None:
    import heyoka as hy

    p = kt.RodParameters()
    po = kt.fixed_point(rod06, (2.08, 0.0))
    _refused(lambda: kt.certify(po, steps=10**6), "max_steps")
    _refused(lambda: kt.certify(po, taylor_order=2000), "taylor_order")
    _refused(lambda: kt.enclose_strobe(rod06, (2.0, 0.0), steps=10**7), "max_steps")
    _refused(lambda: kt.strobe(rod06, [[2.0, 0.0]], 1, fp_type=hy.real, prec=3000), "prec")
    _refused(lambda: homogeneous.force_for_theta0(p, 2.043, dps=10**6), "dps")
    _refused(lambda: homogeneous.theta0(p, dps=10**30), "dps")
    _refused(lambda: kt.map_jacobian(rod06, (2.0, 0.0), 1e300), "n_periods")
    _refused(lambda: homogeneous.elliptic_orbit(p, 1e-300), "theta")
    _refused(lambda: kt.helix_force(0.086, 0.043, 0.0), "theta")
    for bad in (math.nan, math.inf, 1j):
        _refused(lambda bad=bad: kt.helix_force(0.086, 0.043, bad), "theta",
                 TypeError if isinstance(bad, complex) else ValueError)
    o = kt.orbit(rod06, (2.0, 0.0), rod06.period, 21)
    _refused(lambda: kt.plot_rod(o, azimuth=math.nan), "azimuth")
    _refused(lambda: kt.plot_rod(None), "orbit", TypeError)
    _refused(lambda: kt.classify(0.5, parabolic_tol=math.nan), "parabolic_tol")
    imap = kt.indicator_map(rod06, [1.5, 2.0], [0.0], 2)
    _refused(lambda: kt.chaotic_fraction(imap, threshold=math.nan), "threshold")
    _refused(lambda: kt.FourierModulus(0.12, cos_coeffs=b"x"), "cos_coeffs", TypeError)
    _refused(lambda: kt.strobe(rod06, [[2.0, 0.0]], 1, progress=object()), "progress",
             TypeError)
    _refused(lambda: kt.Rod.paper(omega_ratio="abc"), "omega_ratio", TypeError)
    with pytest.warns(DeprecationWarning):
        _refused(lambda: kt.strobe(rod06, [[2.0, 0.0]], 1, chunk=0), "chunk")
    _refused(lambda: kt.Rod("not parameters", None), "params", TypeError)
    _refused(lambda: kt.Rod(p, "not a profile"), "modulus", TypeError)
    br = kt.continuation(kt.Rod.paper(1.9, 0.1), (2.03, 0.0), (1.9, 2.1))
    _refused(lambda: kt.locus(br.bifurcations[0], omega_range=0.5), "omega_range", TypeError)
    # a 3000-row array is quoted short, on one line
    msg = _refused(lambda: kt.strobe(rod06, np.full((3000, 2), np.nan), 1), "initial")
    assert len(msg) < 300


@pytest.mark.parametrize("argv", [
    "appendix --dps 1000000", "appendix --order 100000",
    "strobe --periods 1e12 --out {d}/x.png", "orbit --periods 1e300 --out {d}/x.png",
    "orbit --samples 1e12 --out {d}/x.png", "chaos --periods 1e12 --grid 2x2 --out {d}/y.h5",
    "certify --taylor-order 5000", "certify --max-steps 1e30", "fixed-points --grid 1e9",
    "continuation --steps 1e12 --out {d}/c.png", "strobe --theta-min nan --out {d}/x.png",
])
def test_the_command_line_refuses_unbounded_work_in_one_line(
        argv: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(argv.replace("{d}", str(tmp_path)).split())
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and "error:" in err, err
