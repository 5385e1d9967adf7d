"""Arguments at the door: every public callable, every argument, a table of bad values.

The callables are discovered: everything callable in ``kirchtaylor.__all__``, the public
functions of ``kirchtaylor.homogeneous``, and the public methods of a few result objects
(``Orbit.save``, ``StrobeMap.save``, ``IndicatorMap.plot``, ...). A new public name is
fuzzed without any change here, as long as its required arguments have names found in
`VALID` (the test `test_every_public_callable_is_fuzzed` says which are missing).

For each argument one bad value is put in at a time, the others valid; the call must then
either return normally, or raise TypeError / ValueError with a one-line message that names
the argument (OSError too for a path). Anything else (another exception type, a multi-line
message, a message that does not name the argument, a call slower than `BUDGET` seconds)
is flagged. Values a call must refuse (NaN, infinity, complex, booleans, strings where a
number is meant, counts above their caps) are marked *strict*: returning normally with
them is flagged too.

# NOTE: run time. The valid values are tiny (one orbit, one period) so that a call that
# accepts an edge value returns in milliseconds; the callables whose smallest valid call
# takes seconds (`EXPENSIVE`) get the strict values only, which must be refused before any
# work starts.
"""

from __future__ import annotations

import inspect
import math
import signal
import time
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor import homogeneous

#: Seconds one call may take (a bad argument must be refused before the work starts; a
#: drawing that accepts an edge value takes ~0.1 s, 5 s when 9 engineers share 2 cores).
BUDGET = 20.0


class _Slow(BaseException):
    """Raised by the alarm in a call that takes longer than `BUDGET`."""


@dataclass(frozen=True)
class Bad:
    value: Any
    strict: bool  # the call must refuse it (a normal return is flagged)
    label: str


def _b(value: Any, label: str | None = None, strict: bool = True) -> Bad:
    return Bad(value, strict, label or repr(value)[:40])


_NAN, _INF = float("nan"), float("inf")
_OBJ = object()

