"""The documentation runs: the examples of docs/guide.md and README.md execute, docs/api.md
is what docs/make_api.py generates, and the docstring examples of the public modules pass.
"""

from __future__ import annotations

import ast
import doctest
import importlib
import importlib.util
import re
import time
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"

#: Files whose ```python blocks must run, each in a fresh namespace, blocks in order.
EXAMPLE_FILES = ("docs/guide.md", "README.md")

#: Modules whose docstring examples are run (a module that does not exist yet is skipped).
DOCTEST_MODULES = (
    "kirchtaylor.model.params",
    "kirchtaylor.model.profiles",
    "kirchtaylor.model.rod",
    "kirchtaylor._strobe",
    "kirchtaylor._orbit",
    "kirchtaylor.homogeneous",
    "kirchtaylor._periodic",
    "kirchtaylor._continuation",
    "kirchtaylor._chaos",
    "kirchtaylor._runs",
    "kirchtaylor._sweep",
)

#: Optional dependencies (extras): an example importing one that is not installed is skipped.
OPTIONAL = {"dask", "distributed"}

_FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.M | re.S)


def python_blocks(text: str) -> list[tuple[int, str]]:
    """``(first line number, source)`` of every ```python fenced block of a Markdown text."""
    return [(text.count("\n", 0, m.start(1)) + 1, m.group(1)) for m in _FENCE.finditer(text)]


def missing_optional(src: str) -> set[str]:
    """The optional top-level packages that ``src`` imports and that are not installed."""
    wanted = set()
    for node in ast.walk(ast.parse(src)):
        if isinstance(node, ast.Import):
            wanted |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            wanted.add(node.module.split(".")[0])
    return {m for m in wanted & OPTIONAL if importlib.util.find_spec(m) is None}


def test_python_blocks_are_found() -> None:
    text = "a\n```python\nx = 1\n```\n```bash\nls\n```\n```python\ny = 2\n```\n"
    assert python_blocks(text) == [(3, "x = 1\n"), (9, "y = 2\n")]


def test_missing_optional_names_only_uninstalled_extras(monkeypatch: pytest.MonkeyPatch) -> None:
    src = "import numpy\nfrom dask.distributed import Client\n"
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None)
    assert missing_optional(src) == {"dask"}  # numpy is not an optional extra


@pytest.mark.parametrize("name", EXAMPLE_FILES)
def test_examples_run(name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every ```python block of the file runs, in order, in one fresh namespace, in a
    temporary working directory (files the examples write land there)."""
    import matplotlib

    matplotlib.use("Agg")
    path = ROOT / name
    blocks = python_blocks(path.read_text())
    assert blocks, f"{name} has no python examples"
    monkeypatch.chdir(tmp_path)
    # "__main__" so that examples written as scripts (if __name__ == "__main__":) run too
    namespace: dict[str, object] = {"__name__": "__main__"}
    t0 = time.perf_counter()
    for line, src in blocks:
        if missing_optional(src):
            continue  # e.g. the dask example without the [dask] extra
        code = compile("\n" * (line - 1) + src, str(path), "exec")
        try:
            exec(code, namespace)
        except Exception as exc:  # report which example failed, with its line
            pytest.fail(f"the example at {name}:{line} failed: {type(exc).__name__}: {exc}")
    elapsed = time.perf_counter() - t0
    # the budget of the whole documentation run is about a minute on a small machine
    assert elapsed < 120, f"the examples of {name} took {elapsed:.0f} s"


def _load_make_api() -> ModuleType:
    spec = importlib.util.spec_from_file_location("make_api", DOCS / "make_api.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_api_reference_is_up_to_date() -> None:
    make_api = _load_make_api()
    current = (DOCS / "api.md").read_text()
    assert make_api.generate() == current, (
        "docs/api.md is stale: run `python docs/make_api.py`")


def test_api_reference_covers_the_public_surface() -> None:
    import kirchtaylor as kt
    from kirchtaylor import homogeneous

    text = (DOCS / "api.md").read_text()
    for name in kt.__all__:
        if name != "homogeneous":
            assert f"### `kt.{name}`" in text, name
    for name in homogeneous.__all__:
        assert f"### `kt.homogeneous.{name}`" in text, name
    assert " at 0x" not in text  # no memory addresses: the output is deterministic


def test_api_generator_is_deterministic() -> None:
    make_api = _load_make_api()
    assert make_api.generate() == make_api.generate()


def test_make_api_check_flags_a_stale_file(tmp_path: Path) -> None:
    make_api = _load_make_api()
    stale = tmp_path / "api.md"
    stale.write_text("# old\n")
    assert make_api.main(["--check", "--out", str(stale)]) == 1
    assert make_api.main(["--out", str(stale)]) == 0
    assert make_api.main(["--check", "--out", str(stale)]) == 0


@pytest.mark.parametrize("module", DOCTEST_MODULES)
def test_docstring_examples(module: str, tmp_path: Path,
                            monkeypatch: pytest.MonkeyPatch) -> None:
    if importlib.util.find_spec(module) is None:
        pytest.skip(f"{module} does not exist yet")
    monkeypatch.chdir(tmp_path)
    mod = importlib.import_module(module)
    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    failures: list[str] = []
    for test in finder.find(mod, mod.__name__):
        out: list[str] = []
        result = runner.run(test, out=out.append)
        if result.failed:
            failures.append("".join(out))
    assert not failures, "\n".join(failures)
