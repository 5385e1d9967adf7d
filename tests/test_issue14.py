"""What a new user and a fault-injection run ran into (issue 14): each test failed on the
code before the fix (commit 0e484a5) and passes after it."""

from __future__ import annotations

import json
import math
import os
import tracemalloc
from pathlib import Path

import h5py
import mpmath
import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor import cli
from kirchtaylor.cli import build_parser, main

ROD = kt.Rod.paper(omega_ratio=0.6)


def one_line_error(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    """Run the CLI, expect exit 2 and exactly one line on stderr; return it."""
    rc = main(argv)
    err = capsys.readouterr().err.strip()
    assert rc == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


# ---------------------------------------------------------------- 1. precision


def test_appendix_prints_every_value_to_the_digits_asked(capsys: pytest.CaptureFixture[str]
                                                         ) -> None:
    assert main(["appendix", "--order", "8", "--dps", "50"]) == 0
    out = capsys.readouterr().out
    c2 = next(line for line in out.splitlines() if line.startswith("c2 "))
    digits = c2.split()[1]
    assert len(digits.replace("0.", "", 1)) >= 45, c2  # ~16 before the fix
    theta0 = next(line for line in out.splitlines() if line.startswith("theta0 "))
    assert "+0.00e+00" not in theta0
    assert abs(float(theta0.split()[3])) < 1e-45  # the exact force puts it at 2.043


def test_appendix_takes_another_rod(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["appendix", "--order", "3", "--dps", "30", "--p-psi", "0.1", "--p-phi",
                 "0.03", "--theta0", "1.9"]) == 0
    out = capsys.readouterr().out
    assert "p_psi = 0.1, p_phi = 0.03" in out
    assert next(ln for ln in out.splitlines() if ln.startswith("theta0 ")).split()[1] == "1.9"
    assert main(["appendix", "--order", "2", "--force", "0.02"]) == 0
    assert "force F = 0.02 " in capsys.readouterr().out


def test_exact_force_keeps_the_helix_where_asked() -> None:
    h = kt.homogeneous
    f = h.force_for_theta0(("0.086", "0.043"), "2.043", dps=50)  # no dummy RodParameters
    exact = h.ExactParameters("0.086", "0.043", f)
    assert mpmath.nstr(h.theta0(exact, dps=50), 50) == "2.043"
    # the DESIGN.md signature still works, and a RodParameters rounds to a double
    assert abs(h.force_for_theta0(kt.RodParameters(), 2.043) - kt.RodParameters().force) < 1e-17
    assert exact.rounded.force == float(f)


def test_appendix_order_is_bounded(capsys: pytest.CaptureFixture[str]) -> None:
    assert "--order must be between" in one_line_error(capsys, ["appendix", "--order", "2000"])


# ---------------------------------------------------------------- 2. maps where they are


def test_indicator_map_extent_is_the_outer_cell_edges() -> None:
    th, pp = np.linspace(0.6, 2.0, 3), np.array([0.1, 0.2])
    m = kt.indicator_map(kt.Rod.paper(omega_ratio=1.0), th, pp, 2)
    left, right, bottom, top = m.extent
    nt, npp = th.size, pp.size
    # imshow puts cell i's centre at left + (i + 1/2) (right - left) / nt: on the grid
    centres_t = left + (np.arange(nt) + 0.5) * (right - left) / nt
    centres_p = bottom + (np.arange(npp) + 0.5) * (top - bottom) / npp
    np.testing.assert_allclose(centres_t, th)
    np.testing.assert_allclose(centres_p, pp)


# ---------------------------------------------------------------- 3. the CLI


def _sub_parsers() -> dict[str, object]:
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    return dict(sub.choices)  # type: ignore[attr-defined]


def test_every_option_shows_its_default_in_help() -> None:
    missing = []
    for name, p in _sub_parsers().items():
        for a in p._actions:  # type: ignore[attr-defined]
            if not a.option_strings or a.nargs == 0 or a.dest == "help":
                continue  # flags have no default worth showing
            text = p._get_formatter()._expand_help(a) if a.help else ""  # type: ignore
            if "default" not in text:
                missing.append(f"{name} {a.option_strings[0]}")
    assert not missing, missing


@pytest.mark.parametrize("command", ["reproduce", "strobe", "chaos"])
def test_no_progress_on_every_long_command(command: str) -> None:
    assert "--no-progress" in _sub_parsers()[command]._option_string_actions  # type: ignore


def test_strobe_without_progress_writes_no_bar(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["strobe", "--orbits", "2", "--periods", "2", "--no-progress",
                 "--out", str(tmp_path / "s.png")]) == 0
    assert "\r" not in capsys.readouterr().err


def test_orbit_title_names_alpha(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                 capsys: pytest.CaptureFixture[str]) -> None:
    from kirchtaylor.present import figures as _plot

    titles: list[str] = []
    real = _plot.plot_rod_figure
    monkeypatch.setattr(_plot, "plot_rod_figure",
                        lambda rods, *a, **kw: (titles.extend(t for t, _ in rods),
                                                real(rods, *a, **kw))[1])
    assert main(["orbit", "--periods", "1", "--samples", "11", "--alpha", "0.25",
                 "--out", str(tmp_path / "o.png")]) == 0
    assert titles and "alpha = 0.25" in titles[0]


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and kt.__version__ in capsys.readouterr().out


def test_negative_scientific_numbers_parse() -> None:
    args = build_parser().parse_args(["chaos", "--alpha", "-1e-3", "--p-range", "-1e-3",
                                      "1e-3"])
    assert args.alpha == -1e-3 and tuple(args.p_range) == (-1e-3, 1e-3)


def test_bad_count_message_names_no_internal_helper(capsys: pytest.CaptureFixture[str]
                                                    ) -> None:
    with pytest.raises(SystemExit):
        main(["strobe", "--orbits", "2.5"])
    err = capsys.readouterr().err
    assert "_count" not in err and "must be a positive integer, not '2.5'" in err


def _small_chaos(out: Path, *extra: str) -> list[str]:
    return ["chaos", "--grid", "2x2", "--periods", "4", "--chunk", "2", "--renorm", "2",
            "--no-progress", "--out", str(out), *extra]


def test_chaos_resume_takes_the_settings_from_the_file(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]
                                                       ) -> None:
    out = tmp_path / "m.h5"
    assert main(_small_chaos(out, "--alpha", "0.3")) == 0
    # only the file and a new total: the grid, alpha, renorm and chunk come from the file
    assert main(["chaos", "--resume", str(out), "--periods", "6", "--no-progress"]) == 0
    assert kt.load_map(out).n_periods == 6
    assert kt.read_info(out)["settings"]["n_periods"] == 6
    with h5py.File(out) as f:  # the flat copy for h5dump readers follows the resume
        assert int(f.attrs["n_periods"]) == 6
    capsys.readouterr()
    # a resume that changes a setting is still refused
    assert main(_small_chaos(out, "--alpha", "0.4", "--resume")) == 2
    assert "refusing to resume" in capsys.readouterr().err


