"""Fault injection on the files kirchtaylor writes: runs killed at random moments, run files
with bytes overwritten, two writers racing for one path, and a killed reproduction. Checks
that nothing committed is lost and nothing is misreported: every outcome is either the
uninterrupted run's numbers, bit for bit, or a refusal that says why.

``python -m validation --only fault_injection`` writes ``results/fault_injection.md`` and
``.png`` (kills, corruption, races, a watched run) and, one report each, ``_sweep`` (bit
flips over a run file's used bytes), ``_disk`` (the writers on a full tmpfs, needs root),
``_reproduce`` and ``_exports``; ``python -m validation.fault_injection --part=NAME`` runs
one of them (NAME: base, sweep, disk, reproduce, exports).
"""

from __future__ import annotations

import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import textwrap
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

import kirchtaylor as kt

from ._common import Report, figure

ROD = kt.Rod.paper(1.0, 0.5)
INIT = [[0.4, 0.0], [1.0, 0.0], [1.5, 0.1], [2.08, 0.0], [2.6, 0.0], [0.8, -0.1]]
CHILD = textwrap.dedent("""
    import sys, numpy as np, kirchtaylor as kt
    kind, path, n, chunk = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    rod, init = kt.Rod.paper(1.0, 0.5), np.array(eval(sys.argv[5]))
    say = lambda done, total: print(done, flush=True)
    if kind == "strobe":
        kt.run_strobe(path, rod, init, n, chunk=chunk, callback=say)
    else:
        kt.run_indicators(path, rod, init, n, chunk=chunk, renorm=10, callback=say)
""")


