"""The result convention shared by every verb: status vocabularies, typed provenance, and a
compact representation.

Every result object has ``ok`` (bool), ``status`` (a word from its family's vocabulary, or
an array of them, one per orbit), ``message`` (what happened, in words) and ``provenance``
(a `Provenance`). A numerical failure is a status; a bad argument raises.
"""

from __future__ import annotations

import dataclasses
import platform
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import heyoka as hy
import numpy as np

from .engine.fp import FLOAT_TYPES, FloatType

if TYPE_CHECKING:
    from .model.rod import Rod

__all__ = ["BRANCH_STATUSES", "NEWTON_STATUSES", "ORBIT_STATUSES", "Provenance", "ResultRepr",
           "count_summary", "orbit_summary", "versions"]

ORBIT_STATUSES: dict[str, str] = {
    "ok": "completed",
    "non-finite": "the state became non-finite",
    "pole": "theta left (0, pi)",
    "max-steps": "the step budget (max_steps) ran out",
}
"""How one integrated orbit ended (`Orbit`, `StrobeMap`, `ChaosIndicators`, `MapJacobian`)."""

NEWTON_STATUSES: dict[str, str] = {
    "converged": "the fixed-point residual reached the tolerance or the rounding floor",
    "max-iterations": "the iteration limit was reached first",
    "line-search": "no step decreased the residual: no fixed point near the guess",
    "singular": "M - I is singular (a parabolic orbit): Newton's method cannot proceed",
    "flow-failed": "the map could not be evaluated (an integration failed)",
}
"""How a periodic-orbit solve ended (`PeriodicOrbit`)."""

BRANCH_STATUSES: dict[str, str] = {
    "ok": "the branch reached the end of the requested range",
    "left-range": "the branch turned back and left the requested range at its other end",
    "closed": "the branch came back to its start",
    "min-step": "the step fell below the minimum: the corrector did not converge",
    "flow-failed": "an integration along the branch failed",
    "max-points": "the point limit was reached",
}
"""How a continuation ended (`Branch`)."""


def versions() -> dict[str, str]:
    """Versions of the package and of what computed a result."""
    import mpmath

    from ._version import __version__

    return {"kirchtaylor": __version__, "heyoka": hy.__version__, "numpy": np.__version__,
            "mpmath": mpmath.__version__, "python": platform.python_version()}


@dataclass(frozen=True)
class Provenance:
    """What produced a result: the rod, its profile, the precision settings, the versions,
    and the verb's own settings (method, restart schedule, periods, ...).

    It reads like the flat dictionary it stores as (``prov["fp_type"]``,
    ``prov["profile"]["kind"]``, ``prov.get("renorm")``); `to_dict` and `from_dict` convert,
    `rod` rebuilds the rod, `float_type` the ``(fp_type, prec)`` pair the run used.

    Attributes
    ----------
    p_psi, p_phi, force, gamma0 : float
        The rod's constants.
    profile : dict
        ``{"kind": "homogeneous"}``, or the profile's kind and fields.
    tol : float
        The tolerance heyoka used (the type's epsilon by default).
    tol_requested : float or None
        What was asked for (None: the default).
    fp_type : str
        "double", "longdouble", "real128" or "real".
    prec : int
        Its bits of mantissa.
    versions : dict
        Package versions.
    settings : dict
        The verb's settings that shaped the numbers.
    """

    p_psi: float
    p_phi: float
    force: float
    gamma0: float
    profile: dict[str, Any]
    tol: float
    tol_requested: float | None
    fp_type: str
    prec: int
    versions: dict[str, str] = field(default_factory=versions)
    settings: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def of(cls, rod: Rod, fp: FloatType, tol: Any, tol_requested: float | None = None,
           **settings: Any) -> Provenance:
        """The provenance of a result computed for ``rod`` in type ``fp`` at ``tol``."""
        p = rod.params
        prof: dict[str, Any] = {"kind": "homogeneous"}
        if rod.modulus is not None:
            prof = {"kind": rod.modulus.kind,
                    **{k: v for k, v in vars(rod.modulus).items() if not k.startswith("_")}}
        return cls(p.p_psi, p.p_phi, p.force, p.gamma0, prof, float(tol), tol_requested,
                   fp.name, fp.prec, versions(), dict(settings))

    def with_settings(self, **settings: Any) -> Provenance:
        """A copy with ``settings`` added or replaced."""
        return dataclasses.replace(self, settings={**self.settings, **settings})

    def to_dict(self) -> dict[str, Any]:
        """The flat form stored in files: the fields, with versions and settings merged."""
        return {"p_psi": self.p_psi, "p_phi": self.p_phi, "force": self.force,
                "gamma0": self.gamma0, "profile": dict(self.profile), "tol": self.tol,
                "tol_requested": self.tol_requested, "fp_type": self.fp_type,
                "prec": self.prec, **self.versions, **self.settings}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Provenance:
        """Inverse of `to_dict` (keys it does not know become settings)."""
        known = {"p_psi", "p_phi", "force", "gamma0", "profile", "tol", "tol_requested",
                 "fp_type", "prec"}
        vkeys = set(versions())
        return cls(d["p_psi"], d["p_phi"], d["force"], d["gamma0"], dict(d["profile"]),
                   float(d.get("tol", 0.0)), d.get("tol_requested"), d.get("fp_type", "double"),
                   int(d.get("prec", 53)), {k: d[k] for k in vkeys if k in d},
                   {k: v for k, v in d.items() if k not in known | vkeys})

    def __getitem__(self, key: str) -> Any:
        return self.to_dict()[key]

    def __contains__(self, key: object) -> bool:
        return key in self.to_dict()

    def get(self, key: str, default: Any = None) -> Any:
        """``prov[key]``, or ``default`` when the flat form has no such key."""
        return self.to_dict().get(key, default)

    def rod(self) -> Rod:
        """The rod the result was computed for."""
        from .model.params import RodParameters
        from .model.profiles import CosineModulus, FourierModulus
        from .model.rod import Rod

        params = RodParameters(p_psi=self.p_psi, p_phi=self.p_phi, force=self.force,
                               gamma0=self.gamma0)
        prof = dict(self.profile)
        kind = prof.pop("kind")
        if kind == "homogeneous":
            return Rod(params, None)
        if kind == "cosine":
            return Rod(params, CosineModulus(alpha=prof["alpha"], omega=prof["omega"]))
        if kind == "fourier":
            return Rod(params, FourierModulus(omega=prof["omega"],
                                              cos_coeffs=tuple(prof["cos_coeffs"]),
                                              sin_coeffs=tuple(prof["sin_coeffs"]),
                                              amplitude=prof.get("amplitude", 1.0)))
        raise ValueError(f"unknown profile kind {kind!r} in the provenance")

    def float_type(self) -> tuple[Any, int | None]:
        """``(fp_type, prec)`` of the run, as `kirchtaylor.strobe` and friends take them."""
        return FLOAT_TYPES[self.fp_type], (self.prec if self.fp_type == "real" else None)


