"""Profiles from samples and DNA sequences (issue 23, items 1, 4 and 6): the Fourier fit,
the shipped Olson 1998 table against the numbers of its source, user tables, the Chebyshev
harmonics against the direct ones and the oscillators against both, and bad input."""

from __future__ import annotations

import csv
import math
from dataclasses import replace
from functools import partialmethod
from pathlib import Path

import heyoka as hy
import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor.engine import compiled
from kirchtaylor.engine.fp import resolve_fp

DATA = Path(kt.__file__).parent / "model" / "data" / "olson1998.csv"
PARAMS = ("tilt", "roll", "twist", "shift", "slide", "rise")


# --- from_samples -------------------------------------------------------------------------

@pytest.mark.parametrize("m", [7, 8])
def test_all_harmonics_interpolate_the_samples(m: int) -> None:
    """Kept whole, the series passes through every sample (normalised by the mean)."""
    v = np.random.default_rng(m).uniform(0.5, 2.0, m)
    mod = kt.FourierModulus.from_samples(v, omega=0.7)
    assert mod.n_harmonics == m // 2
    s = np.arange(m) * mod.period / m
    np.testing.assert_allclose(mod(s), v / v.mean(), rtol=0, atol=1e-14)
    assert mod.fit is not None and mod.fit.max_error < 1e-14
    assert mod.fit.variance_kept == pytest.approx(1.0)
    assert mod.fit.mean == pytest.approx(v.mean())


def test_one_sampled_harmonic_reproduces_the_cosine_orbit() -> None:
    """Eight samples of 1 + alpha cos(omega s) give the CosineModulus back, and its orbit to
    round-off."""
    rod_c = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    w = rod_c.omega
    m = 8
    mod = kt.FourierModulus.from_samples(1 + 0.1 * np.cos(2 * np.pi * np.arange(m) / m), w, 1)
    assert mod.cos_coeffs[0] == pytest.approx(0.1, abs=1e-15)
    assert abs(mod.sin_coeffs[0]) < 1e-15
    rod_f = kt.Rod(rod_c.params, mod)
    oc = kt.orbit(rod_c, (2.0, 0.0), 5 * rod_c.period, 101)
    of = kt.orbit(rod_f, (2.0, 0.0), 5 * rod_c.period, 101)
    np.testing.assert_allclose(of.theta, oc.theta, rtol=0, atol=1e-12)
    np.testing.assert_allclose(of.xyz, oc.xyz, rtol=0, atol=1e-11)


