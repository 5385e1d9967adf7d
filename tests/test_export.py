"""Files: Orbit.save / StrobeMap.save to CSV, NPZ, HDF5 and .vtp read back (arrays equal,
attributes present; the .vtp through VTK's own XML reader), and the run files' attributes
(per-dataset axes, compression, root attributes after a resume)."""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor.io.export import ORBIT_UNITS, orbit_arrays


@pytest.fixture(scope="module")
def rod() -> kt.Rod:
    return kt.Rod.paper(omega_ratio=0.92, alpha=0.1)


@pytest.fixture(scope="module")
def orb(rod: kt.Rod) -> kt.Orbit:
    return kt.orbit(rod, (2.2, 0.0), 100.0, 301)


def _csv(path: Path) -> tuple[dict[str, str], dict[str, np.ndarray]]:
    lines = path.read_text().splitlines()
    attrs = dict(ln[2:].split(": ", 1) for ln in lines if ln.startswith("# "))
    names = next(ln for ln in lines if not ln.startswith("#")).split(",")
    data = np.loadtxt(path, delimiter=",", comments="#", skiprows=len(attrs) + 1, ndmin=2)
    return attrs, dict(zip(names, data.T, strict=True))


def _rod_attrs_ok(attrs: dict, rod: kt.Rod) -> None:
    assert float(attrs["omega_ratio"]) == pytest.approx(0.92, rel=1e-12)
    assert float(attrs["alpha"]) == 0.1
    assert float(attrs["omega0"]) == pytest.approx(rod.omega0, rel=1e-15)
    prov = json.loads(attrs["provenance"])
    assert prov["p_phi"] == rod.params.p_phi and "heyoka" in prov


def test_orbit_csv_npz_h5_round_trip(tmp_path: Path, orb: kt.Orbit, rod: kt.Rod) -> None:
    cols = orbit_arrays(orb)
    assert {"s", "theta", "phi", "x", "curvature", "torsion", "twist", "writhe_along",
            "d1_x", "d3_z"} <= set(cols)
    attrs, got = _csv(orb.save(tmp_path / "o.csv"))
    _rod_attrs_ok(attrs, rod)
    assert json.loads(attrs["column_units"])["curvature"] == "1/scaled length"
    for k, v in cols.items():
        np.testing.assert_array_equal(got[k], v)  # %.17g round-trips doubles exactly
    z = np.load(orb.save(tmp_path / "o.npz"))
    _rod_attrs_ok(json.loads(str(z["attributes"])), rod)
    assert json.loads(str(z["units"])) == {k: ORBIT_UNITS[k] for k in cols}
    for k, v in cols.items():
        np.testing.assert_array_equal(z[k], v)
    with h5py.File(orb.save(tmp_path / "o.h5"), "r") as f:
        _rod_attrs_ok(dict(f.attrs), rod)
        assert f.attrs["status"] == "ok"
        assert float(f.attrs["writhe"]) == orb.writhe
        for k, v in cols.items():
            np.testing.assert_array_equal(f[k][()], v)
            assert f[k].compression == "gzip"
            assert f[k].attrs["units"] == ORBIT_UNITS[k]


def test_vtp_read_back_by_vtk(tmp_path: Path, orb: kt.Orbit) -> None:
    vtk_io = pytest.importorskip("vtkmodules.vtkIOXML")
    from vtkmodules.util.numpy_support import vtk_to_numpy

    path = orb.save(tmp_path / "rod.vtp")
    reader = vtk_io.vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    assert reader.GetErrorCode() == 0
    poly = reader.GetOutput()
    assert poly.GetNumberOfPoints() == orb.s.size and poly.GetNumberOfLines() == 1
    np.testing.assert_array_equal(vtk_to_numpy(poly.GetPoints().GetData()), orb.xyz)
    pd = poly.GetPointData()
    for i, name in enumerate(("d1", "d2", "d3")):
        np.testing.assert_array_equal(vtk_to_numpy(pd.GetArray(name)), orb.frame[:, i])
    r = vtk_to_numpy(pd.GetArray("tube_radius"))
    assert r.shape == (orb.s.size,) and np.all(r > 0)
    np.testing.assert_array_equal(vtk_to_numpy(pd.GetArray("twist")), orb.twist)
    fd = poly.GetFieldData()
    assert vtk_to_numpy(fd.GetArray("omega_ratio"))[0] == pytest.approx(0.92, rel=1e-12)
    assert vtk_to_numpy(fd.GetArray("writhe"))[0] == orb.writhe


