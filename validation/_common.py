"""Helpers shared by the validation scripts: where results go, machine facts, Markdown tables,
checks, timing.

Every script builds a `Report`, adds paragraphs, tables and `Report.check` results, and
finally calls `Report.write`, which writes ``<name>.md`` (and the figure ``<name>.png``) and
returns the exit code (0 when every check passed).

Results of a full run go to ``validation/results/``. A quick run (``quick=True``) writes to a
scratch directory instead, so that CI never overwrites the committed results: the
environment variable ``KIRCHTAYLOR_VALIDATION_OUT`` when it is set, otherwise
``<tempdir>/kirchtaylor-validation-quick``.
"""

from __future__ import annotations

import datetime as _dt
import math
import os
import platform
import statistics
import tempfile
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = [
    "RESULTS",
    "Check",
    "Report",
    "cpu_model",
    "fmt",
    "machine_facts",
    "md_table",
    "median_time",
    "output_dir",
    "result_stamp",
    "staleness",
]

RESULTS = Path(__file__).resolve().parent / "results"
_ENV_OUT = "KIRCHTAYLOR_VALIDATION_OUT"


def output_dir(quick: bool) -> Path:
    """Where a script writes: ``validation/results`` for a full run, a scratch directory for
    a quick one (see the module docstring)."""
    if not quick:
        out = RESULTS
    elif os.environ.get(_ENV_OUT):
        out = Path(os.environ[_ENV_OUT])
    else:
        out = Path(tempfile.gettempdir()) / "kirchtaylor-validation-quick"
    out.mkdir(parents=True, exist_ok=True)
    return out


