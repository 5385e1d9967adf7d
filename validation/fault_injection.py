"""Fault injection on the files kirchtaylor writes: runs killed at random moments, run files
with bytes overwritten, two writers racing for one path, and a killed reproduction. Checks
that nothing committed is lost and nothing is misreported: every outcome is either the
uninterrupted run's numbers, bit for bit, or a refusal that says why.

``python -m validation --only fault_injection`` writes ``results/fault_injection.md`` and
``.png``.
"""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import textwrap
import time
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
    import shutil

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
    c = subprocess.Popen([*base, "--alpha", "0.2", "--overwrite"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    time.sleep(6.0)
    os.replace(other, out)
    c_out, c_err = c.communicate()
    rows.append(("a run whose file was replaced under it", c.returncode,
                 (c_err.strip().splitlines() or ["-"])[-1][:110]))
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


def main(quick: bool = False) -> int:
    rep = Report("fault_injection", "Fault injection: kills, corruption and races",
                 "killed, corrupted and raced runs against uninterrupted ones", quick=quick)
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


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main(quick="--quick" in sys.argv))
