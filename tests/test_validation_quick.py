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
