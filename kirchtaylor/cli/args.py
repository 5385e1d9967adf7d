"""Argument types and the parser class every subcommand shares."""

from __future__ import annotations

import argparse
import math
import re
from typing import Any

__all__ = ["Parser", "add_progress_option", "add_rod_options", "check_outputs", "count", "grid",
           "positive", "rod_from"]

# NOTE: argparse takes "-1e-3" for an option because its test for negative numbers knows
# no exponent; this one does, so `--alpha -1e-3` and `--p-range -1e-3 1e-3` parse.
_NEGATIVE = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


class Parser(argparse.ArgumentParser):
    """An ArgumentParser that reads negative numbers in scientific notation as numbers and
    shows every default in ``--help``."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", argparse.ArgumentDefaultsHelpFormatter)
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE

    def add_argument(self, *args: Any, **kwargs: Any) -> Any:
        # an option without help text would show no default at all
        if kwargs.get("help") is None and kwargs.get("default") is not argparse.SUPPRESS:
            kwargs["help"] = kwargs.get("dest", args[-1].lstrip("-")).replace("_", " ")
        return super().add_argument(*args, **kwargs)


def positive(text: str) -> float:
    """A positive finite number."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a positive number, not {text!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"must be positive and finite, not {text!r}")
    return v


def real(text: str) -> float:
    """A number (its range is the model's to check, which names the field)."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, not {text!r}") from None


def count(text: str) -> int:
    """A positive integer (``1e6`` is accepted when it is a whole number)."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a positive integer, not {text!r}") from None
    if not (math.isfinite(v) and v >= 1 and v == int(v)):
        raise argparse.ArgumentTypeError(f"must be a positive integer, not {text!r}")
    return int(v)


count.__name__ = "integer"  # what argparse names in "invalid integer value"
positive.__name__ = "positive number"
real.__name__ = "number"


def grid(text: str) -> tuple[int, int]:
    """``NTxNP``, e.g. ``200x200``."""
    m = re.fullmatch(r"\s*(\d+)\s*[xX*]\s*(\d+)\s*", text)
    if not m or int(m.group(1)) < 1 or int(m.group(2)) < 1:
        raise argparse.ArgumentTypeError(f"must look like 200x200 (theta x P_theta), not"
                                         f" {text!r}")
    return int(m.group(1)), int(m.group(2))


grid.__name__ = "grid"


def add_rod_options(p: argparse.ArgumentParser, *, omega_ratio: float = 0.6) -> None:
    """Options that fix the rod: the paper's constants unless overridden."""
    from ..model.params import RodParameters

    d = RodParameters()
    p.add_argument("--omega-ratio", type=positive, default=omega_ratio,
                   help="omega/omega0, omega0 = sqrt(V''(theta0))")
    p.add_argument("--alpha", type=real, default=0.1, help="modulus amplitude, 0 <= alpha < 1")
    p.add_argument("--p-psi", type=real, default=d.p_psi, help="P_psi")
    p.add_argument("--p-phi", type=real, default=d.p_phi, help="P_phi")
    p.add_argument("--force", type=real, default=d.force,
                   help="scaled force (the default is inferred from the Appendix)")
    p.add_argument("--reading", choices=("frequency", "eq5"), default="frequency",
                   help="how omega0 is read from the paper's eq. (5)")


def rod_from(args: argparse.Namespace) -> Any:
    """The rod the rod options describe."""
    from ..model.params import RodParameters
    from ..model.rod import Rod

    params = RodParameters(p_psi=args.p_psi, p_phi=args.p_phi, force=args.force)
    return Rod.paper(omega_ratio=args.omega_ratio, alpha=args.alpha, params=params,
                     reading=args.reading)


#: Commands whose ``--out`` names a folder (the others name a file, written in its folder).
_FOLDER_OUT = ("reproduce",)


def check_outputs(args: argparse.Namespace) -> None:
    """Every output folder of a command exists (created if need be) and is writable, before
    any work starts: a read-only folder used to fail only after the computation.

    Raises OSError naming the option and the folder.
    """
    import tempfile
    from pathlib import Path

    paths: list[tuple[str, Any]] = []
    if isinstance(getattr(args, "out", None), str):
        paths.append(("--out", args.out))
    paths += [("--save", p) for p in getattr(args, "save", None) or []]
    if isinstance(getattr(args, "resume", None), str):
        paths.append(("--resume", args.resume))
    for option, text in paths:
        path = Path(text)
        folder = path if args.command in _FOLDER_OUT else path.parent
        try:
            folder.mkdir(parents=True, exist_ok=True)
            with tempfile.TemporaryFile(dir=folder):
                pass
        except OSError as exc:
            raise OSError(f"{option} {text}: cannot write in the folder {folder}"
                          f" ({exc.strerror or type(exc).__name__})") from None


def add_progress_option(p: argparse.ArgumentParser) -> None:
    """``--no-progress``: no progress bar (its carriage returns fill a log file)."""
    p.add_argument("--no-progress", action="store_true",
                   help="no progress bar (for logs and batch jobs)")
