"""The main job, as a user runs it: `kirchtaylor reproduce --quick` in an empty folder."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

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


def test_reproduce_quick_writes_every_file_and_a_verdict_per_statement(tmp_path: Path) -> None:
    out = tmp_path / "out"
    run = subprocess.run(
        [sys.executable, "-m", "kirchtaylor", "reproduce", "--quick", "--no-progress",
         "--out", str(out)], capture_output=True, text=True, timeout=600, check=False)
    assert run.returncode == 0, run.stderr[-2000:]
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
    assert "statements of the paper agree" in run.stdout


def test_reproduce_refuses_an_output_path_that_is_a_file(tmp_path: Path) -> None:
    target = tmp_path / "taken"
    target.write_text("")
    run = subprocess.run([sys.executable, "-m", "kirchtaylor", "reproduce", "--quick",
                          "--out", str(target)], capture_output=True, text=True, timeout=120,
                         check=False)
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and "error" in run.stderr
    assert "Traceback" not in run.stderr
