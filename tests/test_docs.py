"""The documentation runs: the examples of docs/guide.md and README.md execute, the API pages
cover the public surface and every public member is documented (the checks the site build
runs), and the docstring examples of the public modules pass. The site itself (its executed
tutorials, warnings as errors) is built by `mkdocs build --strict` in .ci/run.
"""

from __future__ import annotations

import ast
import doctest
import importlib
import importlib.util
import re
import textwrap
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"

#: Files whose ```python blocks must run, each in a fresh namespace, blocks in order.
EXAMPLE_FILES = ("docs/guide.md", "docs/index.md", "README.md")

#: Modules whose docstring examples are run (a module that does not exist yet is skipped).
DOCTEST_MODULES = (
    "kirchtaylor.model.params",
    "kirchtaylor.model.profiles",
    "kirchtaylor.model.rod",
    "kirchtaylor.model.sequence",
    "kirchtaylor.model.units",
    "kirchtaylor.maps.strobe",
    "kirchtaylor.maps.orbit",
    "kirchtaylor.homogeneous",
    "kirchtaylor.periodic.fixed_points",
    "kirchtaylor.periodic.branches",
    "kirchtaylor.periodic.loci",
    "kirchtaylor.periodic.core",
    "kirchtaylor.chaos.indicators",
    "kirchtaylor.chaos.spectrum",
    "kirchtaylor.chaos.runs",
    "kirchtaylor.chaos.sweep",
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
    for line, src in blocks:
        if missing_optional(src):
            continue  # e.g. the dask example without the [dask] extra
        code = compile("\n" * (line - 1) + src, str(path), "exec")
        try:
            exec(code, namespace)
        except Exception as exc:  # report which example failed, with its line
            pytest.fail(f"the example at {name}:{line} failed: {type(exc).__name__}: {exc}")


def _load_hooks() -> ModuleType:
    spec = importlib.util.spec_from_file_location("docs_hooks", DOCS / "hooks.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_api_pages_cover_the_public_surface() -> None:
    """Every public name has its ``::: kirchtaylor.NAME`` block on an API page (the
    homogeneous submodule as one block), and no page reaches into a private module."""
    import kirchtaylor as kt

    text = "\n".join(p.read_text() for p in sorted((DOCS / "api").glob("*.md")))
    blocks = re.findall(r"^::: (\S+)", text, re.M)
    for name in kt.__all__:
        assert f"kirchtaylor.{name}" in blocks, f"no API page documents kt.{name}"
    private = [b for b in blocks if any(part.startswith("_") for part in b.split("."))]
    assert not private, f"API pages name private paths: {private}"


def test_public_surface_is_documented() -> None:
    """The checks the site build runs (docs/hooks.py): every public name and public class
    member has a docstring or an Attributes entry; no docstring names a private name."""
    hooks = _load_hooks()
    pkg = hooks._load()
    assert hooks.undocumented(pkg) == []
    assert hooks.nonpublic_mentions(pkg) == []


FAKE_PACKAGE = {
    "__init__.py": """
        \"\"\"A package.\"\"\"
        from . import homogeneous
        from ._a import Thing, act
        __all__ = ["Thing", "act", "homogeneous"]
    """,
    "homogeneous.py": """
        \"\"\"Closed forms.\"\"\"
        __all__ = ["f"]
        def f():
            return 1
    """,
    "_a.py": """
        \"\"\"Private.\"\"\"
        LIMIT = 3

        class Thing:
            \"\"\"A thing.

            Attributes
            ----------
            a, b : int
                Two.
            \"\"\"

            a: int
            b: int
            c: int

            @property
            def ok(self) -> bool:
                return True

        def act(n):
            \"\"\"Act ``n`` times, at most `LIMIT` (see `fakept._a.LIMIT`).\"\"\"
    """,
}


def test_documentation_checks_flag_what_they_should(tmp_path: Path) -> None:
    """On a package with an undocumented field, property and function and a docstring naming
    a private constant, the checks name exactly those."""
    import griffe

    (tmp_path / "fakept").mkdir()
    for name, src in FAKE_PACKAGE.items():
        (tmp_path / "fakept" / name).write_text(textwrap.dedent(src))
    hooks = _load_hooks()
    loaded = griffe.load("fakept", search_paths=[str(tmp_path)], docstring_parser="numpy")
    assert hooks.undocumented(loaded) == [
        "kirchtaylor.Thing.c", "kirchtaylor.Thing.ok", "kirchtaylor.homogeneous.f"]
    assert hooks.nonpublic_mentions(loaded) == ["kirchtaylor.act: LIMIT",
                                                "kirchtaylor.act: fakept._a.LIMIT"]


def test_results_page_links_every_report() -> None:
    hooks = _load_hooks()
    reports = [uri for _, uri in hooks.report_files() if uri.endswith(".md")]
    assert any("validation" in r for r in reports) and any("benchmarks" in r for r in reports)
    missing = hooks.unlinked_reports((DOCS / hooks.RESULTS_PAGE).read_text())
    assert not missing, f"{hooks.RESULTS_PAGE} does not link {missing}"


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


def test_report_pages_get_the_width_and_linked_figures() -> None:
    """Report pages hide the side bars; a bare figure becomes a link to the PNG (full size
    on click), a figure already linked is left alone."""
    from types import SimpleNamespace

    hooks = _load_hooks()
    page = SimpleNamespace(file=SimpleNamespace(src_uri="results/validation/x.md"), meta={})
    md = "text\n\n![x](x.png)\n\n[![y](y.png)](y.png)\n"
    out = hooks.on_page_markdown(md, page, None, None)
    assert "[![x](x.png)](x.png)" in out and out.count("[![y](y.png)](y.png)") == 1
    assert "](y.png)](y.png)](y.png)" not in out
    assert set(page.meta["hide"]) == {"navigation", "toc"}
    other = SimpleNamespace(file=SimpleNamespace(src_uri="guide.md"), meta={})
    assert hooks.on_page_markdown(md, other, None, None) == md and "hide" not in other.meta
