"""Compiled integrators: one specification of what is integrated, one per-process cache, and
the per-thread copies that the runner checks out.

A `Spec` fixes everything that needs a compilation (profile structure, regular pole, kind of
system, floating-point type, tolerance, SIMD lanes, whether the strobe event is installed);
every number is a runtime parameter (`pack_pars`), so one compiled integrator serves a whole
sweep. heyoka's own disk cache makes a compilation in a new process cheap as well.
"""

from __future__ import annotations

import copy
import threading
from collections.abc import Callable, Hashable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import heyoka as hy
import numpy as np

from ..model.equations import (
    N_FIXED_PARS,
    OSCILLATOR_KINDS,
    Kind,
    dimension,
    first_oscillator_par,
    oscillator_pars,
    oscillator_state,
    system,
)
from .fp import FloatType

if TYPE_CHECKING:
    from ..model.rod import Rod

__all__ = ["COMPACT_HARMONICS", "Spec", "cached", "checkout", "integrator", "pack_pars",
           "spec_for"]

#: Fourier profiles of more harmonics than this compile in heyoka's compact mode.
#: NOTE: measured by benchmarks/many_harmonics.py at 54b3831 (RESULTS.md, "Many harmonics:
#: E(s) representations compared", CPU s of a cold compilation, harmonics as oscillators):
#: full mode compiles in 1.3 s ("map") and 3.1 s ("var") at 16 harmonics but takes
#: 12.7-14.6 s at 40 and 45-55 s at 100, where compact mode takes 1.1-2.2 s and 2.3-5.4 s.
#: heyoka's disk cache serves any later compilation of the same size in ~0.1 s. A `Spec`
#: takes the mode when it is made (`Spec.compact`, part of the cache key), so a change
#: applies to later specs.
COMPACT_HARMONICS = 16

#: Fourier profiles of more harmonics than this (all of them) carry them as linear
#: oscillators in the state (`kirchtaylor.model.equations.system`, ``oscillators``) in the
#: kinds that allow it. NOTE: measured in the same run as `COMPACT_HARMONICS`: the
#: Chebyshev recurrence's products cost O(order) per Taylor order each, the oscillators'
#: O(1). At 100 harmonics (compact mode) a step costs 3.5-4x less; at 12 and 16 (full mode)
#: the compilation takes half the time (16: 1.3 against 2.6 CPU s for "map", 3.1 against
#: 5.7 for "var") and a step is no slower. The same results to round-off.
OSCILLATOR_HARMONICS = 0


@dataclass(frozen=True)
class Spec:
    """What fixes a compiled integrator."""

    structure: tuple[Any, ...]  # the profile's structure, ("none",) when homogeneous
    pole: int  # regularised pole: +1 (theta = 0), -1 (theta = pi), 0 none
    kind: Kind  # see kirchtaylor.model.equations
    fp: FloatType
    tol: float | None  # None: the type's epsilon
    batch: int = 1  # SIMD lanes (double only)
    strobe_event: bool = False  # non-terminal event at s = 2 pi k / par[3]
    var_pars: tuple[int, ...] = ()  # "param-var": the runtime parameters differentiated in
    var_order: int = 1  # "param-var": the order of the variational equations
    # the strobe period is the profile's own: the event reuses the profile's phase omega s
    profile_phase: bool = False
    # a Fourier profile's harmonics are linear oscillators in the state, after the rod's
    # variables (see `OSCILLATOR_HARMONICS`); `checkout` sets them, `dim` leaves them out
    oscillators: bool = False
    # heyoka's compact mode; None: decided when the spec is made (always for "param-var",
    # above `COMPACT_HARMONICS` harmonics otherwise), and then part of the cache key
    compact: bool | None = None

    def __post_init__(self) -> None:
        if self.compact is None:
            object.__setattr__(self, "compact", self.kind == "param-var" or (
                self.structure[0] == "fourier" and self.structure[1] > COMPACT_HARMONICS))

    @property
    def dim(self) -> int:
        """The rod's state variables (what callers set and read)."""
        return dimension(self.kind)

    @property
    def n_oscillators(self) -> int:
        """Harmonics carried as oscillators (two state variables each), 0 without."""
        return self.structure[1] if self.oscillators else 0

    def scalar(self) -> Spec:
        """The same integrator with one lane (where a failing batch is redone): the spec a
        scalar run of the same orbits uses (never the shared phase, see `spec_for`)."""
        return replace(self, batch=1, profile_phase=False)


