"""Generate docs/api.md, the API reference, from the public surface of kirchtaylor.

Every name in ``kirchtaylor.__all__`` and in ``kirchtaylor.homogeneous.__all__`` gets its
signature (from `inspect.signature`) and its docstring, grouped by the stage of the module
that defines it (DESIGN.md: parameters -> profiles -> rod -> verbs -> files). Classes list
their public methods and properties too.

Usage::

    python docs/make_api.py            # rewrite docs/api.md
    python docs/make_api.py --check    # exit 1 if docs/api.md is not what this would write

The output is deterministic: names are sorted, default values are written without memory
addresses, and nothing depends on the machine (versions, paths, timings).
"""

from __future__ import annotations

import argparse
import dataclasses
import enum
import importlib
import inspect
import re
import sys
import types
from pathlib import Path
from typing import Any

API_MD = Path(__file__).resolve().with_name("api.md")

#: Stages in the order data flows through them: (defining module, section title, blurb).
STAGES: tuple[tuple[str, str, str], ...] = (
    ("kirchtaylor.model.params", "Parameters",
     "The constants of a rod: the two conserved momenta, the axial force, Gamma0."),
    ("kirchtaylor.model.profiles", "Stiffness profiles",
     "How the Young's modulus E(s) varies along the rod."),
    ("kirchtaylor.model.rod", "The rod", "Parameters plus a profile; the paper's setting."),
    ("kirchtaylor._orbit", "Orbits and rod shapes",
     "One orbit, its centreline x(s) and the invariant K."),
    ("kirchtaylor._render", "Drawing rods",
     "A rod as a shaded tube with a stripe along its material direction."),
    ("kirchtaylor._strobe", "Strobe maps",
     "(theta, P_theta) at s = k T for many orbits; the map's Jacobian."),
    ("kirchtaylor._periodic", "Periodic orbits",
     "Fixed points of the strobe map, their stability, the symmetric search."),
    ("kirchtaylor._continuation", "Continuation and bifurcations",
     "Branches of symmetric periodic orbits followed in omega/omega0."),
    ("kirchtaylor._chaos", "Chaos indicators",
     "Lyapunov exponent, FLI and MEGNO of the strobe map; maps of them."),
    ("kirchtaylor._runs", "Long runs on HDF5",
     "Strobe and indicator runs streamed to a file in chunks, with resume."),
    ("kirchtaylor._sweep", "Sweeps",
     "omega/omega0 x alpha x initial conditions on any concurrent.futures.Executor."),
)
OTHER = "Other names"

_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")


# --------------------------------------------------------------------------- formatting


def _default(value: Any) -> str:
    """A default value as source-like text, without memory addresses."""
    if isinstance(value, type):
        mod = value.__module__
        if mod == "builtins":
            return value.__qualname__
        top = mod.split(".")[0]
        return f"{top}.{value.__qualname__}"
    if isinstance(value, enum.Enum):
        return f"{type(value).__qualname__}.{value.name}"
    if isinstance(value, (types.FunctionType, types.BuiltinFunctionType)):
        return value.__qualname__
    return _ADDRESS.sub("", repr(value))


def _annotation(ann: Any) -> str:
    if isinstance(ann, str):
        return ann
    return _ADDRESS.sub("", inspect.formatannotation(ann))


def _factories(obj: Any) -> dict[str, str]:
    """``name -> 'Factory()'`` for dataclass fields with a default_factory."""
    if not (isinstance(obj, type) and dataclasses.is_dataclass(obj)):
        return {}
    out = {}
    for f in dataclasses.fields(obj):
        if f.default_factory is not dataclasses.MISSING:
            fac = f.default_factory
            out[f.name] = f"{getattr(fac, '__qualname__', _default(fac))}()"
    return out