def test_a_step_profile_converges_in_mean_square() -> None:
    """A square wave sampled finely: the rms error at the samples falls like n^-1/2 as
    harmonics are added (Gibbs keeps the largest error near 9% of the jump)."""
    m = 512
    v = np.where(np.arange(m) < m // 2, 1.3, 0.7)
    errs = [kt.FourierModulus.from_samples(v, 1.0, n).fit.rms_error for n in (8, 32, 128)]
    assert errs[0] > errs[1] > errs[2]
    assert errs[0] / errs[2] == pytest.approx(4.0, rel=0.15)  # sqrt(128/8)


def test_scaled_profile_is_the_homotopy_to_the_helix() -> None:
    mod = kt.FourierModulus(omega=0.5, cos_coeffs=(0.2, 0.1), sin_coeffs=(0.0, 0.05))
    s = np.linspace(0, 10, 7)
    np.testing.assert_allclose(mod.scaled(0.25)(s) - 1, 0.25 * (mod(s) - 1), atol=1e-15)
    assert mod.scaled(0.0).min_modulus == 1.0


@pytest.mark.parametrize("values, match", [
    ([1.0], "at least 2"), ([[1.0, 2.0]], "1-D"), ([1.0, -1.0], "positive"),
    ([1.0, 0.0], "positive"), ([1.0, math.nan], "finite"), ("ab", "numbers"),
])
def test_from_samples_refuses_bad_values(values: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        kt.FourierModulus.from_samples(values, 1.0)


def test_from_samples_refuses_bad_harmonics_and_omega() -> None:
    with pytest.raises(ValueError, match="n_harmonics"):
        kt.FourierModulus.from_samples([1.0, 2.0, 3.0], 1.0, 2)
    with pytest.raises(ValueError, match="omega"):
        kt.FourierModulus.from_samples([1.0, 2.0], -1.0)
    with pytest.raises(ValueError, match="keep more harmonics"):
        kt.FourierModulus.from_samples([10.0] + [1.0] * 7, 1.0, 1)


# --- the shipped table ------------------------------------------------------------------------

def _rows() -> dict[str, dict[str, float]]:
    lines = [ln for ln in DATA.read_text().splitlines() if ln and not ln.startswith("#")]
    return {r["step"]: {k: float(v) for k, v in r.items() if k != "step"}
            for r in csv.DictReader(lines)}


def test_the_data_file_cites_the_paper_and_holds_16_steps() -> None:
    text = DATA.read_text()
    assert "Proc. Natl. Acad. Sci. USA 95(19), 11163-11168 (1998)" in text
    assert "kT/deg^2" in text
    rows = _rows()
    assert sorted(rows) == sorted(a + b for a in "ACGT" for b in "ACGT")
    # the values of the source (emDNA's ForceConstants_Olson1998.h), spot-checked
    assert rows["AA"]["F_tilt_tilt"] == 0.1 and rows["CG"]["F_rise_rise"] == 14.164
    assert rows["TA"]["roll0"] == 3.3 and rows["GC"]["rise0"] == 3.40


def test_the_table_is_a_consistent_set_of_force_constants() -> None:
    """Each matrix is symmetric positive definite, and a step read on the other strand
    (its reverse complement) has the same constants with tilt and shift (the axes that
    reverse) changing sign in their couplings."""
    rows = _rows()
    flip = np.diag([-1, 1, 1, -1, 1, 1])
    comp = str.maketrans("ACGT", "TGCA")
    for step, r in rows.items():
        f = np.array([[r[f"F_{a}_{b}"] for b in PARAMS] for a in PARAMS])
        assert np.array_equal(f, f.T)
        assert np.linalg.eigvalsh(f).min() > 0
        other = rows[step.translate(comp)[::-1]]
        g = np.array([[other[f"F_{a}_{b}"] for b in PARAMS] for a in PARAMS])
        np.testing.assert_array_equal(flip @ f @ flip, g)


def test_the_unit_of_the_force_constants_from_emdna_ideal_dna(tmp_path: Path) -> None:
    """emDNA's isotropic IdealDNA model (tilt = roll = 0.0427, rise 3.4 A) is stated there to
    have a 47.7 nm bending persistence length: read in this table's format, it does."""
    names = [f"F_{a}_{b}" for a in PARAMS for b in PARAMS]
    diag = {"tilt": 0.0427, "roll": 0.0427, "twist": 0.0597, "shift": 20.0, "slide": 20.0,
            "rise": 20.0}
    vals = [diag[a] if a == b else 0.0 for a in PARAMS for b in PARAMS]
    path = tmp_path / "ideal.csv"
    path.write_text("step,rise0," + ",".join(names) + "\n"
                    + "".join(f"{a}{b},3.4," + ",".join(map(str, vals)) + "\n"
                              for a in "ACGT" for b in "ACGT"))
    for rule in kt.model.sequence.BENDING_RULES:
        t = kt.load_table(path, bending=rule)
        assert t.stiffness["GC"] == pytest.approx(47.7, abs=0.05)
        assert t.unit == "nm"


def test_olson_persistence_lengths() -> None:
    """The steps' bending persistence lengths: tens of nm, TA the softest step and AG/CT
    among the stiffest (as in Olson et al. 1998, where the pyrimidine-purine steps are the
    most deformable)."""
    t = kt.load_table("olson1998")
    b = t.stiffness
    assert min(b, key=b.get) == "TA"
    assert max(b, key=b.get) in ("AG", "CT")
    arith, harm = t.mean_persistence_nm()
    assert 40 < harm < arith < 100
    assert kt.load_table(bending="block").stiffness["TA"] > b["TA"]  # fewer free modes


# --- sequences --------------------------------------------------------------------------------

def test_ca_repeat() -> None:
    """(CA)n: two steps, CA and AC; the profile is one harmonic of amplitude
    (B_AC - B_CA)/(B_AC + B_CA) and period 2 rises."""
    t = kt.load_table()
    steps = kt.sequence_steps("ca")
    assert steps.steps == ("CA", "AC") and steps.repeat == "CA"
    b_ca, b_ac = t.stiffness["CA"], t.stiffness["AC"]
    mod = kt.sequence_profile("CA")
    assert mod.n_harmonics == 1
    assert mod.cos_coeffs[0] == pytest.approx((b_ca - b_ac) / (b_ca + b_ac), rel=1e-14)
    u = kt.Units.dna()
    rise = (_rows()["CA"]["rise0"] + _rows()["AC"]["rise0"]) / 2 / 10
    assert mod.period * u.length_nm == pytest.approx(2 * rise, rel=1e-14)
    # E at the two steps is B/<B>
    np.testing.assert_allclose(mod(np.array([0.0, mod.period / 2])),
                               [2 * b_ca / (b_ca + b_ac), 2 * b_ac / (b_ca + b_ac)], atol=1e-15)


def test_user_tables_dinucleotide_and_trinucleotide(tmp_path: Path) -> None:
    """A user's dinucleotide table with one step of each complementary pair (the other
    strand fills in), and a trinucleotide table; no rise: the units' 0.34 nm."""
    di = tmp_path / "di.csv"
    unique = ["AA", "AC", "AG", "AT", "CA", "CC", "CG", "GA", "GC", "TA"]
    di.write_text("# my table\nstep,stiffness\n"
                  + "".join(f"{s},{i + 1}\n" for i, s in enumerate(unique)))
    st = kt.sequence_steps("TTGG", di)   # TT <- AA, TG <- CA, GG <- CC, GT <- AC
    np.testing.assert_array_equal(st.stiffness, [1, 5, 6, 2])
    assert st.rise_nm == 0.34 and st.table.unit == "as given" and st.persistence_nm is None
    u = kt.Units(length_nm=0.5, force_pN=100.0)
    assert kt.sequence_steps("ACGTA", di, units=u).omega == pytest.approx(
        2 * np.pi * 0.5 / (5 * 0.34))
    tri = tmp_path / "tri.csv"
    tri.write_text("step,stiffness,rise_nm\n" + "".join(
        f"{a}{b}{c},{1 + 'ACGT'.index(b)},0.33\n" for a in "ACGT" for b in "ACGT" for c in "ACGT"))
    st3 = kt.sequence_steps("AACG", tri)
    assert st3.steps == ("GAA", "AAC", "ACG", "CGA")
    np.testing.assert_array_equal(st3.stiffness, [1, 1, 2, 3])
    assert st3.rise_nm == 0.33


@pytest.mark.parametrize("repeat, match", [
    ("CAX", "'X' at position 2"), ("", "empty"), ("  ", "empty"), ("A", "at least 2"),
    ("CA-T", "'-' at position 2"),
])
def test_bad_repeats(repeat: str, match: str) -> None:
    with pytest.raises(ValueError, match=f"repeat.*{match}|{match}"):
        kt.sequence_profile(repeat)


def test_bad_repeat_type_and_copies() -> None:
    with pytest.raises(TypeError, match="repeat"):
        kt.sequence_profile(42)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="copies"):
        kt.sequence_profile("CA", copies=0)
    with pytest.raises(TypeError, match="units"):
        kt.sequence_profile("CA", units=0.3)  # type: ignore[arg-type]


@pytest.mark.parametrize("body, match", [
    ("step,stiffness\nAA,1\nCC,2\n", "no entry for the steps"),
    ("step,stiffness\nAA,1\nAC,-2\n", "must be positive"),
    ("step,stiffness\nAA,1\nAC,0\n", "must be positive"),
    ("step,stiffness\nAX,1\n", "not a dinucleotide"),
    ("step,stiffness\nAA,1\nACG,1\n", "mixes entries"),
    ("step,other\nAA,1\n", "needs a 'stiffness' column"),
    ("stiffness\n1\n", "'step' column"),
    ("step,stiffness\nAA,soft\n", "not a number"),
])
def test_bad_tables(tmp_path: Path, body: str, match: str) -> None:
    path = tmp_path / "t.csv"
    path.write_text(body)
    with pytest.raises(ValueError, match=match):
        kt.sequence_profile("AACA", path)


def test_unknown_table_name() -> None:
    with pytest.raises(ValueError, match="table must be one of"):
        kt.sequence_profile("CA", "gromiha2000")
    with pytest.raises(ValueError, match="bending"):
        kt.load_table(bending="mean")


# --- item 4: the harmonics from one oscillator pair ------------------------------------------

def test_chebyshev_harmonics_agree_with_numpy_at_100() -> None:
    """E(s) and dE/ds as compiled by heyoka (Chebyshev recurrence) against numpy's cos and
    sin of k omega s, for 100 harmonics."""
    n = 100
    rng = np.random.default_rng(7)
    c, d = rng.normal(0, 0.3 / n, n), rng.normal(0, 0.3 / n, n)
    mod = kt.FourierModulus(omega=0.37, cos_coeffs=tuple(c), sin_coeffs=tuple(d))
    x = hy.make_vars("x")
    e, de = mod.expressions([hy.expression(v) for v in mod.values], x)
    f = hy.cfunc([e, de], [x], compact_mode=True)
    # |k omega s| < 800: numpy's own reference then carries phases good to ~1e-13
    s = rng.uniform(-20, 20, 257)
    out = f(s[None, :])
    k = np.arange(1, n + 1)
    scale_e = np.sum(np.abs(c) + np.abs(d))
    scale_de = mod.omega * np.sum(k * (np.abs(c) + np.abs(d)))
    np.testing.assert_allclose(out[0], mod(s), rtol=0, atol=1e-13 * scale_e)
    np.testing.assert_allclose(out[1], mod.derivative(s), rtol=0, atol=1e-13 * scale_de)


def test_chebyshev_orbit_matches_the_direct_representation(monkeypatch: pytest.MonkeyPatch
                                                         ) -> None:
    """At 12 harmonics the integrator built from the Chebyshev recurrence and the one built
    from a cos/sin pair per harmonic (the representation before) give the same strobe
    point to round-off over 5 periods (the "map" system: the variational ones derive from
    the same right-hand side)."""
    rng = np.random.default_rng(12)
    n = 12
    base = kt.Rod.paper(omega_ratio=0.7)
    mod = kt.FourierModulus(omega=base.omega, cos_coeffs=tuple(rng.normal(0, 0.02, n)),
                            sin_coeffs=tuple(rng.normal(0, 0.02, n)))
    rod = kt.Rod(base.params, mod)
    # the recurrence, not the oscillators the package now uses (see below)
    spec = replace(compiled.spec_for(rod, "map", resolve_fp(float), None), oscillators=False)
    assert not spec.compact
    pars = compiled.pack_pars(rod, rod.omega)

    def run() -> np.ndarray:
        ta = compiled._build(spec)
        ta.state[:] = [2.0, 0.01]
        ta.pars[:] = pars
        ta.propagate_until(5 * rod.period)
        return np.array(ta.state)

    cheb = run()
    original = kt.FourierModulus.expressions
    monkeypatch.setattr(kt.FourierModulus, "expressions",
                        partialmethod(original, method="direct"))
    direct = run()
    np.testing.assert_allclose(cheb, direct, rtol=0, atol=1e-12 * np.abs(direct).max())


def test_many_harmonics_compile_in_compact_mode(monkeypatch: pytest.MonkeyPatch) -> None:
    big = kt.FourierModulus(omega=1.0, cos_coeffs=(0.01,) * (compiled.COMPACT_HARMONICS + 1))
    small = kt.FourierModulus(omega=1.0, cos_coeffs=(0.01,) * compiled.COMPACT_HARMONICS)
    fp = resolve_fp(float)
    spec = compiled.spec_for(kt.Rod(modulus=big), "map", fp, None)
    assert spec.compact
    assert not compiled.spec_for(kt.Rod(modulus=small), "map", fp, None).compact
    # the mode is part of the cache key: a spec made after the threshold moved is another
    # integrator, and the first keeps its mode
    monkeypatch.setattr(compiled, "COMPACT_HARMONICS", 10**6)
    later = compiled.spec_for(kt.Rod(modulus=big), "map", fp, None)
    assert not later.compact and later != spec
    assert spec.compact


def test_oscillators_carry_the_harmonics_above_the_threshold(monkeypatch: pytest.MonkeyPatch
                                                             ) -> None:
    fp = resolve_fp(float)
    monkeypatch.setattr(compiled, "OSCILLATOR_HARMONICS", 16)
    big = kt.Rod(modulus=kt.FourierModulus(omega=1.0, cos_coeffs=(0.01,) * 17))
    small = kt.Rod(modulus=kt.FourierModulus(omega=1.0, cos_coeffs=(0.01,) * 16))
    for kind in ("map", "var", "tangent", "shape"):
        assert compiled.spec_for(big, kind, fp, None).oscillators, kind
        assert not compiled.spec_for(small, kind, fp, None).oscillators, kind
    monkeypatch.undo()
    assert compiled.spec_for(small, "map", fp, None).oscillators  # the package: all sizes
    # the parameter-variational systems differentiate in the profile's parameters, which
    # the oscillators carry in their start values: those keep the Chebyshev recurrence
    assert not compiled.spec_for(big, "param-var", fp, None).oscillators
    assert not compiled.spec_for(kt.Rod.paper(), "map", fp, None).oscillators


def test_oscillator_state_is_the_profile() -> None:
    """E = 1 + sum u_k and E' = sum (-k omega) v_k from the oscillators' start values
    against the profile's own numpy E and dE/ds, at scattered arc lengths, one per lane."""
    from kirchtaylor.model.equations import N_FIXED_PARS, oscillator_pars, oscillator_state

    rng = np.random.default_rng(5)
    n = 40
    mod = kt.FourierModulus(omega=0.83, cos_coeffs=tuple(rng.normal(0, 0.2 / n, n)),
                            sin_coeffs=tuple(rng.normal(0, 0.2 / n, n)), amplitude=0.7)
    rod = kt.Rod(kt.Rod.paper().params, mod)
    s = rng.uniform(-30, 30, 8)
    pars = np.repeat(np.array(compiled.pack_pars(rod, 1.0))[:, None], s.size, axis=1)
    full = oscillator_pars(pars, n, N_FIXED_PARS + 2 + 2 * n)
    state = oscillator_state(full, n, s)
    assert state.shape == (2 * n, s.size)
    k = np.arange(1, n + 1)[:, None]
    np.testing.assert_allclose(full[-2 * n : -n], -k * mod.omega * np.ones_like(s), rtol=1e-15)
    np.testing.assert_allclose(1 + state[:n].sum(0), mod(s), rtol=0, atol=1e-14)
    de = (full[-2 * n : -n] * state[n:]).sum(0)
    np.testing.assert_allclose(de, mod.derivative(s), rtol=0, atol=1e-13)


def test_oscillators_give_todays_results_at_12_harmonics(monkeypatch: pytest.MonkeyPatch
                                                         ) -> None:
    """A 12-harmonic profile (sines, cosines, an amplitude) with its harmonics carried as
    oscillators gives the strobe points (a SIMD batch and a single orbit), the fixed point
    and its monodromy matrix, the Lyapunov run (the tangent system) and the shape of an
    orbit that the Chebyshev recurrence gives, to round-off. Both compile in compact mode
    here (as above `COMPACT_HARMONICS`), so the representation is the only difference."""
    rng = np.random.default_rng(12)
    n = 12
    base = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    k = np.arange(1, n + 1)
    mod = kt.FourierModulus(omega=base.omega, cos_coeffs=tuple(rng.normal(0, 0.1, n) / k**2),
                            sin_coeffs=tuple(rng.normal(0, 0.1, n) / k**2), amplitude=0.9)
    rod = kt.Rod(base.params, mod)
    ini = np.column_stack([np.linspace(1.8, 2.2, 9), np.zeros(9)])

    def run(oscillators: bool) -> dict[str, np.ndarray]:
        import threading

        # fresh caches: the compiled integrators depend on the two thresholds patched here
        monkeypatch.setattr(compiled, "_CACHE", {})
        monkeypatch.setattr(compiled, "_LOCAL", threading.local())
        monkeypatch.setattr(compiled, "COMPACT_HARMONICS", 0)
        monkeypatch.setattr(compiled, "OSCILLATOR_HARMONICS", 0 if oscillators else 10**6)
        sm = kt.strobe(rod, ini, 10)
        one = kt.strobe(rod, ini[4:5], 10)
        po = kt.fixed_point(rod, (base.theta0, 0.0))
        ly = kt.lyapunov(rod, ini[:3], 10)
        o = kt.orbit(rod, (2.0, 0.0), 2 * mod.period, n_samples=41)
        assert sm.ok and one.ok and po.converged and ly.ok and o.ok
        return {"batch": sm.points, "single": one.points,
                "fixed point": np.array([po.theta, po.p_theta]), "monodromy": po.monodromy,
                "lyapunov": np.column_stack([ly.lyapunov, ly.final.reshape(3, -1)]),
                "orbit": np.column_stack([o.theta, o.p_theta, o.psi, o.xyz])}

    osc = run(True)
    assert compiled.spec_for(rod, "map", resolve_fp(float), None).oscillators
    cheb = run(False)
    for key, ref in cheb.items():
        assert osc[key].shape == ref.shape, key
        np.testing.assert_allclose(osc[key], ref, rtol=0, atol=1e-13 * max(1.0, np.abs(ref).max()),
                                   err_msg=key)


# --- the command ------------------------------------------------------------------------------

def test_sequence_command_writes_its_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                           ) -> None:
    from kirchtaylor.cli import main

    out = tmp_path / "ca"
    assert main(["sequence", "CA", "--periods", "3", "--out", str(out)]) == 0
    for name in ("profile.csv", "harmonics.csv", "orbit.npz", "rod_nm.csv", "sequence.png",
                 "report.md"):
        assert (out / name).is_file(), name
    report = (out / "report.md").read_text()
    assert "Helix-born orbit: ok" in report and "Gromiha" in report
    import json

    data = np.load(out / "orbit.npz")
    attrs = json.loads(str(data["attributes"]))
    assert json.loads(attrs["physical_units"])["length_nm"] == pytest.approx(0.37629, abs=1e-5)
    np.testing.assert_allclose(data["z_nm"], data["z"] * 0.3762877814322162, rtol=1e-12)
    rows = list(csv.reader((out / "rod_nm.csv").read_text().splitlines()[1:]))
    assert rows[0][:4] == ["s_nm", "x_nm", "y_nm", "z_nm"] and float(rows[1][0]) == 0.0


