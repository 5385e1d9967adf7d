"""Computer-assisted proofs of periodic orbits (kt.certify, kt.enclose_strobe).

Cheap cases only (omega = 1.6 and 2.0 omega0, about a second each); the full cases are in
validation/certify.py.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import kirchtaylor as kt

pytest.importorskip("flint")
hy = pytest.importorskip("heyoka")


@pytest.fixture(scope="module")
def centre16() -> kt.PeriodicOrbit:
    return kt.fixed_point(kt.Rod.paper(omega_ratio=1.6), (2.0218, 0.0))


@pytest.fixture(scope="module")
def cert16(centre16: kt.PeriodicOrbit) -> kt.Certificate:
    return kt.certify(centre16)


def test_island_centre_proved_elliptic(centre16: kt.PeriodicOrbit,
                                       cert16: kt.Certificate) -> None:
    c = cert16
    assert c.proved and c.ok and c.status == "proved", c.message
    assert c.width <= 1e-10
    assert c.stability == "elliptic"
    lo, hi = c.trace
    assert -2 < lo <= centre16.trace <= hi < 2
    assert hi - lo < 1e-6
    # the Newton solution in quadruple precision is the orbit the box holds
    po128 = kt.fixed_point(centre16.rod, (centre16.theta, 0.0), fp_type=hy.real128)
    assert c.contains(po128.theta, po128.p_theta)
    assert np.all(c.enclosure[..., 0] >= c.boxes[..., 0])
    assert np.all(c.enclosure[..., 1] <= c.boxes[..., 1])
    assert any("elliptic" in claim for claim in c.claims)
    assert c.elapsed > 0 and c.steps > 0 and len(c.log) >= 4
    assert c.provenance["python-flint"]


def test_flip_orbit_proved_outside_minus_two() -> None:
    po = kt.fixed_point(kt.Rod.paper(omega_ratio=2.0), (2.0313, 0.0))
    c = kt.certify(po)
    assert c.proved, c.message
    assert c.stability == "flip"
    assert c.trace[1] < -2 and c.trace[0] <= po.trace <= c.trace[1]


def test_shifted_box_fails(centre16: kt.PeriodicOrbit) -> None:
    th = float(centre16.theta)
    box = ((th + 1e-6, th + 1.2e-6), (-1e-7, 1e-7))
    c = kt.certify(centre16, box=box)
    assert not c.proved and c.status == "krawczyk_failed"
    assert c.box == box and c.stability is None
    assert not c.contains(centre16.theta, centre16.p_theta)


def test_wide_parameter_ball_fails(centre16: kt.PeriodicOrbit) -> None:
    c = kt.certify(centre16, param_radius={"alpha": 1e-3}, radius=1e-9)
    assert not c.proved and c.status == "krawczyk_failed", c.message


def test_not_converged_and_unsupported(centre16: kt.PeriodicOrbit) -> None:
    bad = dataclasses.replace(centre16, converged=False, message="max iterations")
    c = kt.certify(bad)
    assert not c.proved and c.status == "not_converged"
    assert "max iterations" in c.message
    # Fourier profiles are certified since issue 23 (tests/test_sequence.py); a rod without
    # a period is what remains unsupported
    rod = kt.Rod(centre16.rod.params)
    c = kt.certify(dataclasses.replace(centre16, rod=rod))
    assert not c.proved and c.status == "unsupported" and "homogeneous" in c.message.lower()


def test_bad_arguments(centre16: kt.PeriodicOrbit) -> None:
    with pytest.raises(TypeError, match="po must be a PeriodicOrbit"):
        kt.certify((2.0, 0.0))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="radius must be positive"):
        kt.certify(centre16, radius=0.0)
    with pytest.raises(ValueError, match="box must be"):
        kt.certify(centre16, box=((2.1, 2.0), (0.0, 1.0)))
    with pytest.raises(ValueError, match="param_radius keys"):
        kt.certify(centre16, param_radius={"gamma": 1e-9})
    with pytest.raises(ValueError, match="method must be one of"):
        kt.certify(centre16, method="qr")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="taylor_order must be"):
        kt.enclose_strobe(centre16.rod, (2.0, 0.0), taylor_order=2)
    with pytest.raises(ValueError, match="radius must be non-negative"):
        kt.enclose_strobe(centre16.rod, (2.0, 0.0), radius=-1.0)


def _bare_real128_strobe(rod: kt.Rod, x: np.ndarray) -> np.ndarray:
    """P(x) by a heyoka real128 integrator of our own over T = 2 pi / omega of the double
    omega (independent of kirchtaylor's drivers)."""
    r128 = hy.real128
    th, p = hy.make_vars("th", "p")
    e = 1.0 + r128(rod.modulus.alpha) * hy.cos(r128(rod.modulus.omega) * hy.time)
    a, b, f = (r128(v) for v in (rod.params.p_psi, rod.params.p_phi, rod.params.force))
    c, s = hy.cos(th), hy.sin(th)
    ta = hy.taylor_adaptive([(th, p / e), (p, f * s - (a - b * c) * (b - a * c) / (e * s**3))],
                            [r128(float(v)) for v in x], fp_type=r128)
    pi = r128("3.14159265358979323846264338327950288")
    ta.propagate_until(2 * pi / r128(rod.modulus.omega))
    return ta.state


def test_enclosure_holds_real128_strobe_points() -> None:
    rod = kt.Rod.paper(omega_ratio=1.6)
    rng = np.random.default_rng(15)
    starts = np.c_[rng.uniform(1.5, 2.5, 3), rng.uniform(-0.02, 0.02, 3)]
    for x in starts:
        enc = kt.enclose_strobe(rod, x)
        assert enc.ok, enc.message
        assert enc.width < 1e-18
        assert enc.contains(*_bare_real128_strobe(rod, x))
        # kt.strobe's own real128 point too (before the doubles were converted exactly to
        # real128 it lay 1e-16 away, outside)
        sm = kt.strobe(rod, x[None], 1, fp_type=hy.real128, tol=1e-32)
        assert enc.contains(*sm.points[0, 1])


def test_lohner_narrower_than_direct() -> None:
    rod = kt.Rod.paper(omega_ratio=1.6)
    w = {m: kt.enclose_strobe(rod, (2.0218, 0.0), steps=24, method=m).width
         for m in kt.WRAPPING_METHODS}
    assert w["lohner"] < w["direct"]
    assert all(v < 1e-18 for v in w.values())


def test_cli_certify(capsys: pytest.CaptureFixture[str]) -> None:
    from kirchtaylor.cli import main

    rc = main(["certify", "--omega-ratio", "1.6", "--theta-min", "1.9", "--theta-max", "2.2"])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "proved 1 of 1" in out and "elliptic" in out


def test_cli_certify_bad_input(capsys: pytest.CaptureFixture[str]) -> None:
    from kirchtaylor.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["certify", "--order", "0"])
    assert exc.value.code == 2
    assert "positive integer" in capsys.readouterr().err


def test_cached_certificate_matching(tmp_path: Path, cert16: kt.Certificate,
                                     centre16: kt.PeriodicOrbit) -> None:
    import json

    from kirchtaylor.interval.certify import cached_certificates, match_certificate

    entry = {"omega_ratio": 1.6, "order": 1, "proved": True, "box": [list(b) for b in
                                                                       cert16.box],
             "provenance": cert16.provenance}
    path = tmp_path / "cache.json"
    path.write_text(json.dumps({"certificates": [entry]}, default=str))
    entries = cached_certificates(path)
    assert match_certificate(entries, centre16.rod, centre16) is not None
    other = kt.fixed_point(centre16.rod, (2.788, 0.0))  # the other island centre
    assert match_certificate(entries, centre16.rod, other) is None
    assert match_certificate(entries, kt.Rod.paper(omega_ratio=1.0), centre16) is None
    assert cached_certificates(tmp_path / "missing.json") == []