def orbit_summary(status: np.ndarray, messages: tuple[str, ...]) -> str:
    """One message for many orbits: "all orbits completed" or the failures' messages."""
    bad = [m for m in messages if m]
    if not bad:
        return "all orbits completed"
    shown = "; ".join(bad[:5])
    return shown if len(bad) <= 5 else f"{shown}; and {len(bad) - 5} more failures"


def count_summary(status: np.ndarray) -> str:
    """One message for an array of statuses: "all orbits completed", or how many failed
    and how."""
    st = np.asarray(status).astype(str)
    bad = st[st != "ok"]
    if bad.size == 0:
        return "all orbits completed"
    kinds, counts = np.unique(bad, return_counts=True)
    return f"{bad.size} of {st.size} orbits failed: " + ", ".join(
        f"{c} {k}" for k, c in zip(kinds, counts, strict=True))


def _short(v: Any) -> str:
    if isinstance(v, np.ndarray):
        if v.size <= 4 and v.dtype != object:
            return np.array2string(v, precision=6)
        return f"<array {v.shape} {v.dtype}>"
    if isinstance(v, tuple) and len(v) > 4:
        return f"<{len(v)} items>"
    if isinstance(v, float):
        return f"{v:.10g}"
    return repr(v)


class ResultRepr:
    """Mixin for result dataclasses: a repr that shows arrays by shape, not by value."""

    def __repr__(self) -> str:
        parts = [f"{f.name}={_short(getattr(self, f.name))}"
                 for f in dataclasses.fields(self)  # type: ignore[arg-type]
                 if f.repr]
        return f"{type(self).__name__}({', '.join(parts)})"


class OrbitStatuses(ResultRepr):
    """Mixin for results of many orbits (or grid cells) that carry one status word each in
    ``status``: `ok`, and a `message` that counts the failures by kind."""

    if TYPE_CHECKING:
        @property
        def status(self) -> np.ndarray: ...

    @property
    def ok(self) -> bool:
        """Every orbit completed (``status`` all "ok")."""
        return bool(np.all(self.status == "ok"))

    @property
    def message(self) -> str:
        """"all orbits completed", or how many orbits failed and how."""
        return count_summary(self.status)


class OrbitMessages(OrbitStatuses):
    """`OrbitStatuses` for results that also say what happened to each orbit (in
    ``messages``): the `message` quotes the failures."""

    if TYPE_CHECKING:
        @property
        def messages(self) -> tuple[str, ...]: ...

    @property
    def message(self) -> str:
        """"all orbits completed", or the failures' messages."""
        return orbit_summary(self.status, self.messages)