#: Bad values by kind of argument.
BAD: dict[str, list[Bad]] = {
    "real": [_b(_NAN), _b(_INF), _b(-_INF), _b(1 + 2j), _b(True), _b("abc"), _b(b"x"),
             _b(_OBJ, "object()"), _b(1e300, strict=False), _b(-1e300, strict=False),
             _b(1e-300, strict=False), _b(0.0, strict=False), _b(-1.0, strict=False)],
    "count": [_b(0, strict=False), _b(-1), _b(10**30), _b(2**63), _b(1.5), _b(True),
              _b("3"), _b(_NAN), _b(10**12, "10**12", strict=False)],
    # counts of work (periods, samples, grid points, iterations): 10**12 must be refused
    "work": [_b(0, strict=False), _b(-1), _b(10**30), _b(2**63), _b(1.5), _b(True),
             _b("3"), _b(_NAN), _b(10**12, "10**12")],
    "digits": [_b(0), _b(-5), _b(10**6, "10**6"), _b(10**30, "10**30"), _b(2.5), _b("30"),
               _b(True)],
    "prec": [_b(0), _b(3000), _b(10**6, "10**6"), _b(1.5), _b(True), _b("128")],
    "order": [_b(-1), _b(2000), _b(10**9, "10**9"), _b(1.5), _b(True), _b("6")],
    "choice": [_b("nope"), _b(3), _b(b"x"), _b(_OBJ, "object()")],
    "decimal": [_b(_NAN), _b(_INF), _b(1 + 2j), _b(True), _b("abc"), _b(_OBJ, "object()")],
    "flag": [_b("yes"), _b(_OBJ, "object()"), _b(2), _b(_NAN)],
    "rod": [_b(None), _b("a rod"), _b(3), _b(kt.RodParameters(), "RodParameters()")],
    "params": [_b("params"), _b(3), _b(_OBJ, "object()")],
    "pairs": [_b([[_NAN, 0.0]], "[[nan, 0]]"), _b([[_INF, 0.0]], "[[inf, 0]]"),
              _b("abc"), _b([], "[]"), _b([[1.0, 2.0, 3.0]], "3 columns"),
              _b([[1j, 0.0]], "[[1j, 0]]"), _b([[True, 0.0]], "[[True, 0]]"),
              _b(np.full((3000, 2), _NAN), "3000 NaN rows"), _b(None),
              _b([[0.0, 0.0]], "theta = 0", strict=False)],
    "range": [_b(0.5), _b((1.0,), "(1.0,)"), _b((2.0, 1.0), "(2, 1)"),
              _b((_NAN, 1.0), "(nan, 1)"), _b(("a", "b"), "('a', 'b')"),
              _b((0.5, _INF), "(0.5, inf)"), _b(None)],
    "matrix": [_b(b"x"), _b("abc"), _b([[_NAN]], "[[nan]]"), _b([[1j]], "[[1j]]"),
               _b(_OBJ, "object()"), _b([0.1, 0.2], "1-D"), _b([[True]], "[[True]]")],
    "vector": [_b(b"x"), _b("abc"), _b([_NAN, 0.0, 0.5], "[nan, 0, 0.5]"),
               _b([1j, 0.0, 0.5], "[1j, 0, 0.5]"), _b(_OBJ, "object()"), _b((0.0, 0.5), "2 items"),
               _b([True, 0.0, 0.5], "[True, 0, 0.5]")],
    # an integer of either sign (a linking number)
    "signed": [_b(10**30), _b(2**63), _b(1.5), _b(True), _b("3"), _b(_NAN),
               _b(10**12, "10**12"), _b(-1, strict=False)],
    "reals": [_b(b"x"), _b("abc"), _b([_NAN], "[nan]"), _b([1j], "[1j]"),
              _b(_OBJ, "object()"), _b([[0.6, 0.7], [0.8, 0.9]], "2-D")],
    "mapping": [_b("x"), _b({"bogus": 1.0}, "{'bogus': 1}"), _b({"alpha": _NAN},
                                                              "{'alpha': nan}")],
    "executor": [_b(_OBJ, "object()"), _b("x")],
    "callback": [_b(3), _b("x")],
    "ax": [_b("x"), _b(3)],
    "colour": [_b("not-a-colour"), _b(_OBJ, "object()")],
    "path": [_b(3), _b(None), _b(_OBJ, "object()")],
    "fp_type": [_b(int), _b("double"), _b(_OBJ, "object()")],
    "result": [_b(None), _b("x"), _b(3)],
}

#: The kind of an argument, by name (else from its default, see `kind_of`).
KIND: dict[str, str] = {
    **dict.fromkeys(["max_steps", "threads", "renorm", "every", "chunk", "block",
                     "restart_every", "first_period", "index"], "count"),
    **dict.fromkeys(["n_periods", "n_samples", "max_iter", "n_grid", "n_p", "max_points",
                     "n_around", "max_rings", "steps", "n"], "work"),
    **dict.fromkeys(["dps"], "digits"),
    **dict.fromkeys(["prec"], "prec"),
    **dict.fromkeys(["taylor_order", "order"], "order"),
    **dict.fromkeys(["tol", "ftol", "s_end", "s_start", "s0", "psi0", "theta", "p_theta",
                     "theta0", "omega", "alpha", "omega_ratio", "p_psi", "p_phi", "force",
                     "gamma0", "radius", "azimuth", "elevation", "trace", "parabolic_tol",
                     "threshold", "trust_radius", "max_step", "min_step", "bif_tol",
                     "same_tol", "start_tol", "offset", "alpha_line", "value",
                     "theta_line", "about", "s"], "real"),
    **dict.fromkeys(["method", "indicator", "reading", "parameter", "line", "kinds"],
                    "choice"),
    **dict.fromkeys(["progress", "stripe", "quick", "resume", "overwrite", "batch",
                     "period2"], "flag"),
    **dict.fromkeys(["rod"], "rod"),
    **dict.fromkeys(["params"], "params"),
    **dict.fromkeys(["initial", "x0", "guess", "x", "start"], "pairs"),
    **dict.fromkeys(["omega_range", "alpha_range", "theta_range", "p_range", "values"],
                    "range"),
    **dict.fromkeys(["omega_ratios", "alphas", "cos_coeffs", "sin_coeffs", "thetas",
                     "p_thetas", "mask", "s_history"], "reals"),
    **dict.fromkeys(["log_sum"], "matrix"),
    **dict.fromkeys(["param_radius"], "mapping"),
    **dict.fromkeys(["executor"], "executor"),
    **dict.fromkeys(["callback"], "callback"),
    **dict.fromkeys(["ax"], "ax"),
    **dict.fromkeys(["colour", "stripe_colour"], "colour"),
    **dict.fromkeys(["path", "table"], "path"),
    **dict.fromkeys(["fp_type"], "fp_type"),
    **dict.fromkeys(["orbit", "po", "imap", "branch", "bifurcation", "cell", "eq", "ends",
                     "bif"], "result"),
    **dict.fromkeys(["position"], "vector"),
}

