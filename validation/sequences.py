"""DNA tandem repeats to rods (issue 23): units, the Olson 1998 table, sampled profiles, and
three repeats from sequence to helix-born orbit.

* Units: `kt.Units.dna` against the recipe of the units page (20 pN and 50 nm give 0.376 nm
  and 1451 pN), round trips, the paper's parameters both ways.
* The table: each step's bending persistence length from the Olson et al. (1998) force
  constants; their means beside the accepted ~50 nm for DNA; the unit of the constants
  checked on emDNA's IdealDNA model, whose persistence length (47.7 nm) emDNA states; the
  range of E = B/<B> beside the paper's alpha = 0.66 (which comes from another table).
* `FourierModulus.from_samples`: a sampled cosine reproduces the `CosineModulus` orbit to
  round-off; a step profile's Fourier error against the number of harmonics.
* Three repeats, (CA)n, an (A)5N5 repeat and a 171-bp repeat (synthetic: a seeded random
  sequence, no published satellite is claimed): the profile, the harmonic/resonance table,
  the helix-born orbit (`kt.helix_born`), its max |theta - theta0| and its rod in nm, with
  the time each took; the orbit's periodicity checked by a plain integration of the rod (a
  different system from the variational one Newton's method uses), reached again by
  pseudo-arclength continuation in "amplitude" (`kt.continuation`), for the even (CA)n
  profile found by the symmetric search, and for the repeats of up to 5 harmonics
  certified in ball arithmetic (`kt.certify`).
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

import numpy as np

import kirchtaylor as kt

from ._common import Report, figure

NAME = "sequences"
EPS = float(np.finfo(float).eps)
#: A synthetic 171-bp repeat (the length of the human alpha-satellite monomer; the bases
#: are drawn at random with a fixed seed, not taken from any published sequence).
SYNTHETIC_171 = "".join(np.random.default_rng(1998).choice(list("ACGT"), 171))
REPEATS = (("(CA)n", "CA"), ("(A)5N5", "AAAAACTGCG"), ("171-bp synthetic", SYNTHETIC_171))


def _units(rep: Report) -> None:
    u = kt.Units.dna(persistence_nm=50.0, force_pN=20.0, kT_pN_nm=4.11)
    params = kt.RodParameters()
    rep.heading("Units")
    rep.check("Units.dna(50 nm, 20 pN): length unit 0.376 nm, force unit 1451 pN (units page)",
              abs(u.length_nm - 0.376) < 5e-4 and abs(u.force_pN - 1451) < 0.5,
              f"{u.length_nm:.6f} nm, {u.force_pN:.3f} pN")
    x = np.random.default_rng(0).uniform(-1e4, 1e4, 10_000)
    worst = max(float(np.max(np.abs(back(there(x)) / x - 1))) for there, back in (
        (u.length, u.length_scaled), (u.force, u.force_scaled), (u.moment, u.moment_scaled),
        (u.curvature, u.curvature_scaled), (u.length_bp, u.bp_scaled)))
    rep.check("round trips scaled -> physical -> scaled exact to 2 ulp", worst <= 2 * EPS,
              f"largest relative change {worst:.2e} ({worst / EPS:.1f} ulp) over 10^4 values")
    h = kt.homogeneous.helix(params)
    rod = kt.Rod(params)
    rows = [
        ("P_psi", params.p_psi, f"{u.moment(params.p_psi):.2f} pN nm"),
        ("P_phi", params.p_phi, f"{u.moment(params.p_phi):.2f} pN nm"),
        ("F (the paper's '20 pN')", params.force, f"{u.force(params.force):.6g} pN"),
        ("20 pN read back", u.force_scaled(20.0), "20 pN"),
        ("helix radius", h.radius, f"{u.length(h.radius):.4f} nm"),
        ("helix pitch", h.pitch, f"{u.length(h.pitch):.4f} nm"),
        ("omega0 (rad per unit length)", rod.omega0, f"{u.curvature(rod.omega0):.4f} rad/nm"),
        ("2 pi / omega0 (oscillation wavelength)", 2 * math.pi / rod.omega0,
         f"{u.length(2 * math.pi / rod.omega0):.3f} nm = "
         f"{u.length_bp(2 * math.pi / rod.omega0):.2f} bp"),
        ("one base-pair step (0.34 nm)", u.bp, "0.34 nm"),
    ]
    rep.para(f"`kt.Units.dna()`: {u.describe()}. The paper's parameters both ways:")
    rep.table(["quantity", "scaled", "physical"], [(a, f"{b:.8g}", c) for a, b, c in rows])


def _table(rep: Report, tmp: Any) -> tuple[float, float]:
    rep.heading("The Olson et al. (1998) table")
    marg = kt.load_table("olson1998")
    block = kt.load_table("olson1998", bending="block")
    names = sorted(marg.stiffness)
    rows = [(s, f"{marg.stiffness[s]:.2f}", f"{block.stiffness[s]:.2f}",
             f"{marg.rise_nm[s]:.3f}" if marg.rise_nm else "") for s in names]
    rep.para("Bending persistence length B/kT of each dinucleotide step (nm): 'marginal'"
             " inverts the whole 6x6 force-constant matrix (every other step parameter free,"
             " the package's default), 'block' the tilt-roll block alone; B/kT = 2 rise /"
             " (var tilt + var roll), angles in radians (see the data file).")
    rep.table(["step", "marginal (nm)", "block (nm)", "rise (nm)"], rows)
    a_m, h_m = marg.mean_persistence_nm()
    a_b, h_b = block.mean_persistence_nm()
    rep.para(f"Means over the 16 steps (a random sequence): marginal {a_m:.1f} nm"
             f" (arithmetic), {h_m:.1f} nm (harmonic: the long-scale persistence length of a"
             f" chain whose steps' bending compliances add); block {a_b:.1f} / {h_b:.1f} nm."
             " The accepted average for DNA is about 50 nm: the table's marginal means are"
             f" {h_m / 50 - 1:+.0%} (harmonic) and {a_m / 50 - 1:+.0%} (arithmetic) off it."
             " They are larger, as expected of force constants from the spread of step"
             " parameters in crystal complexes alone, which leaves out the static bends of"
             " the intrinsic (rest) roll and tilt that also shorten the measured persistence"
             " length. The package normalises E = B/<B>, so only ratios enter the rod; the"
             " mean sets the unit of length through `Units.dna(persistence_nm=...)`.")
    rep.check("mean persistence length of the table within a factor 2 of 50 nm",
              25 < h_m < 100 and 25 < a_m < 100, f"harmonic {h_m:.1f}, arithmetic {a_m:.1f} nm")
    # the unit of the constants: emDNA's IdealDNA (isotropic 0.0427 kT/deg^2, rise 3.4 A)
    params = ("tilt", "roll", "twist", "shift", "slide", "rise")
    diag = dict(zip(params, (0.0427, 0.0427, 0.0597, 20.0, 20.0, 20.0), strict=True))
    cols = [f"F_{a}_{b}" for a in params for b in params]
    vals = [str(diag[a] if a == b else 0.0) for a in params for b in params]
    path = tmp / "ideal.csv"
    path.write_text("step,rise0," + ",".join(cols) + "\n" + "".join(
        f"{x}{y},3.4," + ",".join(vals) + "\n" for x in "ACGT" for y in "ACGT"))
    ideal = kt.load_table(path).stiffness["AA"]
    rep.check("unit of the force constants: emDNA's IdealDNA model gives its stated 47.7 nm",
              abs(ideal - 47.7) < 0.05, f"{ideal:.3f} nm")
    b = np.array(list(marg.stiffness.values()))
    amp = (b.max() - b.min()) / (b.max() + b.min())
    rep.para(f"Range: the softest step ({min(marg.stiffness, key=marg.stiffness.get)},"
             f" {b.min():.1f} nm) and the stiffest ({max(marg.stiffness, key=marg.stiffness.get)},"
             f" {b.max():.1f} nm) give at most (max - min)/(max + min) = {amp:.3f} for a"
             " repeat alternating the two; a real repeat's E = B/<B> varies less (table"
             " below). The paper's alpha = 0.66 comes from Gromiha's (2000) trinucleotide"
             " Young's-modulus table, not available here and not reconstructed: this table"
             f" does not give an amplitude comparable to 0.66 (at most {amp:.2f}).")
    return h_m, amp


def _samples(rep: Report, quick: bool) -> None:
    rep.heading("Profiles from samples")
    rod_c = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    m = 16
    mod = kt.FourierModulus.from_samples(
        1 + 0.1 * np.cos(2 * np.pi * np.arange(m) / m), rod_c.omega)
    rod_f = kt.Rod(rod_c.params, mod)
    n_per = 5 if quick else 20
    oc = kt.orbit(rod_c, (2.0, 0.0), n_per * rod_c.period, 401)
    of = kt.orbit(rod_f, (2.0, 0.0), n_per * rod_c.period, 401)
    d_th = float(np.max(np.abs(of.theta - oc.theta)))
    d_x = float(np.max(np.abs(of.xyz - oc.xyz)))
    rep.check(f"16 samples of 1 + 0.1 cos: the orbit of the sampled profile ({mod.n_harmonics}"
              f" harmonics) equals the CosineModulus orbit over {n_per} periods to 1e-11",
              d_th < 1e-11 and d_x < 1e-10,
              f"max |d theta| {d_th:.2e}, max |d x| {d_x:.2e}; higher coefficients"
              f" {max(map(abs, mod.cos_coeffs[1:] + mod.sin_coeffs)):.1e}")
    fine = 1024
    step = np.where(np.arange(fine) < fine // 2, 1.3, 0.7)
    rows, rms = [], []
    for n in (4, 8, 16, 32, 64, 128, 256, 512):
        fit = kt.FourierModulus.from_samples(step, 1.0, n).fit
        assert fit is not None
        rows.append((n, f"{fit.rms_error:.4e}", f"{fit.max_error:.4f}",
                     f"{fit.variance_kept:.6f}"))
        rms.append(fit.rms_error)
    rep.para(f"A step profile (E = 1.3 on half the period, 0.7 on the other) sampled at {fine}"
             " points: the error of the truncated series at the samples against the number"
             " of harmonics. The rms error falls like n^-1/2 (the square wave's coefficients"
             " fall like 1/k); the largest error stays near the jump (Gibbs) until every"
             " harmonic is kept.")
    rep.table(["harmonics", "rms error", "max error", "variance kept"], rows)
    slope = np.polyfit(np.log([4, 8, 16, 32, 64, 128, 256]), np.log(rms[:-1]), 1)[0]
    rep.check("step profile: rms error ~ n^-1/2 (fitted exponent within 0.1), 0 at n = m/2",
              abs(slope + 0.5) < 0.1 and rms[-1] < 1e-14,
              f"exponent {slope:.3f}, rms at 512 harmonics {rms[-1]:.1e}")


def _repeat(rep: Report, label: str, repeat: str, axes: Any, quick: bool) -> list[Any]:
    t0 = time.perf_counter()
    units = kt.Units.dna()
    st = kt.sequence_steps(repeat, units=units)
    mod = st.modulus()
    rod = kt.Rod(modulus=mod)
    t_prof = time.perf_counter() - t0
    table = kt.resonance_table(rod)
    # the largest harmonics, and any within 10% of a root of the chart
    top = sorted(table, key=lambda r: -r.amplitude)[:6]
    top += [r for r in table if abs(r.distance) < 0.1 and r not in top]
    t1 = time.perf_counter()
    born = kt.helix_born(rod)
    t_born = time.perf_counter() - t1
    row: list[Any] = [label, st.n_steps, mod.n_harmonics, f"{st.period_nm:.3f}",
                      f"{rod.omega_ratio:.4g}",
                      f"{st.relative.min():.3f}-{st.relative.max():.3f}"]
    rep.heading(f"{label}: {repeat if len(repeat) <= 40 else repeat[:40] + '...'}", 3)
    rep.para(f"{st.n_steps} steps, {mod.n_harmonics} harmonics, period {st.period_nm:.3f} nm ="
             f" {mod.period:.5g} scaled, omega/omega0 = {rod.omega_ratio:.5g}; E at the steps"
             f" {st.relative.min():.3f} to {st.relative.max():.3f}; the repeat's own"
             f" persistence length {st.persistence_nm:.1f} nm. The largest harmonics, and any"
             " within 10% of a root, beside the nearest root of the chart:")
    rep.table(["k", "amplitude", "k omega/omega0", "nearest root", "relative distance"],
              [(r.k, f"{r.amplitude:.4f}", f"{r.ratio:.4f}", f"{r.kind} {r.root:.4g}",
                f"{r.distance:+.3f}") for r in sorted(top, key=lambda r: r.k)])
    ax = axes[0]
    s = np.arange(st.n_steps) * mod.period / st.n_steps
    fine = np.linspace(0, mod.period, 20 * st.n_steps + 1)
    ax.plot(units.length(s), st.relative, ".", ms=3, color="k", label="steps")
    ax.plot(units.length(fine), mod(fine), lw=0.8, label=f"{mod.n_harmonics} harmonics")
    ax.set(xlabel="s (nm)", ylabel="E", title=f"{label}: profile")
    ax.legend(fontsize=6)
    rep.check(f"{label}: the series through every step (all harmonics kept)",
              mod.fit is not None and mod.fit.max_error < 1e-12,
              f"max error {mod.fit.max_error if mod.fit else float('nan'):.1e}")
    if born.orbit is None:
        rep.check(f"{label}: helix-born orbit reached amplitude 1", False, born.message)
        return row + ["-", "-", "-", f"{t_prof:.2f}", f"{t_born:.1f}"]
    po = born.orbit
    n_per = max(1, int(np.ceil(100.0 / st.period_nm)))
    if quick:
        n_per = min(n_per, 3)
    t2 = time.perf_counter()
    o = kt.orbit(rod, (float(po.theta), float(po.p_theta)), n_per * mod.period,
                 min(20_001, max(401, 60 * n_per * mod.n_harmonics + 1)))
    one = kt.orbit(rod, (float(po.theta), float(po.p_theta)), mod.period, 2)
    t_orb = time.perf_counter() - t2
    closure = float(np.hypot(one.theta[-1] - po.theta, one.p_theta[-1] - po.p_theta))
    rep.check(f"{label}: helix-born orbit periodic in a plain integration of the rod (the"
              " shape system) to 1e-9", closure < 1e-9, f"|x(T) - x(0)| = {closure:.1e}")
    dev = o.max_deviation(rod.theta0)
    phys = units.orbit(o)
    ext = np.ptp(phys["xyz_nm"], axis=0)
    rep.para(f"Helix-born orbit ({len(born.amplitude)} amplitudes from 0 to 1,"
             f" {t_born:.1f} s): theta = {float(po.theta):.8f}, P_theta ="
             f" {float(po.p_theta):.2e}, trace {po.trace:.5f} ({po.stability});"
             f" max |theta - theta0| = {dev:.4g} rad over {n_per} periods"
             f" ({units.length(o.s[-1]):.1f} nm of rod, extent {ext[0]:.1f} x {ext[1]:.1f} x"
             f" {ext[2]:.1f} nm).")
    t3 = time.perf_counter()
    br = kt.continuation(rod, (rod.theta0, 0.0), np.linspace(0.0, 1.0, 11),
                         parameter="amplitude")
    t_br = time.perf_counter() - t3
    # the symmetric (even-profile) path steps past the end of the range; the full 2-D path
    # stops on it: where it does not, theta at amplitude 1 is a cubic through the 4 nearest
    # branch points (steps ~0.01: an interpolation error well below 1e-7)
    if br.ok and br.values[-1] == 1.0:
        th1, how, bound = float(br.theta[-1]), "its last point", 1e-9
    elif br.ok:
        near = np.argsort(np.abs(br.values - 1.0))[:4]
        th1 = float(np.polyval(np.polyfit(br.values[near], br.theta[near], 3), 1.0))
        how, bound = "a cubic through its 4 points nearest amplitude 1", 1e-7
    else:
        th1, how, bound = math.nan, "", 0.0
    gap = abs(th1 - float(po.theta)) if br.ok else math.inf
    rep.check(f"{label}: pseudo-arclength continuation in 'amplitude' from the helix reaches"
              f" the helix-born orbit (a second method) to {bound:g}", br.ok and gap < bound,
              f"{br.status}, {how}: |d theta| = {gap:.1e}, {len(br.values)} points,"
              f" {t_br:.1f} s")
    if rod.is_even:
        fps = kt.find_fixed_points(rod, theta_range=(0.3, 2.8), n_grid=300)
        mark = fps.helix_born()
        rep.check(f"{label}: the symmetric search finds the helix-born orbit and marks it",
                  mark is not None and abs(float(mark.theta) - float(po.theta)) < 1e-8,
                  f"{len(fps)} orbits: " + ", ".join(f"{float(p.theta):.5f}" for p in fps))
    if mod.n_harmonics <= 5 and not quick:
        t4 = time.perf_counter()
        cert = kt.certify(po)
        lo, hi = cert.box[0]
        rep.check(f"{label}: the helix-born orbit certified in ball arithmetic (kt.certify)",
                  cert.proved and lo <= float(po.theta) <= hi,
                  f"{cert.message} ({time.perf_counter() - t4:.1f} s)")
    ax = axes[1]
    ax.plot(phys["s_nm"], o.theta - rod.theta0, lw=0.7)
    ax.set(xlabel="s (nm)", ylabel="theta - theta0", title=f"{label}: helix-born orbit")
    ax = axes[2]
    ax.plot(phys["xyz_nm"][:, 0], phys["xyz_nm"][:, 2], lw=0.7)
    ax.set(xlabel="x (nm)", ylabel="z (nm)", title=f"{label}: rod (x, z)")
    ax.set_aspect("equal", adjustable="datalim")
    return row + [f"{dev:.4g}", f"{ext[0]:.1f} x {ext[1]:.1f} x {ext[2]:.1f}",
                  f"{po.stability}", f"{t_prof:.2f}", f"{t_born + t_orb:.1f}"]


def main(quick: bool = False) -> int:
    import tempfile
    from pathlib import Path

    rep = Report(
        NAME, "DNA repeats: units, the Olson 1998 table, sampled profiles, three rods",
        "`kt.Units` against the units page's recipe and round trips; the Olson et al. (1998)"
        " force constants (as carried by nicocvn/emDNA) against the accepted ~50 nm"
        " persistence length and emDNA's stated IdealDNA persistence length; sampled"
        " profiles against `CosineModulus` orbits and the Fourier error of a step profile;"
        " three repeats from sequence to the helix-born orbit and its rod in nm, each orbit"
        " checked by a plain integration and, when the profile is even, by the symmetric"
        " search.", quick=quick)
    _units(rep)
    with tempfile.TemporaryDirectory() as tmp:
        _table(rep, Path(tmp))
    _samples(rep, quick)
    rep.heading("Three repeats")
    repeats = REPEATS[:1] if quick else REPEATS
    fig = figure(figsize=(11, 3.2 * len(repeats)))
    rows = []
    for i, (label, seq) in enumerate(repeats):
        axes = [fig.add_subplot(len(repeats), 3, 3 * i + j + 1) for j in range(3)]
        rows.append(_repeat(rep, label, seq, axes, quick))
    fig.tight_layout()
    rep.heading("Summary of the repeats")
    rep.table(["repeat", "steps", "harmonics", "period (nm)", "omega/omega0", "E range",
               "max |theta - theta0|", "rod extent (nm)", "stability", "profile (s)",
               "orbits (s)"], rows,
              caption="Times are wall seconds on a shared machine (a cold compilation of the"
              " variational system is most of the first orbit's time).")
    if quick:
        rep.notice("quick: (CA)n only, its orbit cut to 3 periods")
    return rep.write(fig)


if __name__ == "__main__":
    sys.exit(main("--quick" in sys.argv))

