"""The paper's Appendix: the Taylor expansion of V about the helix, beside the printed values.

This module sits on top of `kirchtaylor.homogeneous` and feeds the ``appendix`` subcommand
and the reproduction report.
"""

from __future__ import annotations

from typing import Any

import mpmath

from . import homogeneous
from .model.params import PAPER_THETA0, RodParameters, helix_force

__all__ = ["PAPER_COEFFICIENTS", "PAPER_THETA0", "appendix_report", "appendix_rows"]

PAPER_COEFFICIENTS: dict[int, float] = {2: 0.0205, 3: 0.0227, 4: 0.0235, 5: 0.0257, 6: 0.0275}
"""The coefficients of ``(theta - theta0)^k`` printed in the Appendix, to four decimals."""

#: Half a unit in the last printed place: the largest discrepancy rounding can explain.
_COEFF_TOL = 0.5e-4
_THETA0_TOL = 0.5e-3


def _row(name: str, description: str, value: Any, dps: int,
         paper: float | None = None, tol: float | None = None) -> dict[str, Any]:
    computed = float(value)
    diff = None if paper is None else computed - paper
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


def appendix_rows(
    params: RodParameters | None = None, *, order: int = 6, dps: int = 30
) -> list[dict[str, Any]]:
    """The Appendix comparison as structured data, one dict per quantity.

    Parameters
    ----------
    params : RodParameters, optional
        Default: the paper's momenta with the force inferred from the Appendix's
        ``theta0 = 2.043``.
    order : int
        Highest Taylor coefficient, an integer ``>= 0``.
    dps : int
        Decimal digits of the computation.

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
    p = RodParameters() if params is None else params
    coeffs = homogeneous.potential_taylor(p, order, dps=dps)
    inferred = p.force == helix_force(p.p_psi, p.p_phi, PAPER_THETA0)
    source = ("inferred from the Appendix's theta0 = 2.043" if inferred else "given by the caller")
    t0 = homogeneous.theta0(p, dps=dps)
    rows = [
        _row("force", f"scaled axial force F ({source})", mpmath.mpf(p.force), dps),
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


def _fmt(x: float | None, spec: str) -> str:
    return "-" if x is None else format(x, spec)


def appendix_report(
    params: RodParameters | None = None, *, order: int = 6, dps: int = 30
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
    params : RodParameters, optional
        Default: the paper's parameters with the inferred force.
    order : int
        Highest Taylor coefficient (integer ``>= 0``).
    dps : int
        Decimal digits of the computation; the ``value`` column shows 16 of them.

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
    rows = appendix_rows(params, order=order, dps=dps)
    p = RodParameters() if params is None else params
    head = [
        "Appendix of da Fonseca, Malta and de Aguiar: Taylor expansion of V about theta0",
        f"p_psi = {p.p_psi!r}, p_phi = {p.p_phi!r}, computed with {dps} digits",
        f"force F = {rows[0]['computed_text']} ({rows[0]['description'].split('(', 1)[1]}",
        "omega0 has two readings: sqrt(V'') (the frequency) and eq. (5) (equal to V'',"
        " its square)",
        "",
        f"{'quantity':<12} {'value':>22} {'paper':>8} {'difference':>12}  within rounding",
    ]
    lines = []
    for r in rows[1:]:
        ok = {None: "", True: "yes", False: "NO"}[r["agrees"]]
        value = mpmath.nstr(mpmath.mpf(r["computed_text"]), 16)
        lines.append(
            f"{r['name']:<12} {value:>22} {_fmt(r['paper'], '8.4f'):>8}"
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