#: Arguments whose bad values are not fuzzed: (callable name, argument) or argument.
NOT_FUZZED = {
    "title",  # any text is a title
    "what",  # SweepCell/sweep: a tuple of names, checked by its own test
    "shade_grid",
}

#: Callables whose smallest valid call takes seconds: strict bad values only.
EXPENSIVE = {"chart", "locus", "continuation", "find_fixed_points", "certify",
             "enclose_strobe", "period_doubling_branch", "resonance_points", "sweep",
             "appendix_report", "appendix_rows", "indicator_map", "run_indicators",
             "run_strobe", "resume_run", "Branch.at", "elliptic_orbit", "localised_orbit",
             "axis_roots", "bvp_continuation"}

#: Not fuzzed at all, and why.
SKIPPED = {
    "BadTypeError": "an exception class",
    "InlineExecutor": "no arguments",
    "expressions": "a profile's heyoka expressions (plumbing the compiler calls)",
    # result dataclasses are built by the verbs from validated values; their constructors
    # are public for type annotations and isinstance, not for building by hand
    **dict.fromkeys(["FixedPoints", "Bifurcation", "Branch", "Chart", "Codim2", "Locus",
                     "ParameterBranch", "Certificate", "ChaosIndicators", "IndicatorMap",
                     "MapJacobian", "Orbit", "PeriodicOrbit", "Provenance", "RunSummary",
                     "StrobeEnclosure", "StrobeMap", "SweepResult", "SweepCell",
                     "EllipticOrbit", "Helix", "LocalisedOrbit", "SampleFit",
                     "SequenceSteps", "StepTable", "HarmonicResonance", "HelixBorn",
                     "LyapunovEstimate", "LyapunovSpectrum", "Equilibrium", "BvpBranch",
                     "SpecialPoint"],
                    "a result dataclass"),
}


#: Found by this test in code merged from other branches and not fixed here (the owner's
#: to fix): callable -> what is wrong. Their cases are run and reported, not failed. Empty:
#: every callable fuzzed here refuses its bad arguments at the door (``locus(condition=)``
#: included: a non-string is now a TypeError from `check_choice`, nothing was left that
#: could not be checked before the work starts).
KNOWN: dict[str, str] = {}

#: Optional arguments a valid call of a callable needs (its defaults alone are refused).
BASE_EXTRA: dict[str, dict[str, Any]] = {
    "FourierModulus": {"cos_coeffs": (0.1,)},
    "homogeneous.localised_orbit": {"params": kt.RodParameters(0.05, 0.05, 0.01)},
}