def spec_for(rod: Rod, kind: Kind, fp: FloatType, tol: float | None, *, batch: int = 1,
             strobe_event: bool = False, profile_period: bool = False) -> Spec:
    """The spec of ``rod``'s ``kind`` of system; ``profile_period``: the strobe period is the
    profile's own (the strobe event can then share the profile's phase)."""
    structure = ("none",) if rod.modulus is None else rod.modulus.structure
    # NOTE: SIMD batches only. In a scalar integrator the shared event changes the compiled
    # Taylor step's rounding (the scalar points then equal the grid method's bit for bit
    # and move from the stored event reference by up to 6.8e-11 over 250 periods of chaotic
    # orbits, tests/test_regression.py); a batch's points do not change at all.
    shared = (strobe_event and profile_period and batch > 1
              and structure[0] in ("cosine", "fourier"))
    osc = (structure[0] == "fourier" and structure[1] > OSCILLATOR_HARMONICS
           and kind in OSCILLATOR_KINDS)
    # the strobe event cannot share the phase omega s: the oscillators do not compute it
    return Spec(structure, rod.params.pole, kind, fp, tol, batch, strobe_event,
                profile_phase=shared and not osc, oscillators=osc)


def strobe_event_function(spec: Spec) -> tuple[Any, dict[str, Any]]:
    """The strobe event's function and its options: zeros exactly at ``s = 2 pi k / omega``.

    # NOTE: ``sin(omega s)`` crossing upwards has the zeros of ``sin(omega s / 2)``, and when
    # omega is the profile's own its Taylor coefficients are already computed for E(s) (the
    # decomposition of cos(omega s) carries sin(omega s)): the event then adds no work to the
    # Taylor step. Measured (benchmarks/event_cost.py): 4 fewer Taylor variables out of 27.
    # Otherwise (another strobe period, a homogeneous rod) ``sin(par[3] s / 2)``.
    """
    if spec.profile_phase:
        return (hy.sin(hy.par[N_FIXED_PARS] * hy.time),
                {"direction": hy.event_direction.positive})
    return hy.sin(hy.par[3] * hy.time / 2), {}


def pack_pars(rod: Rod, strobe_omega: float | None, n: int | None = None) -> list[float]:
    """The runtime parameters of ``rod`` in the layout the compiled systems read (the
    first ``n`` of them: an integrator's ``len(ta.pars)``)."""
    p = rod.params
    w = strobe_omega if strobe_omega is not None else 1.0
    vals = () if rod.modulus is None else rod.modulus.values
    return [p.p_psi, p.p_phi, p.force, w, *vals][:n]


def _build(spec: Spec) -> Any:
    sys = system(spec.structure, spec.pole, spec.kind, spec.var_pars, spec.var_order,
                 spec.oscillators)
    plain = sys.sys if isinstance(sys, hy.var_ode_sys) else sys
    dim = len(plain)
    strobe_ev, ev_opts = strobe_event_function(spec)
    # heyoka wants exactly as many values as the system reads (a homogeneous rod without a
    # strobe event never reads par[3])
    used = hy.get_params([r for _, r in plain] + ([strobe_ev] if spec.strobe_event else []))
    n_pars = 1 + max(int(str(q)[1:]) for q in used)
    fp = spec.fp
    # NOTE: the parameter-variational systems compile in compact mode. The loci's order-2
    # system (30 equations, 449 Taylor variables) takes 16-18 s in full mode and 0.9 s in
    # compact mode, which steps it 1.5-2.2x slower; the order-1 system of a continuation in
    # alpha 1.15 s against 0.29 s, stepping 10% slower (0.49 against 0.44 ms a period): the
    # compilation outweighs the stepping of a quick chart and of `kirchtaylor reproduce` on
    # a cold cache. The strobe-map and periodic-orbit systems keep the full mode (the "var"
    # system steps 2.4x slower in compact mode for 1.0 against 0.37 s of compilation).
    kw: dict[str, Any] = {"compact_mode": True} if spec.compact else {}
    if spec.tol is not None:
        kw["tol"] = fp.scalar(spec.tol) if spec.batch == 1 else spec.tol
    if spec.batch > 1:
        if fp.name != "double":
            raise ValueError("batch mode is available for double precision only")
        state = np.zeros((dim, spec.batch))
        state[0] = 1.0
        if spec.strobe_event:
            kw["nt_events"] = [hy.nt_event_batch(strobe_ev, BatchRecorder(), **ev_opts)]
        return hy.taylor_adaptive_batch(sys, state, pars=np.ones((n_pars, spec.batch)), **kw)
    if spec.strobe_event:
        kw["nt_events"] = [hy.nt_event(strobe_ev, Recorder(), fp_type=fp.hy_type, **ev_opts)]
    if fp.name == "real":
        kw["prec"] = fp.prec
    state0 = fp.array([1.0] + [0.0] * (dim - 1))
    return hy.taylor_adaptive(sys, state0, pars=fp.array([1.0] * n_pars), fp_type=fp.hy_type,
                              **kw)