def _git(*args: str) -> str | None:
    """Output of a git command in the repository, or None (no git, not a checkout)."""
    import subprocess

    try:
        out = subprocess.run(["git", "-C", str(RESULTS.parent.parent), *args],
                             capture_output=True, text=True, timeout=20, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def source_commit() -> str:
    """The checkout's commit (short hash, ``+dirty`` when files differ from it), or "-"."""
    head = _git("rev-parse", "--short", "HEAD")
    if head is None:
        return "-"
    # the code only: results files being rewritten by a run do not make it dirty
    dirty = _git("status", "--porcelain", "--untracked-files=no", "--", "kirchtaylor",
                 "validation/*.py")
    return head + ("+dirty" if dirty else "")


def result_stamp(md: Path) -> dict[str, str]:
    """The ``date (UTC)``, ``kirchtaylor`` version and ``quick`` flag a results file was
    written with (read from its machine table; empty when it has none)."""
    import re

    try:
        text = md.read_text(encoding="utf-8")
    except OSError:
        return {}
    out = {}
    for key in ("date (UTC)", "kirchtaylor", "kirchtaylor commit"):
        m = re.search(r"^\| " + re.escape(key) + r" \| ([^|]+) \|", text, re.M)
        if m:
            out[key] = m.group(1).strip()
    out["quick"] = "yes" if "in quick mode (short variant)" in text else "no"
    return out


def staleness(name: str, results: Path = RESULTS) -> str | None:
    """Why ``results/<name>.md`` is out of date, or None when it is current: missing, no
    stamp, written by another kirchtaylor version than the installed one, or its script
    ``validation/<name>.py`` differs from the one of the commit that last wrote it."""
    import kirchtaylor

    md = results / f"{name}.md"
    if not md.is_file():
        return "missing"
    stamp = result_stamp(md)
    if "kirchtaylor" not in stamp or "date (UTC)" not in stamp:
        return "no version/date stamp"
    if stamp["kirchtaylor"] != kirchtaylor.__version__:
        return f"written by kirchtaylor {stamp['kirchtaylor']}, {kirchtaylor.__version__} installed"
    # the script against the one the committed results were made with: the commit that
    # last wrote the results file (results rewritten but not committed yet are current)
    if results != RESULTS:
        return None
    rel = md.resolve().relative_to(RESULTS.parent.parent)
    if not _git("status", "--porcelain", "--", str(rel)):
        made = _git("log", "-1", "--format=%h", "--", str(rel))
        if made and _git("diff", "--quiet", made, "--", f"validation/{name}.py") is None:
            return f"its script validation/{name}.py changed after the results ({made})"
    return None


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine_facts() -> dict[str, str]:
    """The machine and the versions a result was produced with."""
    import heyoka as hy
    import mpmath
    import numpy as np

    import kirchtaylor

    facts = {
        "date (UTC)": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M"),
        "cpu": cpu_model(),
        "nproc": str(os.cpu_count()),
        "load average (1 min) at start": f"{os.getloadavg()[0]:.2f}",
        "python": platform.python_version(),
        "kirchtaylor": kirchtaylor.__version__,
        "kirchtaylor commit": source_commit(),
        "heyoka": hy.__version__,
        "heyoka simd size (double)": str(hy.recommended_simd_size()),
        "numpy": np.__version__,
        "mpmath": mpmath.__version__,
    }
    try:
        import scipy

        facts["scipy"] = scipy.__version__
    except ImportError:  # pragma: no cover - scipy is a test dependency
        pass
    return facts


def fmt(x: Any, digits: int = 2) -> str:
    """A number for a table: scientific for floats, plain for ints and strings."""
    if x is None:
        return "-"
    if isinstance(x, str):
        return x
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    v = float(x)
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    if v == 0:
        return "0"
    return f"{v:.{digits}e}"


def md_table(headers: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """A GitHub-flavoured Markdown table; cells go through `fmt`."""
    def cell(v: Any) -> str:
        return fmt(v).replace("|", "\\|").replace("\n", " ")

    lines = ["| " + " | ".join(cell(h) for h in headers) + " |",
             "| " + " | ".join("---" for _ in headers) + " |"]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)


def median_time(fn: Callable[[], Any], repeat: int = 3, *, warmup: int = 0) -> tuple[float, Any]:
    """Median wall time of ``repeat`` calls of ``fn`` (after ``warmup`` untimed calls) and the
    last call's result."""
    out = None
    for _ in range(warmup):
        out = fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


@dataclass
class Check:
    name: str
    passed: bool
    detail: str


@dataclass
class Report:
    """A results file under construction.

    Parameters
    ----------
    name : str
        File stem: ``<name>.md`` and ``<name>.png``.
    title : str
        First heading.
    compared : str
        What is compared with what (stated at the top of the file).
    quick : bool
        A quick run: write to the scratch directory (`output_dir`).
    """

    name: str
    title: str
    compared: str
    quick: bool = False
    parts: list[str] = field(default_factory=list)
    checks: list[Check] = field(default_factory=list)
    notices: list[str] = field(default_factory=list)
    _t0: float = field(default_factory=time.perf_counter)
    _facts: dict[str, str] = field(default_factory=machine_facts)

    @property
    def directory(self) -> Path:
        return output_dir(self.quick)

    @property
    def md_path(self) -> Path:
        return self.directory / f"{self.name}.md"

    @property
    def png_path(self) -> Path:
        return self.directory / f"{self.name}.png"

    def para(self, text: str) -> None:
        self.parts.append(text.strip())

    def heading(self, text: str, level: int = 2) -> None:
        self.parts.append("#" * level + " " + text)

    def table(self, headers: Sequence[str], rows: Iterable[Sequence[Any]],
              caption: str | None = None) -> None:
        if caption:
            self.parts.append(caption.strip())
        self.parts.append(md_table(headers, list(rows)))

    def notice(self, text: str) -> None:
        """Something skipped (e.g. a module that is not there yet): printed and recorded."""
        print(f"[{self.name}] NOTICE: {text}")
        self.notices.append(text)

    def check(self, name: str, passed: bool, detail: str = "") -> bool:
        passed = bool(passed)
        self.checks.append(Check(name, passed, detail))
        print(f"[{self.name}] {'PASS' if passed else 'FAIL'}: {name}" +
              (f" ({detail})" if detail else ""))
        return passed

    @property
    def failed(self) -> list[Check]:
        return [c for c in self.checks if not c.passed]

    def write(self, fig: Any = None) -> int:
        """Write the Markdown file (and the figure); return 0 if every check passed, else 1."""
        elapsed = time.perf_counter() - self._t0
        head = [f"# {self.title}", "",
                f"**Compared:** {self.compared.strip()}", "",
                f"Produced by `python -m validation.{self.name}`"
                + (" in quick mode (short variant)." if self.quick else "."),
                f"Run time {elapsed:.1f} s. Timings on a shared machine are noisy: they are"
                " medians of repeated runs, and ratios are taken within one run.", "",
                "**Machine and versions:**", "",
                md_table(["item", "value"], list(self._facts.items())), ""]
        verdict = "all checks passed" if not self.failed else \
            f"{len(self.failed)} of {len(self.checks)} checks FAILED"
        tail = ["## Checks", "", f"Verdict: **{verdict}**.", "",
                md_table(["check", "result", "detail"],
                         [(c.name, "PASS" if c.passed else "FAIL", c.detail)
                          for c in self.checks])]
        if self.notices:
            tail += ["", "## Notices (parts skipped)", ""] + [f"- {n}" for n in self.notices]
        if fig is not None:
            # a link around the figure: on the docs site a click opens it at full size
            tail += ["", f"[![{self.name}]({self.png_path.name})]({self.png_path.name})", "",
                     "*Click the figure to open it at full size.*"]
        text = "\n".join(head) + "\n" + "\n\n".join(self.parts) + "\n\n" + "\n".join(tail) + "\n"
        self.md_path.write_text(text, encoding="utf-8")
        if fig is not None:
            import matplotlib.pyplot as plt

            fig.savefig(self.png_path, dpi=130, bbox_inches="tight")
            plt.close(fig)
        print(f"[{self.name}] wrote {self.md_path}" +
              (f" and {self.png_path.name}" if fig is not None else "") +
              f" ({verdict}, {elapsed:.1f} s)")
        return 0 if not self.failed else 1


def figure(*args: Any, **kwargs: Any) -> Any:
    """A matplotlib figure on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.figure(*args, **kwargs)


# ------------------------------------------------------------------ shared numerics


def exact_fp(values: Sequence[float], fp_type: Any, prec: int | None = None) -> list[Any]:
    """Doubles converted *exactly* to an extended type (heyoka.real128, heyoka.real or
    numpy.longdouble), so that a reference run starts from the very same point as a double
    run (``repr`` would give the shortest decimal, which is a different number)."""
    from decimal import Decimal

    import heyoka as hy
    import numpy as np

    out = []
    for v in values:
        text = str(Decimal(float(v)))
        if fp_type is hy.real:
            out.append(hy.real(text, prec))
        elif fp_type is hy.real128:
            out.append(hy.real128(text))
        elif fp_type is np.longdouble:
            out.append(np.longdouble(float(v)))  # a double is exact in longdouble
        else:
            out.append(float(v))
    return out


def hilo(arr: Any) -> tuple[Any, Any]:
    """An array of any floating-point type as a sum of two double arrays ``hi + lo`` (about
    106 bits), so arrays of different extended types can be compared in plain numpy."""
    import numpy as np

    hi = np.asarray(arr).astype(float)
    if np.asarray(arr).dtype == np.float64:
        return hi, np.zeros_like(hi)
    return hi, (np.asarray(arr) - hi).astype(float)


def diff(a: Any, b: Any) -> Any:
    """``|a - b|`` in double for arrays of any (possibly different) floating-point types."""
    import numpy as np

    (ah, al), (bh, bl) = hilo(a), hilo(b)
    return np.abs((ah - bh) + (al - bl))


def scipy_rhs(rod: Any) -> tuple[Callable[..., list[float]], Callable[..., list[list[float]]]]:
    """Hamilton's equations of ``rod`` (cosine profile, |p_psi| != |p_phi|) and their Jacobian
    as plain-Python functions for ``scipy.integrate.solve_ivp``: the baseline every Python
    user would write."""
    a, b, force = rod.params.p_psi, rod.params.p_phi, rod.params.force
    w, al = rod.modulus.omega, rod.modulus.alpha
    cos, sin = math.cos, math.sin

    def f(s: float, y: Any) -> list[float]:
        th, p = y
        c, sn = cos(th), sin(th)
        e = 1.0 + al * cos(w * s)
        return [p / e, force * sn - (a - b * c) * (b - a * c) / (e * sn**3)]

    def jac(s: float, y: Any) -> list[list[float]]:
        th, p = y
        c, sn = cos(th), sin(th)
        e = 1.0 + al * cos(w * s)
        q1, q2 = a - b * c, b - a * c
        dg = (b * q2 + a * q1) / sn**2 - 3 * q1 * q2 * c / sn**4
        return [[0.0, 1 / e], [force * c - dg / e, 0.0]]

    return f, jac


def scipy_strobe(rod: Any, x0: Sequence[float], n_periods: int, method: str, rtol: float,
                 atol: float) -> tuple[Any, int]:
    """Strobe points ``(n_periods + 1, 2)`` by ``solve_ivp`` restarted at every period (each
    call ends exactly on s = k T; the next starts with the last step size), and the number
    of right-hand-side evaluations."""
    import numpy as np
    from scipy.integrate import solve_ivp

    f, jac = scipy_rhs(rod)
    period = rod.period
    y = np.array(x0, dtype=float)
    pts = np.empty((n_periods + 1, 2))
    pts[0] = y
    nfev, h = 0, None
    kw: dict[str, Any] = {} if method == "DOP853" else {"jac": jac}
    for k in range(n_periods):
        if h is not None:
            kw["first_step"] = h
        r = solve_ivp(f, (k * period, (k + 1) * period), y, method=method, rtol=rtol,
                      atol=atol, **kw)
        if not r.success:
            pts[k + 1:] = np.nan
            break
        y = r.y[:, -1]
        pts[k + 1] = y
        nfev += r.nfev
        if r.t.size > 1:
            h = min(float(r.t[-1] - r.t[-2]), period)
    return pts, nfev