#: Kinds that differ for one callable: (callable, argument) -> kind.
KIND_OF = {
    ("estimate_exponent", "period"): "real",  # required there, an arc length
    ("bvp_continuation", "values"): "reals",  # targets of the parameter, either way
    ("Ring", "link"): "signed",  # a linking number of either sign
    ("map_jacobian", "n_periods"): "real",  # any positive arc length in periods
    ("PeriodicOrbit.shape", "n_periods"): "real",
    ("FourierModulus.from_samples", "values"): "reals",  # samples of E over one period
    ("homogeneous.ExactParameters", "p_psi"): "decimal",  # exact decimal strings welcome
    ("homogeneous.ExactParameters", "p_phi"): "decimal",
    ("homogeneous.ExactParameters", "force"): "decimal",
    ("homogeneous.force_for_theta0", "theta0"): "decimal",
}

#: Kinds whose right type is a string (a string that is not allowed is a ValueError).
STRING_KINDS = {"choice", "decimal", "colour", "path"}


def kind_of(name: str, param: inspect.Parameter, owner: str = "") -> str | None:
    if (owner, name) in KIND_OF:
        return KIND_OF[(owner, name)]
    if name in KIND:
        return KIND[name]
    d = param.default
    if isinstance(d, bool):
        return "flag"
    if isinstance(d, int):
        return "count"
    if isinstance(d, float):
        return "real"
    if isinstance(d, str):
        return "choice"
    ann = str(param.annotation)
    if "int" in ann and "float" not in ann:
        return "count"
    if "float" in ann:
        return "real"
    return None


# --------------------------------------------------------------------------------------------
# valid values


class Valid:
    """Tiny valid arguments by name, built once."""

    def __init__(self, tmp: Path) -> None:
        self.tmp = tmp
        self.rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
        self.params = kt.RodParameters()
        self.o = kt.orbit(self.rod, (2.0, 0.0), self.rod.period, 41)
        self.sm = kt.strobe(self.rod, [[2.0, 0.0]], 2)
        self.imap = kt.indicator_map(self.rod, [1.5, 2.0], [0.0], 2)
        self.po = kt.fixed_point(self.rod, (2.08, 0.0))
        # a short branch through the period doubling near omega = 2 omega0
        self.branch = kt.continuation(kt.Rod.paper(1.9, 0.1), (2.03, 0.0), (1.9, 2.1))
        self.bifurcation = self.branch.bifurcations[0]
        self.spectrum = kt.lyapunov_spectrum(self.rod, [[2.0, 0.0]], 40)
        self.chaos = kt.indicators(self.rod, [[2.0, 0.0]], 40)
        # a finite rod: straight under tension, twisted a little (0.4 s, 1 s)
        self.eq = kt.bvp(kt.Rod(), 4.0, kt.Tweezers(force=1.0), stability=False)
        self.bvp_branch = kt.bvp_continuation(self.eq, "turns", (0.0, 0.1), stability=False,
                                              n_samples=11)
        # a cheap bifurcation: the same rod twisted through its first buckling (at 1.619
        # turns), 7 points with their stability (~5 s); switch_branch leaves it in ~1 s
        twisted = kt.bvp(kt.Rod(), 4.0, kt.Tweezers(force=1.0, turns=1.58),
                         guess=((0.0, 0.0, 0.0), (0.0, 0.0, 2 * math.pi * 1.58 / 4.0)))
        self.bif = kt.bvp_continuation(twisted, "turns", (1.58, 1.66), n_samples=11,
                                       max_step=0.2).bifurcations[0]
        self.run = tmp / "run.h5"
        kt.run_strobe(self.run, self.rod, [[2.0, 0.0]], 2, chunk=1)
        self.counter = 0

    def fresh(self, suffix: str = ".npz") -> Path:
        self.counter += 1
        return self.tmp / f"out{self.counter}{suffix}"

    def value(self, owner: str, name: str) -> Any:
        table: dict[str, Callable[[], Any]] = {
            "rod": lambda: self.rod,
            "params": lambda: self.params,
            "initial": lambda: [[2.0, 0.0]],
            "x0": lambda: (2.0, 0.0),
            "x": lambda: (2.0, 0.0),
            "guess": lambda: (2.08, 0.0),
            "start": lambda: (2.08, 0.0),
            "n_periods": lambda: 1,
            "s_end": lambda: 1.0,
            "theta": lambda: 2.0,
            "p_psi": lambda: 0.086,
            "p_phi": lambda: 0.043,
            "theta0": lambda: 2.043,
            "omega": lambda: 0.12,
            "alpha": lambda: 0.1,
            "trace": lambda: 0.5,
            "indicator": lambda: "fli",
            "omega_ratios": lambda: (0.6, 0.61),
            "omega_ratio": lambda: 0.6,
            "alphas": lambda: (0.1,),
            "orbit": lambda: self.o,
            "po": lambda: self.po,
            "imap": lambda: self.imap,
            "branch": lambda: self.branch,
            "bifurcation": lambda: self.bifurcation,
            "path": lambda: self.fresh(),
            "thetas": lambda: (1.5, 2.0),
            "p_thetas": lambda: (0.0,),
            "p_theta": lambda: (0.0,) if owner == "indicator_map" else 0.0,
            "s": lambda: np.linspace(0.0, 1.0, 3),
            "value": lambda: 0.6,
            "force": lambda: 0.01378,
            "length_nm": lambda: 50.0,
            "force_pN": lambda: 20.0,
            "repeat": lambda: "CA",
            "amplitude": lambda: 0.1,
            "values": lambda: (1.1, 0.95, 0.9, 1.05),
            # a history of 40 records one period apart (estimate_exponent)
            "s_history": lambda: np.arange(1.0, 41.0),
            "log_sum": lambda: 0.01 * np.arange(1.0, 41.0)[None, :],
            "period": lambda: 1.0,
            "length": lambda: 4.0,
            "ends": lambda: kt.Tweezers(force=1.0),
            "eq": lambda: self.eq,
            "bif": lambda: self.bif,
            "parameter": lambda: "turns",
            "position": lambda: (0.0, 0.0, 0.5),
            "cell": lambda: kt.SweepCell(self.params, 0.6, 0.1, "frequency",
                                         np.array([[2.0, 0.0]]), 1, ("strobe",)),
        }
        if owner == "bvp_continuation" and name == "values":
            return (0.0, 0.1)
        if owner == "indicator_map" and name == "theta":
            return (1.5, 2.0)
        if owner in ("load_strobe", "read_info", "resume_run") and name == "path":
            return self.run
        if owner in ("load_map", "load_indicators") and name == "path":
            return self.imap_run()
        if name not in table:
            raise KeyError(name)
        return table[name]()

    def imap_run(self) -> Path:
        p = self.tmp / "imap.h5"
        if not p.exists():
            kt.run_indicators(p, self.rod, None, 2, grid=([1.5, 2.0], [0.0]), chunk=2,
                              renorm=1)
        return p


