"""HDF5 streaming: stored runs equal in-memory ones, survive SIGKILL and resume bit for bit,
refuse to mix settings; and the ``chaos`` command line."""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import h5py
import heyoka as hy
import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor import (
    cli,
    indicators,
    load_indicators,
    load_map,
    load_strobe,
    read_info,
    resume_run,
    run_indicators,
    run_strobe,
)

INIT = np.array([[0.6, 0.1], [0.5, 0.2], [1.0, 0.2], [2.0, -0.3], [0.8, 0.15], [0.7, -0.2],
                 [1.2, -0.2], [1.9, 0.25]])
ROD = kt.Rod.paper(1.0, 0.5)
IND = ("lyapunov", "fli", "megno", "log_norm", "fli_history", "megno_history", "final",
       "steps", "s_history", "status")


def _same(a: object, b: object, names: tuple[str, ...]) -> None:
    for name in names:
        x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        assert x.shape == y.shape and np.array_equal(x, y), name


def _datasets(path: Path) -> dict[str, np.ndarray]:
    """Every committed number in a run file: series cut at ``completed``, the live slot."""
    info = read_info(path)
    done, chunk = info["completed"], info["settings"]["chunk"]
    slot = (-(-done // chunk)) % 2
    out: dict[str, np.ndarray] = {}
    with h5py.File(path, "r") as f:
        for name, ds in f.items():
            if isinstance(ds, h5py.Group):
                for k, v in ds.items():
                    out[f"state/{k}"] = np.asarray(v[slot])
            elif name == "points":
                out[name] = ds[:, : done + 1]
            elif name in ("log_norm", "fli", "megno"):
                out[name] = ds[:, : np.count_nonzero(f["periods"][()] <= done)]
            elif name == "periods":
                out[name] = ds[: np.count_nonzero(ds[()] <= done)]
            else:
                out[name] = ds[()]
    return out


def _assert_files_equal(a: Path, b: Path) -> None:
    da, db = _datasets(a), _datasets(b)
    assert da.keys() == db.keys()
    for k in da:
        assert da[k].shape == db[k].shape and np.array_equal(da[k], db[k]), k


# --------------------------------------------------------------------------------------


def test_stored_indicators_equal_in_memory_bit_for_bit(tmp_path: Path) -> None:
    f = tmp_path / "ind.h5"
    s = run_indicators(f, ROD, INIT, 60, chunk=20, renorm=10, every=10)
    assert s.done and s.ok and s.completed == 60 and s.n_orbits == 8
    _same(load_indicators(f), indicators(ROD, INIT, 60, renorm=10, every=10), IND)


def test_stored_strobe_restarts_at_each_chunk(tmp_path: Path) -> None:
    f = tmp_path / "s.h5"
    run_strobe(f, ROD, INIT[:3], 30, chunk=12)
    sm = load_strobe(f)
    assert sm.points.shape == (3, 31, 2) and sm.ok
    first = kt.strobe(ROD, INIT[:3], 12, batch=False)
    np.testing.assert_array_equal(sm.points[:, :13], first.points)
    second = kt.strobe(ROD, sm.points[:, 12], 12, first_period=12, batch=False)
    np.testing.assert_array_equal(sm.points[:, 12:25], second.points)
    assert sm.steps.sum() > 0 and sm.provenance["chunk"] == 12


def test_interrupted_in_process_then_resumed(tmp_path: Path) -> None:
    full, cut = tmp_path / "full.h5", tmp_path / "cut.h5"
    run_indicators(full, ROD, INIT, 80, chunk=20, renorm=10)

    class Stop(Exception):
        pass

    def stop_after_two(done: int, total: int) -> None:
        if done >= 40:
            raise Stop

    with pytest.raises(Stop):
        run_indicators(cut, ROD, INIT, 80, chunk=20, renorm=10, callback=stop_after_two)
    assert read_info(cut)["completed"] == 40
    s = run_indicators(cut, ROD, INIT, 80, chunk=20, renorm=10, resume=True)
    assert s.resumed_from == 40 and s.completed == 80
    _assert_files_equal(full, cut)
    assert len(read_info(cut)["sessions"]) == 2


_CHILD = textwrap.dedent(
    """
    import sys, numpy as np, kirchtaylor as kt
    from kirchtaylor import run_indicators, run_strobe
    kind, path = sys.argv[1], sys.argv[2]
    init = np.array({init})
    rod = kt.Rod.paper(1.0, 0.5)
    def say(done, total):
        print(done, flush=True)
    if kind == "strobe":
        run_strobe(path, rod, init, {n}, chunk={chunk}, callback=say)
    else:
        run_indicators(path, rod, init, {n}, chunk={chunk}, renorm=10, callback=say)
    """
)


@pytest.mark.parametrize("kind", ["strobe", "indicators"])
def test_sigkill_mid_run_then_resume_is_bit_identical(tmp_path: Path, kind: str) -> None:
    n, chunk = 400, 40
    path = tmp_path / f"{kind}.h5"
    code = _CHILD.format(init=INIT.tolist(), n=n, chunk=chunk)
    proc = subprocess.Popen([sys.executable, "-c", code, kind, str(path)],
                            stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None
        seen = [proc.stdout.readline() for _ in range(2)]
        assert all(line.strip() for line in seen), seen
        os.kill(proc.pid, signal.SIGKILL)  # in the middle of the third chunk
    finally:
        proc.wait(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    done = read_info(path)["completed"]
    assert 2 * chunk <= done < n and done % chunk == 0
    # what survived is readable and is exactly the committed part
    if kind == "strobe":
        assert load_strobe(path).points.shape == (8, done + 1, 2)
        resumed = run_strobe(path, ROD, INIT, n, chunk=chunk, resume=True)
        ref = run_strobe(tmp_path / "ref.h5", ROD, INIT, n, chunk=chunk)
        _same(load_strobe(path), load_strobe(tmp_path / "ref.h5"), ("points", "status",
                                                                    "steps"))
    else:
        assert load_indicators(path).n_periods == done
        resumed = run_indicators(path, ROD, INIT, n, chunk=chunk, renorm=10, resume=True)
        ref = run_indicators(tmp_path / "ref.h5", ROD, INIT, n, chunk=chunk, renorm=10)
        _same(load_indicators(path), load_indicators(tmp_path / "ref.h5"), IND)
    assert resumed.resumed_from == done and resumed.done and ref.done
    _assert_files_equal(path, tmp_path / "ref.h5")


def test_failures_and_messages_survive_the_file(tmp_path: Path) -> None:
    f = tmp_path / "fail.h5"
    run_indicators(f, ROD, INIT[:3], 20, chunk=10, renorm=10, max_steps=2000)
    got, want = load_indicators(f), indicators(ROD, INIT[:3], 20, renorm=10, every=10,
                                               max_steps=2000)
    assert "max-steps" in set(want.status)  # the budget runs out for some orbit
    _same(got, want, ("status", "steps"))
    assert got.messages == want.messages and any("step budget" in m for m in got.messages)


def test_resume_run_from_the_file_alone_and_extend(tmp_path: Path) -> None:
    f = tmp_path / "r.h5"
    run_indicators(f, ROD, INIT[:4], 40, chunk=20, renorm=10, every=10)
    s = resume_run(f, n_periods=60)
    assert s.completed == 60
    _same(load_indicators(f), indicators(ROD, INIT[:4], 60, renorm=10, every=10), IND)
    g = tmp_path / "s.h5"
    run_strobe(g, ROD, INIT[:2], 20, chunk=10)
    assert resume_run(g, n_periods=30).completed == 30


def test_longdouble_runs_are_stored_exactly(tmp_path: Path) -> None:
    f = tmp_path / "ld.h5"
    x0 = [[np.longdouble("0.6") + np.longdouble(2.0) ** -60, 0.1]]
    run_indicators(f, ROD, x0, 10, chunk=10, renorm=5, every=5, fp_type=np.longdouble)
    with h5py.File(f, "r") as h:
        assert h["initial"].dtype == np.longdouble
        assert h["initial"][0, 0] == x0[0][0]  # not rounded to double
    _same(load_indicators(f), indicators(ROD, x0, 10, renorm=5, every=5,
                                         fp_type=np.longdouble), IND)


def test_provenance_attributes(tmp_path: Path) -> None:
    f = tmp_path / "p.h5"
    run_indicators(f, ROD, INIT[:2], 10, chunk=10, renorm=10, tol=1e-12)
    with h5py.File(f, "r") as h:
        a = {k: v.decode() if isinstance(v, bytes) else v for k, v in h.attrs.items()}
        # texts are fixed-length strings (no HDF5 global heap): h5py reads them as bytes
        assert isinstance(h.attrs["provenance"], bytes)
        assert a["format"] == "kirchtaylor-run" and a["kind"] == "indicators"
        assert a["p_psi"] == ROD.params.p_psi and a["force"] == ROD.params.force
        assert a["profile.alpha"] == 0.5 and a["profile.omega"] == ROD.modulus.omega
        assert a["tol"] == 1e-12 and a["fp_type"] == "double" and a["heyoka"] == hy.__version__
        assert a["chunk"] == 10 and a["n_periods"] == 10 and a["completed"] == 10
        prov = json.loads(a["provenance"])
        assert prov["profile"]["kind"] == "cosine" and "kirchtaylor" in prov
        np.testing.assert_array_equal(h["initial"][()], INIT[:2])


# --------------------------------------------------------------------------------------
# refusals


@pytest.fixture()
def stored(tmp_path: Path) -> Path:
    f = tmp_path / "base.h5"
    run_indicators(f, ROD, INIT[:2], 20, chunk=10, renorm=10)
    return f


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"rod": ROD.with_alpha(0.4)}, "profile = .*'alpha': 0.5.* in the file"),
        ({"rod": kt.Rod.paper(1.0, 0.5, params=kt.RodParameters(force=0.014))},
         "force = 0.01378.* in the file, 0.014 now"),
        ({"initial": INIT[:2] + 1e-9}, "its initial differs"),
        ({"tol": 1e-10}, "tol = None in the file, 1e-10 now"),
        ({"fp_type": np.longdouble}, "fp_type = 'double' in the file"),
        ({"chunk": 20}, "chunk = 10 in the file, 20 now"),
        ({"renorm": 5}, "renorm = 10 in the file, 5 now"),
        ({"v0": (1.0, 0.0)}, "its v0 differs"),
    ],
)
def test_resume_refuses_other_settings(stored: Path, change: dict, match: str) -> None:
    args = {"rod": ROD, "initial": INIT[:2], "chunk": 10, "renorm": 10, **change}
    with pytest.raises(ValueError, match=match):
        run_indicators(stored, args.pop("rod"), args.pop("initial"), 30, resume=True, **args)
    assert read_info(stored)["completed"] == 20  # untouched