@pytest.mark.parametrize("argv, match", [
    (["sequence", "CAX"], "repeat must hold only the letters A, C, G, T"),
    (["sequence", "A"], "at least 2 bases"),
    (["sequence", "CA", "--table", "nowhere.csv"], "table must be one of"),
    (["sequence", "CA", "--force-pN", "-3"], "--force-pN"),
])
def test_sequence_command_bad_input(argv: list[str], match: str, tmp_path: Path,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    from kirchtaylor.cli import main

    argv = [*argv, "--out", str(tmp_path / "x")]
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own refusal (a bad option value)
        code = int(exc.code or 0)
    assert code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert match in err.strip().splitlines()[-1]  # one line says what is wrong


# --- item 3: continuation in the amplitude, loci and certificates of Fourier profiles -------

def test_amplitude_branch_from_the_helix_meets_helix_born() -> None:
    """An (A)5N5 profile (not even): the pseudo-arclength branch in "amplitude" from the
    helix and the natural-parameter path of helix_born end on the same orbit; a search of
    the even (CA)n profile marks that orbit."""
    rod = kt.Rod(modulus=kt.sequence_profile("AAAAACTGCG"))
    assert not rod.is_even
    br = kt.continuation(rod, (rod.theta0, 0.0), np.linspace(0.0, 1.0, 11),
                         parameter="amplitude")
    assert br.ok and br.parameter == "amplitude"
    assert br.values[0] == 0.0 and br.values[-1] == pytest.approx(1.0)
    assert br.theta[0] == pytest.approx(rod.theta0, abs=1e-12)
    born = kt.helix_born(rod)
    assert born.ok and born.amplitude[0] == 0.0 and born.amplitude[-1] == 1.0
    assert abs(float(born.orbit.theta) - br.theta[-1]) < 1e-9
    ca = kt.Rod(modulus=kt.sequence_profile("CA"))
    fps = kt.find_fixed_points(ca, theta_range=(0.3, 2.8), n_grid=200)
    mark = fps.helix_born()
    assert mark is not None and mark in fps
    assert abs(float(mark.theta) - float(kt.helix_born(ca).orbit.theta)) < 1e-10


def test_amplitude_locus_of_one_harmonic_is_the_alpha_locus() -> None:
    """E = 1 + a (0.1 cos w s) is the cosine profile with alpha = 0.1 a: the period-doubling
    locus near 2 omega0 continued in the amplitude passes where the one in alpha does."""
    rod_c = kt.Rod.paper(1.9, 0.1)
    rod_f = kt.Rod(rod_c.params, kt.FourierModulus(omega=rod_c.omega, cos_coeffs=(0.1,)))
    pd_c = kt.continuation(rod_c, 2.03, [1.9, 2.1], max_step=0.01).period_doublings[0]
    pd_f = kt.continuation(rod_f, 2.03, [1.9, 2.1], max_step=0.01).period_doublings[0]
    assert abs(pd_c.omega_ratio - pd_f.omega_ratio) < 1e-12
    loc_c = kt.locus(pd_c, "alpha", (0.02, 0.12), omega_range=(1.5, 2.5), max_step=0.03)
    loc_f = kt.locus(pd_f, "amplitude", (0.2, 1.2), omega_range=(1.5, 2.5), max_step=0.3)
    assert loc_c.ok and loc_f.ok, (loc_c.message, loc_f.message)
    (w_c, th_c, _), = loc_c.at(0.05)
    (w_f, th_f, _), = loc_f.at(0.5)
    assert abs(w_c - w_f) < 1e-10 and abs(th_c - th_f) < 1e-9


def test_amplitude_is_refused_where_it_does_not_apply() -> None:
    with pytest.raises(ValueError, match="amplitude.*FourierModulus"):
        kt.continuation(kt.Rod.paper(0.6), 2.0, [0.0, 1.0], parameter="amplitude")
    rod = kt.Rod(modulus=kt.FourierModulus(omega=0.2, cos_coeffs=(0.5,)))
    with pytest.raises(ValueError, match="amplitude"):
        kt.continuation(rod, rod.theta0, [0.0, 3.0], parameter="amplitude")  # E < 0 at 2


def test_certify_a_sequence_profile() -> None:
    """The rigorous integrator takes Fourier profiles: the helix-born orbit of (A)5N5
    (5 harmonics, not even) is proved, in a box holding the Newton point."""
    pytest.importorskip("flint")
    born = kt.helix_born(kt.Rod(modulus=kt.sequence_profile("AAAAACTGCG")))
    cert = kt.certify(born.orbit)
    assert cert.proved, cert.message
    lo, hi = cert.box[0]
    assert lo <= float(born.orbit.theta) <= hi and hi - lo < 1e-10
    assert cert.stability == born.orbit.stability