@dataclass(frozen=True)
class Target:
    name: str
    fn: Callable[..., Any]


def targets(v: Valid) -> list[Target]:
    out = []
    for name in kt.__all__:
        obj = getattr(kt, name)
        if inspect.ismodule(obj) or not callable(obj) or name in SKIPPED:
            continue
        out.append(Target(name, obj))
    for name in homogeneous.__all__:
        obj = getattr(homogeneous, name)
        if callable(obj) and name not in SKIPPED:
            out.append(Target(f"homogeneous.{name}", obj))
    # the public methods of results and of the model's objects (classmethods included)
    instances = {"Rod": v.rod, "RodParameters": v.params, "CosineModulus": v.rod.modulus,
                 "FourierModulus": kt.FourierModulus(omega=0.12, cos_coeffs=(0.1,)),
                 "Orbit": v.o, "StrobeMap": v.sm, "IndicatorMap": v.imap,
                 "PeriodicOrbit": v.po, "Branch": v.branch,
                 "LyapunovSpectrum": v.spectrum, "ChaosIndicators": v.chaos,
                 "Equilibrium": v.eq, "BvpBranch": v.bvp_branch,
                 "EllipticOrbit": homogeneous.elliptic_orbit(v.params, 2.2),
                 "Helix": homogeneous.helix(v.params)}
    for cname, inst in instances.items():
        for mname, member in inspect.getmembers(type(inst)):
            plain = inspect.isfunction(member) or inspect.ismethod(member)
            if mname.startswith("_") or mname in SKIPPED or not plain:
                continue
            out.append(Target(f"{cname}.{mname}", getattr(inst, mname)))
    return [t for t in out if _has_signature(t.fn)]


