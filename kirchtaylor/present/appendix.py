"""The paper's Appendix: the Taylor expansion of V about the helix, beside the printed values.

This module sits on top of `kirchtaylor.homogeneous` and feeds the ``appendix`` subcommand
and the reproduction report.
"""

from __future__ import annotations

from typing import Any

import mpmath

from .. import homogeneous
from ..model.params import PAPER_THETA0, RodParameters, helix_force

__all__ = ["MAX_ORDER", "PAPER_COEFFICIENTS", "PAPER_THETA0", "appendix_report",
           "appendix_rows", "default_parameters"]

PAPER_COEFFICIENTS: dict[int, float] = {2: 0.0205, 3: 0.0227, 4: 0.0235, 5: 0.0257, 6: 0.0275}
"""The coefficients of ``(theta - theta0)^k`` printed in the Appendix, to four decimals."""

#: Half a unit in the last printed place: the largest discrepancy rounding can explain.
_COEFF_TOL = 0.5e-4
_THETA0_TOL = 0.5e-3


def _row(name: str, description: str, value: Any, dps: int,
         paper: float | None = None, tol: float | None = None) -> dict[str, Any]:
    computed = float(value)
    # the difference in mpmath, against the printed decimal (not its double): at 50 digits
    # a difference of 1e-40 must not read as 0
    with mpmath.workdps(dps + 5):
        diff = None if paper is None else float(mpmath.mpf(value) - mpmath.mpf(repr(paper)))
    agrees = None if diff is None or tol is None else abs(diff) <= tol
    return {
        "name": name,
        "description": description,
        "computed": computed,
        "computed_text": mpmath.nstr(value, dps),
        "paper": paper,
        "difference": diff,
        "tolerance": tol,
        "agrees": agrees,
    }


#: The paper's momenta as exact decimals.
_PAPER_MOMENTA = ("0.086", "0.043")

#: Highest order the Appendix commands take: the series costs O(order^2) products at
#: ``dps`` digits (order 200 at 50 digits takes a few seconds).
MAX_ORDER = 500


def default_parameters(dps: int) -> homogeneous.ExactParameters:
    """The paper's momenta (exact decimals) with the force that puts the helix at exactly
    ``theta0 = 2.043``, to ``dps`` digits: no double rounding anywhere."""
    f = homogeneous.force_for_theta0(_PAPER_MOMENTA, repr(PAPER_THETA0), dps=dps + 5)
    return homogeneous.ExactParameters(*_PAPER_MOMENTA, f)


def _force(p: Any, dps: int) -> Any:
    """The force as an mpf with all its digits (``mpf(x)`` at the default 15 digits would
    round an exact force to a double)."""
    with mpmath.workdps(dps + 5):
        return +mpmath.mpf(p.force)


def _is_inferred(p: Any) -> bool:
    if isinstance(p, homogeneous.ExactParameters):
        with mpmath.workdps(40):
            f = homogeneous.force_for_theta0((p.p_psi, p.p_phi), repr(PAPER_THETA0), dps=40)
            return bool(abs(p.values()[2] - f) <= 1e-30 * abs(f))
    return bool(p.force == helix_force(p.p_psi, p.p_phi, PAPER_THETA0))


