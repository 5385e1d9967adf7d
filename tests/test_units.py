"""Physical units (issue 23, item 2): the conversions both ways, the DNA recipe of the units
page, what files record, and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

import kirchtaylor as kt


def test_dna_units_give_the_units_page_numbers() -> None:
    """20 pN on the inferred scaled force and B = kT x 50 nm: L = 0.376 nm, F_unit = 1451 pN
    (the recipe of docs/units.md, and of issue 23)."""
    u = kt.Units.dna(persistence_nm=50.0, force_pN=20.0, kT_pN_nm=4.11)
    assert u.length_nm == pytest.approx(0.376, abs=5e-4)
    assert u.force_pN == pytest.approx(1451, abs=0.5)
    # what went in comes back out
    assert u.persistence_nm == pytest.approx(50.0, rel=1e-14)
    assert u.force(kt.RodParameters().force) == pytest.approx(20.0, rel=1e-14)
    assert u.bending_pN_nm2 == pytest.approx(4.11 * 50.0, rel=1e-14)


def test_round_trips_are_exact_to_round_off() -> None:
    u = kt.Units.dna(persistence_nm=47.0, force_pN=7.5)
    x = np.random.default_rng(3).uniform(-1e3, 1e3, 1000)
    eps = np.finfo(float).eps
    pairs = [(u.length, u.length_scaled), (u.force, u.force_scaled),
             (u.moment, u.moment_scaled), (u.curvature, u.curvature_scaled),
             (u.length_bp, u.bp_scaled)]
    for there, back in pairs:
        np.testing.assert_allclose(back(there(x)), x, rtol=4 * eps, atol=0)
        np.testing.assert_allclose(there(back(x)), x, rtol=4 * eps, atol=0)
        assert isinstance(there(2.0), float)
    assert u.bp_scaled(1) == pytest.approx(u.bp, rel=eps)
    assert u.length(u.bp) == pytest.approx(0.34, rel=eps)


def test_from_a_length_and_a_force() -> None:
    u = kt.Units(length_nm=2.0, force_pN=3.0)
    assert u.moment_pN_nm == 6.0 and u.bending_pN_nm2 == 12.0
    assert u.persistence_nm == pytest.approx(12.0 / 4.11)
    assert kt.Units.from_dict(u.to_dict()) == u


def test_a_helix_in_nanometres() -> None:
    """The homogeneous helix's radius and curvature: kappa r = sin^2(theta0) in any units,
    and one converts by L, the other by 1/L."""
    params = kt.RodParameters()
    u = kt.Units.dna()
    h = kt.homogeneous.helix(params)
    r_nm, k_nm = u.length(h.radius), u.curvature(h.curvature)
    assert r_nm * k_nm == pytest.approx(math.sin(h.theta0) ** 2, rel=1e-12)
    o = kt.orbit(kt.Rod(params), (h.theta0, 0.0), 50.0, 201)
    phys = u.orbit(o)
    assert phys["xyz_nm"].shape == (201, 3)
    np.testing.assert_allclose(phys["s_nm"][-1], 50.0 * u.length_nm, rtol=1e-14)
    np.testing.assert_allclose(phys["curvature_per_nm"][5:-5], k_nm, rtol=1e-6)


@pytest.mark.parametrize("field", ["length_nm", "force_pN", "kT_pN_nm", "rise_nm"])
@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_units_that_are_not_positive_are_refused(field: str, bad: float) -> None:
    kw = {"length_nm": 1.0, "force_pN": 1.0, field: bad}
    with pytest.raises(ValueError, match=field):
        kt.Units(**kw)


@pytest.mark.parametrize("name", ["persistence_nm", "force_pN", "kT_pN_nm", "scaled_force"])
def test_dna_units_refuse_bad_numbers(name: str) -> None:
    with pytest.raises(ValueError, match=name):
        kt.Units.dna(**{name: -2.0})
    with pytest.raises(TypeError, match=name):
        kt.Units.dna(**{name: "50"})


@pytest.mark.parametrize("suffix", [".csv", ".npz", ".h5"])
def test_saved_orbits_record_their_units(tmp_path, suffix: str) -> None:
    """Orbit.save(path, units=...) writes the rod in nm beside the scaled columns and the
    units as an attribute, read back equal."""
    import json

    u = kt.Units.dna(persistence_nm=45.0, force_pN=12.0)
    o = kt.orbit(kt.Rod.paper(0.6), (2.0, 0.0), 20.0, 51)
    p = o.save(tmp_path / f"rod{suffix}", units=u)
    if suffix == ".npz":
        data = np.load(p)
        attrs = json.loads(str(data["attributes"]))
        x_nm, x = data["x_nm"], data["x"]
        assert json.loads(str(data["units"]))["x_nm"] == "nm"
    elif suffix == ".h5":
        import h5py

        with h5py.File(p) as f:
            attrs = dict(f.attrs)
            x_nm, x = f["x_nm"][()], f["x"][()]
            assert f["curvature_per_nm"].attrs["units"] == "1/nm"
    else:
        lines = p.read_text().splitlines()
        attrs = {ln[2:].split(": ", 1)[0]: ln[2:].split(": ", 1)[1]
                 for ln in lines if ln.startswith("# ")}
        i = next(i for i, ln in enumerate(lines) if not ln.startswith("#"))
        header = lines[i].split(",")
        data = np.array([[float(v) for v in ln.split(",")] for ln in lines[i + 1:]])
        x_nm, x = data[:, header.index("x_nm")], data[:, header.index("x")]
    assert kt.Units.from_dict(json.loads(attrs["physical_units"])) == u
    np.testing.assert_allclose(x_nm, x * u.length_nm, rtol=1e-15)
