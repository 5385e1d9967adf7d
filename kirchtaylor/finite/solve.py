"""`bvp`: the equilibria of a finite rod held at its ends, and the `Equilibrium` result."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from .._checks import BadTypeError, check_count, check_finite, check_flag, check_positive
from ..model.rod import Rod
from ..results import Provenance, ResultRepr
from . import shooting as sh
from .ends import Clamped, Ends, Ring, Tweezers
from .stability import Stability, stability

__all__ = ["BVP_STATUSES", "Equilibrium", "bvp", "problem_for"]

BVP_STATUSES: dict[str, str] = {
    "converged": "the end conditions hold to the Newton tolerance or the rounding floor",
    "max-iterations": "the iteration limit was reached first",
    "line-search": "no step decreased the residual: no equilibrium near the guess",
    "flow-failed": "an integration of the rod failed (non-finite state or step limit)",
}
"""How a boundary-value solve ended (`Equilibrium.status`)."""


@dataclass(frozen=True, repr=False)
class Equilibrium(ResultRepr):
    """An equilibrium of a finite rod (or the last iterate of a solve that failed).

    Attributes
    ----------
    rod : Rod
        The rod (its profile and Gamma0).
    length : float
        ``L``.
    ends : Clamped, Tweezers or Ring
        The end conditions.
    s : ndarray, shape (m,)
        Arc lengths of the samples, ``0 .. L``.
    xyz : ndarray, shape (m, 3)
        The centreline, in the start's frame (start at the origin, tangent along e3).
    frame : ndarray, shape (m, 3, 3)
        The director frame at each sample, rows ``d1, d2, d3``.
    moment : ndarray, shape (m, 3)
        The contact moment ``m(s)`` (lab frame).
    force : ndarray, shape (3,)
        The contact force ``n`` (constant; the load on the end at ``s = L``).
    status, message : str
        One of `BVP_STATUSES`, and what happened.
    residual : float
        The largest end-condition and node-continuity residual (scaled: lengths in segment
        lengths, frames in radians).
    iterations : int
        Newton iterations.
    stable : bool or None
        No conjugate point in ``(0, L)`` (see `kirchtaylor.finite.stability`); None when
        not computed (``stability=False``, or a failed solve) or indeterminate.
    conjugate_points : tuple of float
        Arc lengths of the conjugate points in ``(0, L)``, with multiplicity.
    stability_message : str
    q_end : float
        The ratio of the extreme singular values of the Jacobi-field matrix at ``s = L``
        (a symmetry's neutral direction left out): near 0 at a fold or bifurcation.
    provenance : Provenance
        Rod, tolerance, end conditions, length, segments.
    problem, iterate : object
        The shooting problem and its unknowns (what a continuation or a new solve starts
        from).
    """

    rod: Rod
    length: float
    ends: Ends
    s: np.ndarray
    xyz: np.ndarray
    frame: np.ndarray
    moment: np.ndarray
    force: np.ndarray
    status: str
    message: str
    residual: float
    iterations: int
    stable: bool | None
    conjugate_points: tuple[float, ...]
    stability_message: str
    q_end: float
    provenance: Provenance = field(repr=False)
    problem: sh.Problem = field(repr=False, compare=False)
    iterate: sh.Iterate = field(repr=False, compare=False)

    @property
    def ok(self) -> bool:
        """The solve converged."""
        return self.status == "converged"

    @property
    def extension(self) -> float:
        """``z(L)``: the end's height along e3 (the tweezers' extension)."""
        return float(self.xyz[-1, 2])

    @property
    def end_torque(self) -> float:
        """``m(L) . e3``: the torque about the force axis on the end."""
        return float(self.moment[-1, 2])

    @property
    def twist_density(self) -> np.ndarray:
        """``kappa_3 = m . d3 / C`` along the rod, shape (m,)."""
        return np.einsum("ij,ij->i", self.moment, self.frame[:, 2]) / self.rod.params.gamma0

    @cached_property
    def twist_number(self) -> float:
        """``Tw = (1/2 pi) integral kappa_3 ds`` (turns; Simpson's rule on the samples)."""
        return _simpson(self.twist_density, self.s) / (2 * math.pi)

    @cached_property
    def writhe(self) -> float:
        """Fuller's writhe about e3, ``(1/2 pi) integral (e3 x t) . t' / (1 + e3 . t) ds``
        (turns; Simpson's rule), valid while the tangent never points along -e3: NaN when
        it comes within ``1 + e3 . t < 0.05`` of it somewhere (a loop, a ring), where the
        quadrature of the nearly singular integrand would be meaningless."""
        t = self.frame[:, 2]
        if t.size == 0 or float((1 + t[:, 2]).min()) < 0.05:
            return math.nan
        u = self.darboux
        dt = np.cross(u, t)
        e3 = np.array([0.0, 0.0, 1.0])
        dens = np.einsum("ij,ij->i", np.cross(e3, t), dt) / (1 + t[:, 2])
        return _simpson(dens, self.s) / (2 * math.pi)

    @property
    def linking_number(self) -> float:
        """``Lk = Tw + Wr`` (turns): for the tweezers, the end's turns of the branch."""
        return self.twist_number + self.writhe

    @property
    def darboux(self) -> np.ndarray:
        """The Darboux vector ``u`` (``d_i' = u x d_i``) along the rod, shape (m, 3)."""
        b = self.bending_stiffness[:, None]
        d3 = self.frame[:, 2]
        md3 = np.einsum("ij,ij->i", self.moment, d3)[:, None]
        return self.moment / b + (1 / self.rod.params.gamma0 - 1 / b) * md3 * d3

    @property
    def bending_stiffness(self) -> np.ndarray:
        """``B(s) = E(s)`` at the samples."""
        mod = self.rod.modulus
        return np.ones_like(self.s) if mod is None else np.asarray(mod(self.s), dtype=float)

    @property
    def frame_defect(self) -> float:
        """``max |D D^T - I|`` over the samples: the drift of the integrated frame."""
        f = self.frame
        return float(np.abs(np.einsum("kij,klj->kil", f, f) - np.eye(3)).max())

    @property
    def energy(self) -> float:
        """Elastic energy ``(1/2) integral (m . u) ds`` (Simpson's rule on the samples)."""
        return 0.5 * _simpson(np.einsum("ij,ij->i", self.moment, self.darboux), self.s)

    def jacobi_matrix(self, s: Any = None) -> np.ndarray:
        """The matrix ``J(s)`` of the Jacobi fields at arc length ``s`` (default ``L``): the
        derivatives of the constrained end components with respect to the free start data,
        in physical units, from heyoka's variational equations composed over the segments.

        Rows: the position ``r(s)`` (3, not for `Tweezers`) and the rotation vector of the
        frame (3); columns: the start moment ``m(0)`` (3) and, unless the ends give it, the
        force ``n`` (3). A point ``s`` is conjugate to 0 where ``J(s)`` is singular (see
        `kirchtaylor.finite.stability`); at ``s = L`` it is singular at a fold or a
        bifurcation of the equilibrium's branch.

        Raises
        ------
        TypeError, ValueError
            For ``s`` not a real number in ``[0, L]``, or an equilibrium that did not
            converge.
        """
        s_val = self.length if s is None else check_finite("s", s)
        if not 0.0 <= s_val <= self.length:
            raise ValueError(f"s must lie within [0, L] = [0, {self.length:.6g}], but it is"
                             f" {s_val!r}")
        if not self.ok:
            raise ValueError(f"the equilibrium did not converge (status {self.status!r}):"
                             " its Jacobi fields are not defined")
        from .stability import jacobi_matrix

        prob = self.problem
        j = jacobi_matrix(prob, self.iterate, s_val)
        h = prob.h
        # scaled units: rho = r / h, mu = h m, nu = h^2 n (frame rotations are angles)
        rows = np.ones(j.shape[0])
        if prob.kind != "tweezers":
            rows[0:3] = h
        cols = np.full(j.shape[1], h)
        cols[3:] = h * h
        return np.asarray(rows[:, None] * j * cols[None, :])

    def with_stability(self) -> Equilibrium:
        """This equilibrium with its stability computed (a no-op when it was)."""
        if self.stable is not None or not self.ok:
            return self
        st = stability(self.problem, self.iterate, _neutral(self.ends))
        return _replace(self, st)

    def plot(self, ax: Any = None, **kw: Any) -> Any:
        """The rod's shape (see `kirchtaylor.finite.figures.plot_shape`)."""
        from .figures import plot_shape

        if ax is not None and not hasattr(ax, "plot"):
            raise BadTypeError(f"ax must be a matplotlib Axes or None, but it is {ax!r}"
                               " instead")
        return plot_shape(self, ax=ax, **kw)

    def save(self, path: Any) -> Any:
        """Write the equilibrium to ``path`` (``.csv``, ``.npz``, ``.h5``/``.hdf5``, or
        ``.vtp``), like `kirchtaylor.Orbit.save`; see `kirchtaylor.finite.files`."""
        from .files import save_equilibrium

        return save_equilibrium(self, path)


def _replace(eq: Equilibrium, st: Stability) -> Equilibrium:
    import dataclasses

    return dataclasses.replace(eq, stable=st.stable, conjugate_points=st.conjugate_points,
                               stability_message=st.message, q_end=st.q_end)


def _neutral(ends: Ends) -> bool:
    """A symmetry gives a Jacobi field vanishing at both ends (axisymmetric ends; a ring,
    turned about its start's tangent)."""
    return bool(ends.axisymmetric) or isinstance(ends, Ring)


def _simpson(y: np.ndarray, x: np.ndarray) -> float:
    n = y.size
    if n < 3 or n % 2 == 0:
        return float(np.trapezoid(y, x))
    h = (x[-1] - x[0]) / (n - 1)
    return float(h / 3 * (y[0] + y[-1] + 4 * y[1:-1:2].sum() + 2 * y[2:-1:2].sum()))


def problem_for(rod: Rod, length: float, ends: Ends, segments: int, tol: float | None,
                phase: np.ndarray | None) -> sh.Problem:
    """The shooting problem of ``rod`` of ``length`` held by ``ends``."""
    h = length / segments
    structure = ("none",) if rod.modulus is None else rod.modulus.structure
    values = () if rod.modulus is None else tuple(rod.modulus.values)
    inv_c = 1 / rod.params.gamma0
    if isinstance(ends, Tweezers):
        return sh.Problem(structure, values, inv_c, length, segments, "tweezers",
                          np.zeros(3), ends.frame, np.array([0.0, 0.0, ends.force * h * h]),
                          phase, tol)
    kind = "ring" if isinstance(ends, Ring) else "clamped"
    return sh.Problem(structure, values, inv_c, length, segments, kind,
                      np.asarray(ends.position) / h, ends.frame, None, phase, tol)


def _check_ends(ends: Any, length: float) -> None:
    if not isinstance(ends, (Clamped, Tweezers, Ring)):
        raise BadTypeError("ends must be a kirchtaylor.Clamped, Tweezers or Ring, but it is"
                           f" {ends!r} instead")
    if isinstance(ends, Clamped):
        d = float(np.linalg.norm(ends.position))
        if d > length:
            raise ValueError(f"ends.position is {d:.6g} from the start, beyond the rod's"
                             f" length {length:.6g}: an inextensible rod cannot reach it")


#: The longest and shortest rod `bvp` takes (scaled lengths): the default segments are ~10
#: long and at most 10^5 of them are allowed; below 1e-8 the scaled unknowns underflow.
MAX_LENGTH = 1e6
MIN_LENGTH = 1e-8


def _default_segments(length: float, rod: Rod) -> int:
    # NOTE: a segment of a few bending lengths keeps the variational components O(1) (the
    # scaled position derivative grows like sigma^3 h^3 |n|) and the product of the segments'
    # Jacobians well conditioned; the paper's rods (force ~0.014, curvature ~0.1) bend on
    # a scale of ~10.
    return max(1, math.ceil(length / 10.0))


def _initial_data(rod: Rod, guess: Any, ends: Ends, length: float
                  ) -> tuple[np.ndarray, np.ndarray]:
    """``(n, m(0))`` in the start's frame from the guess (physical units)."""
    from ..maps.orbit import Orbit

    if guess is None:
        # constant curvature towards the end frame, no force (a tweezers' force is given)
        if isinstance(ends, Ring):
            # the planar circle bending towards e1 with the twist density 2 pi link / L
            # (no writhe): m = (B/R) e2 + C Omega e3, n = (C Omega / R) e2
            b0 = 1.0 if rod.modulus is None else float(np.mean(rod.modulus(
                np.linspace(0.0, length, 257))))
            kappa, omega = 2 * math.pi / length, 2 * math.pi * ends.link / length
            c = rod.params.gamma0
            return (np.array([0.0, c * omega * kappa, 0.0]),
                    np.array([0.0, b0 * kappa, c * omega]))
        rot = _rotation_vector(ends.frame.T)  # frame rows d_i = R e_i: R = frame.T
        m0 = rot / length * np.array([1.0, 1.0, rod.params.gamma0])
        return np.zeros(3), m0
    if isinstance(guess, Equilibrium):
        return np.asarray(guess.force, dtype=float), np.asarray(guess.moment[0], dtype=float)
    if isinstance(guess, Orbit):
        return orbit_initial_data(guess)
    if isinstance(guess, tuple) and len(guess) == 2:
        n = np.asarray(guess[0], dtype=float)
        m = np.asarray(guess[1], dtype=float)
        if n.shape != (3,) or m.shape != (3,) or not (np.isfinite(n).all()
                                                     and np.isfinite(m).all()):
            raise ValueError("guess as a pair must be (force, moment), two finite vectors of"
                             " shape (3,)")
        return n, m
    raise BadTypeError("guess must be None, an Orbit, an Equilibrium or a (force, moment)"
                       f" pair, but it is {type(guess).__name__}")


def orbit_initial_data(o: Any) -> tuple[np.ndarray, np.ndarray]:
    """The contact force and moment at the start of orbit ``o``, in its start frame.

    From the Euler angles of `kirchtaylor.orbit` (``R = Rz(psi) Ry(theta) Rz(phi)``), the
    Darboux vector is ``u = psi' e3 + theta' Rz(psi) e2 + phi' d3`` and the moment
    ``m = E u_perp + Gamma0 (u . d3) d3``; the Hamiltonian's ``+F cos theta`` is the work
    term ``n . d3`` of a contact force ``n = F e3``.
    """
    from ..maps.geometry import _rates

    rod = o.rod
    s, th, p = o.s[:1], o.theta[:1], o.p_theta[:1]
    th1, _, psi1, _ = _rates(rod, s, th, p)
    psi = float(o.psi[0])
    frame0 = o.frame[0]
    d3 = frame0[2]
    e_node = np.array([-math.sin(psi), math.cos(psi), 0.0])
    u3 = rod.params.p_phi / rod.params.gamma0
    u_perp = float(psi1[0]) * np.array([0.0, 0.0, 1.0]) + float(th1[0]) * e_node
    u_perp = u_perp - (u_perp @ d3) * d3
    e0 = 1.0 if rod.modulus is None else float(rod.modulus(float(s[0])))
    m = e0 * u_perp + rod.params.gamma0 * u3 * d3
    n = np.array([0.0, 0.0, rod.params.force])
    return frame0 @ n, frame0 @ m


def _rotation_vector(r: np.ndarray) -> np.ndarray:
    c = max(-1.0, min(1.0, (np.trace(r) - 1) / 2))
    a = math.acos(c)
    w = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    if a < 1e-12:
        return 0.5 * w
    if abs(math.pi - a) < 1e-6:
        k = int(np.argmax(np.diag(r)))
        v = r[:, k] + np.eye(3)[k]
        return a * v / np.linalg.norm(v)
    return a / (2 * math.sin(a)) * w


def bvp(rod: Rod, length: float, ends: Ends, guess: Any = None, *, segments: int | None = None,
        n_samples: int = 201, tol: float | None = None, max_iterations: int = 40,
        stability: bool = True) -> Equilibrium:
    """An equilibrium of a finite rod of ``length`` held by ``ends``, by multiple shooting.

    Parameters
    ----------
    rod : Rod
        The stiffness profile ``E(s)`` (bending) and ``Gamma0`` (twist); with
        ``guess=None`` nothing else of it is used (the force and moments are unknowns fixed
        by the ends; a `Tweezers` end gives the force).
    length : float
        ``L > 0``.
    ends : Clamped, Tweezers or Ring
    guess : None, Orbit, Equilibrium, or (force, moment)
        Where Newton's method starts: an orbit of `kirchtaylor.orbit` (its start's force
        ``F e3`` and moment, in its start frame), a previous equilibrium, or the force and
        start moment as two vectors in the start's frame. None: no force and the constant
        curvature that turns the start frame into the end's (a ring: a circle with the
        ring's twist).
    segments : int, optional
        Shooting segments (default: ``ceil(L / 10)``).
    n_samples : int
        Samples of the returned shape (>= 2; rounded up to fill every segment evenly).
    tol : float, optional
        heyoka's tolerance (default: double epsilon).
    max_iterations : int
    stability : bool
        Compute the conjugate points (see `kirchtaylor.finite.stability`).

    Returns
    -------
    Equilibrium
        ``.status`` says whether Newton's method converged; a failed solve returns its last
        iterate with ``ok = False``, never raises.

    Raises
    ------
    TypeError, ValueError
        For a rod that is not a `Rod`, ``length <= 0``, ends that are not an end condition,
        a clamped end farther than ``length`` from the start, a bad guess or count.

    Notes
    -----
    The director-frame equations and the scaled segments are in
    `kirchtaylor.finite.equations`, the multiple shooting with its exact Jacobian (heyoka's
    variational equations composed over segments by the rigid-motion equivariance) in
    `kirchtaylor.finite.shooting`. For axisymmetric ends (tweezers; a clamped end on the
    start's tangent line, parallel to it) a solution turned about e3 is a solution again:
    the extra equation ``m(0) . e_perp = 0`` picks one of the circle.

    References
    ----------
    M. A. F. da Fonseca, M. A. M. de Aguiar, "Solving the boundary value problem for finite
    Kirchhoff rods", Physica D 181 (2003) 53 (shooting and continuation for finite rods).

    Examples
    --------
    >>> import kirchtaylor as kt
    >>> eq = kt.bvp(kt.Rod(), 1.0, kt.Clamped(position=(0.0, 0.0, 0.9)),
    ...             guess=((0.0, 0.0, -30.0), (0.0, 5.0, 0.0)), stability=False)
    >>> eq.ok, bool(eq.residual < 1e-12)
    (True, True)
    """
    if not isinstance(rod, Rod):
        raise BadTypeError(f"rod must be a kirchtaylor.Rod, but it is {rod!r} instead")
    length = check_positive("length", length)
    if not MIN_LENGTH <= length <= MAX_LENGTH:
        raise ValueError(f"length must lie within [{MIN_LENGTH:g}, {MAX_LENGTH:g}] (scaled"
                         f" units; up to 10^5 segments of 10), but it is {length!r}")
    stability = check_flag("stability", stability)
    _check_ends(ends, length)
    k = _default_segments(length, rod) if segments is None else check_count(
        "segments", segments, 1, 100_000)
    n_samples = check_count("n_samples", n_samples, 2, 10**7)
    max_iterations = check_count("max_iterations", max_iterations, 0, 10**6)
    if tol is not None:
        tol = check_positive("tol", tol)
    n0, m0 = _initial_data(rod, guess, ends, length)
    phase = None
    if ends.axisymmetric:
        perp = np.array([-m0[1], m0[0], 0.0])
        if np.linalg.norm(perp) < 1e-300:
            perp = np.array([1.0, 0.0, 0.0])
        # NOTE: m(0) . e_perp = 0 with e_perp normal to the guess's start bending moment:
        # the rotation about e3 turns (m_x(0), m_y(0)), so this slice meets the circle of
        # solutions once (twice: the two signs), and the straight rod lies on it.
        phase = perp / np.linalg.norm(perp)
    prob = problem_for(rod, length, ends, k, tol, phase)
    if isinstance(guess, Equilibrium) and guess.problem.n_segments == k and \
            guess.length == length:
        it0: sh.Iterate | None = guess.iterate
        if prob.fixed_nu is not None:
            it0 = sh.Iterate(prob.fixed_nu, guess.iterate.rho, guess.iterate.frames,
                             guess.iterate.mu)
    else:
        h = prob.h
        nu0 = prob.fixed_nu if prob.fixed_nu is not None else n0 * h * h
        it0 = sh.propagate(prob, nu0, m0 * h)
    return solve(rod, length, ends, prob, it0, n_samples=n_samples,
                 max_iterations=max_iterations, with_stability=stability)


def solve(rod: Rod, length: float, ends: Ends, prob: sh.Problem, it0: sh.Iterate | None, *,
          n_samples: int = 201, max_iterations: int = 40, with_stability: bool = True
          ) -> Equilibrium:
    """Newton's method from ``it0`` and the `Equilibrium` it ends at."""
    if it0 is None:
        it0 = _straight(prob)
        res = sh.Newton("flow-failed", "the guess could not be integrated along the rod",
                        it0, math.inf, 0)
    else:
        res = sh.newton(prob, it0, max_iterations=max_iterations)
    return equilibrium(rod, length, ends, prob, res, n_samples, with_stability)


def _straight(prob: sh.Problem) -> sh.Iterate:
    kk = prob.n_segments
    rho = np.zeros((kk, 3))
    rho[:, 2] = np.arange(kk)
    nu = prob.fixed_nu if prob.fixed_nu is not None else np.zeros(3)
    return sh.Iterate(nu, rho, np.tile(np.eye(3), (kk, 1, 1)), np.zeros((kk, 3)))


def equilibrium(rod: Rod, length: float, ends: Ends, prob: sh.Problem, res: sh.Newton,
                n_samples: int, with_stability: bool) -> Equilibrium:
    """The result of a Newton solve: the sampled rod, its stability, its provenance."""
    kk, h = prob.n_segments, prob.h
    per = max(1, math.ceil((n_samples - 1) / kk))
    grid = np.arange(per + 1) / per
    s_parts, xyz, frames, moments = [], [], [], []
    it = res.iterate
    status, message = res.status, res.message
    for k in range(kk):
        oc, states = sh.run_segment(prob, it, k, grid)
        if oc != "ok" or states.shape[0] != grid.size:
            if status == "converged":
                status, message = "flow-failed", "the converged rod could not be sampled"
            states = np.full((grid.size, 84), np.nan)
        first = 0 if k == 0 else 1
        for j in range(first, grid.size):
            r, f, m, _ = sh.transfer(prob, it, k, states[j]) if np.isfinite(
                states[j]).all() else (np.full(3, np.nan), np.full((3, 3), np.nan),
                                       np.full(3, np.nan), None)
            s_parts.append((k + grid[j]) * h)
            xyz.append(r * h)
            frames.append(f)
            moments.append(m / h)
    st = Stability(None, (), math.nan, "not computed")
    if with_stability and status == "converged":
        st = stability(prob, it, _neutral(ends))
    prov = Provenance.of(rod, _double(), _tol_used(prob), prob.tol, length=length,
                         ends=repr(ends), segments=kk, iterations=res.iterations)
    return Equilibrium(rod, length, ends, np.array(s_parts), np.array(xyz), np.array(frames),
                       np.array(moments), it.nu / h**2, status, message, float(res.residual),
                       res.iterations, st.stable, st.conjugate_points, st.message, st.q_end,
                       prov, prob, it)


def _double() -> Any:
    from ..engine.fp import resolve_fp

    return resolve_fp(float)


def _tol_used(prob: sh.Problem) -> float:
    return float(np.finfo(float).eps) if prob.tol is None else float(prob.tol)