def _read_vtp(path: Path):  # type: ignore[no-untyped-def]
    vtk_io = pytest.importorskip("vtkmodules.vtkIOXML")
    reader = vtk_io.vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    assert reader.GetErrorCode() == 0
    return reader.GetOutput()


ROD_KINDS = {
    "homogeneous": lambda: kt.Rod(kt.RodParameters()),
    "cosine": lambda: kt.Rod.paper(omega_ratio=0.92, alpha=0.1),
    "fourier": lambda: kt.Rod(kt.RodParameters(),
                              kt.FourierModulus(omega=0.2, cos_coeffs=(0.1, 0.05),
                                                sin_coeffs=(0.02,))),
}


@pytest.mark.parametrize("kind", list(ROD_KINDS))
def test_vtp_of_every_profile_reads_back_with_all_points(tmp_path: Path, kind: str) -> None:
    """Regression (issue 21): a homogeneous rod's field data held ASCII ``nan`` (omega,
    omega_ratio), and VTK's reader then read 0 points. Every column comes back exactly,
    the missing attributes are named, the present ones are there."""
    pytest.importorskip("vtkmodules.vtkIOXML")
    from vtkmodules.util.numpy_support import vtk_to_numpy

    rod = ROD_KINDS[kind]()
    o = kt.orbit(rod, (rod.theta0 + 0.1, 0.0), 60.0, 201)
    poly = _read_vtp(o.save(tmp_path / f"{kind}.vtp"))
    assert poly.GetNumberOfPoints() == o.s.size == 201 and poly.GetNumberOfLines() == 1
    assert poly.GetLines().GetNumberOfConnectivityIds() == 201
    np.testing.assert_array_equal(vtk_to_numpy(poly.GetPoints().GetData()), o.xyz)
    pd, cols = poly.GetPointData(), orbit_arrays(o)
    for name, v in cols.items():
        if name[:1] == "d" or name in ("x", "y", "z"):
            continue
        np.testing.assert_array_equal(vtk_to_numpy(pd.GetArray(name)), v, err_msg=name)
    for i, name in enumerate(("d1", "d2", "d3")):
        np.testing.assert_array_equal(vtk_to_numpy(pd.GetArray(name)), o.frame[:, i])
    fd = poly.GetFieldData()
    assert vtk_to_numpy(fd.GetArray("writhe"))[0] == o.writhe
    assert vtk_to_numpy(fd.GetArray("omega0"))[0] == rod.omega0
    assert fd.GetAbstractArray("profile").GetValue(0) == (
        "homogeneous" if rod.modulus is None else rod.modulus.kind)
    assert fd.GetAbstractArray("status").GetValue(0) == "ok"
    if kind == "homogeneous":
        assert fd.GetArray("omega") is None and fd.GetArray("omega_ratio") is None
        missing = fd.GetAbstractArray("missing")
        assert {missing.GetValue(i) for i in range(missing.GetNumberOfValues())} == {
            "omega", "omega_ratio"}
    else:
        assert vtk_to_numpy(fd.GetArray("omega"))[0] == rod.omega
        assert fd.GetAbstractArray("missing") is None


def test_vtp_keeps_non_finite_point_data(tmp_path: Path, orb: kt.Orbit) -> None:
    """NaN in a column (the torsion where the curvature vanishes) is written and read back
    as NaN, with every point still there."""
    from dataclasses import replace

    pytest.importorskip("vtkmodules.vtkIOXML")
    from vtkmodules.util.numpy_support import vtk_to_numpy

    bad = replace(orb, K=np.where(np.arange(orb.s.size) % 7 == 0, np.nan, orb.K))
    poly = _read_vtp(bad.save(tmp_path / "nan.vtp"))
    assert poly.GetNumberOfPoints() == orb.s.size
    np.testing.assert_array_equal(vtk_to_numpy(poly.GetPointData().GetArray("K")), bad.K)


def test_periodic_orbit_shape_saves(tmp_path: Path, rod: kt.Rod) -> None:
    po = kt.fixed_point(rod, (2.3, 0.0))
    o = po.shape(n_samples=51)
    with h5py.File(o.save(tmp_path / "po.hdf5"), "r") as f:
        np.testing.assert_array_equal(f["theta"][()], o.theta)
        assert f["theta"][0] == pytest.approx(float(po.theta), abs=0.0)


