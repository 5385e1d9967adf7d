"""MkDocs hooks of the documentation site (``hooks:`` in mkdocs.yml).

- Before the build, two checks of the public surface (``kirchtaylor.__all__`` and
  ``kirchtaylor.homogeneous.__all__``), read with griffe as mkdocstrings reads it: every public
  name, and every public member of a public class, has a docstring or an entry in its class's
  Attributes (or Parameters) section; and no public docstring names, in backquotes, a name
  that exists only in the private modules. Each failure is logged as a warning, so
  ``mkdocs build --strict`` fails; ``tests/test_docs.py`` runs the same checks.
- The validation and benchmark reports live outside ``docs/`` (validation/results/*.md with
  their figures, benchmarks/RESULTS.md); they are added to the site as generated files under
  ``results/``, and the results page must link every one of them (a warning otherwise).
  Their pages hide the navigation and table-of-contents side bars, so that the figures
  (each a link to the PNG at full size, see validation/_common.py) get the page's width.
"""

from __future__ import annotations

import logging
import re
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
log = logging.getLogger("mkdocs.hooks.kirchtaylor")

#: (folder in the repository, glob, folder in the site) of the reports copied into the site.
REPORTS = (
    ("validation/results", "*.md", "results/validation"),
    ("validation/results", "*.png", "results/validation"),
    ("benchmarks", "*.md", "results/benchmarks"),
    ("benchmarks", "*.png", "results/benchmarks"),
)
RESULTS_PAGE = "results.md"

#: A Markdown image not already inside a link: ``![alt](x.png)``.
_BARE_IMAGE = re.compile(r"(?<!\[)!\[([^\]]*)\]\(([^)\s]+\.png)\)")
_TICKED = re.compile(r"``?([A-Za-z_][A-Za-z0-9_]*)(?:\(\))?``?")
#: A backquoted dotted path with a private part, e.g. `kirchtaylor.io.export.save_orbit`.
_PRIVATE_PATH = re.compile(r"`([A-Za-z_][\w]*(?:\.[\w]+)*\._[A-Za-z0-9][\w.]*)`")


def _load() -> Any:
    import griffe

    return griffe.load("kirchtaylor", search_paths=[str(ROOT)], docstring_parser="numpy")


def public_objects(pkg: Any = None) -> dict[str, Any]:
    """``{"kirchtaylor.NAME": griffe object}`` for every public name (aliases resolved)."""
    pkg = _load() if pkg is None else pkg
    out = {f"kirchtaylor.{n}": pkg[n] for n in pkg.exports if n != "homogeneous"}
    hom = pkg["homogeneous"]
    out["kirchtaylor.homogeneous"] = hom
    out.update({f"kirchtaylor.homogeneous.{n}": hom[n] for n in hom.exports})
    return out


def _entry_names(obj: Any, kinds: tuple[str, ...]) -> set[str]:
    """Names listed in the given numpydoc sections of ``obj``'s docstring ("a, b : type"
    lists several)."""
    if not obj.docstring:
        return set()
    names: set[str] = set()
    for section in obj.docstring.parse("numpy"):
        if section.kind.value in kinds:
            for item in section.value:
                names |= {n.strip() for n in item.name.split(",")}
    return names


def public_members(cls: Any) -> dict[str, Any]:
    """The public members of a class (its own and inherited ones, no dunders)."""
    return {n: m for n, m in cls.all_members.items() if not n.startswith("_")}


def undocumented(pkg: Any = None) -> list[str]:
    """Public names and public class members with neither a docstring nor an entry in their
    class's Attributes/Parameters section."""
    missing = []
    for path, obj in public_objects(pkg).items():
        if not obj.docstring:
            missing.append(path)
        if obj.kind.value != "class":
            continue
        listed = _entry_names(obj, ("attributes", "parameters"))
        for name, member in public_members(obj).items():
            if not member.docstring and name not in listed:
                missing.append(f"{path}.{name}")
    return missing


def nonpublic_mentions(pkg: Any = None) -> list[str]:
    """``"where: name"`` for every backquoted name in a public docstring that is defined in a
    private module of the package and is not public itself (nor a member of a public class,
    nor a parameter of the documented function), and every backquoted dotted path through a
    private module."""
    pkg = _load() if pkg is None else pkg
    objects = public_objects(pkg)
    public = {p.rsplit(".", 1)[-1] for p in objects}
    for obj in objects.values():
        if obj.kind.value == "class":
            public |= set(public_members(obj))
    private: set[str] = set()
    stack = [pkg]
    while stack:
        mod = stack.pop()
        stack.extend(mod.modules.values())
        private |= {n for n, m in mod.members.items() if not m.is_alias and not n.startswith("__")}
    private -= public
    found = []
    for path, obj in objects.items():
        docs = [(path, obj)]
        if obj.kind.value == "class":
            docs += [(f"{path}.{n}", m) for n, m in public_members(obj).items()]
        for where, item in docs:
            if not item.docstring:
                continue
            params = {p.name for p in getattr(item, "parameters", [])}
            for name in _TICKED.findall(item.docstring.value):
                if name in private and name not in params:
                    found.append(f"{where}: {name}")
            found += [f"{where}: {path}" for path in _PRIVATE_PATH.findall(item.docstring.value)]
    return found


def on_config(config: Any) -> Any:
    # the executed pages import their helpers (docs/_tutorial.py) by name
    if str(ROOT / "docs") not in sys.path:
        sys.path.insert(0, str(ROOT / "docs"))
    return config


def on_pre_build(config: Any) -> None:
    pkg = _load()
    for path in undocumented(pkg):
        log.warning(f"{path} is public but has no docstring (nor an Attributes entry)")
    for mention in nonpublic_mentions(pkg):
        log.warning(f"a public docstring names a non-public name: {mention}")


def report_files() -> list[tuple[Path, str]]:
    """``(file in the repository, its path in the site)`` of every report."""
    out = []
    for folder, pattern, target in REPORTS:
        for src in sorted((ROOT / folder).glob(pattern)):
            out.append((src, f"{target}/{src.name}"))
    return out


def on_files(files: Any, config: Any) -> Any:
    from mkdocs.structure.files import File

    for src, uri in report_files():
        files.append(File.generated(config, uri, abs_src_path=str(src)))
    return files


def unlinked_reports(markdown: str) -> list[str]:
    """The site paths of the reports (.md) that the results page's text does not link."""
    return [uri for _, uri in report_files() if uri.endswith(".md") and f"]({uri})" not in markdown]


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    if page.file.src_uri.startswith("results/"):
        # mkdocs-material reads ``hide`` from the page's metadata when it renders the page
        page.meta["hide"] = sorted({*page.meta.get("hide", ()), "navigation", "toc"})
        markdown = _BARE_IMAGE.sub(r"[![\1](\2)](\2)", markdown)
    if page.file.src_uri == RESULTS_PAGE:
        for uri in unlinked_reports(markdown):
            log.warning(f"{RESULTS_PAGE} does not link the report {uri}")
    return markdown