def signature(obj: Any, name: str, *, drop_self: bool = False) -> str:
    """``name(param: type = default, *, ...) -> ret`` for a callable, wrapped when long."""
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return f"{name}(...)"
    factories = _factories(obj)
    parts: list[str] = []
    star_done = False
    params = list(sig.parameters.values())
    if drop_self and params and params[0].name in ("self", "cls"):
        params = params[1:]
    for i, p in enumerate(params):
        if p.kind is p.KEYWORD_ONLY and not star_done:
            parts.append("*")
            star_done = True
        if p.kind is p.VAR_POSITIONAL:
            star_done = True
        stars = "*" if p.kind is p.VAR_POSITIONAL else "**" if p.kind is p.VAR_KEYWORD else ""
        text = stars + p.name
        if p.annotation is not p.empty:
            text += f": {_annotation(p.annotation)}"
        if p.default is not p.empty:
            default = factories.get(p.name, _default(p.default))
            text += f" = {default}" if p.annotation is not p.empty else f"={default}"
        parts.append(text)
        nxt = params[i + 1] if i + 1 < len(params) else None
        if p.kind is p.POSITIONAL_ONLY and (nxt is None or nxt.kind is not p.POSITIONAL_ONLY):
            parts.append("/")
    ret = ""
    if sig.return_annotation is not sig.empty and not isinstance(obj, type):
        ret = f" -> {_annotation(sig.return_annotation)}"
    one_line = f"{name}({', '.join(parts)}){ret}"
    if len(one_line) <= 92:
        return one_line
    body = "".join(f"    {q},\n" for q in parts)
    return f"{name}(\n{body}){ret}"


def _doc(obj: Any) -> str:
    doc = inspect.getdoc(obj) or ""
    return _ADDRESS.sub("", doc).strip()


def _doc_block(doc: str) -> list[str]:
    """A docstring as a fenced block (numpydoc underlines would otherwise become headings)."""
    if not doc:
        return ["*(no docstring)*", ""]
    return ["```text", *doc.splitlines(), "```", ""]


def _constant_comment(module: Any, name: str) -> str:
    """The ``#:`` comment lines right above ``name = ...`` in the module's source."""
    try:
        lines = inspect.getsource(module).splitlines()
    except (OSError, TypeError):
        return ""
    pat = re.compile(rf"^{re.escape(name)}\s*(:[^=]*)?=")
    for i, line in enumerate(lines):
        if pat.match(line):
            j = i - 1
            comment: list[str] = []
            while j >= 0 and lines[j].lstrip().startswith("#:"):
                comment.insert(0, lines[j].lstrip()[2:].strip())
                j -= 1
            if not comment:  # the sphinx style that continues on plain "#" lines
                j = i - 1
                while j >= 0 and lines[j].startswith("#"):
                    comment.insert(0, lines[j].lstrip("#: ").rstrip())
                    j -= 1
            return " ".join(c for c in comment if c)
    return ""


def _anchor(title: str) -> str:
    """GitHub's anchor for a heading."""
    a = title.strip().lower()
    a = re.sub(r"[^\w\- ]", "", a)
    return a.replace(" ", "-")


# --------------------------------------------------------------------------- one entry


def _kind(obj: Any) -> int:
    """Sort order within a section: functions, classes, then data."""
    if isinstance(obj, type):
        return 1
    if callable(obj):
        return 0
    return 2


def _members(cls: type) -> list[tuple[str, Any]]:
    """Public methods and properties defined on ``cls`` itself (not inherited)."""
    out = []
    for name, attr in cls.__dict__.items():
        if name.startswith("_"):
            continue
        if isinstance(attr, (property, classmethod, staticmethod, types.FunctionType)) or \
                type(attr).__name__ == "cached_property":
            out.append((name, attr))
    return sorted(out)


def _member_entry(cls: type, prefix: str, name: str, attr: Any) -> list[str]:
    full = f"{prefix}{cls.__name__}.{name}"
    if isinstance(attr, property) or type(attr).__name__ == "cached_property":
        fget: Any = attr.fget if isinstance(attr, property) else attr.func
        ret = inspect.signature(fget).return_annotation
        ann = "" if ret is inspect.Signature.empty else f": `{_annotation(ret)}`"
        head = f"#### `{full}` (property){ann}"
        return [head, "", *_doc_block(_doc(fget))]
    if isinstance(attr, (classmethod, staticmethod)):
        func = attr.__func__
        kind = "classmethod" if isinstance(attr, classmethod) else "staticmethod"
        sig = signature(func, full, drop_self=isinstance(attr, classmethod))
        return [f"#### `{full}` ({kind})", "", "```python", sig, "```", "",
                *_doc_block(_doc(func))]
    sig = signature(attr, full, drop_self=True)
    return [f"#### `{full}`", "", "```python", sig, "```", "", *_doc_block(_doc(attr))]