def test_strobe_map_round_trip(tmp_path: Path, rod: kt.Rod) -> None:
    sm = kt.strobe(rod, [[2.0, 0.0], [2.3, 0.0]], 4)
    attrs, got = _csv(sm.save(tmp_path / "m.csv"))
    _rod_attrs_ok(attrs, rod)
    np.testing.assert_array_equal(got["theta"].reshape(2, 5), sm.points[:, :, 0])
    z = np.load(sm.save(tmp_path / "m.npz"))
    np.testing.assert_array_equal(z["p_theta"], sm.points[:, :, 1])
    with h5py.File(sm.save(tmp_path / "m.h5"), "r") as f:
        _rod_attrs_ok(dict(f.attrs), rod)
        np.testing.assert_array_equal(f["theta"][()], sm.points[:, :, 0])
        np.testing.assert_array_equal(f["s"][()], sm.s)
        assert f["theta"].attrs["axes"].startswith("(orbit, strobe point")
        assert f.attrs["period"] == sm.period


def test_save_rejects_bad_paths(tmp_path: Path, orb: kt.Orbit) -> None:
    with pytest.raises(ValueError, match=r"path must end in one of .*o\.txt'"):
        orb.save(tmp_path / "o.txt")
    with pytest.raises(TypeError, match="path must be a str or Path"):
        orb.save(3)
    with pytest.raises(ValueError, match="path must end in"):
        kt.strobe(kt.Rod.paper(0.6), [[2.0, 0.0]], 1).save(tmp_path / "m.vtp")


def test_run_file_attributes_after_resume(tmp_path: Path) -> None:
    """Root attributes follow a resume (n_periods grows), tol is the type's epsilon for the
    default, every dataset says its axes, the series are compressed."""
    rod = kt.Rod.paper(omega_ratio=0.6)
    p = tmp_path / "s.h5"
    kt.run_strobe(p, rod, [[2.1, 0.0], [2.0, 0.0]], 4, chunk=2)
    kt.run_strobe(p, rod, [[2.1, 0.0], [2.0, 0.0]], 6, chunk=2, resume=True)
    q = tmp_path / "i.h5"
    kt.run_indicators(q, rod, [[2.1, 0.0]], 20, chunk=10)
    kt.run_indicators(q, rod, [[2.1, 0.0]], 30, resume=True)
    for path, n, series in ((p, 6, ("points",)), (q, 30, ("log_norm", "fli", "megno"))):
        with h5py.File(path, "r") as f:
            assert f.attrs["n_periods"] == n
            assert json.loads(f.attrs["settings"])["n_periods"] == n
            assert f.attrs["tol"] == np.finfo(float).eps
            assert json.loads(f.attrs["provenance"])["tol"] == np.finfo(float).eps
            for name in ("initial", *series):
                assert f[name].attrs["axes"].startswith("(")
                # the static arrays are compressed, the growing series not: a commit killed
                # mid-write must not damage earlier commits (see io/runfile.py)
                assert f[name].compression == ("gzip" if name == "initial" else None)
            assert f["state"].attrs["axes"]
    assert kt.load_strobe(p).points.shape == (2, 7, 2)


def test_tables_of_finite_rods_share_the_writers(tmp_path: Path) -> None:
    """`save_branch` and `save_equilibrium` go through `write_columns` as `Orbit.save` does:
    the .npz carries the units (a branch's did not), the formats agree with each other,
    and a .vtp needs a centreline."""
    from kirchtaylor.io.export import write_columns

    eq = kt.bvp(kt.Rod(kt.RodParameters(gamma0=1.3)), 4.0, kt.Tweezers(force=1.0),
                stability=False)
    br = kt.bvp_continuation(eq, "turns", [0.0, 0.6], stability=False, n_samples=11)
    _, cols = _csv(br.save(tmp_path / "b.csv"))
    with np.load(br.save(tmp_path / "b.npz")) as z:
        units = json.loads(str(z["units"]))
        assert set(units) == set(cols) and units["extension"] == "scaled length"
        assert units["value"] == "turns"  # the parameter's own unit
        for k, v in cols.items():
            assert np.array_equal(z[k], v), k
    from kirchtaylor.finite import files

    assert set(files._PARAMETER_UNITS) == set(kt.BVP_PARAMETERS)  # one for every parameter
    with h5py.File(eq.save(tmp_path / "e.h5")) as f, np.load(eq.save(tmp_path / "e.npz")) as z:
        assert all(np.array_equal(f[k][()], z[k]) for k in f)
    with pytest.raises(ValueError, match="path: t.vtp is a .vtp file"):
        write_columns(tmp_path / "t.vtp", {"a": np.zeros(2)}, {}, {"a": "1"}, "(i)")
