"""The main job, as a user runs it: `kirchtaylor reproduce --quick` in an empty folder."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

EXPECTED = [
    "appendix.txt", "appendix.json", "fixed_points.csv",
    "fig1_strobe_maps.png", "fig1_strobe_maps.pdf", "fig1_strobe_maps.npz",
    "fig2_shapes.png", "fig2_shapes.pdf", "fig3_shapes.png", "fig3_shapes.pdf",
    "fig4_shapes.png", "fig4_shapes.pdf", "shapes.npz",
    "fig5_branches.png", "fig5_branches.pdf", "fig5_branches.npz",
    "omega0_reading_eq5.png", "report.md", "report.html", "timings.json",
]

STATEMENTS = [
    "appendix-coefficients", "appendix-theta0", "fig1a-main-island", "fig1a-small-island",
    "main-island-ends", "left-island-born", "left-island-moves-right", "period-doubling",
    "fig2-trend", "fig3-trend", "deviation-far", "deviation-resonant", "fig4-small-alpha",
]


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """The quick job in a fresh process with its stages on 2 worker processes."""
    out = tmp_path_factory.mktemp("quick") / "out"
    run = subprocess.run(
        [sys.executable, "-m", "kirchtaylor", "reproduce", "--quick", "--no-progress",
         "--workers", "2", "--out", str(out)], capture_output=True, text=True, timeout=600,
        check=False)
    assert run.returncode == 0, run.stderr[-2000:]
    return out, run.stdout


def _statement_rows(report: str) -> list[str]:
    return re.findall(r"^\| [\w-]+ \|.*\*\*(?:agrees|differs)\*\* \|.*$", report, re.M)


def test_reproduce_quick_writes_every_file_and_a_verdict_per_statement(
        quick_run: tuple[Path, str]) -> None:
    out, stdout = quick_run
    for name in EXPECTED:
        f = out / name
        assert f.is_file(), name
        assert f.stat().st_size > 0, name
    report = (out / "report.md").read_text()
    rows = {m.group(1): m.group(2) for m in
            re.finditer(r"^\| ([\w-]+) \|.*\| \*\*(agrees|differs)\*\* \|", report, re.M)}
    assert set(rows) == set(STATEMENTS)
    assert "inferred" in report and "V''(theta0)" in report
    from _browser import check_report_page  # the page as a browser shows it

    check_report_page(out / "report.html")
    assert not (out / "INCOMPLETE").exists()
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") >= 6  # figures inline: self-contained
    assert "id='kt-canvas'" in html and "id='kt-rods'" in html  # the 3D viewer
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//)""", html)  # works offline
    assert len(html.encode()) < 10_000_000
    assert "statements of the paper agree" in stdout


def test_stages_in_parallel_give_the_job_of_one_process(quick_run: tuple[Path, str],
                                                         tmp_path: Path) -> None:
    # the stages split over worker processes (in the order the scheduler picks) and run one
    # after the other in this process: the same statements and values, the same arrays
    from kirchtaylor.jobs.reproduce import reproduce

    par, _ = quick_run
    job = reproduce(tmp_path / "seq", quick=True, progress=False, workers=1)
    assert len(job.statements) == len(STATEMENTS)
    rows = _statement_rows((par / "report.md").read_text())
    assert len(rows) == len(STATEMENTS)
    assert _statement_rows((tmp_path / "seq" / "report.md").read_text()) == rows
    for name in ("shapes.npz", "fig1_strobe_maps.npz", "fig5_branches.npz"):
        with np.load(par / name) as a, np.load(tmp_path / "seq" / name) as b:
            assert list(a) == list(b), name
            for k in a:
                np.testing.assert_array_equal(a[k], b[k], err_msg=f"{name}: {k}")


def test_reproduce_refuses_an_output_path_that_is_a_file(tmp_path: Path) -> None:
    target = tmp_path / "taken"
    target.write_text("")
    run = subprocess.run([sys.executable, "-m", "kirchtaylor", "reproduce", "--quick",
                          "--out", str(target)], capture_output=True, text=True, timeout=120,
                         check=False)
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and "error" in run.stderr
    assert "Traceback" not in run.stderr