def _has_signature(fn: Any) -> bool:
    try:
        inspect.signature(fn)
    except (TypeError, ValueError):  # pragma: no cover
        return False
    return True


def _short(name: str) -> str:
    return name.split(".")[-1]


# --------------------------------------------------------------------------------------------
# the calls


@dataclass
class Outcome:
    target: str
    arg: str
    bad: str
    verdict: str  # "ok" (returned), "refused" (good error), or what is wrong
    detail: str = ""
    seconds: float = 0.0

    @property
    def flagged(self) -> bool:
        return self.verdict not in ("returned", "refused")


def _alarm(signum: int, frame: Any) -> None:
    raise _Slow


@pytest.fixture(scope="module")
def valid(tmp_path_factory: pytest.TempPathFactory) -> Valid:
    return Valid(tmp_path_factory.mktemp("fuzz"))


def cases(v: Valid) -> Iterator[tuple[Target, dict[str, Any], str, Bad, str]]:
    """(target, base keyword arguments, the argument made bad, the bad value, its kind)."""
    for t in targets(v):
        sig = inspect.signature(t.fn)
        base: dict[str, Any] = {}
        missing = []
        for name, p in sig.parameters.items():
            if p.kind in (p.VAR_KEYWORD, p.VAR_POSITIONAL):
                continue
            if p.default is p.empty:
                try:
                    base[name] = v.value(_short(t.name), name)
                except KeyError:
                    missing.append(name)
        if missing:
            continue
        base.update(BASE_EXTRA.get(t.name, {}))
        strict_only = t.name in EXPENSIVE or _short(t.name) in EXPENSIVE
        for name, p in sig.parameters.items():
            if p.kind in (p.VAR_KEYWORD, p.VAR_POSITIONAL) or name in NOT_FUZZED:
                continue
            kind = kind_of(name, p, t.name)
            if kind is None:
                continue
            for bad in BAD[kind]:
                if strict_only and not bad.strict:
                    continue
                if bad.value is None and (p.default is None or "None" in str(p.annotation)):
                    continue  # None is that argument's "not given"
                yield t, base, name, bad, kind


def call(t: Target, base: dict[str, Any], arg: str, bad: Bad, v: Valid,
         kind: str | None = None) -> Outcome:
    kwargs = dict(base)
    kwargs[arg] = bad.value
    if arg != "path" and "path" in kwargs and _short(t.name) not in (
            "load_strobe", "read_info", "resume_run", "load_map", "load_indicators"):
        kwargs["path"] = v.fresh(Path(str(kwargs["path"])).suffix or ".npz")
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, BUDGET)
    t0 = time.perf_counter()
    try:
        t.fn(**kwargs)
    except _Slow:
        return Outcome(t.name, arg, bad.label, "slow", f"over {BUDGET} s",
                       time.perf_counter() - t0)
    except (TypeError, ValueError, OSError) as exc:
        dt = time.perf_counter() - t0
        msg = str(exc)
        if isinstance(exc, OSError) and not (arg == "path" or kind == "path"):
            return Outcome(t.name, arg, bad.label, "OSError", msg[:200], dt)
        if "\n" in msg.strip():
            return Outcome(t.name, arg, bad.label, "multi-line", msg[:200], dt)
        if not _names(msg, arg):
            return Outcome(t.name, arg, bad.label, "unnamed", f"{type(exc).__name__}:"
                           f" {msg[:200]}", dt)
        if not isinstance(exc, TypeError) and _wrong_type(bad.value, kind):
            return Outcome(t.name, arg, bad.label, "ValueError for a type", msg[:200], dt)
        return Outcome(t.name, arg, bad.label, "refused", msg[:200], dt)
    except Exception as exc:  # noqa: BLE001 - the point: any other type is flagged
        return Outcome(t.name, arg, bad.label, type(exc).__name__, str(exc)[:200],
                       time.perf_counter() - t0)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    dt = time.perf_counter() - t0
    if bad.strict:
        return Outcome(t.name, arg, bad.label, "accepted", "returned normally", dt)
    return Outcome(t.name, arg, bad.label, "returned", "", dt)