_CACHE: dict[Hashable, Any] = {}
_LOCK = threading.Lock()
_LOCAL = threading.local()


def integrator(spec: Spec) -> Any:
    """This thread's integrator for ``spec``, compiled once per process.

    The same object is handed out again to the same thread: use `checkout`, which sets
    time, state and parameters, rather than this directly.
    """
    return cached(spec, lambda: _build(spec))


def cached(key: Hashable, build: Callable[[], Any]) -> Any:
    """This thread's copy of the integrator that ``build()`` compiles, once per process for
    each ``key``: the one cache of compiled integrators (`integrator` keys it by a `Spec`;
    another system, e.g. the finite rods' shooting segment, by a key of its own kind).

    # NOTE: a deep copy costs ~0.7 ms, more than integrating one period, so reusing one
    # integrator per thread is what keeps Newton iterations and chunked runs cheap.
    """
    with _LOCK:
        proto = _CACHE.get(key)
        if proto is None:
            proto = _CACHE[key] = build()
    mine = _LOCAL.__dict__.setdefault("integrators", {})
    ta = mine.get(key)
    if ta is None:
        ta = mine[key] = copy.deepcopy(proto)
    return ta


@contextmanager
def checkout(spec: Spec, time: Any, state: Any, pars: Any) -> Iterator[Any]:
    """This thread's integrator for ``spec`` set to ``time``, ``state`` (shape (dim,), or
    (dim, batch)) and ``pars``; its event recorder is disarmed on the way out, so no later
    use writes into a caller's buffer."""
    ta = integrator(spec)
    if spec.batch > 1:
        ta.set_time(np.full(spec.batch, time) if np.ndim(time) == 0 else time)
    else:
        ta.time = time
    if spec.oscillators:
        # NOTE: set from the exact cosines at every start, so no phase error is carried
        # from one propagation to the next
        n = spec.n_oscillators
        pars = oscillator_pars(pars, n, first_oscillator_par(spec.structure, spec.kind))
        osc = oscillator_state(pars, n, time)
        state = np.concatenate([np.asarray(state, dtype=osc.dtype), osc])
    ta.state[:] = state
    ta.pars[:] = pars
    try:
        yield ta
    finally:
        if spec.strobe_event:
            ta.nt_events[0].callback.disarm()


class Recorder:
    """Non-terminal event callback: records the dense output at s = k T exactly.

    # NOTE: heyoka locates the zero of sin(omega s / 2) to about one ulp of s; the callback
    # snaps to the exact strobe time k T (T in the integrator's own type) and evaluates the
    # dense output there, so the strobe points do not inherit the root-finding error, which
    # grows with s.
    """

    def __init__(self) -> None:
        self.disarm()

    def disarm(self) -> None:
        self.setup(None, 1.0, 0)

    def setup(self, out: Any, period: Any, k0: int) -> None:
        """Record point ``k`` (``k0 <= k < k0 + len(out)``) into ``out[k - k0]``."""
        self.out, self.period, self.k0 = out, period, k0
        self._period_f: Any = float(period)
        self._m = 0 if out is None else out.shape[0]

    def __call__(self, ta: Any, t: Any, d_sgn: Any) -> None:
        # NOTE: this runs once per strobe point from inside heyoka's step: every attribute
        # look-up and numpy temporary shows in the event method's cost (benchmarks/
        # event_cost.py), hence the precomputed length and no bounds object
        i = round(float(t) / self._period_f) - self.k0
        if 0 <= i < self._m:
            self.out[i] = ta.update_d_output((i + self.k0) * self.period)[:2]


class BatchRecorder(Recorder):
    """The same for a SIMD batch: one call per lane; ``out`` has shape (m, lanes, 2)."""

    def setup(self, out: Any, period: Any, k0: int) -> None:
        # plain floats: numpy scalar arithmetic costs more than the rest of the callback
        self.out, self.k0 = out, k0
        self.period = self._period_f = float(period)
        self._m = 0 if out is None else out.shape[0]
        # the other lanes are evaluated at whatever time was last set (their values are not
        # read, and SIMD lanes do not mix): no copy of ta.time per call
        self._times = np.zeros(1 if out is None else out.shape[1])

    def __call__(self, ta: Any, t: Any, d_sgn: Any, lane: int = 0) -> None:
        k = round(t / self._period_f)
        i = k - self.k0
        if 0 <= i < self._m:
            times = self._times
            times[lane] = k * self._period_f
            self.out[i, lane] = ta.update_d_output(times)[:2, lane]