def _entry(prefix: str, name: str, obj: Any, module: Any) -> list[str]:
    full = f"{prefix}{name}"
    if isinstance(obj, type):
        out = [f"### `{full}` (class)", "", "```python", signature(obj, full), "```", "",
               *_doc_block(_doc(obj))]
        for mname, attr in _members(obj):
            out += _member_entry(obj, prefix, mname, attr)
        return out
    if callable(obj):
        return [f"### `{full}`", "", "```python", signature(obj, full), "```", "",
                *_doc_block(_doc(obj))]
    comment = _constant_comment(module, name) if module is not None else ""
    out = [f"### `{full}` (constant)", "", "```python", f"{full} = {_default(obj)}", "```",
           ""]
    if comment:
        out += [comment, ""]
    return out


def _defining_module(name: str, obj: Any, candidates: list[Any]) -> Any:
    """The module that defines ``obj``: its ``__module__``, or for plain data the first
    stage module that lists ``name`` in its ``__all__``."""
    mod_name = getattr(obj, "__module__", None)
    if isinstance(mod_name, str) and (isinstance(obj, type) or callable(obj)):
        return sys.modules.get(mod_name)
    for m in candidates:
        if name in getattr(m, "__all__", ()) and getattr(m, name, None) is obj:
            return m
    return None


# --------------------------------------------------------------------------- the page


def generate() -> str:
    """The text of docs/api.md."""
    kt = importlib.import_module("kirchtaylor")
    hom = importlib.import_module("kirchtaylor.homogeneous")
    stage_mods = []
    for mod_name, _, _ in STAGES:
        try:
            stage_mods.append(importlib.import_module(mod_name))
        except ImportError:
            continue
    sections: dict[str, list[tuple[str, Any, Any]]] = {}
    order = {m: i for i, (m, _, _) in enumerate(STAGES)}
    titles = {m: t for m, t, _ in STAGES}
    blurbs = {m: b for m, _, b in STAGES}
    for name in sorted(set(kt.__all__)):
        obj = getattr(kt, name)
        if isinstance(obj, types.ModuleType):
            continue  # the submodule (homogeneous) has its own section at the end
        mod = _defining_module(name, obj, stage_mods)
        key = mod.__name__ if mod is not None and mod.__name__ in order else OTHER
        sections.setdefault(key, []).append((name, obj, mod))

    lines = [
        "# kirchtaylor API reference",
        "",
        "<!-- Generated by docs/make_api.py from the docstrings; do not edit by hand."
        " Regenerate with `python docs/make_api.py`. -->",
        "",
        "Every public name, with its signature and docstring, in the order data flows"
        " through the package (see the [user guide](guide.md) for worked examples)."
        " `kt` is `import kirchtaylor as kt`.",
        "",
        "## Contents",
        "",
    ]
    keys = sorted(sections, key=lambda k: order.get(k, len(order)))
    for key in keys:
        title = titles.get(key, OTHER)
        names = ", ".join(f"`{n}`" for n, _, _ in
                          sorted(sections[key], key=lambda t: (_kind(t[1]), t[0])))
        lines.append(f"- [{title}](#{_anchor(title)}): {names}")
    hom_names = ", ".join(f"`{n}`" for n in
                          sorted(hom.__all__, key=lambda n: (_kind(getattr(hom, n)), n)))
    lines += [f"- [kirchtaylor.homogeneous](#{_anchor('kirchtaylor.homogeneous')})"
              f" (`kt.homogeneous`, closed forms for E = 1 in mpmath): {hom_names}", ""]

    for key in keys:
        title = titles.get(key, OTHER)
        lines += [f"## {title}", ""]
        if key in blurbs:
            lines += [f"{blurbs[key]} Defined in `{key}`.", ""]
        for name, obj, mod in sorted(sections[key], key=lambda t: (_kind(t[1]), t[0])):
            lines += _entry("kt.", name, obj, mod)

    lines += ["## kirchtaylor.homogeneous", ""]
    lines += _doc_block(_doc(hom))
    for name in sorted(hom.__all__, key=lambda n: (_kind(getattr(hom, n)), n)):
        lines += _entry("kt.homogeneous.", name, getattr(hom, name), hom)
    while lines and lines[-1] == "":
        lines.pop()
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true",
                        help="exit 1 if docs/api.md differs from what would be written")
    parser.add_argument("--out", type=Path, default=API_MD, help="where to write")
    args = parser.parse_args(argv)
    text = generate()
    if args.check:
        current = args.out.read_text() if args.out.is_file() else ""
        if current != text:
            print(f"{args.out} is stale: run `python docs/make_api.py`", file=sys.stderr)
            return 1
        print(f"{args.out} is up to date")
        return 0
    args.out.write_text(text)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