#: Names a message may use for an argument (the CLI's spelling, or the field a value
#: fills).
ALIASES = {"initial": ("x0",), "x0": ("initial",), "orbit": ("orbit",), "s_end": ("s_end",)}


def _names(msg: str, arg: str) -> bool:
    return any(a in msg for a in (arg, *ALIASES.get(arg, ())))


def _wrong_type(value: Any, kind: str | None) -> bool:
    """A bad value of the wrong type (not merely out of range): TypeError is due."""
    if isinstance(value, str):
        return kind not in STRING_KINDS
    return isinstance(value, (bool, np.bool_, bytes, complex)) or value is _OBJ


def run_all(v: Valid) -> list[Outcome]:
    return [call(t, base, arg, bad, v, kind) for t, base, arg, bad, kind in cases(v)]


def test_every_public_callable_is_fuzzed(valid: Valid) -> None:
    """A public callable whose required arguments have no valid value here is not fuzzed:
    add its argument to `Valid.value`."""
    missing = {}
    for t in targets(valid):
        sig = inspect.signature(t.fn)
        need = [n for n, p in sig.parameters.items() if p.default is p.empty
                and p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)]
        lacking = []
        for n in need:
            try:
                valid.value(_short(t.name), n)
            except KeyError:
                lacking.append(n)
        if lacking:
            missing[t.name] = lacking
    assert not missing, f"no valid value for the required arguments {missing}"


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_bad_arguments_are_refused_at_the_door(valid: Valid) -> None:
    t0 = time.perf_counter()
    got = run_all(valid)
    known = [o for o in got if o.flagged and o.target in KNOWN]
    if known:
        print(f"\nknown, not fixed here: {len(known)} cases of {sorted(KNOWN)}")
    flagged = [o for o in got if o.flagged and o.target not in KNOWN]
    summary = Counter(o.verdict for o in got)
    report = "\n".join(f"{o.target}({o.arg}={o.bad}): {o.verdict}: {o.detail}"
                       for o in flagged)
    print(f"\n{len({o.target for o in got})} callables, {len(got)} cases,"
          f" {len(flagged)} flagged in {time.perf_counter() - t0:.1f} s: {dict(summary)}")
    assert not flagged, f"{len(flagged)} of {len(got)} cases flagged:\n{report}"


def test_the_fuzz_flags_what_it_should() -> None:
    """The fuzz itself: a callable that accepts NaN, raises a KeyError, prints an array or
    hangs is flagged; one that refuses properly is not."""
    v = object.__new__(Valid)
    v.tmp, v.counter = Path("."), 0

    def accepts(x: float) -> float:
        return x

    def key_error(x: float) -> float:
        raise KeyError("x")

    def dumps(x: float) -> float:
        raise ValueError(f"x is bad:\n{np.zeros((20, 20))}")

    def hangs(x: float) -> float:
        t = time.perf_counter()
        while time.perf_counter() - t < 60:
            pass
        return x  # pragma: no cover

    def proper(x: float) -> float:
        if not math.isfinite(x):
            raise ValueError(f"x must be finite, but it is {x!r}")
        return x

    nan = _b(_NAN)
    verdicts = [call(Target(f.__name__, f), {}, "x", nan, v).verdict
                for f in (accepts, key_error, dumps, proper)]
    assert verdicts == ["accepted", "KeyError", "multi-line", "refused"]
    global BUDGET
    saved, BUDGET = BUDGET, 0.2
    try:
        assert call(Target("hangs", hangs), {}, "x", nan, v).verdict == "slow"
    finally:
        BUDGET = saved