def test_file_refusals(stored: Path, tmp_path: Path) -> None:
    with pytest.raises(FileExistsError, match="exists; resume it"):
        run_indicators(stored, ROD, INIT[:2], 20, chunk=10)
    with pytest.raises(FileNotFoundError, match="nothing to resume"):
        run_indicators(tmp_path / "none.h5", ROD, INIT[:2], 20, resume=True)
    with pytest.raises(ValueError, match="holds a indicators run, not a strobe run"):
        run_strobe(stored, ROD, INIT[:2], 20, chunk=10, resume=True)
    with pytest.raises(ValueError, match="n_periods must be at least the 20 periods"):
        run_indicators(stored, ROD, INIT[:2], 10, chunk=10, renorm=10, resume=True)
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as h:
        h["x"] = 1
    with pytest.raises(ValueError, match="not a kirchtaylor run file"):
        load_indicators(other)
    partial = tmp_path / "partial.h5"
    run_indicators(partial, ROD, INIT[:2], 15, chunk=10, renorm=5)
    with pytest.raises(ValueError, match="its last chunk is partial"):
        run_indicators(partial, ROD, INIT[:2], 30, chunk=10, renorm=5, resume=True)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"chunk": 15, "renorm": 10}, r"chunk must be a multiple of renorm \(10\)"),
        ({"chunk": 20, "renorm": 10, "every": 15}, r"and of every \(15\)"),
        ({"fp_type": hy.real128}, "supports fp_type float and numpy.longdouble"),
        ({"chunk": 0}, "chunk must be >= 1"),
    ],
)
def test_bad_run_arguments(tmp_path: Path, kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        run_indicators(tmp_path / "x.h5", ROD, INIT[:1], 20, **kwargs)
    assert not (tmp_path / "x.h5").exists()


# --------------------------------------------------------------------------------------
# the command line


def _chaos_args(*argv: str) -> argparse.Namespace:
    return cli.build_parser().parse_args(["chaos", *argv])


def test_cli_chaos_writes_file_and_png_and_resumes(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "fli.h5"
    base = ["--grid", "3x2", "--periods", "20", "--chunk", "10", "--alpha", "0.5",
            "--out", str(out)]
    assert _chaos_args(*base).func(_chaos_args(*base)) == 0
    assert out.exists() and out.with_suffix(".png").exists()
    m = load_map(out)
    assert m.fli.shape == (2, 3) and m.n_periods == 20
    np.testing.assert_array_equal(m.theta, np.linspace(0.1, 3.0, 3))
    assert "chaotic fraction" in capsys.readouterr().out
    more = [*base[:3], "30", *base[4:], "--resume"]
    assert _chaos_args(*more).func(_chaos_args(*more)) == 0
    assert load_map(out).n_periods == 30
    with pytest.raises(ValueError, match="refusing to resume"):
        bad = [*more, "--alpha", "0.4"]
        _chaos_args(*bad).func(_chaos_args(*bad))


def test_cli_errors_are_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                 capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)  # as if dask were not installed
    rc = cli.main(["chaos", "--grid", "2x2", "--periods", "2", "--workers", "2",
                   "--out", str(tmp_path / "x.h5")])
    err = capsys.readouterr().err
    assert rc == 2 and "need dask.distributed" in err and len(err.strip().splitlines()) == 1
    rc = cli.main(["chaos", "--theta-range", "2", "1", "--out", str(tmp_path / "y.h5")])
    assert rc == 2 and "--theta-range must satisfy" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["chaos", "--grid", "20by20"])
    assert "must look like 200x200" in capsys.readouterr().err


