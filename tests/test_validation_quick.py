"""The quick variant of every validation script (the full runs are `python -m validation`).

Each script's ``main(quick=True)`` must return 0: a failed physics check fails the test.
Results go to pytest's temporary directory, never over the committed validation/results.
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from validation import SCRIPTS  # noqa: E402

OURS = ("homogeneous_limit", "work_precision", "extreme_cases", "omega0_reading")

pytest.importorskip("scipy")
pytest.importorskip("matplotlib")


@pytest.fixture(autouse=True)
def _scratch(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("KIRCHTAYLOR_VALIDATION_OUT", str(tmp_path))


@pytest.mark.parametrize("name", SCRIPTS)
def test_quick_variant(name: str, tmp_path: Path) -> None:
    try:
        mod = importlib.import_module(f"validation.{name}")
    except ModuleNotFoundError as exc:
        if exc.name == f"validation.{name}":
            pytest.skip(f"validation/{name}.py is not there yet")
        raise
    rc = mod.main(quick=True)
    assert rc == 0, f"{name}: a check failed; see {tmp_path / (name + '.md')}"
    if name in OURS:  # the scripts built on validation._common write where they are told
        assert (tmp_path / f"{name}.md").is_file(), f"{name} wrote no table to {tmp_path}"
        assert (tmp_path / f"{name}.png").is_file(), f"{name} wrote no figure to {tmp_path}"


def test_quick_output_is_not_the_committed_results(tmp_path: Path) -> None:
    from validation._common import RESULTS, output_dir

    assert output_dir(quick=True) == tmp_path
    assert output_dir(quick=True) != RESULTS


def test_staleness_flags_missing_unstamped_and_other_versions(tmp_path: Path) -> None:
    import kirchtaylor
    from validation._common import md_table, result_stamp, staleness

    def write(name: str, version: str | None, quick: bool = False) -> None:
        rows = [("date (UTC)", "2026-12-20 10:00")] + (
            [("kirchtaylor", version)] if version else [])
        mode = " in quick mode (short variant)." if quick else "."
        (tmp_path / f"{name}.md").write_text(
            f"# t\n\nProduced by `python -m validation.{name}`{mode}\n\n"
            + md_table(["item", "value"], rows) + "\n")

    assert staleness("nothing", tmp_path) == "missing"
    write("old", "0.0.1")
    assert staleness("old", tmp_path) == (
        f"written by kirchtaylor 0.0.1, {kirchtaylor.__version__} installed")
    write("bare", None)
    assert staleness("bare", tmp_path) == "no version/date stamp"
    write("now", kirchtaylor.__version__, quick=True)
    assert staleness("now", tmp_path) is None
    assert result_stamp(tmp_path / "now.md") == {
        "date (UTC)": "2026-12-20 10:00", "kirchtaylor": kirchtaylor.__version__,
        "quick": "yes"}