def test_chaos_resume_on_a_strobe_file_is_one_line(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "s.h5"
    kt.run_strobe(f, ROD, [[2.0, 0.0]], 2, chunk=1)
    assert "holds a strobe run" in one_line_error(capsys, ["chaos", "--resume", str(f)])
    with pytest.raises(ValueError, match="holds a strobe run"):
        kt.run_indicators(f, ROD, [[2.0, 0.0]], 4, renorm=2, resume=True)


# ---------------------------------------------------------------- 4. checks at the door


@pytest.mark.parametrize("theta", [-0.5, 0.0, math.pi, 10.0])
def test_theta_outside_is_refused_everywhere(theta: float) -> None:
    for call in (lambda: kt.strobe(ROD, [[theta, 0.0]], 1),
                 lambda: kt.orbit(ROD, (theta, 0.0), 1.0, 5),
                 lambda: kt.fixed_point(ROD, (theta, 0.0)),
                 lambda: kt.fli(ROD, [[theta, 0.0]], 2)):
        with pytest.raises(ValueError, match="theta"):
            call()


def test_orbit_cli_theta_zero_is_one_line_and_writes_nothing(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = one_line_error(capsys, ["orbit", "--theta", "0", "--out", str(tmp_path / "o.png")])
    assert "theta" in err and not list(tmp_path.iterdir())


def test_guess_and_chunk_messages() -> None:
    with pytest.raises(ValueError, match=r"shape \(2,\), one \(theta, p_theta\) pair"):
        kt.fixed_point(ROD, [[2.0, 0.0], [2.1, 0.0]])
    with pytest.raises(ValueError, match=r"chunk=30"):
        kt.run_indicators("unused.h5", ROD, [[2.0, 0.0]], 30, chunk=15, renorm=10)


# ---------------------------------------------------------------- 5. classification


def test_margin_reports_how_close_to_parabolic() -> None:
    rod = kt.Rod.paper(omega_ratio=1.0, alpha=1e-8)
    po = kt.fixed_point(rod, (rod.theta0, 0.0))
    assert po.converged
    assert po.margin == pytest.approx(abs(po.trace) - 2) and po.margin < 0
    # the absolute default calls it parabolic; a tolerance on the scale of the rounding
    # (det_error) classifies it as what it is
    assert po.stability == "parabolic"
    assert kt.classify(po.trace, parabolic_tol=10 * max(po.det_error, 1e-15)) == "elliptic"


# ---------------------------------------------------------------- 6. the report page


def test_report_table_cells_survive_pipes_and_markup(tmp_path: Path) -> None:
    from _browser import check_report_page

    from kirchtaylor.present.report_html import cell, markdown_to_html

    md = "\n".join([
        "# report", "",
        "- force **inferred**, the *paper's* value", "",
        "| statement | paper | computed | verdict | note |", "|---|---|---|---|---|",
        f"| a | {cell('max |theta - theta0| ~ 0.03')} | {cell('|x| = 1')} | **agrees** |"
        f" {cell('within |d| < 1')} |",
        "| b | 1 | 2 | **differs** | - |", ""])
    page = tmp_path / "r.html"
    page.write_text(markdown_to_html(md, tmp_path))
    check_report_page(page)


# ---------------------------------------------------------------- 7. results read well


def test_results_repr_is_compact_and_public_members_are_documented() -> None:
    import inspect

    ci = kt.fli(kt.Rod.paper(omega_ratio=1.0), [[2.08, 0.0]], 400, renorm=1, every=1)
    assert len(repr(ci)) < 1500
    missing = []
    for name in kt.__all__:
        obj = getattr(kt, name)
        objs = ([(f"{name}.{m}", getattr(obj, m)) for m in getattr(obj, "__all__", [])]
                if inspect.ismodule(obj) else [(name, obj)])
        for qual, o in objs:
            if (inspect.isclass(o) or inspect.isfunction(o)) and not inspect.getdoc(o):
                missing.append(qual)
            if inspect.isclass(o):
                for attr, v in vars(o).items():
                    f = v.fget if isinstance(v, property) else getattr(v, "__func__", v)
                    if (not attr.startswith("_") and inspect.isfunction(f)
                            and not (f.__doc__ or "").strip()):
                        missing.append(f"{qual}.{attr}")
    assert not missing, missing


# ---------------------------------------------------------------- 8. faults


def test_one_orbit_out_of_steps_does_not_fail_its_batch() -> None:
    sm = kt.strobe(kt.Rod.paper(omega_ratio=1.0), [[1e-3, 0], [0.5, 0], [1.0, 0], [2.0, 0]],
                   10)
    assert list(sm.status[1:]) == ["ok"] * 3 and np.isfinite(sm.points[1:].astype(float)).all()


def test_chaos_out_png_does_not_overwrite_the_data(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    err = one_line_error(capsys, _small_chaos(tmp_path / "x.png"))
    assert "names the HDF5 run file" in err and not list(tmp_path.iterdir())


def test_a_run_whose_file_is_replaced_does_not_report_the_other(tmp_path: Path) -> None:
    f, other = tmp_path / "a.h5", tmp_path / "b.h5"
    kt.run_indicators(other, ROD, [[1.0, 0.0]], 4, chunk=2, renorm=2)

    def replace(k: int, n: int) -> None:  # a concurrent --overwrite lands its file here
        if k == 2:
            os.replace(other, f)

    with pytest.raises(OSError, match="replaced or removed by another process"):
        kt.run_indicators(f, ROD, [[2.0, 0.0]], 4, chunk=2, renorm=2, callback=replace)


def test_a_run_whose_file_is_replaced_as_it_is_created_does_not_write_the_other(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # the other file lands between the rename of the new one and its opening: the run
    # must not take it for its own (it opened the other run's file and wrote into it)
    f, other = tmp_path / "a.h5", tmp_path / "b.h5"
    kt.run_indicators(other, ROD, [[1.0, 0.0]], 4, chunk=2, renorm=2)
    before = other.read_bytes()
    real = os.replace

    def racing(src: str | os.PathLike[str], dst: str | os.PathLike[str]) -> None:
        real(src, dst)
        if str(src).endswith(".creating"):
            real(other, dst)

    monkeypatch.setattr(os, "replace", racing)
    with pytest.raises(OSError, match="replaced by another process as this run created"):
        kt.run_indicators(f, ROD, [[2.0, 0.0]], 4, chunk=2, renorm=2)
    monkeypatch.undo()
    assert f.read_bytes() == before  # the other run's file, untouched
    assert not [p.name for p in tmp_path.iterdir() if p.name != "a.h5"]


def test_a_reader_holding_the_file_delays_the_writer_instead_of_ending_it(
        tmp_path: Path) -> None:
    # a second process reading the file (HDF5 locks it) as the run opens it for writing:
    # the run ended at once with "open for writing in another process"
    import subprocess
    import sys

    from kirchtaylor.io.runfile import RunFile

    f = tmp_path / "a.h5"
    kt.run_indicators(f, ROD, [[1.0, 0.0]], 2, chunk=2, renorm=2)
    reader = subprocess.Popen(
        [sys.executable, "-c", "import h5py, sys, time; f = h5py.File(sys.argv[1], 'r');"
         " print('open', flush=True); time.sleep(1.5); f.close()", str(f)],
        stdout=subprocess.PIPE, text=True)
    try:
        assert reader.stdout is not None and reader.stdout.readline().strip() == "open"
        rf = RunFile.open(f, "indicators")
        rf.close()
    finally:
        reader.wait(timeout=60)


def test_a_second_writer_is_refused_while_the_first_runs(tmp_path: Path) -> None:
    from kirchtaylor.io.runfile import writer_lock

    f = tmp_path / "a.h5"
    with writer_lock(f), pytest.raises(FileExistsError, match="is being written by process"):
        kt.run_indicators(f, ROD, [[2.0, 0.0]], 2, chunk=2, renorm=2, overwrite=True)
    # a lock left by a killed writer (no such process) is taken over
    (tmp_path / "a.h5.lock").write_text(json.dumps({"pid": 2**22 + 12345,
                                                    "host": os.uname().nodename}))
    assert kt.run_indicators(f, ROD, [[2.0, 0.0]], 2, chunk=2, renorm=2).done
    assert not (tmp_path / "a.h5.lock").exists()


def test_find_fixed_points_reports_failed_scan_points(capsys: pytest.CaptureFixture[str]
                                                      ) -> None:
    rod = kt.Rod.paper(omega_ratio=1e-9)
    with pytest.warns(RuntimeWarning, match="scan points"):
        fps = kt.find_fixed_points(rod, n_grid=3)
    assert len(fps) == 0 and not fps.complete and "max-steps" in fps.failures[0]
    assert main(["fixed-points", "--omega-ratio", "1e-9", "--grid", "3"]) == 1
    assert "INCOMPLETE" in capsys.readouterr().out


def test_fixed_point_that_cannot_evaluate_invents_nothing() -> None:
    po = kt.fixed_point(kt.Rod.paper(omega_ratio=1e-9), (2.0, 0.0), max_iter=2)
    assert not po.converged
    assert po.status == "flow-failed" and po.stability == "unknown"
    assert np.isnan(po.monodromy.astype(float)).all() and math.isnan(po.trace)


def test_continuation_refuses_a_start_newton_moved_far() -> None:
    b = kt.continuation(ROD, 1.0, np.linspace(0.6, 0.62, 3))
    assert b.status == "failed" and "moved the start" in b.message
    assert len(b.omega_ratio) == 0
    with pytest.raises(ValueError, match="min_step must not exceed max_step"):
        kt.continuation(ROD, 2.08, [0.6, 0.7], min_step=0.1, max_step=0.01)


@pytest.mark.parametrize("argv, words", [
    (["orbit", "--p-theta", "1e300"], "overflows"),
    (["orbit", "--periods", "1e17"], "periods"),
    (["orbit", "--samples", "1e9"], "memory"),
    (["orbit", "--p-psi", "1e308"], "p_psi"),
    (["strobe", "--orbits", "100000000000", "--periods", "1000000000"], "memory"),
    (["chaos", "--grid", "100000x100000"], "memory"),
    (["continuation", "--seeds", "1000000"], "--seeds"),
])
def test_tracebacks_became_one_line_errors(argv: list[str], words: str, tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    out = str(tmp_path / ("x.h5" if argv[0] == "chaos" else "x.png"))
    assert words in one_line_error(capsys, [*argv, "--out", out])


def test_tiny_force_and_huge_momenta(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                     ) -> None:
    assert kt.Rod.paper(params=kt.RodParameters(force=1e-300)).theta0 == pytest.approx(
        math.acos(0.5), abs=1e-12)  # polyroots failed here: a RuntimeError
    with pytest.raises(ValueError, match="p_psi"):
        kt.RodParameters(p_psi=1e308)


def test_huge_periods_leave_no_creating_file(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    one_line_error(capsys, ["chaos", "--grid", "2x2", "--periods", "99999999999999999999",
                            "--out", str(tmp_path / "e.h5")])
    assert not list(tmp_path.iterdir())


def test_a_failed_create_leaves_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch
                                        ) -> None:
    from kirchtaylor.io.runfile import RunFile

    def broken(tmp: Path, *args: object) -> None:
        tmp.write_bytes(b"half")
        raise OSError("disk full")

    monkeypatch.setattr(RunFile, "_build", staticmethod(broken))
    with pytest.raises(OSError, match="disk full"):
        kt.run_strobe(tmp_path / "r.h5", ROD, [[2.0, 0.0]], 2, chunk=1)
    assert not list(tmp_path.iterdir())


def _corrupt(path: Path, name: str) -> None:
    with h5py.File(path, "r+") as f:
        ds = f[name]
        block = ds[()]
        block.flat[0] = block.flat[0] + 1  # one number changed on disk
        ds[...] = block


@pytest.mark.parametrize("where", ["fli", "state/x", "initial"])
def test_a_corrupted_run_file_is_refused(where: str, tmp_path: Path) -> None:
    f = tmp_path / "c.h5"
    kt.run_indicators(f, ROD, [[2.0, 0.0], [1.0, 0.0]], 4, chunk=2, renorm=2)
    kt.load_indicators(f)  # intact: loads
    _corrupt(f, where)
    with pytest.raises(ValueError, match="corrupt"):
        kt.run_indicators(f, ROD, [[2.0, 0.0], [1.0, 0.0]], 6, chunk=2, renorm=2,
                          resume=True)
    with pytest.raises(ValueError, match="corrupt"):
        kt.load_indicators(f)


def test_a_corrupted_strobe_file_is_refused(tmp_path: Path) -> None:
    f = tmp_path / "s.h5"
    kt.run_strobe(f, ROD, [[2.0, 0.0]], 4, chunk=2)
    _corrupt(f, "points")
    with pytest.raises(ValueError, match="corrupt"):
        kt.resume_run(f, n_periods=6)


def test_a_newer_format_version_is_refused(tmp_path: Path) -> None:
    f = tmp_path / "v.h5"
    kt.run_strobe(f, ROD, [[2.0, 0.0]], 2, chunk=1)
    with h5py.File(f, "r+") as h:
        h.attrs["format_version"] = 99
    with pytest.raises(ValueError, match="format version 99"):
        kt.load_strobe(f)
    with pytest.raises(ValueError, match="format version 99"):
        kt.resume_run(f)


def test_reproduce_writes_atomically_and_marks_an_unfinished_folder(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from kirchtaylor.jobs import reproduce as _reproduce
    from kirchtaylor.present import figures as _plot

    out = tmp_path / "out"
    out.mkdir()
    (out / "report.md").write_text("the previous run's report\n")

    def killed(job: object) -> None:
        raise KeyboardInterrupt  # as if the run were stopped after the Appendix

    monkeypatch.setattr(_reproduce, "_centres", killed)
    # in this process: worker processes would not see the patched stage
    with pytest.raises(KeyboardInterrupt):
        _reproduce.reproduce(out, quick=True, progress=False, workers=1)
    assert (out / _reproduce.INCOMPLETE).exists()
    assert (out / "appendix.txt").read_text().endswith("agrees by construction: the force"
                                                       " was inferred from it.\n")
    # a figure whose writing fails leaves the old file, and no partial one
    fig = _plot.figure()
    (out / "f.png").write_bytes(b"old")
    monkeypatch.setattr(fig, "savefig", lambda p, **kw: (Path(p).write_bytes(b"par"),
                                                         1 / 0))
    with pytest.raises(ZeroDivisionError):
        _plot.save(fig, out / "f.png")
    assert (out / "f.png").read_bytes() == b"old"
    assert sorted(p.name for p in out.iterdir()) == [
        _reproduce.INCOMPLETE, "appendix.json", "appendix.txt", "f.png", "report.md"]


def test_fourier_modulus_validation_is_not_quadratic() -> None:
    n = 1000
    c = np.full(n, 0.3 / n)
    tracemalloc.start()
    try:
        m = kt.FourierModulus(1.0, c)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 100 * 2**20  # the (n, 64 n) grid took 512 MB an array
    # E = 1 + c (D_n(x) - 1/2) with the Dirichlet kernel D_n, on a fine grid
    x = np.linspace(1e-9, np.pi, 2_000_001)
    brute = 1 + c[0] * (np.sin((n + 0.5) * x) / (2 * np.sin(x / 2)) - 0.5)
    assert brute.min() - 1e-8 <= m.min_modulus <= brute.min() + 1e-12


def test_unbounded_work_is_refused_up_front() -> None:
    with pytest.raises(ValueError, match="thousandth of the epsilon"):
        kt.strobe(ROD, [[2.0, 0.0]], 1, tol=1e-300)
    with pytest.raises(ValueError, match="memory"):
        kt.sweep(np.linspace(0.5, 1.5, 10**6), np.linspace(0, 0.5, 10**6), [[2.0, 0.0]], 10)


def test_accepted_without_complaint_before(tmp_path: Path) -> None:
    with pytest.raises(TypeError):
        kt.strobe(ROD, [[2.0, 0.0]], 1, tol="1e-10")
    with pytest.raises(TypeError):
        kt.strobe(ROD, [[2.0, 0.0]], True)
    with pytest.raises(ValueError, match="below 1"):
        kt.strobe(ROD, [[2.0, 0.0]], 1, tol=10)
    import heyoka as hy

    with pytest.raises(TypeError, match="prec"):
        kt.strobe(ROD, [[2.0, 0.0]], 1, fp_type=hy.real, prec=2.5)
    with pytest.raises(ValueError, match="n_periods"):
        kt.map_jacobian(ROD, (2.0, 0.0), n_periods=-1)
    # heyoka's own wording no longer leaks
    with pytest.raises(ValueError, match="distinct samples") as exc:
        kt.orbit(ROD, (2.0, 0.0), 0.0, 11)
    assert "propagate_grid" not in str(exc.value)
    bad = np.c_[np.full(100_001, 2.0), np.zeros(100_001), np.zeros(100_001)]
    with pytest.raises(ValueError) as exc:
        kt.strobe(ROD, bad, 1)
    assert len(str(exc.value)) < 500


def test_unexpected_errors_are_one_line(monkeypatch: pytest.MonkeyPatch,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    def boom(args: object) -> int:
        raise RuntimeError("polyroots did not converge\nsecond line")

    monkeypatch.delenv("KIRCHTAYLOR_DEBUG", raising=False)
    parser = build_parser()
    args = parser.parse_args(["appendix"])
    args.func = boom
    monkeypatch.setattr(cli, "build_parser", lambda: _Fixed(parser, args))
    rc = main(["appendix"])
    err = capsys.readouterr().err.strip()
    assert rc == 3 and len(err.splitlines()) == 1 and "RuntimeError" in err


class _Fixed:
    def __init__(self, parser: object, args: object) -> None:
        self.parser, self.args = parser, args

    def parse_args(self, argv: object) -> object:
        return self.args

    def print_help(self) -> None:  # pragma: no cover
        pass



def test_ctrl_c_during_start_up_is_one_line() -> None:
    # issue 14: a SIGINT while the package is still being imported (~1.3 s) gave a traceback
    import signal
    import subprocess
    import sys
    import time

    # NOTE: a SIGINT before CPython has imported `site` (0.1-0.4 s on a loaded machine) is a
    # "Fatal Python error" of the interpreter's own start-up, before any code of ours runs:
    # the signal goes after that, into the package's import
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], check=True)
    startup = time.perf_counter() - t0
    # SIGINT at its default, as a terminal's foreground job has it (a suite run from a
    # background job has it ignored: the command finished and the test skipped)
    proc = subprocess.Popen([sys.executable, "-m", "_kirchtaylor_launcher", "appendix"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(startup + 0.15)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    if proc.returncode == 0:  # pragma: no cover - the import beat the signal
        pytest.skip("the command finished before the interrupt arrived")
    # 130 from the launcher, or -SIGINT when Python re-raises the signal on its way out
    assert proc.returncode in (130, -signal.SIGINT), (proc.returncode, err)
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert "interrupted" in err


def test_ctrl_c_with_dask_workers_is_one_line(tmp_path: Path) -> None:
    # issue 14: a Ctrl-C (to the whole process group, as a terminal sends it) during
    # `chaos --workers` printed the workers' KeyboardInterrupt tracebacks and CancelledError
    # warnings before the one-line message
    pytest.importorskip("distributed")
    import os
    import signal
    import socket
    import subprocess
    import sys
    import time

    # a dask cluster of the user's own holds distributed's default HTTP port (8787), as a
    # concurrent run may in CI: the run must still print nothing but its one line
    busy = socket.socket()
    try:
        busy.bind(("", 8787))
        busy.listen()
    except OSError:
        pass  # taken already: the same situation
    out = tmp_path / "x.h5"
    # NOTE: the command starts as a terminal's foreground job does, with SIGINT at its
    # default: a suite run from a background job (`pytest &` in a script) has it ignored,
    # which the command keeps on purpose (as a background job must), so the Ctrl-C was
    # never seen and the test hung for 120 s
    proc = subprocess.Popen([sys.executable, "-m", "_kirchtaylor_launcher", "chaos",
                             "--workers", "1", "--grid", "16x16", "--periods", "200000",
                             "--chunk", "10", "--out", str(out), "--no-progress"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        t0 = time.monotonic()
        while not out.exists() and time.monotonic() - t0 < 120:
            time.sleep(0.2)
        time.sleep(3)  # the blocks are on the workers now
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        busy.close()
        if proc.poll() is None:  # pragma: no cover - a hang: leave no cluster behind
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert proc.returncode in (130, -signal.SIGINT), (proc.returncode, err)
    assert err.strip().splitlines() == ["kirchtaylor chaos: interrupted"], err



def test_the_chaos_dask_cluster_says_nothing_on_stderr(
        capfd: pytest.CaptureFixture[str]) -> None:
    # the two causes of the flaky test above, made here on purpose (before the fix, each
    # time with the right exit status 130 but more than the one line on stderr):
    # 1. a block's result still being gathered as the Ctrl-C closes the client ends in a
    #    CommClosedError that tornado logs on "tornado.application" (51 lines; 4 of 50
    #    interrupted runs): distributed gives that logger a level of its own, so quieting
    #    "tornado" did not reach it;
    # 2. the scheduler serves HTTP on port 8787 even with no dashboard: with the port taken
    #    (another cluster on the machine) a 4-line UserWarning came first (3 of 20 runs
    #    made while other clusters came and went).
    import logging
    import socket
    import warnings

    pytest.importorskip("distributed")
    from distributed.comm.core import CommClosedError

    from kirchtaylor.cli.chaos import _dask_executor

    seen: list[logging.LogRecord] = []

    class Keep(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            seen.append(record)

    keep = Keep()
    tornado_app = logging.getLogger("tornado.application")
    tornado_app.addHandler(keep)
    levels = {n: logging.getLogger(n).level for n in list(logging.root.manager.loggerDict)
              if n.split(".", 1)[0] in ("distributed", "tornado")}
    port = socket.socket()
    try:
        try:
            port.bind(("127.0.0.1", 8787))
            port.listen()
        except OSError:  # taken already: the case to test
            pass
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            with _dask_executor(1, None) as executor:
                client = executor._client

                async def gather_on_a_closed_comm() -> None:
                    raise CommClosedError("in <TCP (closed) ConnectionPool.gather>: Stream"
                                          " is closed")

                client.loop.add_callback(gather_on_a_closed_comm)
                assert executor.submit(int, "7").result(timeout=60) == 7  # after the above
    finally:
        port.close()
        tornado_app.removeHandler(keep)
        for name, level in levels.items():  # the rest of the session logs as before
            logging.getLogger(name).setLevel(level)
    assert not seen, [r.getMessage() for r in seen]
    assert not [str(w.message) for w in caught if "in use" in str(w.message)]
    err = capfd.readouterr().err
    assert "CommClosedError" not in err and "Traceback" not in err, err
