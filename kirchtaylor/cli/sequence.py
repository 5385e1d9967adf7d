"""``kirchtaylor sequence``: a DNA tandem repeat to its stiffness profile, the resonances of
its harmonics, the orbit born from the helix and that rod in nanometres."""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path
from typing import Any

import numpy as np

from .args import count, positive


def add_parsers(sub: Any) -> None:
    p = sub.add_parser(
        "sequence", help="a DNA tandem repeat: its profile, resonances and rod in nm",
        description="Read a tandem repeat step by step through a stiffness table, expand"
        " E(s) = B(s)/<B> in its Fourier series, list each harmonic beside the nearest"
        " resonance of the chart, continue the helix to the profile (the helix-born orbit)"
        " and write that rod in nm. Files: profile.csv, harmonics.csv, orbit.npz,"
        " rod_nm.csv, sequence.png, report.md in --out.")
    p.add_argument("repeat", help="the repeat unit over A, C, G, T (e.g. CA)")
    p.add_argument("--copies", type=count, default=1,
                   help="copies of the unit in one period of the profile")
    p.add_argument("--table", default="olson1998",
                   help="a shipped table (olson1998) or a CSV file (see the tutorial)")
    p.add_argument("--bending", choices=("marginal", "block"), default="marginal",
                   help="how force constants give a step's bending stiffness")
    p.add_argument("--force-pN", type=positive, default=20.0, dest="force_pN",
                   help="the force the scaled force stands for, pN (default 20)")
    p.add_argument("--persistence-nm", type=positive, default=50.0, dest="persistence_nm",
                   help="the mean bending persistence length, nm (default 50)")
    p.add_argument("--harmonics", type=count, default=None,
                   help="harmonics kept (default: all the repeat's steps resolve)")
    p.add_argument("--periods", type=count, default=None,
                   help="periods of the rod written (default: the fewest that make 100 nm)")
    p.add_argument("--out", default="sequence-out", help="output folder")
    p.set_defaults(func=_sequence)


