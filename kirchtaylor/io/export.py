"""Files others can open: an orbit (or a strobe map) as CSV, NPZ, HDF5, and a rod as VTK
polydata (``.vtp``) for ParaView.

Every array is named and has a unit; the rod (omega/omega0, omega, omega0, alpha), the
status and the full provenance go with it as attributes. "Scaled units" are the paper's:
lengths in the unit that makes the bending stiffness at E = 1 equal to 1 (arc length s,
positions, 1/curvature), angles in radians, momenta and forces in the matching units.

The ``.vtp`` arrays are written in VTK's inline ``binary`` encoding (base64 of a byte count
and the little-endian values), not as ASCII: VTK's ASCII parser cannot read ``nan`` (a
homogeneous rod's omega, omega/omega0 or a straight piece's torsion made the reader stop
and return 0 points), and base64 keeps every double exactly. Attributes with no value
(omega and omega/omega0 of a rod without a profile) are left out of the field data and
named in its ``missing`` string array.

HDF5 rather than netCDF through xarray: h5py is already a dependency (the run files), and
xarray (with a netCDF backend) would add dependencies for labelling that per-dataset
``units`` and ``axes`` attributes already carry. A ``.vtp`` is VTK's XML polydata, written
here directly: it is a few lines of XML, while the ``vtk`` wheel installs over 500 MB, so
only the tests use it (to read the files back with VTK's own reader).

Every file is written under a temporary name and renamed (`kirchtaylor.io.atomic`): a full
disk or a kill leaves the previous file, never a truncated one.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any
from xml.sax.saxutils import escape

import numpy as np

from .atomic import write_h5, write_text, write_with

__all__ = ["INDICATOR_UNITS", "ORBIT_UNITS", "check_path", "indicator_map_dataset",
           "indicators_dataset", "orbit_arrays", "orbit_attributes", "save_indicator_map",
           "save_indicators", "save_orbit", "save_strobe", "write_columns"]

#: unit of each array `save_orbit` writes.
ORBIT_UNITS = {
    "s": "scaled length", "theta": "rad", "p_theta": "scaled momentum", "psi": "rad",
    "phi": "rad", "x": "scaled length", "y": "scaled length", "z": "scaled length",
    "K": "scaled energy (H - integral of dH/ds)", "curvature": "1/scaled length",
    "torsion": "1/scaled length", "twist": "rad/scaled length", "accumulated_twist": "rad",
    "writhe_along": "turns (Fuller, about the direction of advance)",
    **{f"d{i}_{c}": "1 (unit vector)" for i in (1, 2, 3) for c in "xyz"},
}
_SUFFIXES = (".csv", ".npz", ".h5", ".hdf5", ".vtp")



def default_radius(orbit: Any) -> float:
    """Tube radius for drawing ``orbit``: 8% of its smallest radius of curvature (a
    helix of the paper's rod gets 0.67, a tube that never folds into itself), at least
    0.1% of the arc length (a straight rod)."""
    length = float(abs(orbit.s[-1] - orbit.s[0])) if orbit.s.size else 1.0
    kappa = float(np.max(orbit.curvature)) if orbit.s.size else 0.0
    return max(0.08 / kappa if kappa > 0 else 0.0, 1e-3 * length, 1e-6)

def orbit_arrays(o: Any) -> dict[str, Any]:
    """The columns of an orbit file, each shape (m,), as float64."""
    frame = o.frame
    out = {"s": o.s, "theta": o.theta, "p_theta": o.p_theta, "psi": o.psi, "phi": o.phi,
           "x": o.xyz[:, 0], "y": o.xyz[:, 1], "z": o.xyz[:, 2], "K": o.K,
           "curvature": o.curvature, "torsion": o.torsion, "twist": o.twist,
           "accumulated_twist": o.accumulated_twist, "writhe_along": o.writhe_along}
    for i in range(3):
        for j, c in enumerate("xyz"):
            out[f"d{i + 1}_{c}"] = frame[:, i, j]
    return {k: np.asarray(v, dtype=float) for k, v in out.items()}


def _rod_attributes(rod: Any) -> dict[str, Any]:
    mod = rod.modulus
    return {"omega_ratio": rod.omega_ratio if rod.omega_ratio is not None else math.nan,
            "omega": rod.omega if rod.omega is not None else math.nan,
            "omega0": rod.omega0, "theta0": rod.theta0,
            "alpha": float(getattr(mod, "alpha", 0.0)) if mod is not None else 0.0,
            "profile": "homogeneous" if mod is None else mod.kind}


def orbit_attributes(o: Any) -> dict[str, Any]:
    """Scalars (and JSON text) that describe an orbit file."""
    attrs = {**_rod_attributes(o.rod), "status": o.status, "message": o.message,
             "writhe": o.writhe, "twist_number": o.twist_number,
             "linking_number": o.linking_number, "units": "scaled units (see docs/guide.md)",
             "provenance": json.dumps(o.provenance.to_dict(), default=str)}
    return attrs


def check_path(path: Any, allowed: tuple[str, ...] = _SUFFIXES) -> Path:
    """``path`` as a Path whose suffix is one of ``allowed``, its folder created."""
    if not isinstance(path, (str, Path)):
        raise TypeError(f"path must be a str or Path, but it is {path!r} instead")
    p = Path(path)
    if p.suffix.lower() not in allowed:
        raise ValueError(f"path must end in one of {', '.join(allowed)}, but it is"
                         f" {str(path)!r}")
    p.parent.mkdir(parents=True, exist_ok=True)
    return p


def save_orbit(o: Any, path: Any, *, radius: float | None = None, units: Any = None) -> Path:
    """Write orbit ``o`` to ``path`` in the format its suffix names.

    ``units`` (a `kirchtaylor.Units`, or anything with its ``length``, ``curvature`` and
    ``to_dict``): also the columns ``s_nm``, ``x_nm``, ``y_nm``, ``z_nm``,
    ``curvature_per_nm`` and ``torsion_per_nm``, and the units as the attribute
    ``physical_units`` (JSON), so that the file says how its scaled numbers read in nm.

    ``.csv``: ``# key: value`` lines with the attributes and units, a header line, one row
    per sample (17 significant digits). ``.npz``: compressed, one array per column plus
    ``attributes`` and ``units`` (JSON text). ``.h5``/``.hdf5``: one gzip-compressed
    dataset per column with ``units`` and ``axis`` attributes, the attributes on the root.
    ``.vtp``: the centreline as one polyline with every column as point data, ``d1``,
    ``d2``, ``d3`` as vectors and ``tube_radius`` (``radius``, default
    `default_radius`) for ParaView's Tube filter; the attributes as
    field data.

    Raises
    ------
    TypeError
        If ``path`` is not a str or Path.
    ValueError
        For another suffix.
    """
    p = check_path(path, _SUFFIXES)
    cols, attrs = orbit_arrays(o), orbit_attributes(o)
    col_units = dict(ORBIT_UNITS)
    if units is not None:
        for name in ("s", "x", "y", "z"):
            cols[f"{name}_nm"] = np.asarray(units.length(cols[name]), dtype=float)
            col_units[f"{name}_nm"] = "nm"
        for name in ("curvature", "torsion"):
            cols[f"{name}_per_nm"] = np.asarray(units.curvature(cols[name]), dtype=float)
            col_units[f"{name}_per_nm"] = "1/nm"
        attrs["physical_units"] = json.dumps(units.to_dict())
    write_columns(p, cols, attrs, col_units, "sample along the rod (s)",
                  tube=lambda: (o.xyz, default_radius(o) if radius is None else radius))
    return p


def write_columns(p: Path, cols: dict[str, Any], attrs: dict[str, Any],
                  units: dict[str, str], axis: str, *,
                  tube: Callable[[], tuple[Any, float]] | None = None) -> None:
    """One table of columns (samples along a rod, points of a branch) to ``p`` by its
    suffix, written under a temporary name and renamed: ``.csv`` (`_write_csv`), ``.npz``
    (the columns, ``attributes`` and ``units`` as JSON text), ``.h5``/``.hdf5`` (a dataset
    per column with its unit and ``axis``) or ``.vtp`` (``tube()``: the centreline points,
    shape (n, 3), and the tube radius; called only then)."""
    suffix = p.suffix.lower()
    if suffix == ".csv":
        _write_csv(p, cols, attrs, units)
    elif suffix == ".npz":
        write_with(p, lambda tmp: np.savez_compressed(
            tmp, **cols, attributes=json.dumps(attrs),
            units=json.dumps({k: units[k] for k in cols})))
    elif suffix == ".vtp":
        if tube is None:
            raise ValueError(f"path: {p.name} is a .vtp file, but this table has no centreline")
        xyz, radius = tube()
        _write_vtp(p, np.asarray(xyz, dtype=float), cols, attrs, float(radius))
    else:
        _write_h5(p, cols, attrs, {k: (units[k], axis) for k in cols})


def save_strobe(sm: Any, path: Any) -> Path:
    """Write strobe map ``sm`` to ``.csv`` (one row per orbit and strobe point), ``.npz``
    or ``.h5``/``.hdf5`` (``theta``, ``p_theta`` of shape (n_orbits, n_periods + 1), ``s``
    of shape (n_periods + 1,), per-orbit ``status`` and ``steps``), with the rod's
    attributes and the provenance."""
    p = check_path(path, (".csv", ".npz", ".h5", ".hdf5"))
    pts = np.asarray(sm.points, dtype=float)
    prov = sm.provenance
    attrs = {"period": float(sm.period), "method": sm.method,
             "first_period": int(sm.first_period),
             "units": "scaled units (see docs/guide.md)",
             "provenance": json.dumps(prov.to_dict(), default=str)}
    attrs = {**_rod_attributes(prov.rod()), **attrs}
    if p.suffix.lower() == ".csv":
        n, k = pts.shape[:2]
        cols = {"orbit": np.repeat(np.arange(n), k).astype(float),
                "k": np.tile(np.arange(k), n).astype(float),
                "s": np.tile(np.asarray(sm.s, dtype=float), n),
                "theta": pts[:, :, 0].ravel(), "p_theta": pts[:, :, 1].ravel()}
        units = {"orbit": "index", "k": "strobe index", "s": "scaled length",
                 "theta": "rad", "p_theta": "scaled momentum"}
        _write_csv(p, cols, {**attrs, "status": " ".join(map(str, sm.status))}, units)
        return p
    arrays: dict[str, Any] = {"theta": pts[:, :, 0], "p_theta": pts[:, :, 1],
              "s": np.asarray(sm.s, dtype=float), "status": np.asarray(sm.status, dtype=str),
              "steps": np.asarray(sm.steps)}
    if p.suffix.lower() == ".npz":
        write_with(p, lambda tmp: np.savez_compressed(tmp, **arrays,
                                                      attributes=json.dumps(attrs)))
    else:
        per = "(orbit, strobe point k: s = k T)"
        _write_h5(p, arrays, attrs, {"theta": ("rad", per), "p_theta": ("scaled momentum", per),
                                     "s": ("scaled length", "(strobe point k)"),
                                     "status": ("", "(orbit)"), "steps": ("", "(orbit)")})
    return p


def _write_csv(p: Path, cols: dict[str, Any], attrs: dict[str, Any],
               units: dict[str, str], text: dict[str, Any] | None = None) -> None:
    """``# key: value`` lines, the units, a header, then one row per point: the numeric
    ``cols`` to full precision, then the ``text`` columns (status words) as they are."""
    text = text or {}
    names = [*cols, *text]
    lines = [f"# {k}: {v}" for k, v in attrs.items()]
    lines.append("# column_units: " + json.dumps({k: units[k] for k in names}))
    lines.append(",".join(names))
    data = np.column_stack(list(cols.values())) if cols else np.zeros((0, 0))
    words = list(zip(*text.values(), strict=True)) if text else [()] * len(data)
    body = "\n".join(",".join([*(f"{v:.17g}" for v in row), *map(str, w)])
                     for row, w in zip(data, words, strict=True))
    write_text(p, "\n".join(lines) + "\n" + body + ("\n" if body else ""))


def _write_h5(p: Path, arrays: dict[str, Any], attrs: dict[str, Any],
              meta: dict[str, tuple[str, str]]) -> None:
    import h5py

    def build(f: Any) -> None:
        for k, v in attrs.items():
            f.attrs[k] = v
        for k, v in arrays.items():
            if v.dtype.kind == "U":
                d = f.create_dataset(k, data=v.astype(object), dtype=h5py.string_dtype())
            else:
                d = f.create_dataset(k, data=v, compression="gzip", shuffle=True)
            d.attrs["units"], d.attrs["axes"] = meta[k]

    write_h5(p, build)


_VTK_TYPES = {np.dtype("<f8"): "Float64", np.dtype("<i8"): "Int64"}


def _vtk_array(name: str, values: Any, components: int = 1, dtype: str = "<f8") -> str:
    """One ``<DataArray>`` in VTK's inline binary encoding: base64 of a UInt32 byte count
    followed by the values (little-endian), so NaN and inf survive (ASCII ``nan`` does not
    parse in VTK's reader)."""
    import base64

    flat = np.ascontiguousarray(np.asarray(values).ravel(), dtype=np.dtype(dtype))
    raw = flat.tobytes()
    data = base64.b64encode(np.uint32(len(raw)).astype("<u4").tobytes() + raw).decode("ascii")
    # NumberOfTuples is what VTK reads the size of a FieldData array from
    return (f'<DataArray type="{_VTK_TYPES[flat.dtype]}" Name="{escape(name)}"'
            f' NumberOfComponents="{components}" NumberOfTuples="{flat.size // components}"'
            f' format="binary">{data}</DataArray>')


def _vtk_strings(name: str, values: list[str]) -> str:
    """A string array of field data (ASCII: VTK reads strings as the bytes of each,
    each ended by a zero)."""
    codes = " ".join(" ".join(str(b) for b in v.encode("utf-8")) + " 0" for v in values)
    return (f'<DataArray type="String" Name="{escape(name)}" NumberOfTuples="{len(values)}"'
            f' format="ascii">{codes}</DataArray>')


def _write_vtp(p: Path, xyz: np.ndarray, cols: dict[str, Any], attrs: dict[str, Any],
               radius: float) -> None:
    m = xyz.shape[0]
    vectors = {f"d{i}": np.column_stack([cols[f"d{i}_{c}"] for c in "xyz"]) for i in (1, 2, 3)}
    scalars = {k: v for k, v in cols.items() if k[:1] != "d" and k not in ("x", "y", "z")}
    point_data = [_vtk_array("tube_radius", np.full(m, radius))]
    point_data += [_vtk_array(k, v) for k, v in scalars.items()]
    point_data += [_vtk_array(k, v, 3) for k, v in vectors.items()]
    numeric = {k: v for k, v in attrs.items() if isinstance(v, (int, float))}
    missing = [k for k, v in numeric.items() if not math.isfinite(v)]
    field = [_vtk_array(k, np.array([v])) for k, v in numeric.items() if k not in missing]
    if missing:
        field.append(_vtk_strings("missing", missing))
    text_attrs = {k: v for k, v in attrs.items() if k not in numeric}
    field += [_vtk_strings(k, [str(v)]) for k, v in text_attrs.items()]
    comment = escape(json.dumps(text_attrs, default=str)).replace("--", "- -")
    piece = (f'<Piece NumberOfPoints="{m}" NumberOfVerts="0" NumberOfLines="{1 if m else 0}"'
             ' NumberOfStrips="0" NumberOfPolys="0">')
    lines = ("<Lines>" + _vtk_array("connectivity", np.arange(m), dtype="<i8")
             + _vtk_array("offsets", np.array([m] if m else [], dtype=np.int64), dtype="<i8")
             + "</Lines>")
    xml = f"""<?xml version="1.0"?>
<!-- kirchtaylor rod: {comment} -->
<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian">
<PolyData>
<FieldData>{''.join(field)}</FieldData>
{piece}
<PointData Scalars="tube_radius" Vectors="d1">{''.join(point_data)}</PointData>
<Points>{_vtk_array("Points", xyz, 3)}</Points>
{lines}
</Piece>
</PolyData>
</VTKFile>
"""
    write_text(p, xml)


# --------------------------------------------------------------------------- indicators

#: unit of each array the indicator exports write.
INDICATOR_UNITS = {
    "theta": "rad", "p_theta": "scaled momentum", "fli": "1 (log of a tangent-vector norm)",
    "megno": "1", "lyapunov": "1/scaled length", "status": "", "s": "scaled length",
    "period_index": "strobe period k (s = k T)", "log_norm": "1 (log of a tangent-vector norm)",
    "fli_history": "1 (log of a tangent-vector norm)", "megno_history": "1",
    "final_theta": "rad", "final_p_theta": "scaled momentum", "steps": "Taylor steps",
    "orbit": "index",
}


def _indicator_attributes(result: Any) -> dict[str, Any]:
    prov = result.provenance
    return {**_rod_attributes(prov.rod()), "period": float(result.period),
            "n_periods": int(result.n_periods), "message": result.message,
            "units": "scaled units (see docs/guide.md)",
            "provenance": json.dumps(prov.to_dict(), default=str)}


def _indicator_target(path: Any, result: Any) -> tuple[Path, dict[str, Any], np.ndarray]:
    """An indicator export's checked path, its attributes and its status words."""
    p = check_path(path, (".csv", ".npz", ".h5", ".hdf5"))
    return p, _indicator_attributes(result), _check_status_words(result.status)


def _write_indicator_arrays(p: Path, arrays: dict[str, Any], attrs: dict[str, Any],
                            meta: dict[str, tuple[str, str]]) -> None:
    """An indicator result's arrays as ``.npz`` (units as JSON text) or ``.h5``/``.hdf5``
    (``meta``: units and axes per dataset), written under a temporary name and renamed."""
    if p.suffix.lower() == ".npz":
        write_with(p, lambda tmp: np.savez_compressed(
            tmp, **arrays, attributes=json.dumps(attrs),
            units=json.dumps({k: INDICATOR_UNITS[k] for k in arrays})))
    else:
        _write_h5(p, arrays, attrs, meta)  # (itself written under a temporary name)


def _check_status_words(status: Any) -> np.ndarray:
    return np.asarray(status).astype(str)


def save_indicator_map(imap: Any, path: Any) -> Path:
    """Write an `IndicatorMap` to ``.csv`` (``# key: value`` lines, then one row per cell:
    theta, p_theta, fli, megno, lyapunov, status), ``.npz`` or ``.h5``/``.hdf5`` (the axes
    and one (n_p_theta, n_theta) array per indicator), with the rod, ``n_periods``, the
    period, units and provenance; written under a temporary name and renamed.

    Raises
    ------
    TypeError
        If ``path`` is not a str or Path.
    ValueError
        For another suffix.
    """
    p, attrs, status = _indicator_target(path, imap)
    grids = {k: np.asarray(getattr(imap, k), dtype=float) for k in ("fli", "megno", "lyapunov")}
    suffix = p.suffix.lower()
    if suffix == ".csv":
        tt, pp = np.meshgrid(np.asarray(imap.theta, float), np.asarray(imap.p_theta, float))
        cols = {"theta": tt.ravel(), "p_theta": pp.ravel(),
                **{k: v.ravel() for k, v in grids.items()}}
        _write_csv(p, cols, attrs, INDICATOR_UNITS, {"status": status.ravel()})
        return p
    arrays: dict[str, Any] = {"theta": np.asarray(imap.theta, float),
                              "p_theta": np.asarray(imap.p_theta, float), **grids,
                              "status": status}
    cell = "(p_theta, theta) cell of the grid"
    _write_indicator_arrays(p, arrays, attrs, {
        "theta": ("rad", "(theta)"), "p_theta": ("scaled momentum", "(p_theta)"),
        **{k: (INDICATOR_UNITS[k], cell) for k in (*grids, "status")}})
    return p


def save_indicators(ci: Any, path: Any) -> Path:
    """Write `ChaosIndicators` to ``.npz`` or ``.h5``/``.hdf5`` (per-orbit arrays and the
    histories of shape (n, m) at ``s``), or ``.csv`` (the per-orbit table: orbit,
    lyapunov, fli, megno, final_theta, final_p_theta, steps, status), with the rod,
    units and provenance; written under a temporary name and renamed.

    Raises
    ------
    TypeError
        If ``path`` is not a str or Path.
    ValueError
        For another suffix.
    """
    p, attrs, status = _indicator_target(path, ci)
    fin = np.asarray(ci.final, dtype=float)
    per_orbit = {"lyapunov": np.asarray(ci.lyapunov, float), "fli": np.asarray(ci.fli, float),
                 "megno": np.asarray(ci.megno, float), "final_theta": fin[:, 0],
                 "final_p_theta": fin[:, 1], "steps": np.asarray(ci.steps, float)}
    suffix = p.suffix.lower()
    if suffix == ".csv":
        cols = {"orbit": np.arange(status.size, dtype=float), **per_orbit}
        _write_csv(p, cols, attrs, INDICATOR_UNITS, {"status": status})
        return p
    arrays: dict[str, Any] = {**per_orbit, "status": status,
                              "s": np.asarray(ci.s_history, float),
                              "period_index": np.asarray(ci.periods_history),
                              "log_norm": np.asarray(ci.log_norm, float),
                              "fli_history": np.asarray(ci.fli_history, float),
                              "megno_history": np.asarray(ci.megno_history, float)}
    hist = "(orbit, recorded period)"
    meta = {k: (INDICATOR_UNITS[k], "(orbit)") for k in (*per_orbit, "status")}
    meta |= {"s": (INDICATOR_UNITS["s"], "(recorded period)"),
             "period_index": (INDICATOR_UNITS["period_index"], "(recorded period)"),
             **{k: (INDICATOR_UNITS[k], hist)
                for k in ("log_norm", "fli_history", "megno_history")}}
    _write_indicator_arrays(p, arrays, attrs, meta)
    return p


def _xarray() -> Any:
    try:
        import xarray
    except ImportError as exc:  # pragma: no cover - xarray comes with the test extra
        raise ImportError("to_xarray() needs xarray: pip install 'kirchtaylor[xarray]'"
                          ) from exc
    return xarray


def _plain_attrs(attrs: dict[str, Any]) -> dict[str, Any]:
    # netCDF attributes take numbers and strings only
    return {k: (v if isinstance(v, (int, float, str)) else str(v)) for k, v in attrs.items()}


def indicator_map_dataset(imap: Any) -> Any:
    """An `IndicatorMap` as an ``xarray.Dataset``: ``fli``, ``megno``, ``lyapunov`` and
    ``status`` on ``(p_theta, theta)``, every variable with its ``units``."""
    xr = _xarray()
    dims = ("p_theta", "theta")
    data = {k: (dims, np.asarray(getattr(imap, k), dtype=float), {"units": INDICATOR_UNITS[k]})
            for k in ("fli", "megno", "lyapunov")}
    data["status"] = (dims, _check_status_words(imap.status), {})
    coords = {"theta": ("theta", np.asarray(imap.theta, float), {"units": "rad"}),
              "p_theta": ("p_theta", np.asarray(imap.p_theta, float),
                          {"units": "scaled momentum"})}
    return xr.Dataset(data, coords=coords, attrs=_plain_attrs(_indicator_attributes(imap)))


def indicators_dataset(ci: Any) -> Any:
    """`ChaosIndicators` as an ``xarray.Dataset``: per-orbit variables on ``orbit``, the
    histories on ``(orbit, period_index)`` with the coordinate ``s``."""
    xr = _xarray()
    fin = np.asarray(ci.final, dtype=float)
    n = fin.shape[0]
    per = {"lyapunov": ci.lyapunov, "fli": ci.fli, "megno": ci.megno,
           "final_theta": fin[:, 0], "final_p_theta": fin[:, 1], "steps": ci.steps}
    data: dict[str, Any] = {k: ("orbit", np.asarray(v, dtype=float),
                                {"units": INDICATOR_UNITS[k]}) for k, v in per.items()}
    data["status"] = ("orbit", _check_status_words(ci.status), {})
    hist = ("orbit", "period_index")
    for k in ("log_norm", "fli_history", "megno_history"):
        data[k] = (hist, np.asarray(getattr(ci, k), dtype=float), {"units": INDICATOR_UNITS[k]})
    coords = {"orbit": ("orbit", np.arange(n), {}),
              "period_index": ("period_index", np.asarray(ci.periods_history),
                               {"units": INDICATOR_UNITS["period_index"]}),
              "s": ("period_index", np.asarray(ci.s_history, float), {"units": "scaled length"})}
    return xr.Dataset(data, coords=coords, attrs=_plain_attrs(_indicator_attributes(ci)))
