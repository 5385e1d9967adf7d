"""validation/ and benchmarks/ use only the public surface (DESIGN.md): the names of
``kirchtaylor.__all__`` and the public submodule ``kirchtaylor.homogeneous``.

The scripts are parsed with `ast`, not run: every ``import kirchtaylor.x``, ``from
kirchtaylor.x import y``, ``from kirchtaylor import y`` and attribute ``kt.y`` (``kt`` bound
to the package) is checked, in the code and in the code the scripts hand to child processes
as strings.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import kirchtaylor as kt
from kirchtaylor import homogeneous

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = ("validation", "benchmarks")
PACKAGE, SUBMODULE = "kirchtaylor", "kirchtaylor.homogeneous"
PUBLIC = set(kt.__all__) | {"homogeneous"}
PUBLIC_HOMOGENEOUS = set(getattr(homogeneous, "__all__", None)
                         or [n for n in dir(homogeneous) if not n.startswith("_")])

#: The scripts that reach below the public surface on purpose, each with its reason: what
#: they measure is the package's inside, which no public name should expose. (None today:
#: add one only with that reason.)
EXCEPTIONS: dict[str, str] = {}


def _allowed(module: str, name: str | None) -> bool:
    """Whether ``name`` of ``module`` (a kirchtaylor module; None: the module itself) is
    public."""
    if name is not None and name.startswith("__") and name.endswith("__"):
        return True  # __version__, __file__
    if module == PACKAGE:
        return name is None or name in PUBLIC
    if module == SUBMODULE:
        return name is None or name in PUBLIC_HOMOGENEOUS
    return False


def _ours(module: str) -> bool:
    return module == PACKAGE or module.startswith(PACKAGE + ".")


def private_uses(source: str, where: str = "<string>") -> list[str]:
    """What ``source`` takes of kirchtaylor beyond its public surface, one line each."""
    tree = ast.parse(source, filename=where)
    bound: dict[str, str] = {}  # a local name -> the kirchtaylor module it stands for
    out: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if not _ours(a.name):
                    continue
                if not _allowed(a.name, None):
                    out.append(f"line {node.lineno}: import {a.name}")
                elif a.asname:
                    bound[a.asname] = a.name
                else:
                    bound[PACKAGE] = PACKAGE
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module \
                and _ours(node.module):
            if node.module not in (PACKAGE, SUBMODULE):
                out.append(f"line {node.lineno}: from {node.module} import ...")
                continue
            for a in node.names:
                if not _allowed(node.module, a.name):
                    out.append(f"line {node.lineno}: from {node.module} import {a.name}")
                elif node.module == PACKAGE and a.name == "homogeneous":
                    bound[a.asname or a.name] = SUBMODULE
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) \
                and PACKAGE in node.value and "import" in node.value:
            try:  # code run in a child process (python -c, a script written out)
                out += [f"line {node.lineno} (code in a string): {u}"
                        for u in private_uses(node.value)]
            except SyntaxError:
                pass
    for node in ast.walk(tree):
        if not isinstance(node, ast.Attribute):
            continue
        base = node.value
        if isinstance(base, ast.Name) and base.id in bound:
            module = bound[base.id]
        elif isinstance(base, ast.Attribute) and isinstance(base.value, ast.Name) \
                and bound.get(base.value.id) == PACKAGE and base.attr == "homogeneous":
            module = SUBMODULE
        else:
            continue
        if not _allowed(module, node.attr):
            out.append(f"line {node.lineno}: {module}.{node.attr}")
    return out


def _scripts() -> list[Path]:
    return sorted(p for folder in FOLDERS for p in (ROOT / folder).rglob("*.py"))


def test_the_checker_finds_internal_names() -> None:
    src = (
        "import kirchtaylor as kt\n"
        "import kirchtaylor.engine.fp\n"
        "from kirchtaylor.periodic.chart import seed_branches\n"
        "from kirchtaylor import strobe, max_deviation\n"
        "from kirchtaylor import homogeneous as hom\n"
        "kt.orbit; kt.periodic; kt.homogeneous.omega0; kt.homogeneous._mp\n"
        "hom.theta0; hom._private\n"
        "code = 'from kirchtaylor.io.runfile import RunFile'\n"
    )
    found = private_uses(src)
    assert found == [
        "line 2: import kirchtaylor.engine.fp",
        "line 3: from kirchtaylor.periodic.chart import ...",
        "line 4: from kirchtaylor import max_deviation",
        "line 8 (code in a string): line 1: from kirchtaylor.io.runfile import ...",
        "line 6: kirchtaylor.periodic",
        "line 6: kirchtaylor.homogeneous._mp",
        "line 7: kirchtaylor.homogeneous._private",
    ]
    assert private_uses("import kirchtaylor as kt\nkt.chart(quick=True).loci\n") == []


@pytest.mark.parametrize("path", _scripts(), ids=lambda p: str(p.relative_to(ROOT)))
def test_scripts_use_only_public_names(path: Path) -> None:
    rel = str(path.relative_to(ROOT))
    found = private_uses(path.read_text(encoding="utf-8"), rel)
    if rel in EXCEPTIONS:
        # an exception that no longer reaches inside is dropped from the list
        assert found, f"{rel} is listed as an exception but uses only public names"
        pytest.skip(f"{EXCEPTIONS[rel]} ({len(found)} internal uses)")
    assert not found, f"{rel} uses names outside kirchtaylor's public surface: {found}"


def test_exceptions_are_files_that_exist() -> None:
    for rel in EXCEPTIONS:
        assert (ROOT / rel).is_file(), f"{rel} is listed as an exception but does not exist"