def _sequence(args: argparse.Namespace) -> int:
    from ..maps.orbit import orbit
    from ..model.rod import Rod
    from ..model.sequence import sequence_steps
    from ..model.units import Units
    from ..periodic.chart import resonance_table
    from ..periodic.fixed_points import helix_born
    from ..present.figures import figure, save

    t0 = time.perf_counter()
    units = Units.dna(persistence_nm=args.persistence_nm, force_pN=args.force_pN)
    steps = sequence_steps(args.repeat, args.table, units=units, bending=args.bending,
                           copies=args.copies)
    mod = steps.modulus(args.harmonics)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rod = Rod(modulus=mod)
    fit = mod.fit
    assert fit is not None
    s_steps = np.arange(steps.n_steps) * mod.period / steps.n_steps
    with open(out / "profile.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["step", "entry", "s_nm", "stiffness", "E_step", "E_series"])
        for j, (name, b, e, es) in enumerate(zip(steps.steps, steps.stiffness, steps.relative,
                                                 mod(s_steps), strict=True)):
            w.writerow([j, name, f"{units.length(s_steps[j]):.6f}", f"{b:.8g}", f"{e:.10f}",
                        f"{es:.10f}"])
    table = resonance_table(rod)
    with open(out / "harmonics.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["k", "amplitude", "k_omega_over_omega0", "nearest_root_kind",
                    "nearest_root", "relative_distance"])
        for r in table:
            w.writerow([r.k, f"{r.amplitude:.6g}", f"{r.ratio:.6g}", r.kind, f"{r.root:.6g}",
                        f"{r.distance:+.4g}"])
    t_profile = time.perf_counter() - t0
    born = helix_born(rod)
    t_born = time.perf_counter() - t0 - t_profile
    lines = [f"# kirchtaylor sequence {steps.repeat}" + (f" x {args.copies}" if args.copies > 1
                                                         else ""), "",
             f"- table: {steps.table.name} ({steps.table.source}); bending rule"
             f" {args.bending}",
             f"- {steps.n_steps} steps, rise {steps.rise_nm:.4f} nm per step, period"
             f" {steps.period_nm:.4f} nm = {mod.period:.6g} scaled",
             f"- units: {units.describe()}",
             f"- E at the steps: {steps.relative.min():.4f} to {steps.relative.max():.4f}"
             f" (amplitude (max - min)/2 = {np.ptp(steps.relative) / 2:.4f}; the paper's alpha"
             " = 0.66 is from another table, Gromiha 2000)",
             f"- {mod.n_harmonics} harmonics kept, max error at the steps {fit.max_error:.3g},"
             f" variance kept {fit.variance_kept:.6f}",
             f"- omega = {mod.omega:.6g} (scaled), omega/omega0 = {rod.omega_ratio:.6g}"]
    if steps.persistence_nm is not None:
        lines.append(f"- the repeat's bending persistence length from the table:"
                     f" {steps.persistence_nm:.2f} nm (harmonic mean of its steps); the"
                     f" rod's is set to {args.persistence_nm:g} nm by --persistence-nm")
    lines += ["", "| k | amplitude | k omega/omega0 | nearest root | distance |",
              "| --- | --- | --- | --- | --- |"]
    shown = sorted(table, key=lambda r: -r.amplitude)[:10]
    lines += [f"| {r.k} | {r.amplitude:.4g} | {r.ratio:.4g} | {r.kind} {r.root:.4g} |"
              f" {r.distance:+.3g} |" for r in sorted(shown, key=lambda r: r.k)]
    if len(table) > len(shown):
        lines.append(f"\n(the 10 largest of {len(table)} harmonics; all in harmonics.csv)")
    lines += ["", f"Helix-born orbit: {born.status}, {born.message}"
              f" ({len(born.amplitude)} amplitudes, {t_born:.1f} s)."]
    code = 0
    fig = figure(figsize=(10, 3.6))
    ax = fig.add_subplot(1, 3, 1)
    fine = np.linspace(0, mod.period, 40 * steps.n_steps + 1)
    ax.step(units.length(np.r_[s_steps, mod.period]), np.r_[steps.relative, steps.relative[0]],
            where="mid", color="0.6", lw=1, label="steps (table)")
    ax.plot(units.length(fine), mod(fine), lw=1, label=f"{mod.n_harmonics} harmonics")
    ax.plot(units.length(s_steps), steps.relative, ".", ms=3, color="k")
    ax.set(xlabel="s (nm)", ylabel="E = B/<B>", title=f"profile of {steps.repeat[:24]}"
           + ("..." if len(steps.repeat) > 24 else ""))
    ax.legend(fontsize=7)
    if args.periods is None:
        args.periods = max(1, int(np.ceil(100.0 / steps.period_nm)))
    if born.orbit is not None:
        po = born.orbit
        o = orbit(rod, (float(po.theta), float(po.p_theta)), args.periods * mod.period,
                  min(20_001, max(401, 60 * args.periods * mod.n_harmonics + 1)))
        dev = o.max_deviation(rod.theta0)
        phys = units.orbit(o)
        o.save(out / "orbit.npz", units=units)  # every column, the rod in nm, the units
        with open(out / "rod_nm.csv", "w", newline="") as fh:
            fh.write(f"# {units.describe()}\n")
            w = csv.writer(fh)
            w.writerow(["s_nm", "x_nm", "y_nm", "z_nm", "theta", "curvature_per_nm"])
            for row in zip(phys["s_nm"], *phys["xyz_nm"].T, phys["theta"],
                           phys["curvature_per_nm"], strict=True):
                w.writerow([f"{v:.8g}" for v in row])
        ext = np.ptp(phys["xyz_nm"], axis=0)
        lines += [f"theta = {float(po.theta):.8f}, P_theta = {float(po.p_theta):.3e},"
                  f" trace {po.trace:.6f} ({po.stability}); max |theta - theta0| over"
                  f" {args.periods} periods: {dev:.4g} rad (theta0 = {rod.theta0:.6f}).",
                  f"The rod over {args.periods} periods ({units.length(o.s[-1]):.2f} nm of"
                  f" arc): extent {ext[0]:.2f} x {ext[1]:.2f} x {ext[2]:.2f} nm;"
                  f" files orbit.npz and rod_nm.csv."]
        ax = fig.add_subplot(1, 3, 2)
        ax.plot(phys["s_nm"], o.theta - rod.theta0, lw=1)
        ax.set(xlabel="s (nm)", ylabel="theta - theta0 (rad)", title="helix-born orbit")
        ax = fig.add_subplot(1, 3, 3, projection="3d")
        x, y, z = phys["xyz_nm"].T
        ax.plot(x, y, z, lw=1)
        ax.set(xlabel="x (nm)", ylabel="y (nm)", zlabel="z (nm)", title="its rod (nm)")
    else:
        code = 1
    fig.tight_layout()
    save(fig, out / "sequence.png", dpi=110, tight=True)
    total = time.perf_counter() - t0
    lines += ["", f"Wall time {total:.1f} s (profile and table {t_profile:.2f} s)."]
    (out / "report.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {out}/ (profile.csv harmonics.csv orbit.npz rod_nm.csv sequence.png"
          " report.md)")
    return code
