"""Files of finite rods: an equilibrium and a branch's curves, written by the export
stage's writers (`kirchtaylor._export`) like `kirchtaylor.Orbit.save`."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["EQUILIBRIUM_UNITS", "equilibrium_arrays", "save_branch", "save_equilibrium"]

EQUILIBRIUM_UNITS = {
    "s": "scaled length", "x": "scaled length", "y": "scaled length", "z": "scaled length",
    **{f"d{i}_{c}": "1 (unit vector)" for i in (1, 2, 3) for c in "xyz"},
    **{f"m_{c}": "scaled moment" for c in "xyz"},
    "twist_density": "rad/scaled length", "bending_stiffness": "scaled (E(s))",
}


def equilibrium_arrays(eq: Any) -> dict[str, np.ndarray]:
    """The columns of an equilibrium file, each shape (m,)."""
    out: dict[str, Any] = {"s": eq.s, "x": eq.xyz[:, 0], "y": eq.xyz[:, 1],
                           "z": eq.xyz[:, 2]}
    for i in range(3):
        for j, c in enumerate("xyz"):
            out[f"d{i + 1}_{c}"] = eq.frame[:, i, j]
    for j, c in enumerate("xyz"):
        out[f"m_{c}"] = eq.moment[:, j]
    out["twist_density"] = eq.twist_density
    out["bending_stiffness"] = eq.bending_stiffness
    return {k: np.asarray(v, dtype=float) for k, v in out.items()}


def _attributes(eq: Any) -> dict[str, Any]:
    return {"status": eq.status, "message": eq.message, "residual": float(eq.residual),
            "length": float(eq.length), "ends": repr(eq.ends),
            "force_x": float(eq.force[0]), "force_y": float(eq.force[1]),
            "force_z": float(eq.force[2]), "stable": str(eq.stable),
            "conjugate_points": json.dumps([float(p) for p in eq.conjugate_points]),
            "twist_number": float(eq.twist_number), "writhe": float(eq.writhe),
            "linking_number": float(eq.linking_number),
            "units": "scaled units (see docs/guide.md)",
            "provenance": json.dumps(eq.provenance.to_dict(), default=str)}


def save_equilibrium(eq: Any, path: Any) -> Path:
    """Write ``eq`` to ``.csv``, ``.npz``, ``.h5``/``.hdf5`` or ``.vtp`` (by suffix), with
    its units, status, force, stability and provenance.

    Raises
    ------
    TypeError
        If ``path`` is not a str or Path.
    ValueError
        For another suffix.
    """
    from ..io import export as ex

    p = ex.check_path(path, (".csv", ".npz", ".h5", ".hdf5", ".vtp"))
    cols: dict[str, Any] = equilibrium_arrays(eq)
    attrs = _attributes(eq)
    ex.write_columns(p, cols, attrs, EQUILIBRIUM_UNITS, "sample along the rod (s)",
                     tube=lambda: (eq.xyz, 0.02 * float(eq.length)))
    return p


#: The unit of a branch's ``value`` column, by its parameter (`BVP_PARAMETERS`).
_PARAMETER_UNITS = {"turns": "turns", "force": "scaled force", "distance": "scaled length",
                    "end_angle": "rad", "end_twist": "turns", "alpha": "1"}
_BRANCH_UNITS = {"extension": "scaled length",
                 "end_torque": "scaled moment", "linking_number": "turns",
                 "energy": "scaled energy", "stable": "1 stable, 0 unstable, -1 unknown",
                 "n_conjugate": "count", "force_x": "scaled force", "force_y": "scaled force",
                 "force_z": "scaled force"}


def save_branch(br: Any, path: Any) -> Path:
    """Write a branch's curves (one row per point) to ``.csv``, ``.npz`` or ``.h5``, with
    its folds and bifurcations as attributes."""
    from ..io import export as ex

    p = ex.check_path(path, (".csv", ".npz", ".h5", ".hdf5"))
    stable = np.array([-1.0 if v is None else float(bool(v)) for v in br.stable])
    cols = {"value": br.values, "extension": br.extension, "end_torque": br.end_torque,
            "linking_number": br.linking_number, "energy": br.energy, "stable": stable,
            "n_conjugate": br.n_conjugate.astype(float), "force_x": br.force[:, 0],
            "force_y": br.force[:, 1], "force_z": br.force[:, 2]}
    cols = {k: np.asarray(v, dtype=float) for k, v in cols.items()}
    specials = [{"kind": sp.kind, "value": sp.value, "extension": sp.extension,
                 "end_torque": sp.end_torque, "converged": sp.converged,
                 "message": sp.message}
                for sp in (*br.folds, *br.bifurcations)]
    attrs = {"parameter": br.parameter, "status": br.status, "message": br.message,
             "specials": json.dumps(specials),
             "provenance": json.dumps(br.provenance.to_dict() if br.provenance else {},
                                      default=str)}
    units = {"value": _PARAMETER_UNITS[br.parameter], **_BRANCH_UNITS}
    ex.write_columns(p, cols, attrs, units, "(branch point)")
    return p
