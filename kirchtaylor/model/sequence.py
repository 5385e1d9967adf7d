"""From a DNA tandem repeat to its stiffness profile E(s).

A table gives each base-pair step (a dinucleotide, or a trinucleotide centred on the step)
a bending stiffness; a repeat unit read cyclically gives one value per step of one period;
divided by their mean and expanded in a Fourier series (`FourierModulus.from_samples`) they
are the scaled Young's modulus E(s) = B(s) / <B> of the rod the repeat makes.

The shipped table, ``"olson1998"`` (kirchtaylor/model/data/olson1998.csv, with its full
citation and units), holds the dinucleotide rest parameters and 6x6 force constants of
Olson et al. (1998); a user's table is a CSV file (see `load_table`).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import numpy as np

from .._checks import BadTypeError, check_count, check_positive
from .profiles import FourierModulus
from .units import Units

__all__ = ["BENDING_RULES", "TABLES", "SequenceSteps", "StepTable", "load_table",
           "sequence_profile", "sequence_steps"]

TABLES = ("olson1998",)
"""The step tables shipped with the package, by name: "olson1998" (Olson et al. 1998,
dinucleotide force constants; the data file states its citation and units)."""
#: How a 6x6 force-constant matrix gives a step's bending stiffness (see `load_table`).
BENDING_RULES = ("marginal", "block")
BendingRule = Literal["marginal", "block"]

_BASES = "ACGT"
_COMPLEMENT = str.maketrans("ACGT", "TGCA")
_PARAMS = ("tilt", "roll", "twist", "shift", "slide", "rise")
_DEG = math.pi / 180


@dataclass(frozen=True)
class StepTable:
    """Bending stiffness per base-pair step.

    Attributes
    ----------
    name : str
        The table's name (a shipped table's, or the file name).
    order : int
        Letters per entry: 2 (dinucleotide steps) or 3 (trinucleotides centred on a step).
    stiffness : dict of str to float
        The bending stiffness of each entry, every one of the 4**order present (a missing
        entry is filled from its reverse complement, the same step read on the other
        strand).
    rise_nm : dict of str to float, or None
        The rise of each entry in nm, when the table has one.
    unit : str
        The unit of ``stiffness`` ("nm": a persistence length B/kT; otherwise as the
        table's header says, only ratios are used).
    source : str
        Where the numbers come from (the citation of a shipped table, the path of a file).
    """

    name: str
    order: int
    stiffness: dict[str, float]
    rise_nm: dict[str, float] | None
    unit: str
    source: str

    def mean_persistence_nm(self) -> tuple[float, float]:
        """``(arithmetic, harmonic)`` mean of the stiffness over the entries (a random
        sequence's steps in equal proportion), in the table's unit; the harmonic mean is
        the long-scale persistence length of a chain whose steps' compliances add."""
        v = np.array(list(self.stiffness.values()))
        return float(v.mean()), float(1.0 / np.mean(1.0 / v))


def _reverse_complement(step: str) -> str:
    return step.translate(_COMPLEMENT)[::-1]


def _bending(row: dict[str, float], rule: str) -> float:
    """B_step / kT in nm from a 6x6 force-constant matrix (kT/deg^2 ...) and the rise (A)."""
    f = np.array([[row[f"F_{a}_{b}"] for b in _PARAMS] for a in _PARAMS])
    if not np.allclose(f, f.T, rtol=0, atol=1e-12) or np.linalg.eigvalsh(f).min() <= 0:
        raise ValueError("the force-constant matrix is not symmetric positive definite")
    cov = np.linalg.inv(f if rule == "marginal" else f[:2, :2])  # deg^2
    var = (cov[0, 0] + cov[1, 1]) * _DEG**2  # tilt + roll variances in rad^2 (kT units)
    return 2 * row["rise0"] / 10 / var


def _read_rows(text: str, where: str) -> list[dict[str, str]]:
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise ValueError(f"table {where}: no rows")
    reader = csv.DictReader(io.StringIO("\n".join(lines)))
    rows = [{(k or "").strip(): (v or "").strip() for k, v in r.items()} for r in reader]
    if not rows or "step" not in rows[0]:
        raise ValueError(f"table {where}: needs a header with a 'step' column, and"
                         " 'stiffness' (optionally 'rise_nm') or the force constants F_a_b")
    return rows


def _number(text: str, what: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise ValueError(f"{what} is not a number: {text!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{what} is not finite: {text!r}")
    return v


def load_table(table: str | Path = "olson1998", *, bending: BendingRule = "marginal"
               ) -> StepTable:
    """A step table: a shipped one by name (`TABLES`) or a CSV file.

    Parameters
    ----------
    table : str or path
        ``"olson1998"``, or the path of a CSV file. Lines starting with ``#`` are comments.
        The header has a ``step`` column (dinucleotides such as ``AG``, or trinucleotides
        such as ``AGC``, whose value is placed at the middle base; all entries of one
        length) and either a ``stiffness`` column (any positive unit; ``rise_nm``
        optional) or the 36 force constants ``F_a_b`` and ``rise0`` (angstrom) of the
        shipped table's format. Entries missing from a table are taken from their reverse
        complement; a table missing both raises.
    bending : {"marginal", "block"}
        How force constants give the step's bending stiffness: ``"marginal"`` inverts the
        whole 6x6 matrix (every other step parameter free), ``"block"`` the tilt-roll
        block alone (the others held at rest); either way ``B/kT = 2 rise /
        (var(tilt) + var(roll))``, the mean of the two bending compliances of a step
        whose frame turns with the helix (radians, nm).

    Raises
    ------
    ValueError
        An unknown name, an unreadable file, letters outside ACGT, entries of mixed
        lengths, a stiffness that is not positive, or a table without the steps needed.

    Examples
    --------
    >>> t = load_table("olson1998")
    >>> t.order, len(t.stiffness), t.unit
    (2, 16, 'nm')
    """
    if bending not in BENDING_RULES:
        raise ValueError(f"bending must be one of {BENDING_RULES}, but it is {bending!r}")
    if isinstance(table, str) and table in TABLES:
        text = resources.files("kirchtaylor.model").joinpath(f"data/{table}.csv").read_text()
        name, where = table, f"{table!r}"
        head = [ln.lstrip("#").strip() for ln in text.splitlines() if ln.startswith("#")]
        start = next(i for i, ln in enumerate(head) if ln.startswith("Source:"))
        stop = next(i for i, ln in enumerate(head) if "doi:" in ln)
        source = " ".join(head[start : stop + 1]).removeprefix("Source: ")
    elif isinstance(table, (str, Path)):
        path = Path(table)
        if not path.is_file():
            raise ValueError(f"table must be one of {TABLES} or a CSV file, but {str(table)!r}"
                             " is neither")
        try:
            text = path.read_text()
        except (OSError, UnicodeDecodeError) as exc:
            raise ValueError(f"table {str(path)!r} cannot be read: {exc}") from None
        name, where, source = path.stem, repr(str(path)), str(path)
    else:
        raise BadTypeError(f"table must be a table name or a path, but it is {table!r}")
    rows = _read_rows(text, where)
    has_f = all(f"F_{a}_{b}" in rows[0] for a in _PARAMS for b in _PARAMS) and "rise0" in rows[0]
    if not has_f and "stiffness" not in rows[0]:
        raise ValueError(f"table {where}: needs a 'stiffness' column or the force constants"
                         " F_a_b with rise0")
    stiff: dict[str, float] = {}
    rise: dict[str, float] = {}
    order = 0
    for i, r in enumerate(rows, 2):
        step = r["step"].upper()
        if not step or any(ch not in _BASES for ch in step) or len(step) not in (2, 3):
            raise ValueError(f"table {where}, row {i}: step {r['step']!r} is not a"
                             " dinucleotide or trinucleotide over ACGT")
        if order and len(step) != order:
            raise ValueError(f"table {where}, row {i}: step {step!r} mixes entries of"
                             f" {order} and {len(step)} letters")
        order = len(step)
        if has_f:
            vals = {k: _number(v, f"table {where}, row {i}, {k}") for k, v in r.items()
                    if k != "step" and v}
            try:
                b = _bending(vals, bending)
            except ValueError as exc:
                raise ValueError(f"table {where}, row {i} ({step}): {exc}") from None
            rise[step] = vals["rise0"] / 10
        else:
            b = _number(r["stiffness"], f"table {where}, row {i}, stiffness")
            if r.get("rise_nm"):
                rise[step] = check_positive(f"table {where}, row {i}, rise_nm",
                                            _number(r["rise_nm"], "rise_nm"))
        if not b > 0:
            raise ValueError(f"table {where}, row {i}: the stiffness of {step} must be"
                             f" positive, but it is {b!r}")
        stiff[step] = b
    for step in [a + b for a in _BASES for b in _BASES] if order == 2 else [
            a + b + c for a in _BASES for b in _BASES for c in _BASES]:
        if step not in stiff and _reverse_complement(step) in stiff:
            stiff[step] = stiff[_reverse_complement(step)]
            if _reverse_complement(step) in rise:
                rise[step] = rise[_reverse_complement(step)]
    unit = "nm" if has_f else "as given"
    return StepTable(name, order, stiff, rise or None, unit, source)


@dataclass(frozen=True)
class SequenceSteps:
    """A tandem repeat read step by step through a table: one period of its profile.

    Attributes
    ----------
    repeat : str
        The repeat unit (upper case).
    steps : tuple of str
        The table entry of each step, read cyclically (step j joins base j and j + 1).
    stiffness : numpy.ndarray, shape (n,)
        Each step's bending stiffness in the table's unit.
    rise_nm : float
        The rise per step: the mean of the table's rises over the repeat, or the units'.
    units : Units
        The physical units the period is expressed in.
    table : StepTable
        The table used.
    """

    repeat: str
    steps: tuple[str, ...]
    stiffness: np.ndarray
    rise_nm: float
    units: Units
    table: StepTable

    @property
    def n_steps(self) -> int:
        """The repeat's length in base-pair steps."""
        return len(self.steps)

    @property
    def period_nm(self) -> float:
        """One repeat's length in nm."""
        return self.n_steps * self.rise_nm

    @property
    def omega(self) -> float:
        """The profile's angular frequency in scaled units, ``2 pi L / period_nm``."""
        return 2 * math.pi * self.units.length_nm / self.period_nm

    @property
    def relative(self) -> np.ndarray:
        """``B_j / <B>``: E at each step."""
        return self.stiffness / self.stiffness.mean()

    @property
    def persistence_nm(self) -> float | None:
        """The repeat's long-scale bending persistence length (the harmonic mean of its
        steps'), when the table's stiffness is one (unit "nm"); else None."""
        if self.table.unit != "nm":
            return None
        return float(1.0 / np.mean(1.0 / self.stiffness))

    def modulus(self, n_harmonics: int | None = None) -> FourierModulus:
        """The profile E(s) as a `FourierModulus` (``n_harmonics`` as in
        `FourierModulus.from_samples`; default all that the steps resolve)."""
        return FourierModulus.from_samples(self.stiffness, self.omega, n_harmonics)


def _check_repeat(repeat: Any) -> str:
    if not isinstance(repeat, str):
        raise BadTypeError(f"repeat must be a string over ACGT, but it is {repeat!r}")
    seq = "".join(repeat.split()).upper()
    if not seq:
        raise ValueError("repeat must not be empty")
    bad = [(i, ch) for i, ch in enumerate(seq) if ch not in _BASES]
    if bad:
        i, ch = bad[0]
        raise ValueError(f"repeat must hold only the letters A, C, G, T, but it has {ch!r} at"
                         f" position {i}")
    if len(seq) < 2:
        raise ValueError(f"repeat must be at least 2 bases long (a repeat of one base has one"
                         f" step, a constant stiffness), but it is {seq!r}")
    return seq


def sequence_steps(repeat: str, table: str | Path | StepTable = "olson1998", *,
                   units: Units | None = None, bending: BendingRule = "marginal",
                   copies: int = 1) -> SequenceSteps:
    """The steps of a tandem repeat and their stiffness from ``table`` (see
    `sequence_profile`); ``copies`` repeats the unit that many times in one period."""
    seq = _check_repeat(repeat) * check_count("copies", copies, 1, 10_000)
    tab = table if isinstance(table, StepTable) else load_table(table, bending=bending)
    u = Units.dna() if units is None else units
    if not isinstance(u, Units):
        raise BadTypeError(f"units must be a Units, but it is {units!r}")
    n = len(seq)
    if tab.order == 2:
        steps = tuple(seq[j] + seq[(j + 1) % n] for j in range(n))
    else:
        steps = tuple(seq[j - 1] + seq[j] + seq[(j + 1) % n] for j in range(n))
    missing = sorted({s for s in steps if s not in tab.stiffness})
    if missing:
        raise ValueError(f"table {tab.name!r} has no entry for the steps {', '.join(missing)}"
                         " (nor for their reverse complements)")
    stiff = np.array([tab.stiffness[s] for s in steps])
    if tab.rise_nm is not None and all(s in tab.rise_nm for s in steps):
        rise = float(np.mean([tab.rise_nm[s] for s in steps]))
    else:
        rise = u.rise_nm
    return SequenceSteps(seq, steps, stiff, rise, u, tab)


def sequence_profile(repeat: str, table: str | Path | StepTable = "olson1998", *,
                     n_harmonics: int | None = None, units: Units | None = None,
                     bending: BendingRule = "marginal", copies: int = 1) -> FourierModulus:
    """The stiffness profile E(s) = B(s) / <B> of a tandem repeat, as a `FourierModulus`.

    Parameters
    ----------
    repeat : str
        The repeat unit over A, C, G, T (case and white space ignored), at least 2 bases,
        e.g. ``"CA"`` for (CA)n. Read cyclically: its last step joins its last base to the
        first base of the next copy.
    table : str, path or StepTable
        ``"olson1998"`` (the default) or a CSV file, see `load_table`.
    n_harmonics : int, optional
        Harmonics kept (default: all the repeat's steps resolve, ``len(repeat) // 2``).
    units : Units, optional
        The physical units that turn the repeat's length into a scaled period (default
        ``Units.dna()``: persistence length 50 nm, the scaled force read as 20 pN).
    bending : {"marginal", "block"}
        See `load_table`.
    copies : int
        Copies of the unit in one period (1: the period is the repeat unit).

    Returns
    -------
    FourierModulus
        ``omega = 2 pi L / (n rise)`` with ``L = units.length_nm`` and ``n`` the steps of
        one period; step ``j`` sits at ``s = j rise / L``. Its ``fit`` says how well the
        kept harmonics reproduce the steps.

    Raises
    ------
    ValueError
        Letters outside ACGT, an empty or one-base repeat, a table without the needed
        steps, a stiffness that is not positive, bad units or ``n_harmonics``.

    Notes
    -----
    The rise per step is the mean of the table's rises over the repeat (Olson 1998:
    3.27-3.42 angstrom) or, for a table without rises, ``units.rise_nm``; the steps are
    spaced evenly.

    References
    ----------
    .. [1] W. K. Olson, A. A. Gorin, X.-J. Lu, L. M. Hock and V. B. Zhurkin, "DNA
       sequence-dependent deformability deduced from protein-DNA crystal complexes",
       Proc. Natl. Acad. Sci. USA 95, 11163 (1998).

    Examples
    --------
    >>> m = sequence_profile("CA")
    >>> m.n_harmonics, round(m.cos_coeffs[0], 3)
    (1, -0.217)
    """
    return sequence_steps(repeat, table, units=units, bending=bending,
                          copies=copies).modulus(n_harmonics)