def appendix_rows(
    params: RodParameters | homogeneous.ExactParameters | None = None, *, order: int = 6,
    dps: int = 30
) -> list[dict[str, Any]]:
    """The Appendix comparison as structured data, one dict per quantity.

    Parameters
    ----------
    params : RodParameters or homogeneous.ExactParameters, optional
        Default: the paper's momenta 0.086 and 0.043 (exact decimals) with the force
        inferred from the Appendix's ``theta0 = 2.043``, to ``dps`` digits, as exact
        `kirchtaylor.homogeneous.ExactParameters`. A `RodParameters` holds doubles: its
        force carries ~17 digits, so its helix angle is off by ~1e-16 however many digits
        are asked for.
    order : int
        Highest Taylor coefficient, an integer in ``[0, MAX_ORDER]``.
    dps : int
        Decimal digits of the computation and of ``computed_text``.

    Returns
    -------
    list of dict
        Keys ``name`` (``"force"``, ``"theta0"``, ``"omega0_sqrt"``, ``"omega0_eq5"``,
        ``"V(theta0)"``, ``"c0"`` ... ``"c<order>"``), ``description``, ``computed``
        (float), ``computed_text`` (``dps`` digits), ``paper`` (printed value or None),
        ``difference`` (computed - paper, or None), ``tolerance`` (half a unit in the last
        printed digit, or None) and ``agrees`` (``|difference| <= tolerance``, or None).

    Raises
    ------
    ValueError
        If ``order`` is not an integer ``>= 0`` or ``dps`` not a positive integer.

    Examples
    --------
    >>> rows = appendix_rows()
    >>> all(r["agrees"] for r in rows if r["name"].startswith("c") and r["paper"] is not None)
    True
    """
    if isinstance(order, int) and not isinstance(order, bool) and order > MAX_ORDER:
        raise ValueError(f"order must be at most {MAX_ORDER}, but it is {order}")
    p = default_parameters(dps) if params is None else params
    coeffs = homogeneous.potential_taylor(p, order, dps=dps)
    source = ("inferred from the Appendix's theta0 = 2.043" if _is_inferred(p)
              else "given by the caller")
    if isinstance(p, RodParameters):
        source += "; a double, so theta0 is good to ~1e-16 only"
    t0 = homogeneous.theta0(p, dps=dps)
    rows = [
        _row("force", f"scaled axial force F ({source})", _force(p, dps), dps),
        _row("theta0", "helix angle, minimum of V", t0, dps, PAPER_THETA0, _THETA0_TOL),
        _row("omega0_sqrt", "sqrt(V''(theta0)): small-oscillation frequency",
             homogeneous.omega0(p, dps=dps), dps),
        _row("omega0_eq5", "eq. (5) p_phi^2 + 2V(theta0) - 6F cos(theta0) = V''(theta0)",
             homogeneous.omega0_eq5(p, dps=dps), dps),
        _row("V(theta0)", "potential at the helix", homogeneous.potential(p, t0, dps=dps), dps),
    ]
    for k, c in enumerate(coeffs):
        paper = PAPER_COEFFICIENTS.get(k)
        rows.append(_row(f"c{k}", f"coefficient of (theta - theta0)^{k}", c, dps, paper,
                         None if paper is None else _COEFF_TOL))
    return rows


def _show(x: Any) -> str:
    return x if isinstance(x, str) else repr(x) if isinstance(x, float) else mpmath.nstr(x, 17)


def _fmt(x: float | None, spec: str) -> str:
    return "-" if x is None else format(x, spec)


def appendix_report(
    params: RodParameters | homogeneous.ExactParameters | None = None, *, order: int = 6,
    dps: int = 30
) -> str:
    """A plain-text table of the Appendix reproduction.

    Prints the force (and whether it was inferred from the Appendix), ``theta0``, ``omega0``
    under both readings (``sqrt(V'')`` and the paper's eq. (5), which is ``V''`` itself),
    ``V(theta0)`` and the coefficients ``c0 ... c_order`` of
    ``V(theta0 + t) = sum c_k t^k``, each beside the paper's printed value where there is
    one, with the difference and whether it lies within the printed rounding
    (``|c - paper| <= 0.5e-4``).

    Parameters
    ----------
    params : RodParameters or homogeneous.ExactParameters, optional
        Default: the paper's parameters with the inferred force (see `appendix_rows`).
    order : int
        Highest Taylor coefficient (integer in ``[0, MAX_ORDER]``).
    dps : int
        Decimal digits of the computation; every value is printed with all of them.

    Returns
    -------
    str

    See Also
    --------
    appendix_rows : the same numbers as a list of dicts.

    Examples
    --------
    >>> print(appendix_report().splitlines()[0])
    Appendix of da Fonseca, Malta and de Aguiar: Taylor expansion of V about theta0
    """
    p = default_parameters(dps) if params is None else params
    rows = appendix_rows(p, order=order, dps=dps)
    width = dps + 8
    head = [
        "Appendix of da Fonseca, Malta and de Aguiar: Taylor expansion of V about theta0",
        f"p_psi = {_show(p.p_psi)}, p_phi = {_show(p.p_phi)}, computed with {dps} digits",
        f"force F = {rows[0]['computed_text']} ({rows[0]['description'].split('(', 1)[1]}",
        "omega0 has two readings: sqrt(V'') (the frequency) and eq. (5) (equal to V'',"
        " its square)",
        "",
        f"{'quantity':<12} {'value':>{width}} {'paper':>8} {'difference':>12}  within"
        " rounding",
    ]
    lines = []
    for r in rows[1:]:
        ok = {None: "", True: "yes", False: "NO"}[r["agrees"]]
        value = r["computed_text"]
        lines.append(
            f"{r['name']:<12} {value:>{width}} {_fmt(r['paper'], '8.4f'):>8}"
            f" {_fmt(r['difference'], '+12.2e'):>12}  {ok}".rstrip()
        )
    coeff_rows = [r for r in rows if r["name"].startswith("c") and r["agrees"] is not None]
    n_ok = sum(bool(r["agrees"]) for r in coeff_rows)
    tail = [
        "",
        f"{n_ok} of {len(coeff_rows)} printed coefficients agree within 0.5e-4.",
    ]
    if "inferred" in rows[0]["description"]:
        tail.append("theta0 agrees by construction: the force was inferred from it.")
    return "\n".join(head + lines + tail)