def _same(a: Path, b: Path) -> bool:
    """The committed numbers of two run files agree bit for bit."""
    import h5py

    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        if int(fa.attrs["completed"]) != int(fb.attrs["completed"]):
            return False
        for name in ("points", "log_norm", "fli", "megno", "periods", "initial"):
            if name in fb and not np.array_equal(fa[name][()], fb[name][()], equal_nan=True):
                return False
        # the live state slot (the other holds the previous chunk's, which no reader uses)
        chunk = int(json.loads(fb.attrs["settings"])["chunk"])
        live = (-(-int(fb.attrs["completed"]) // chunk)) % 2
        return all(np.array_equal(fa["state"][k][live], fb["state"][k][live])
                   for k in fb["state"])


def _reference(d: Path, kind: str, n: int, chunk: int) -> tuple[Path, float]:
    ref = d / f"ref_{kind}.h5"
    t0 = time.perf_counter()
    if kind == "strobe":
        kt.run_strobe(ref, ROD, INIT, n, chunk=chunk)
    else:
        kt.run_indicators(ref, ROD, INIT, n, chunk=chunk, renorm=10)
    return ref, time.perf_counter() - t0


def _kills(d: Path, refs: dict[str, tuple[Path, float]], n: int, chunk: int, trials: int,
           rng: random.Random) -> list[tuple[Any, ...]]:
    """SIGKILL a streamed run at a random moment (before its first commit too), resume it
    here, compare with the uninterrupted run."""
    rows = []
    for trial in range(trials):
        kind = ("strobe", "indicators")[trial % 2]
        ref, t_ref = refs[kind]
        path = d / f"kill{trial}.h5"
        proc = subprocess.Popen([sys.executable, "-c", CHILD, kind, str(path), str(n),
                                 str(chunk), repr(INIT)], stdout=subprocess.PIPE, text=True)
        assert proc.stdout is not None
        early = trial % 3 == 0  # a third are killed before (or while) the file is created
        if not early:
            proc.stdout.readline()
        delay = rng.random() * (0.3 if early else 0.8 * t_ref)
        time.sleep(delay)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        done = kt.read_info(path)["completed"] if path.exists() else None
        leftovers = sorted(p.name for p in d.glob(f"kill{trial}.h5.*"))
        if path.exists():
            kt.resume_run(path)
        else:
            (kt.run_strobe if kind == "strobe" else kt.run_indicators)(
                path, ROD, INIT, n, chunk=chunk, **({} if kind == "strobe" else
                                                    {"renorm": 10}))
        rows.append((trial, kind, f"{delay:.2f}", "-" if done is None else done,
                     ", ".join(leftovers) or "-", "yes" if _same(path, ref) else "NO"))
    return rows


def _corruptions(d: Path, refs: dict[str, tuple[Path, float]], trials: int,
                 rng: random.Random) -> list[tuple[Any, ...]]:
    """Overwrite 8 random bytes of a finished run file, then load it and resume it one
    chunk further: each must either refuse or give the uninterrupted numbers."""
    rows = []
    for trial in range(trials):
        kind = ("strobe", "indicators")[trial % 2]
        ref = refs[kind][0]
        path = d / f"corrupt{trial}.h5"
        shutil.copy(ref, path)
        target = "anywhere"
        if trial % 4 != 3:  # most hit the stored bytes of a dataset; the rest anywhere
            target, (offset, _) = _dataset_bytes(path, rng)
        else:
            offset = rng.randrange(0, path.stat().st_size - 8)
        with path.open("r+b") as fh:
            fh.seek(offset)
            old = fh.read(8)
            fh.seek(offset)
            fh.write(bytes(rng.randrange(256) for _ in range(8)))
        outcome = []
        for what, fn in (("load", lambda p=path, k=kind: (kt.load_strobe(p) if k == "strobe"
                                                          else kt.load_indicators(p))),
                         ("resume", lambda p=path: kt.resume_run(p))):
            try:
                fn()
                outcome.append((what, "ran"))
            except Exception as exc:  # a refusal of any kind is a correct outcome here
                outcome.append((what, f"refused ({type(exc).__name__}:"
                                      f" {str(exc).split(':')[-1].strip()[:60]})"))
        try:
            same = _same(path, ref)
        except Exception:  # an unreadable file cannot be mistaken for a good one
            same = None
        ran = all(o[1] == "ran" for o in outcome)
        # misreported = it ran to the end and the numbers differ from the reference
        misreported = ran and same is False
        rows.append((trial, kind, target, offset, old.hex(),
                     "; ".join(f"{w}: {o}" for w, o in outcome),
                     {True: "yes", False: "no", None: "unreadable"}[same],
                     "NO" if misreported else "yes"))
    return rows


def _dataset_bytes(path: Path, rng: random.Random) -> tuple[str, tuple[int, int]]:
    """A random number a reader uses (a committed element of a random dataset, in the live
    state slot for the state) and the (offset, length) of its bytes in the file."""
    import h5py

    with h5py.File(path, "r") as f:
        chunk = int(json.loads(f.attrs["settings"])["chunk"])
        live = (-(-int(f.attrs["completed"]) // chunk)) % 2
        names: list[str] = []
        f.visititems(lambda name, obj: names.append(name) if isinstance(obj, h5py.Dataset)
                     and obj.size and obj.dtype.kind in "fiu" and name != "checksums"
                     else None)
        name = names[rng.randrange(len(names))]
        ds = f[name]
        idx = [rng.randrange(n) for n in ds.shape]
        if name.startswith("state/"):
            idx[0] = live
        size = ds.dtype.itemsize
        if ds.chunks is None:
            return name, (ds.id.get_offset() + int(np.ravel_multi_index(idx, ds.shape)) * size,
                          size)
        cs = ds.chunks
        origin = tuple(i - i % c for i, c in zip(idx, cs, strict=True))
        info = ds.id.get_chunk_info_by_coord(origin)
        inner = int(np.ravel_multi_index([i % c for i, c in zip(idx, cs, strict=True)], cs))
        # (a compressed chunk is shorter than its data: stay inside its stored bytes)
        return name, (info.byte_offset + min(inner * size, max(info.size - 8, 0)), size)


def _race(d: Path) -> list[tuple[Any, ...]]:
    """Two `kirchtaylor chaos` runs on one path: the second with --overwrite while the
    first runs; then a file replaced under a running run."""
    out = d / "race.h5"
    base = [sys.executable, "-m", "kirchtaylor", "chaos", "--grid", "12x8", "--periods", "300",
            "--chunk", "30", "--no-progress", "--out", str(out)]
    a = subprocess.Popen([*base, "--alpha", "0.5"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    time.sleep(6.0)  # a started and holds the file
    b = subprocess.run([*base, "--alpha", "0.3", "--overwrite"], capture_output=True, text=True,
                       check=False)
    a_out, a_err = a.communicate()
    alpha_in_file = kt.read_info(out)["provenance"]["profile"].get("alpha")
    rows = [("second writer (--overwrite) while the first runs", b.returncode,
             (b.stderr.strip().splitlines() or ["-"])[-1][:110]),
            ("first writer", a.returncode, (a_out.strip().splitlines() or ["-"])[-1][:110]),
            ("alpha in the file (first writer's 0.5)", alpha_in_file, "")]
    # the file replaced under a running run (as by a tool that ignores the lock)
    other = d / "other.h5"
    kt.run_indicators(other, ROD, INIT, 20, chunk=10, renorm=10)
    # (ten times the periods: the run must still be writing when its file is replaced; at
    # 300 periods a fast run had finished before, and exited 0 rightly)
    long = [*base[:7], "3000", *base[8:]]
    c = subprocess.Popen([*long, "--alpha", "0.2", "--overwrite"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    # NOTE: replaced once the run has committed a chunk of its own file (its progress
    # record names its pid). A fixed 6 s sleep replaced the file before a slow start (a
    # loaded machine) had created its own: the run's file then replaced the other one, and
    # its exit 0 was right; this trial reported that as the failure "exit 0".
    t0 = time.perf_counter()
    while c.poll() is None and time.perf_counter() - t0 < 600:
        time.sleep(0.1)
        try:
            info = kt.read_info(out)
        except Exception:  # between files
            continue
        if (info.get("writer") or {}).get("pid") == c.pid and info["completed"] >= 30:
            break
    os.replace(other, out)
    c_out, c_err = c.communicate()
    rows.append(("a run whose file was replaced under it (after its first commit)",
                 c.returncode, (c_err.strip().splitlines() or ["-"])[-1][:110]))
    return rows


def _reproduce_kill(d: Path, rng: random.Random) -> list[tuple[Any, ...]]:
    """Kill `kirchtaylor reproduce --quick` at random moments in a folder holding an older
    run; every visible file must be whole and the folder marked incomplete."""
    import matplotlib.image as mpimg

    rows = []
    out = d / "repro"
    out.mkdir()
    (out / "report.md").write_text("an older run's report\n")
    for trial in range(2):
        proc = subprocess.Popen([sys.executable, "-m", "kirchtaylor", "reproduce", "--quick",
                                 "--no-progress", "--out", str(out)],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        delay = (8 + rng.random() * 10) if trial == 0 else (25 + rng.random() * 15)
        time.sleep(delay)
        finished = proc.poll() is not None  # it may end before the kill: no marker then
        if not finished:
            os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        broken = []
        for png in out.glob("*.png"):
            try:
                mpimg.imread(png)
            except Exception:  # a truncated PNG does not decode
                broken.append(png.name)
        marked = (out / "INCOMPLETE").exists()
        rows.append((trial, f"{delay:.1f}" + (" (had finished)" if finished else ""),
                     len(list(out.glob("*.png"))), ", ".join(broken) or "none",
                     "yes" if marked != finished else "NO"))
    return rows


# ---------------------------------------------------------------------------- full disks


@contextmanager
def small_disk(size: int) -> Iterator[Path | None]:
    """A fresh tmpfs of ``size`` bytes (None where this process may not mount one)."""
    d = Path(tempfile.mkdtemp(prefix="kt-disk-"))
    mounted = False
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(d)],
                           capture_output=True, check=False)
        mounted = r.returncode == 0
    try:
        yield d if mounted else None
    finally:
        if mounted:
            subprocess.run(["umount", "-l", str(d)], capture_output=True, check=False)
        shutil.rmtree(d, ignore_errors=True)


def fill(disk: Path, leave: int) -> Path:
    """Fill ``disk`` with one file so that about ``leave`` bytes stay free."""
    st = os.statvfs(disk)
    free = st.f_bavail * st.f_frsize
    filler = disk / "filler"
    with filler.open("wb") as fh:
        todo = max(0, free - leave)
        block = b"\0" * (1 << 20)
        while todo > 0:
            try:
                todo -= fh.write(block[: min(todo, len(block))])
            except OSError:
                break
    return filler


def _blocks(path: Path) -> int:
    """The disk space ``path`` takes (0 when it is not there)."""
    try:
        return path.stat().st_blocks * 512
    except OSError:
        return 0


def _clear(disk: Path) -> None:
    for p in disk.iterdir():
        if p.is_dir():
            shutil.rmtree(p)
        else:
            p.unlink()


def _one_line(err: str) -> bool:
    """A clean failure: one line on stderr, no traceback, no exception h5py swallowed."""
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    return len(lines) == 1 and "Traceback" not in err and "Exception ignored" not in err


WRITER = textwrap.dedent("""
    import json, sys, numpy as np, kirchtaylor as kt
    kind, path, n, chunk = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    init = np.array(json.loads(sys.argv[5]))
    rod = kt.Rod.paper(0.6, 0.1)
    try:
        if kind == "strobe":
            kt.run_strobe(path, rod, init, n, chunk=chunk, tol=1e-8)
        else:
            kt.run_indicators(path, rod, init, n, chunk=chunk, renorm=10, tol=1e-8)
    except OSError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
""")
# (64 orbits: a strobe run's points fill a 256 kB storage chunk at period 256, so a
# later commit must allocate; the indicator runs' histories allocate at the first commit)
TRIAL_ORBITS, TRIAL_CHUNK = 64, 20
TRIAL_PERIODS = {"strobe": 300, "indicators": 200, "chaos CLI": 200}


def _grid_init(n: int) -> list[list[float]]:
    th = np.linspace(0.4, 2.6, n)
    return [[float(t), 0.05 * ((i % 3) - 1)] for i, t in enumerate(th)]


def _prefix_same(path: Path, ref: Path, kind: str) -> bool:
    """What ``path`` loads is the reference run's first ``completed`` periods, bit for bit."""
    if kind == "strobe":
        a, b = kt.load_strobe(path), kt.load_strobe(ref)
        return bool(np.array_equal(a.points, b.points[:, : a.points.shape[1]]))
    import h5py

    done = kt.read_info(path)["completed"]
    if done == 0:
        return True
    kt.load_indicators(path)  # verified and loadable
    with h5py.File(path, "r") as fa, h5py.File(ref, "r") as fb:
        m = int(np.count_nonzero(fa["periods"][()] <= done))
        return all(np.array_equal(fa[k][:, :m], fb[k][:, :m]) for k in ("fli", "megno",
                                                                           "log_norm"))


def _writer_argv(kind: str, path: Path) -> list[str]:
    if kind == "chaos CLI":
        return [sys.executable, "-m", "kirchtaylor", "chaos", "--grid", "8x8", "--omega-ratio",
                "0.6", "--periods", str(TRIAL_PERIODS[kind]), "--chunk", str(TRIAL_CHUNK),
                "--renorm", "10", "--tol", "1e-8", "--no-progress", "--out", str(path)]
    return [sys.executable, "-c", WRITER, kind, str(path), str(TRIAL_PERIODS[kind]),
            str(TRIAL_CHUNK), json.dumps(_grid_init(TRIAL_ORBITS))]


def _writer_trials(kind: str, trials: int, rng: random.Random) -> list[tuple[Any, ...]]:
    """Runs on a small tmpfs that is filled while they write (after a random commit,
    leaving less room than the rest of the run needs): the disk is then freed, the file
    loaded and resumed, and compared with an uninterrupted run."""
    rows: list[tuple[Any, ...]] = []
    load_kind = "strobe" if kind == "strobe" else "indicators"
    with tempfile.TemporaryDirectory() as tmp:
        ref = Path(tmp) / "ref.h5"
        subprocess.run(_writer_argv(kind, ref), check=True, capture_output=True)
        size = ref.stat().st_size
        # the disk space the whole run takes (the file's blocks, and the PNG of chaos)
        whole = sum(p.stat().st_blocks * 512 for p in (ref, ref.with_suffix(".png"))
                    if p.exists())
        with small_disk(size + (8 << 20)) as disk:
            if disk is None:
                return []
            for trial in range(trials):
                _clear(disk)
                path = disk / "run.h5"
                at = TRIAL_CHUNK * rng.randrange(1, TRIAL_PERIODS[kind] // TRIAL_CHUNK)
                draw = rng.random()  # the free space left: this fraction of what remains
                leave = 0
                checked = trial % 2 == 0  # half with the free-space check off: real
                env = {**os.environ, "KIRCHTAYLOR_SPACE_CHECK": "1" if checked else "0"}
                proc = subprocess.Popen(_writer_argv(kind, path), stdout=subprocess.PIPE,
                                        stderr=subprocess.PIPE, text=True, env=env)
                filler, filled_at = None, "-"
                while proc.poll() is None:
                    time.sleep(0.05)
                    if filler is None:
                        try:
                            done = kt.read_info(path)["completed"]
                        except Exception:  # not created yet
                            continue
                        if done >= at:  # another process fills the disk now
                            # NOTE: leaving less than the rest of the run needs (measured
                            # on the uninterrupted run, less the blocks written so far),
                            # so that every trial meets a full disk: "a random few
                            # hundred kB" was enough to finish in 32 of 60 trials
                            remaining = whole - _blocks(path)
                            leave = int(draw * max(remaining - 8192, 0))
                            filler, filled_at = fill(disk, leave), done
                _, err = proc.communicate()
                if filler is not None:
                    filler.unlink()
                left = sorted(p.name for p in disk.iterdir() if p.name not in
                              ("run.h5", "run.png"))
                line = (err.strip().splitlines() or ["-"])[-1]
                if proc.returncode < 0:
                    how = f"CRASH (signal {-proc.returncode})"
                elif proc.returncode == 0:
                    how = "finished"
                elif _one_line(err):
                    how = "clean error"
                else:
                    how = "NOISY error"
                after, ok = "-", False
                if how == "finished":
                    ok = _same(path, ref)
                    after = "identical" if ok else "DIFFERENT"
                elif path.exists():
                    try:
                        loaded_ok = _prefix_same(path, ref, load_kind)
                    except kt.CorruptRunFile:
                        after, ok = "refused on load", True
                    else:
                        if not loaded_ok:
                            after = "READABLE BUT WRONG"
                        else:
                            done = kt.read_info(path)["completed"]
                            try:
                                kt.resume_run(path)
                            except kt.CorruptRunFile:
                                after, ok = f"loaded {done} periods; resume refused", True
                            else:
                                ok = _same(path, ref)
                                after = (f"resumed from {done}: "
                                         + ("bit-identical" if ok else "DIFFERENT"))
                else:
                    after, ok = "no file", True
                ok = ok and how in ("finished", "clean error") and not left
                rows.append((kind, trial, filled_at, f"{leave / 1024:.0f}",
                             "on" if checked else "off", proc.returncode, how,
                             line.replace(str(disk), "DISK")[:100], after,
                             ", ".join(left) or "-", "yes" if ok else "NO"))
    return rows


EXPORT = textwrap.dedent("""
    import json, os, random, sys, numpy as np, kirchtaylor as kt
    sys.path.insert(0, sys.argv[4])
    from validation.fault_injection import fill, export_content
    suffix, disk, trials = sys.argv[1], sys.argv[2], int(sys.argv[3])
    rng = random.Random(7 + len(suffix))
    rod = kt.Rod.paper(0.6)
    what, ext = suffix.split(".", 1)
    if what == "orbit":
        old, new = (kt.orbit(rod, (2.0, 0.0), 40.0, n_samples=m) for m in (200, 3000))
    elif what == "strobe":
        old, new = (kt.strobe(rod, [[2.0, 0.0], [1.5, 0.0]], m) for m in (20, 400))
    else:  # a finite rod's equilibrium
        old, new = (kt.bvp(kt.Rod(kt.RodParameters(gamma0=1.3)), 4.0, kt.Tweezers(force=1.0),
                           stability=False, n_samples=m) for m in (50, 3000))
    ref = os.path.join(disk, "..", "ref." + ext)
    new.save(ref)
    want_new = export_content(ref)
    size = os.path.getsize(ref)
    for trial in range(trials):
        for p in os.listdir(disk):
            os.unlink(os.path.join(disk, p))
        target = os.path.join(disk, "out." + ext)
        old.save(target)
        before = open(target, "rb").read()
        leave = rng.randrange(0, int(size * 1.5) + 4096)
        filler = fill(__import__("pathlib").Path(disk), leave)
        try:
            new.save(target)
            how, line = "written", ""
        except OSError as exc:
            how, line = "clean error", str(exc)
        except Exception as exc:
            how, line = "OTHER " + type(exc).__name__, str(exc)
        filler.unlink()
        now = open(target, "rb").read()
        if now == before:
            state = "old file intact"
        else:
            try:
                state = "new file whole" if export_content(target) == want_new else "MIXED"
            except Exception:
                state = "TRUNCATED"
        left = sorted(p for p in os.listdir(disk) if p != "out." + ext)
        print(json.dumps([trial, leave, how, line.splitlines()[0][:80] if line else "",
                          len(line.splitlines()), state, left]), flush=True)
""")


def export_content(path: str | Path) -> Any:
    """An export's content, independent of zip timestamps: text files as text, .npz and
    .h5 as {name: array bytes}."""
    p = Path(path)
    if p.suffix in (".csv", ".vtp"):
        return p.read_text()
    if p.suffix == ".npz":
        with np.load(p) as z:
            return {k: z[k].tobytes() for k in z.files}
    import h5py

    def raw(v: np.ndarray) -> Any:
        # (an object array's bytes are pointers: compare its strings)
        return repr(v.tolist()) if v.dtype == object else v.tobytes()

    with h5py.File(p, "r") as f:
        return {k: raw(f[k][()]) for k in f}


EXPORTS = ("orbit.vtp", "orbit.csv", "orbit.npz", "orbit.h5", "strobe.csv", "strobe.npz",
           "strobe.h5", "equilibrium.vtp", "equilibrium.csv", "equilibrium.npz",
           "equilibrium.h5")


def _export_trials(trials: int, formats: tuple[str, ...]) -> list[tuple[Any, ...]]:
    rows: list[tuple[Any, ...]] = []
    root = str(Path(__file__).resolve().parents[1])
    for suffix in formats:
        with small_disk(4 << 20) as disk:
            if disk is None:
                return []
            sub = disk / "d"
            sub.mkdir()
            r = subprocess.run([sys.executable, "-c", EXPORT, suffix, str(sub), str(trials),
                                root], capture_output=True, text=True, check=False)
            got = [json.loads(x) for x in r.stdout.splitlines()]
            outcomes: dict[str, int] = {}
            bad = 0
            for _trial, _leave, how, _line, nlines, state, left in got:
                key = f"{how}, {state}"
                outcomes[key] = outcomes.get(key, 0) + 1
                good = ((how == "clean error" and state == "old file intact" and nlines == 1)
                        or (how == "written" and state == "new file whole")) and not left
                bad += not good
            crashed = r.returncode != 0 or len(got) != trials
            rows.append((suffix, len(got), "; ".join(f"{v} {k}" for k, v in
                                                     sorted(outcomes.items())),
                         f"exit {r.returncode}" + (" CRASH" if r.returncode < 0 else ""),
                         "yes" if not bad and not crashed else "NO"))
    return rows


def _decodes(p: Path) -> bool:
    """A reproduce output is whole: it decodes (figures, arrays, JSON) or ends properly."""
    try:
        if p.suffix == ".png":
            import matplotlib.image as mpimg

            mpimg.imread(p)
        elif p.suffix == ".pdf":
            return p.read_bytes().rstrip().endswith(b"%%EOF")
        elif p.suffix == ".npz":
            with np.load(p) as z:
                for k in z.files:
                    z[k]
        elif p.suffix == ".json":
            json.loads(p.read_text())
        elif p.suffix in (".md", ".txt", ".csv"):
            return p.read_text().endswith("\n")
        elif p.suffix == ".html":
            return p.read_text().rstrip().endswith("</html>")
    except Exception:
        return False
    return True


def _reproduce_trials(trials: int, rng: random.Random) -> list[tuple[Any, ...]]:
    """`kirchtaylor reproduce --quick` into a folder holding an earlier run, on a tmpfs
    filled so that its writes fail; every file must stay whole."""
    rows: list[tuple[Any, ...]] = []
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / "old"
        subprocess.run([sys.executable, "-m", "kirchtaylor", "reproduce", "--quick",
                        "--no-progress", "--out", str(old)], check=True, capture_output=True)
        total = sum(p.stat().st_size for p in old.rglob("*") if p.is_file())
        with small_disk(2 * total + (16 << 20)) as disk:
            if disk is None:
                return []
            for trial in range(trials):
                _clear(disk)
                out = disk / "out"
                shutil.copytree(old, out)
                # (log-uniform from one page to the outputs' size: most trials fail at an
                # early figure, some only at the last, large report)
                leave = int(4096 * (total / 4096) ** rng.random())
                filler = fill(disk, leave)
                t0 = time.perf_counter()
                r = subprocess.run([sys.executable, "-m", "kirchtaylor", "reproduce",
                                    "--quick", "--no-progress", "--out", str(out)],
                                   capture_output=True, text=True, check=False,
                                   start_new_session=True)
                seconds = time.perf_counter() - t0
                filler.unlink()
                files = [p for p in out.rglob("*") if p.is_file()]
                broken = [p.name for p in files if not _decodes(p)]
                partial = [p.name for p in files if ".partial" in p.name]
                marked = (out / "INCOMPLETE").exists()
                line = (r.stderr.strip().splitlines() or ["-"])[-1]
                if r.returncode < 0:
                    how = f"CRASH (signal {-r.returncode})"
                elif r.returncode == 0:
                    how = "finished"
                elif _one_line(r.stderr):
                    how = "clean error"
                else:
                    how = "NOISY error"
                # (a disk too full for the INCOMPLETE marker itself stops the job before
                # it writes anything: then the earlier run's files must all be unchanged)
                untouched = all((out / p.relative_to(old)).is_file() and
                                (out / p.relative_to(old)).read_bytes() == p.read_bytes()
                                for p in old.rglob("*") if p.is_file())
                ok = (how == "finished" and not marked) or (
                    how == "clean error" and r.returncode == 2 and (marked or untouched))
                ok = ok and not broken and not partial
                rows.append((trial, f"{leave / 2**20:.2f}", f"{seconds:.1f}", r.returncode,
                             how, line[:90], len(files), ", ".join(broken + partial) or "none",
                             "yes" if marked else "no", "yes" if ok else "NO"))
    return rows


# ------------------------------------------------------------------------- bit flips


def used_byte_ranges(path: Path) -> list[tuple[int, int]]:
    """``[start, stop)`` byte ranges of a run file that a reader may use: everything but
    the allocated, never written parts of storage chunks (elements outside a dataset's
    current shape), which no reader reads."""
    import h5py

    size = path.stat().st_size
    unused: list[tuple[int, int]] = []
    with h5py.File(path, "r") as f:
        def visit(name: str, obj: Any) -> None:
            if not isinstance(obj, h5py.Dataset) or obj.chunks is None \
                    or obj.compression is not None:
                return
            cs, shape, item = obj.chunks, obj.shape, obj.dtype.itemsize
            for i in range(obj.id.get_num_chunks()):
                info = obj.id.get_chunk_info(i)
                grids = np.meshgrid(*[np.arange(o, o + c) for o, c in
                                      zip(info.chunk_offset, cs, strict=True)], indexing="ij")
                inside = np.ones(grids[0].shape, bool)
                for g, n in zip(grids, shape, strict=True):
                    inside &= g < n
                flat = inside.ravel()
                # runs of elements outside the shape
                edges = np.flatnonzero(np.diff(np.r_[0, (~flat).astype(int), 0]))
                for a, b in zip(edges[::2], edges[1::2], strict=True):
                    unused.append((info.byte_offset + a * item, info.byte_offset + b * item))
        f.visititems(visit)
    unused.sort()
    out, pos = [], 0
    for a, b in unused:
        if a > pos:
            out.append((pos, a))
        pos = max(pos, b)
    if pos < size:
        out.append((pos, size))
    return out


FLIPPER = textwrap.dedent("""
    import json, sys, time, numpy as np, kirchtaylor as kt
    path, out, kind = sys.argv[1], sys.argv[2], sys.argv[3]
    raw = open(path, "rb").read()
    load = kt.load_strobe if kind == "strobe" else kt.load_indicators
    good, info = load(path), kt.read_info(path)
    names = (("points", "status", "steps", "min_step", "max_step") if kind == "strobe" else
             ("lyapunov", "fli", "megno", "log_norm", "fli_history", "megno_history",
              "final", "steps", "status", "s_history"))
    def same(a):
        return (all(np.array_equal(np.asarray(getattr(a, k)), np.asarray(getattr(good, k)))
                    for k in names) and a.provenance == good.provenance
                and list(a.messages) == list(good.messages))
    for line in sys.stdin:
        off, bit = map(int, line.split())
        bad = bytearray(raw)
        bad[off] ^= 1 << bit
        open(out, "wb").write(bad)
        t0 = time.perf_counter()
        try:
            res = load(out)
            i2 = kt.read_info(out)
            keep = ("kind", "completed", "n_periods", "settings", "identity", "provenance")
            verdict = ("harmless" if same(res) and all(i2[k] == info[k] for k in keep)
                       else "WRONG")
        except kt.CorruptRunFile as exc:
            verdict = "refused"
        except Exception as exc:
            verdict = "OTHER " + type(exc).__name__ + ": " + str(exc)[:80]
        print(json.dumps([off, bit, verdict, time.perf_counter() - t0]), flush=True)
""")


def bit_flip_sweep(path: Path, kind: str, offsets: list[int], timeout: float = 10.0
                   ) -> tuple[list[tuple[int, int, str, float]], list[int]]:
    """Flip one bit (``offset % 8``) of each offset in turn and load the copy in a worker
    process; a load that takes longer than ``timeout`` is a hang (the worker is killed and
    a new one takes the next offset). Returns the rows and the hung offsets."""
    import selectors

    rows: list[tuple[int, int, str, float]] = []
    hung: list[int] = []
    todo = list(offsets)
    scratch = path.with_name(path.stem + ".flip.h5")
    while todo:
        proc = subprocess.Popen([sys.executable, "-c", FLIPPER, str(path), str(scratch), kind],
                                stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                                stderr=subprocess.DEVNULL)
        assert proc.stdin is not None and proc.stdout is not None
        sel = selectors.DefaultSelector()
        sel.register(proc.stdout, selectors.EVENT_READ)
        first = True
        while todo:
            off = todo[0]
            proc.stdin.write(f"{off} {off % 8}\n")
            proc.stdin.flush()
            # the first answer includes the worker's start-up (imports, the reference load)
            if not sel.select(timeout + (60.0 if first else 0.0)):
                hung.append(off)
                todo.pop(0)
                proc.kill()
                proc.wait()
                break
            first = False
            line = proc.stdout.readline()
            if not line:  # the worker died (a crash is a failure too)
                rows.append((off, off % 8, "CRASH", 0.0))
                todo.pop(0)
                proc.wait()
                break
            o, b, verdict, secs = json.loads(line)
            rows.append((o, b, verdict, secs))
            todo.pop(0)
        else:
            proc.stdin.close()
            proc.wait()
    return rows, hung


# ------------------------------------------------------------ watching from outside


WATCHED = textwrap.dedent("""
    import sys, numpy as np, kirchtaylor as kt
    kt.run_indicators(sys.argv[1], kt.Rod.paper(1.0, 0.5), np.array(eval(sys.argv[2])),
                      int(sys.argv[3]), chunk=10, renorm=10)
""")


def _watch(d: Path, n: int, polls: int) -> tuple[list[tuple[Any, ...]], dict[str, Any]]:
    """A run watched with read_info from this process while it writes, then killed (after
    ``polls`` answers, or once half the run is committed: on an idle machine 12 polls
    outlasted the whole run, and the kill found it finished)."""
    path = d / "watched.h5"
    proc = subprocess.Popen([sys.executable, "-c", WATCHED, str(path), repr(INIT), str(n)])
    rows: list[tuple[Any, ...]] = []
    t0 = time.perf_counter()
    lat: list[float] = []
    try:
        while len(rows) < polls and proc.poll() is None and \
                (not rows or rows[-1][2] < n // 2):
            time.sleep(0.25)
            t = time.perf_counter()
            try:
                info = kt.read_info(path)
            except FileNotFoundError:
                continue
            lat.append(time.perf_counter() - t)
            if not rows or info["completed"] != rows[-1][2]:
                rows.append((f"{t - t0:.2f}", info["source"], info["completed"],
                             info["n_periods"], json.dumps(info["status"])))
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    t = time.perf_counter()
    after = kt.read_info(path)
    lat_file = time.perf_counter() - t
    rows.append((f"{t - t0:.2f} (after SIGKILL)", after["source"], after["completed"],
                 after["n_periods"], json.dumps(after["status"])))
    last_seen = max((r[2] for r in rows[:-1]), default=0)
    kt.resume_run(path)
    ref = d / "watched_ref.h5"
    kt.run_indicators(ref, ROD, INIT, n, chunk=10, renorm=10)
    facts = {"last_seen": last_seen, "after": after["completed"], "n": n,
             "identical": _same(path, ref), "lat_progress": float(np.median(lat)) if lat
             else float("nan"), "lat_file": lat_file}
    return rows, facts


def _commit_costs(d: Path, repeats: int = 7) -> dict[str, float]:
    """What a commit costs, through the public surface: the same run (64 orbits x 200
    periods) streamed with ``chunk=5`` (40 commits) and ``chunk=200`` (one), less the same
    work done in memory in 40 `strobe` calls and in one (the restarts, which the chunks
    also cost), over the 39 extra commits; one paired difference per repeat, interleaved.
    A commit here holds its flushes, its fsync and the progress record written after it
    (which no public name times on its own)."""
    init, n, small, big = _grid_init(64), 200, 5, 200
    extra = n // small - n // big
    per_commit: list[float] = []
    for r in range(repeats):
        t: dict[str, float] = {}
        for chunk in (small, big):
            t0 = time.perf_counter()
            kt.run_strobe(d / f"costs_{r}_{chunk}.h5", ROD, init, n, chunk=chunk)
            t[f"file{chunk}"] = time.perf_counter() - t0
            t0 = time.perf_counter()
            x = np.asarray(init, dtype=float)
            for k in range(0, n, chunk):
                x = np.asarray(kt.strobe(ROD, x, chunk, first_period=k).points)[:, -1]
            t[f"memory{chunk}"] = time.perf_counter() - t0
        per_commit.append(((t[f"file{small}"] - t[f"file{big}"])
                           - (t[f"memory{small}"] - t[f"memory{big}"])) / extra)
    return {"commit": float(np.median(per_commit)), "lo": min(per_commit),
            "hi": max(per_commit), "repeats": repeats}


SWEEP: dict[str, Any] = {}


def _part_disk(rep: Report, rng: random.Random, trials: int = 22) -> None:
    """Full disks under the writers (22 trials each, at least 20 of them faulted)."""
    rep.heading("Full disks: runs on a small tmpfs filled while they write")
    writer_rows: list[tuple[Any, ...]] = []
    for kind in ("strobe", "indicators", "chaos CLI"):
        writer_rows += _writer_trials(kind, trials, rng)
    if not writer_rows:
        rep.notice("no tmpfs could be mounted (needs root): the full-disk trials are skipped")
    else:
        rep.para(f"Each trial runs {TRIAL_ORBITS} orbits (`run_strobe`, `run_indicators`; an"
                 " 8x8 grid for `kirchtaylor chaos`) in chunks of"
                 f" {TRIAL_CHUNK} periods in a subprocess writing to a tmpfs mounted for the"
                 " trial; after a random commit another process fills the disk, leaving a"
                 " random fraction of the space the rest of the run needs (the uninterrupted"
                 " run's blocks, file and PNG, less those written so far), so that the run"
                 " must meet a full disk. Half the trials switch the free-space check off"
                 " (`KIRCHTAYLOR_SPACE_CHECK=0`), so that HDF5's own writes fail. Then the"
                 " disk is freed, the file loaded (it must be the uninterrupted run's first"
                 " `completed` periods, bit for bit) and resumed (it must then equal the"
                 " uninterrupted run bit for bit), or refused as corrupt. 'left' lists"
                 " files left beside it (lock, progress record, temporary files).")
        rep.table(["writer", "trial", "filled after", "kB left", "space check", "exit",
                   "outcome", "last line", "then", "left", "ok"], writer_rows)
        rep.check("no writer crashed or printed more than one line on a full disk",
                  all(r[6] in ("finished", "clean error") for r in writer_rows),
                  f"{len(writer_rows)} trials")
        rep.check("no file readable but wrong after a full disk; every interrupted run"
                  " resumed bit-identically or was refused",
                  all(r[-1] == "yes" for r in writer_rows))
        faulted = {k: sum(r[0] == k and r[6] != "finished" for r in writer_rows)
                   for k in dict.fromkeys(r[0] for r in writer_rows)}
        rep.check("the disk filled up mid-run in at least 20 trials of every writer",
                  all(v >= 20 for v in faulted.values()),
                  ", ".join(f"{k}: {v} of {sum(r[0] == k for r in writer_rows)}"
                            for k, v in faulted.items()))


def _part_reproduce(rep: Report, rng: random.Random, trials: int) -> None:
    """Full disks under `kirchtaylor reproduce --quick`."""
    rep.heading("Full disks: `kirchtaylor reproduce --quick`")
    repro = _reproduce_trials(trials, rng)
    if repro:
        rep.para("The output folder holds an earlier run's files; the tmpfs is filled"
                 " to a random free space (log-uniform from 4 kB to the size of the"
                 " outputs) and the job is run into it. It must end with exit 0, or with"
                 " one line on stderr and exit 2; every file left must decode (PNG, PDF,"
                 " NPZ, JSON, text ending with its newline), no temporary file may be"
                 " left, and an unfinished folder is marked INCOMPLETE (or, when even the"
                 " marker did not fit, holds the earlier run's files unchanged).")
        rep.table(["trial", "MB free", "seconds", "exit", "outcome", "last line",
                   "files", "broken / partial", "INCOMPLETE", "ok"], repro)
        failed = sum(r[4] == "clean error" for r in repro)
        rep.check("reproduce on a full disk: one line, exit 2, no truncated file",
                  all(r[-1] == "yes" for r in repro),
                  f"{len(repro)} trials, {failed} ended with the disk full")


def _part_sweep(rep: Report, d: Path, quick: bool, rng: random.Random) -> None:
    """The bit-flip sweep."""
    rep.heading("Bit flips over a run file's used bytes")
    sweep_rows = []
    for kind, stride in (("strobe", 3),) if quick else (("strobe", 3), ("indicators", 12)):
        f = d / f"flip_{kind}.h5"
        if kind == "strobe":
            kt.run_strobe(f, ROD, INIT[:4], 12, chunk=3)
        else:
            kt.run_indicators(f, ROD, INIT[:4], 20, chunk=10, renorm=10)
        used = [o for a, b in used_byte_ranges(f) for o in range(a, b)]
        offsets = rng.sample(used, 20) if quick else used[::stride]
        t0 = time.perf_counter()
        rows, hung = bit_flip_sweep(f, kind, offsets)
        took = time.perf_counter() - t0
        counts: dict[str, int] = {}
        for r in rows:
            key = r[2] if r[2] in ("harmless", "refused") else r[2].split(":")[0]
            counts[key] = counts.get(key, 0) + 1
        SWEEP[kind] = rows
        slow_row = max(rows, key=lambda r: r[3], default=(0, 0, "", 0.0))
        slow = slow_row[3]
        other = [r for r in rows if r[2] not in ("harmless", "refused")]
        sweep_rows.append((kind, f.stat().st_size, len(used), "random 20" if quick else
                           f"every {stride}rd/th ({len(offsets)})", counts.get("refused", 0),
                           counts.get("harmless", 0), len(other), len(hung),
                           f"{slow:.2f} (offset {slow_row[0]})", f"{took:.0f}"))
        for r in other[:5]:
            rep.para(f"{kind}: offset {r[0]} bit {r[1]}: {r[2]}")
    rep.para("One bit flipped per offset (bit = offset mod 8) over the bytes a reader may"
             " use (the whole file but the allocated, never written parts of storage"
             " chunks), each copy loaded (`load_strobe` / `load_indicators`, and"
             " `read_info`) in a worker process that must answer within 10 s. 'harmless':"
             " everything loaded equals the unflipped file's (numbers, statuses, messages,"
             " provenance, settings); 'refused': `CorruptRunFile`. Any other outcome is a"
             " failure.")
    rep.table(["file", "bytes", "used bytes", "offsets flipped", "refused", "harmless",
               "other", "hung > 10 s", "slowest load (s)", "sweep (s)"], sweep_rows)
    rep.check("every bit flip refused or harmless, none loaded wrong",
              all(r[6] == 0 for r in sweep_rows))
    rep.check("no load hung past 10 s", all(r[7] == 0 for r in sweep_rows),
              "slowest " + ", ".join(r[8] for r in sweep_rows) + " s")


def _part_watch(rep: Report, d: Path, quick: bool) -> None:
    """A run watched from a second process, then killed; commit costs."""
    rep.heading("A run watched from a second process, then killed")
    rows, facts = _watch(d, 400, 3 if quick else 12)
    rep.para("`run_indicators` writes in a subprocess while this process polls"
             " `kt.read_info` every 0.25 s (HDF5 locks a file open for writing, so the"
             " writer's progress record `<file>.progress.json` answers, with the writer's"
             " pid); the writer is then killed with SIGKILL and the file itself read and"
             " resumed.")
    rep.table(["t (s)", "source", "completed", "n_periods", "status"], rows)
    rep.check("read_info answers from a second process while the run writes",
              any(r[1] == "progress record" for r in rows[:-1]))
    rep.check("the writer was killed before it finished", facts["after"] < facts["n"],
              f"{facts['after']} of {facts['n']} periods in the file after the kill")
    rep.check("after the SIGKILL nothing committed is lost and the resume is bit-identical",
              facts["after"] >= facts["last_seen"] and facts["identical"],
              f"last seen {facts['last_seen']}, in the file {facts['after']}")
    costs = _commit_costs(d, 2 if quick else 7)  # (quick: CI, where only the checks count)
    rep.para(f"Costs: a commit with its flushes, its fsync and the progress record written"
             f" after it {costs['commit'] * 1e3:.2f} ms (median of {costs['repeats']} paired"
             f" runs, {costs['lo'] * 1e3:.2f} to {costs['hi'] * 1e3:.2f} ms: `run_strobe` of 64"
             " orbits x 200 periods at chunk=5 less chunk=200, less the same chunks in memory,"
             " over the 39 extra commits); `read_info` from the progress record"
             f" {facts['lat_progress'] * 1e3:.2f} ms, from the file after the kill"
             f" {facts['lat_file'] * 1e3:.1f} ms.")


def base_main(quick: bool = False) -> int:
    """Kills, corruption, races, the killed reproduction and a watched run:
    ``results/fault_injection.md``."""
    rep = Report("fault_injection", "Fault injection: kills, full disks, corruption and races",
                 "killed, disk-full, corrupted and raced runs against uninterrupted ones",
                 quick=quick)
    n, chunk = (60, 10) if quick else (300, 30)
    kills, corruptions = (3, 6) if quick else (12, 40)
    rng = random.Random(20261216)
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        refs = {k: _reference(d, k, n, chunk) for k in ("strobe", "indicators")}

        rows = _kills(d, refs, n, chunk, kills, rng)
        rep.heading("Runs killed with SIGKILL, then resumed")
        rep.para(f"{len(INIT)} orbits x {n} periods in chunks of {chunk}, in a subprocess"
                 " killed at a random moment (a third before or during the file's creation);"
                 " then resumed here (or started again when no file was left) and compared"
                 " with an uninterrupted run, every dataset and the final state bit for bit."
                 " Leftovers are the files beside the run file after the kill (a lock left by"
                 " the killed process is taken over on resume).")
        rep.table(["trial", "kind", "killed after (s)", "completed at kill", "left beside it",
                   "identical after resume"], rows)
        rep.check("every killed run resumes bit-identically",
                  all(r[-1] == "yes" for r in rows), f"{len(rows)} trials")
        rep.check("no .creating file is left by a kill",
                  all(".creating" not in r[4] for r in rows))

        rows = corrupt_rows = _corruptions(d, refs, corruptions, rng)
        rep.heading("Run files with 8 bytes overwritten at a random offset")
        rep.para("A finished run file is copied, 8 random bytes are written at a random"
                 " offset, and the file is loaded and resumed. Bytes in unused space or in"
                 " metadata that does not change a number may leave it intact; everything"
                 " else must be refused (checksum of each committed chunk and of the state,"
                 " HDF5's own checks). 'not misreported' fails when a load or resume ran to"
                 " the end with numbers that differ from the reference.")
        rep.table(["trial", "kind", "dataset hit", "offset", "old bytes", "outcome",
                   "identical", "not misreported"], rows)
        refused = sum("refused" in r[5] for r in rows)
        rep.check("no corrupted file is read or resumed silently with other numbers",
                  all(r[-1] == "yes" for r in rows),
                  f"{refused} of {len(rows)} refused, the rest identical")

        _part_watch(rep, d, quick)

        if not quick:
            rows = _race(d)
            rep.heading("Two writers on one path")
            rep.table(["case", "exit status / value", "last line printed"], rows)
            rep.check("a second --overwrite writer is refused while the first runs",
                      rows[0][1] == 2 and "being written" in rows[0][2], rows[0][2])
            rep.check("the first writer finishes with its own results",
                      rows[1][1] == 0 and rows[2][1] == 0.5, f"alpha {rows[2][1]}")
            rep.check("a run whose file was replaced under it fails instead of reporting"
                      " the other file", rows[3][1] == 2 and "replaced" in rows[3][2],
                      rows[3][2])

            rows = _reproduce_kill(d, rng)
            rep.heading("`kirchtaylor reproduce --quick` killed at random moments")
            rep.table(["trial", "killed after (s)", "PNG files", "PNG files that do not"
                       " decode", "INCOMPLETE marker right (present iff killed)"], rows)
            rep.check("no truncated figure under a real name after a kill",
                      all(r[3] == "none" for r in rows))
            rep.check("a killed reproduction leaves its folder marked incomplete",
                      all(r[4] == "yes" for r in rows))
        else:
            rep.notice("quick run: the races and the killed reproduction are skipped")

    fig = figure(figsize=(7, 3.6))
    ax = fig.add_subplot()
    kinds = sorted({r[2].split("/")[0] for r in corrupt_rows})
    refused = [sum(1 for r in corrupt_rows if r[2].split("/")[0] == k and "refused" in r[5])
               for k in kinds]
    intact = [sum(1 for r in corrupt_rows if r[2].split("/")[0] == k and "refused" not in r[5])
              for k in kinds]
    ax.barh(kinds, refused, color="tab:blue", label="refused (checksum or HDF5 error)")
    ax.barh(kinds, intact, left=refused, color="tab:gray",
            label="ran, numbers identical to the reference")
    ax.set_xlabel("corrupted copies of a run file (8 bytes overwritten)")
    wrong = sum(r[-1] == "NO" for r in corrupt_rows)
    ax.set_title(f"{len(corrupt_rows)} corruptions by the dataset hit:"
                 f" {wrong or 'none'} misreported", fontsize=9)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    return rep.write(fig)


def part_main(part: str, quick: bool = False) -> int:
    """One part on its own report: ``disk`` (the writers on a full tmpfs), ``reproduce``,
    ``sweep`` (bit flips) or ``exports``; ``results/fault_injection_<part>.md``."""
    if part == "exports":
        return exports_main()
    rng = random.Random({"disk": 21, "reproduce": 22, "sweep": 23}[part])
    titles = {"disk": "Fault injection: runs on a full disk",
              "reproduce": "Fault injection: `kirchtaylor reproduce` on a full disk",
              "sweep": "Fault injection: a bit-flip sweep over run files"}
    rep = Report(f"fault_injection_{part}", titles[part], titles[part].split(": ")[1],
                 quick=quick)
    fig = None
    with tempfile.TemporaryDirectory() as tmp:
        if part == "disk":
            _part_disk(rep, rng)
        elif part == "reproduce":
            trials = int(os.environ.get("KIRCHTAYLOR_REPRODUCE_TRIALS", "20"))
            _part_reproduce(rep, rng, trials)
        else:
            _part_sweep(rep, Path(tmp), quick, rng)
            fig = figure(figsize=(7, 3.6))
            ax = fig.add_subplot()
            for kind, color in (("strobe", "tab:blue"), ("indicators", "tab:orange")):
                rows = SWEEP.get(kind, [])
                if not rows:
                    continue
                offs = np.array([r[0] for r in rows], float)
                refused = np.array([r[2] == "refused" for r in rows])
                bins = np.linspace(0, offs.max() + 1, 40)
                h_all, _ = np.histogram(offs, bins)
                h_ref, _ = np.histogram(offs[refused], bins)
                frac = np.where(h_all > 0, h_ref / np.maximum(h_all, 1), np.nan)
                ax.step(bins[:-1] / 1024, frac, where="post", color=color,
                        label=f"{kind} file ({len(rows)} flips)")
            ax.set_xlabel("offset in the file (kB)")
            ax.set_ylabel("fraction of flips refused")
            ax.set_ylim(-0.02, 1.02)
            wrong = sum(r[2] not in ("harmless", "refused") for k in SWEEP for r in SWEEP[k])
            ax.set_title(f"bit flips: refused or harmless; other outcomes: {wrong}",
                         fontsize=9)
            ax.legend(fontsize=7)
    return rep.write(fig)


def exports_main() -> int:
    """Only the exports on a full disk (``python -m validation.fault_injection --exports``),
    as ``results/fault_injection_exports.md``."""
    rep = Report("fault_injection_exports", "Fault injection: exports on a full disk",
                 "every export format saved over a good file on a full tmpfs", quick=False)
    rows = _export_trials(20, EXPORTS)
    rep.para("For each format, a good file is written on a tmpfs, the disk is filled to a"
             " random free space below 1.5 times the new file's size, and a different"
             " result is saved over it (`Orbit.save`, `StrobeMap.save`,"
             " `Equilibrium.save`). The file must"
             " then be the old one, byte for byte, after a one-line OSError, or the new"
             " one whole (its content equal to the same export written on a free disk);"
             " nothing may be left beside it.")
    rep.table(["format", "trials", "outcomes", "process", "ok"], rows)
    rep.check("every export on a full disk left the old file or the whole new one",
              bool(rows) and all(r[-1] == "yes" for r in rows), f"{20 * len(rows)} trials")
    return rep.write(None)


def main(quick: bool = False) -> int:
    """Every part: the base report (kills, corruption, races, a watched run), the sweep,
    and in a full run the disk, reproduce and export parts (each its own report)."""
    rcs = [base_main(quick), part_main("sweep", quick)]
    if not quick:
        rcs += [part_main(p) for p in ("disk", "reproduce", "exports")]
    return max(rcs)


if __name__ == "__main__":  # pragma: no cover
    parts = [a.split("=", 1)[1] for a in sys.argv if a.startswith("--part=")
             and a != "--part=base"]
    if parts:
        raise SystemExit(max(part_main(p, quick="--quick" in sys.argv) for p in parts))
    if "--part=base" in sys.argv:
        raise SystemExit(base_main(quick="--quick" in sys.argv))
    raise SystemExit(main(quick="--quick" in sys.argv))