def test_resume_with_more_periods_and_default_chunk(tmp_path: Path) -> None:
    """Regression: the default chunk depends on n_periods, so a resume that asks for more
    periods was refused ("other settings"); it now takes the file's chunk."""
    rod = kt.Rod.paper(omega_ratio=1.0)
    x0 = [[2.0, 0.0], [1.5, 0.02]]
    grown = tmp_path / "grown.h5"
    kt.run_indicators(grown, rod, x0, 100)
    kt.run_indicators(grown, rod, x0, 200, resume=True)
    chunk = kt.read_info(grown)["settings"]["chunk"]
    fresh = tmp_path / "fresh.h5"
    kt.run_indicators(fresh, rod, x0, 200, chunk=chunk)
    a, b = kt.load_indicators(grown), kt.load_indicators(fresh)
    np.testing.assert_array_equal(a.lyapunov, b.lyapunov)
    np.testing.assert_array_equal(a.fli, b.fli)


# --------------------------------------------------------------------------------------
# a killed reproduce takes its workers with it


def _children() -> dict[int, int]:
    """pid -> parent pid of every process (Linux /proc)."""
    out = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            out[int(d.name)] = int(stat.rsplit(")", 1)[1].split()[1])
    return out


def _descendants(pid: int) -> set[int]:
    ppid = _children()
    found, todo = set(), [pid]
    while todo:
        p = todo.pop()
        kids = {c for c, pp in ppid.items() if pp == p} - found
        found |= kids
        todo.extend(kids)
    return found


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")
def test_a_killed_reproduce_takes_its_workers_with_it(tmp_path: Path) -> None:
    import time

    proc = subprocess.Popen([sys.executable, "-m", "kirchtaylor", "reproduce", "--quick",
                             "--workers", "2", "--no-progress", "--out", str(tmp_path / "o")],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    kids: set[int] = set()
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and len(kids) < 3:  # 2 workers + the tracker
            time.sleep(0.2)
            kids = _descendants(proc.pid)
        assert len(kids) >= 3, kids
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
        deadline = time.monotonic() + 10
        alive = kids
        while alive and time.monotonic() < deadline:
            time.sleep(0.2)
            alive = {k for k in kids if Path(f"/proc/{k}").exists()
                     and "zombie" not in Path(f"/proc/{k}/status").read_text().lower()}
        assert not alive, f"left running after the parent's SIGKILL: {sorted(alive)}"
    finally:
        for k in kids:  # the processes this test started, should the test fail
            with contextlib.suppress(OSError):
                os.kill(k, signal.SIGKILL)
        with contextlib.suppress(OSError):
            os.killpg(proc.pid, signal.SIGKILL)


# --------------------------------------------------------------------------------------
# faults: write errors, full disks, damaged files (issue 21, item 3; issue 25)

FEW = INIT[:3]


def _strobe_ref(tmp_path: Path, n: int = 12, chunk: int = 3) -> Path:
    ref = tmp_path / "ref_s.h5"
    if not ref.exists():
        run_strobe(ref, ROD, FEW, n, chunk=chunk)
    return ref


def _fail_flush_at(monkeypatch: pytest.MonkeyPatch, call: int) -> None:
    """Make the ``call``-th flush of a run file fail as a full disk does."""
    import errno

    from kirchtaylor.io.runfile import RunFile

    calls = {"n": 0}
    real = RunFile._flush

    def flush(self: RunFile, sync: bool = False) -> None:
        calls["n"] += 1
        if calls["n"] == call:
            raise OSError(errno.ENOSPC, "No space left on device")
        real(self, sync)

    monkeypatch.setattr(RunFile, "_flush", flush)


@pytest.mark.parametrize("call", [3, 4, 5, 9])
def test_an_injected_write_error_ends_at_its_commit_and_resumes_bit_for_bit(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, call: int) -> None:
    ref = _strobe_ref(tmp_path)
    f = tmp_path / "s.h5"
    with monkeypatch.context() as m:
        _fail_flush_at(m, call)
        with pytest.raises(kt.RunWriteError, match="no space left on the device") as err:
            run_strobe(f, ROD, FEW, 12, chunk=3)
    msg = str(err.value)
    assert len(msg.splitlines()) == 1 and str(f) in msg
    done = read_info(f)["completed"]  # what the failed commit left: the one before
    assert done < 12 and done % 3 == 0 and f"keeps the {done} periods" in msg
    np.testing.assert_array_equal(load_strobe(f).points, load_strobe(ref).points[:, :done + 1])
    assert not (tmp_path / "s.h5.lock").exists()
    resume_run(f)
    _assert_files_equal(f, ref)


def test_injected_errors_in_indicator_runs_and_dataset_writes(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    ref, f = tmp_path / "ref.h5", tmp_path / "i.h5"
    run_indicators(ref, ROD, FEW, 40, chunk=10, renorm=10)
    with monkeypatch.context() as m:
        _fail_flush_at(m, 6)
        with pytest.raises(kt.RunWriteError):
            run_indicators(f, ROD, FEW, 40, chunk=10, renorm=10)
    assert 0 < read_info(f)["completed"] < 40
    # a write that fails inside h5py (not at the flush)
    real = h5py.Dataset.__setitem__
    seen = {"n": 0}

    def setitem(self: h5py.Dataset, key: object, value: object) -> None:
        seen["n"] += 1
        if seen["n"] == 12:
            raise OSError("Can't write data (file write failed: errno = 28)")
        real(self, key, value)

    with monkeypatch.context() as m:
        m.setattr(h5py.Dataset, "__setitem__", setitem)
        with pytest.raises(kt.RunWriteError, match="no space left"):
            run_indicators(f, ROD, FEW, 40, chunk=10, renorm=10, resume=True)
    resume_run(f)
    _assert_files_equal(f, ref)
    _same(load_indicators(f), load_indicators(ref), IND)


def test_no_room_for_a_commit_is_refused_before_writing(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "m.h5"
    run_indicators(out, kt.Rod.paper(1.0, 0.1), None, 20, grid=([0.5, 2.0], [0.0, 0.1]),
                   chunk=10, renorm=10)
    real = os.statvfs

    class Full:
        def __init__(self, st: os.statvfs_result) -> None:
            self.f_frsize, self.f_bavail = st.f_frsize, 3

    monkeypatch.setattr(os, "statvfs", lambda p: Full(real(p)))
    rc = cli.main(["chaos", "--resume", str(out), "--periods", "40", "--no-progress"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, err
    assert "no space left on the device" in err and str(out) in err
    monkeypatch.undo()
    assert read_info(out)["completed"] == 20
    with h5py.File(out) as h:  # only the session log changed: no data were written
        assert h["fli"].shape[1] == 2


# ------------------------------------------------------------------- damaged run files


def _edit_attr(path: Path, name: str, value: object) -> None:
    with h5py.File(path, "r+") as h:
        h.attrs[name] = value


@pytest.mark.parametrize(("edit", "why"), [
    (lambda h: h.attrs.__setitem__("provenance", np.bytes_(
        h.attrs["provenance"].replace(b'"alpha": 0.5', b'"alpha": 0.3'))), "metadata"),
    (lambda h: h.attrs.__setitem__("settings", np.bytes_(
        h.attrs["settings"].replace(b'"chunk": 10', b'"chunk": 20'))), "metadata"),
    (lambda h: h.attrs.__setitem__("gamma0", 9.0), "metadata"),
    (lambda h: h.attrs.__setitem__("completed", 10), "completed count"),
    (lambda h: h.__delitem__("checksums"), "checksum table is missing"),
    (lambda h: h["checksums"].resize((1, 6)), "no checksum for the commit"),
])
def test_edited_metadata_and_tables_are_refused(tmp_path: Path, edit: object, why: str,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "m.h5"
    run_indicators(f, ROD, INIT[:2], 20, chunk=10, renorm=10, grid=None)
    with h5py.File(f, "r+") as h:
        edit(h)  # type: ignore[operator]
    for load in (load_indicators, resume_run):
        with pytest.raises(kt.CorruptRunFile, match=f"{f} is corrupt.*{why}"):
            load(f)
    assert isinstance(kt.CorruptRunFile("x"), ValueError)


def test_a_row_beyond_completed_is_checked(tmp_path: Path) -> None:
    f = tmp_path / "b.h5"
    run_strobe(f, ROD, FEW, 6, chunk=3)
    with h5py.File(f, "r+") as h:  # as an interrupted commit leaves it: one row beyond
        h.attrs["completed"], h.attrs["completed_check"] = 3, ~3
    assert load_strobe(f).points.shape == (3, 4, 2)  # its data match its row: harmless
    with h5py.File(f, "r+") as h:
        h["points"][0, 5, 0] += 1.0  # now they do not
    with pytest.raises(kt.CorruptRunFile, match="chunk ending at period 6"):
        load_strobe(f)


def test_every_corrupt_file_is_exit_2_with_corrupt_and_its_name(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "m.h5"
    assert cli.main(["chaos", "--grid", "2x2", "--periods", "4", "--chunk", "2", "--renorm",
                     "2", "--no-progress", "--out", str(out)]) == 0
    data = bytearray(out.read_bytes())
    broken = {"truncated.h5": bytes(data[: len(data) // 2]),
              "superblock.h5": bytes(data[:8]) + b"\xff" * 8 + bytes(data[16:]),
              "zeros.h5": bytes(len(data))}
    with h5py.File(out, "r+") as h:
        h.attrs["alpha"] = 0.25
    broken["meta.h5"] = out.read_bytes()
    for name, raw in broken.items():
        p = tmp_path / name
        p.write_bytes(raw)
        for argv in (["chaos", "--resume", str(p), "--no-progress"],):
            rc = cli.main(argv)
            err = capsys.readouterr().err.strip()
            assert rc == 2 and "corrupt" in err and str(p) in err, (name, err)
            assert len(err.splitlines()) == 1 and "Traceback" not in err
        with pytest.raises(kt.CorruptRunFile, match=name):
            load_map(p)
        with pytest.raises(kt.CorruptRunFile, match=name):
            read_info(p)


def test_a_bit_flip_sample_is_refused_or_harmless_and_never_hangs(tmp_path: Path) -> None:
    """A sample of the sweep in validation/fault_injection.py: 25 single-bit flips in the
    bytes a strobe file uses, loaded in a subprocess (a hang fails the test by its
    timeout)."""
    root = str(Path(__file__).resolve().parents[1])
    if root not in sys.path:
        sys.path.insert(0, root)
    from validation.fault_injection import used_byte_ranges

    f = _strobe_ref(tmp_path)
    used = [o for a, b in used_byte_ranges(f) for o in range(a, b)]
    code = textwrap.dedent("""
        import json, random, sys, numpy as np, kirchtaylor as kt
        path, out, seed = sys.argv[1], sys.argv[2], int(sys.argv[3])
        used = json.loads(sys.stdin.read())
        raw = open(path, "rb").read()
        good = kt.load_strobe(path)
        rng = random.Random(seed)
        for _ in range(25):
            off = rng.choice(used)
            bad = bytearray(raw)
            bad[off] ^= 1 << rng.randrange(8)
            open(out, "wb").write(bad)
            try:
                sm = kt.load_strobe(out)
                same = (np.array_equal(sm.points, good.points) and
                        list(sm.status) == list(good.status) and
                        np.array_equal(sm.steps, good.steps) and
                        sm.provenance == good.provenance)
                print(json.dumps([off, "harmless" if same else "WRONG"]), flush=True)
            except kt.CorruptRunFile as exc:
                print(json.dumps([off, "refused"]), flush=True)
            except Exception as exc:
                print(json.dumps([off, "other " + type(exc).__name__ + str(exc)]), flush=True)
    """)
    res = subprocess.run([sys.executable, "-c", code, str(f), str(tmp_path / "flip.h5"),
                          "2112"], capture_output=True, text=True, timeout=10 * 60,
                         input=json.dumps(used))
    rows = [json.loads(line) for line in res.stdout.splitlines()]
    assert len(rows) == 25, res.stderr[-2000:]
    kinds = {r[1] for r in rows}
    assert kinds <= {"harmless", "refused"}, [r for r in rows if r[1] not in
                                               ("harmless", "refused")]
    assert "refused" in kinds


# ---------------------------------------------------------------------- the lock


def test_the_lock_names_the_holders_pid_and_host(tmp_path: Path) -> None:
    import socket

    from kirchtaylor.io.runfile import writer_lock

    f = tmp_path / "a.h5"
    with writer_lock(f), pytest.raises(FileExistsError) as err:
        run_strobe(f, ROD, FEW, 2, chunk=1, overwrite=True)
    assert f"process {os.getpid()} on {socket.gethostname()}" in str(err.value)
    assert "None" not in str(err.value)


# ----------------------------------------------------- watching a run from outside


_WRITER = textwrap.dedent("""
    import sys, numpy as np, kirchtaylor as kt
    path = sys.argv[1]
    kt.run_indicators(path, kt.Rod.paper(1.0, 0.5), np.array({init}), 400, chunk=10,
                      renorm=10, callback=lambda k, n: print(k, flush=True))
""")


def test_read_info_from_another_process_while_it_writes_and_after_a_sigkill(
        tmp_path: Path) -> None:
    f = tmp_path / "w.h5"
    proc = subprocess.Popen([sys.executable, "-c", _WRITER.format(init=INIT.tolist()),
                             str(f)], stdout=subprocess.PIPE, text=True)
    seen = []
    try:
        assert proc.stdout is not None
        for _ in range(3):
            k = int(proc.stdout.readline())
            info = read_info(f)  # h5py could not open the file here: "unable to lock"
            assert info["source"] == "progress record"
            assert info["writer"]["pid"] == proc.pid
            assert info["completed"] >= k and info["n_periods"] == 400
            assert info["kind"] == "indicators" and info["n_orbits"] == len(INIT)
            seen.append(info["completed"])
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=60)
    after = read_info(f)  # the writer is gone: the file itself
    assert after["source"] == "file" and after["writer"] is None
    assert after["completed"] >= seen[-1] and after["n_periods"] == 400
    assert set(after) >= {"kind", "completed", "n_periods", "done", "n_orbits", "status",
                          "run_id", "settings", "identity", "provenance", "sessions", "grid"}
    assert load_indicators(f).n_periods == after["completed"]  # nothing committed lost


# ------------------------------------------------------------ full disks (a real tmpfs)


@contextlib.contextmanager
def _tmpfs(size: int):  # type: ignore[no-untyped-def]
    """A tmpfs of ``size`` bytes mounted for the test (skipped where that is impossible)."""
    import shutil
    import tempfile

    if not hasattr(os, "geteuid") or os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    d = Path(tempfile.mkdtemp(prefix="kt-tmpfs-"))
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(d)],
                       capture_output=True, check=False)
    if r.returncode != 0:
        shutil.rmtree(d, ignore_errors=True)
        pytest.skip(f"cannot mount a tmpfs: {r.stderr.decode().strip()}")
    try:
        yield d
    finally:
        subprocess.run(["umount", "-l", str(d)], capture_output=True, check=False)
        shutil.rmtree(d, ignore_errors=True)


def _fill(disk: Path, leave: int) -> Path:
    st = os.statvfs(disk)
    filler = disk / "filler"
    with filler.open("wb") as fh, contextlib.suppress(OSError):
        fh.write(b"\0" * max(0, st.f_bavail * st.f_frsize - leave))
    return filler


@pytest.mark.parametrize(("kind", "checked"), [("strobe", "0"), ("indicators", "1")])
def test_a_disk_that_fills_mid_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                   kind: str, checked: str) -> None:
    """The disk fills after the second commit (another process's file); the run ends with
    one line, the file holds the first commits bit for bit and resumes to the
    uninterrupted run (or it finishes, when nothing more had to be allocated)."""
    monkeypatch.setenv("KIRCHTAYLOR_SPACE_CHECK", checked)
    run = run_strobe if kind == "strobe" else run_indicators
    opts = {"chunk": 10} if kind == "strobe" else {"chunk": 10, "renorm": 10}
    ref = tmp_path / "ref.h5"
    run(ref, ROD, FEW, 60, **opts)
    with _tmpfs(2 << 20) as disk:
        f, filler = disk / "run.h5", []

        def fill_after_two(k: int, n: int) -> None:
            if k == 20:
                filler.append(_fill(disk, 4096))

        try:
            run(f, ROD, FEW, 60, callback=fill_after_two, **opts)
            outcome = "finished"
        except kt.RunWriteError as exc:
            assert len(str(exc).splitlines()) == 1 and "no space left" in str(exc)
            outcome = "clean error"
        for p in filler:
            p.unlink()
        assert sorted(p.name for p in disk.iterdir()) == ["run.h5"]  # no lock, no temp
        done = read_info(f)["completed"]
        if outcome == "clean error":
            assert 20 <= done < 60
            if kind == "strobe":
                np.testing.assert_array_equal(load_strobe(f).points,
                                              load_strobe(ref).points[:, : done + 1])
            resume_run(f)
        _assert_files_equal(f, ref)


def test_chaos_on_a_full_disk_is_one_line_and_no_crash(tmp_path: Path) -> None:
    """Issue 21: 10 of 10 such runs segfaulted at their first commit."""
    with _tmpfs(4 << 20) as disk:
        filler = _fill(disk, 64 << 10)
        r = subprocess.run([sys.executable, "-m", "kirchtaylor", "chaos", "--grid", "4x4",
                            "--periods", "20", "--chunk", "10", "--no-progress", "--out",
                            str(disk / "m.h5")], capture_output=True, text=True,
                           check=False, env={**os.environ, "KIRCHTAYLOR_SPACE_CHECK": "0"})
        assert r.returncode == 2, (r.returncode, r.stderr[-1500:])
        err = r.stderr.strip()
        assert len(err.splitlines()) == 1 and "no space left on the device" in err, err
        filler.unlink()
        left = sorted(p.name for p in disk.iterdir())
        assert left in ([], ["m.h5"]), left  # no lock, progress record or temporary file
        if left:  # what is there is the empty run, whole
            assert read_info(disk / "m.h5")["completed"] == 0


def test_an_export_on_a_full_disk_keeps_the_old_file() -> None:
    rod = kt.Rod.paper(0.6)
    old, new = (kt.orbit(rod, (2.0, 0.0), 40.0, n_samples=m) for m in (50, 4000))
    sm_old, sm_new = (kt.strobe(rod, [[2.0, 0.0]], m) for m in (3, 2000))
    cases = [(old, new, f"o{x}") for x in (".vtp", ".csv", ".npz", ".h5")]
    cases += [(sm_old, sm_new, f"s{x}") for x in (".csv", ".npz", ".h5")]
    with _tmpfs(1 << 20) as disk:
        for a, b, name in cases:
            target = disk / name
            a.save(target)
            before = target.read_bytes()
            filler = _fill(disk, 8192)
            with pytest.raises(OSError) as err:
                b.save(target)
            filler.unlink()
            assert len(str(err.value).splitlines()) == 1 and str(target) in str(err.value)
            assert target.read_bytes() == before  # not replaced by a truncated file
            assert sorted(p.name for p in disk.iterdir()) == sorted(
                p.name for p in disk.iterdir() if not p.name.startswith("."))


def test_chaos_resume_takes_unspecified_settings_from_the_file(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 21: ``chaos --resume FILE --grid 2x2`` finished a 1500-period run at the
    default 1000 periods and rewrote the file's n_periods."""
    out = tmp_path / "m.h5"
    run_indicators(out, kt.Rod.paper(1.0, 0.1), None, 40,
                   grid=(np.linspace(0.1, 3.0, 2), np.linspace(-0.5, 0.5, 2)), chunk=20,
                   renorm=10)
    # given settings equal to the file's (one at its default value) are accepted
    assert cli.main(["chaos", "--resume", str(out), "--grid", "2x2", "--renorm", "10",
                     "--alpha", "0.1", "--no-progress"]) == 0
    info = read_info(out)
    assert info["n_periods"] == 40 and info["completed"] == 40  # not the default 1000
    capsys.readouterr()
    rc = cli.main(["chaos", "--resume", str(out), "--grid", "3x2", "--chunk", "10",
                   "--no-progress"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1
    assert "--grid 3x2 (the file has 2x2)" in err and "--chunk 10 (the file has 20)" in err
    assert read_info(out)["n_periods"] == 40
