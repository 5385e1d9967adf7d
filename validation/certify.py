"""Computer-assisted proofs of the island centres (kt.certify) and the rigorous strobe map
(kt.enclose_strobe) against independent computations.

1. The island centres at 0.6, 0.82, 1.0 and 1.6 omega0 (alpha = 0.1): proved, box width at
   most 1e-10, the real128 Newton solution (kt.fixed_point, fp_type=heyoka.real128) inside
   the box, the trace interval inside (-2, 2) and holding the double trace; the flip orbit
   at 2.0 omega0 proved below -2; the period-2 island at 0.6 omega0.
2. A box moved off the orbit fails the Krawczyk test; a parameter ball around alpha (and
   omega) is widened until the proof fails.
3. The one-period enclosure of 20 random starts holds the strobe point of an independent
   heyoka real128 integrator (and, for one start, of mpmath's Taylor ODE solver at 30
   digits); kt.strobe's own real128 strobe point is compared too.
4. Width of the enclosure against the number of steps for the three wrapping controls.
5. The certificates of every island centre the main job reports (nine frequencies, theta in
   (0.3, 2.9), and the period-2 island at 0.6), with their proof logs, written to
   ``kirchtaylor/certified_centres.json`` for ``kirchtaylor reproduce`` (full run only).

The time per proof is checked on this process's CPU time (`time.process_time` around
`kt.certify`), not on its wall time (`Certificate.elapsed`, shown beside it): on a machine
shared with other sessions the wall time is mostly their time slices, so a wall bound would
measure the load, while the CPU time is the work the proof took.
"""

from __future__ import annotations

import json
import math
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import heyoka as hy
import numpy as np

import kirchtaylor as kt

from ._common import Report, exact_fp, figure

NAME = "certify"
#: (omega/omega0, theta guess) of the island centres the issue names
CENTRES = ((0.60, 2.0878), (0.82, 2.1299), (0.82, 0.7205), (1.00, 1.5783), (1.60, 2.0218))
FLIP = (2.00, 2.0313)
CACHE = Path(kt.__file__).resolve().parent / "certified_centres.json"
FIG1_RATIOS = (0.60, 0.82, 0.85, 0.90, 0.92, 1.00, 1.20, 1.60, 2.00)
THETA_WINDOW = (0.3, 2.9)


def _bare_real128(rod: kt.Rod, x: Any, s_end: Any) -> np.ndarray:
    """P(x) by a heyoka real128 integrator written here (no kirchtaylor driver)."""
    r = hy.real128
    th, p = hy.make_vars("th", "p")
    e = 1.0 + r(rod.modulus.alpha) * hy.cos(r(rod.modulus.omega) * hy.time)
    a, b, f = (r(v) for v in (rod.params.p_psi, rod.params.p_phi, rod.params.force))
    c, s = hy.cos(th), hy.sin(th)
    ta = hy.taylor_adaptive([(th, p / e), (p, f * s - (a - b * c) * (b - a * c) / (e * s**3))],
                            exact_fp(x, r), fp_type=r)
    ta.propagate_until(s_end)
    return ta.state.copy()


def _mpmath_strobe(rod: kt.Rod, x: Any, s_end: Any) -> list[Any]:
    import mpmath as mp

    mp.mp.dps = 30
    a, b, f = (mp.mpf(v) for v in (rod.params.p_psi, rod.params.p_phi, rod.params.force))
    al, w = mp.mpf(rod.modulus.alpha), mp.mpf(rod.modulus.omega)

    def rhs(s: Any, y: Any) -> list[Any]:
        e = 1 + al * mp.cos(w * s)
        sn, c = mp.sin(y[0]), mp.cos(y[0])
        return [y[1] / e, f * sn - (a - b * c) * (b - a * c) / (e * sn**3)]

    sol = mp.odefun(rhs, 0, [mp.mpf(float(v)) for v in x], tol=mp.mpf(10) ** -28, degree=30)
    return list(sol(mp.mpf(s_end)))


def _certify(po: kt.PeriodicOrbit) -> tuple[kt.Certificate, float]:
    """kt.certify(po) and the CPU time it took (this process, all threads)."""
    c0 = time.process_time()
    c = kt.certify(po)
    return c, time.process_time() - c0


def _cert_row(r: float, po: kt.PeriodicOrbit, c: kt.Certificate,
              po128: kt.PeriodicOrbit | None, cpu: float) -> tuple[Any, ...]:
    inside = None if po128 is None else c.contains(po128.theta, po128.p_theta)
    tr_in = c.trace is not None and c.trace[0] <= po.trace <= c.trace[1]
    trace = "-" if c.trace is None else f"[{c.trace[0]:.10f}, {c.trace[1]:.10f}]"
    return (f"{r:.2f}", po.order, f"{float(po.theta):.10f}", c.proved, c.width, inside, trace,
            tr_in, c.stability or "-", c.steps, f"{c.elapsed:.1f}", f"{cpu:.1f}")


HEAD = ("omega/omega0", "k", "theta (double)", "proved", "box width", "real128 in box",
        "trace interval", "double trace in it", "stability", "steps/period", "wall (s)",
        "cpu (s)")


def _shows(rep: Report, quick: bool) -> list[float]:
    rows, times = [], []
    cases = CENTRES[-1:] if quick else CENTRES
    for r, guess in (*cases, FLIP):
        rod = kt.Rod.paper(omega_ratio=r)
        po = kt.fixed_point(rod, (guess, 0.0))
        po128 = kt.fixed_point(rod, (po.theta, 0.0), fp_type=hy.real128)
        c, cpu = _certify(po)
        times.append(cpu)
        rows.append(_cert_row(r, po, c, po128, cpu))
        inside = c.contains(po128.theta, po128.p_theta)
        tr_ok = c.trace is not None and c.trace[0] <= po.trace <= c.trace[1]
        want = "flip" if (r, guess) == FLIP else "elliptic"
        rep.check(f"{r:.2f} omega0, theta {float(po.theta):.4f}: proved {want}, width <= 1e-10,"
                  " real128 solution in the box, double trace in the interval",
                  c.proved and c.width <= 1e-10 and inside and tr_ok and c.stability == want,
                  c.message)
    rep.heading("1. Island centres and the flip orbit")
    rep.table(HEAD, rows, "Each orbit from kt.fixed_point (double) at alpha = 0.1; the real128"
              " solution is kt.fixed_point(..., fp_type=heyoka.real128). Default settings:"
              " Taylor order 20, 128-bit balls, Lohner's QR wrapping control, adaptive steps,"
              " box half-width starting at 1e-12. Wall and CPU time of kt.certify on the shared"
              " machine.")
    return times


def _shifted(rep: Report, quick: bool) -> None:
    rod = kt.Rod.paper(omega_ratio=1.6)
    po = kt.fixed_point(rod, (2.0218, 0.0))
    th, rows = float(po.theta), []
    all_fail = True
    for shift in (1e-11, 1e-6) if quick else (1e-11, 1e-9, 1e-6, 1e-3):
        box = ((th + shift - 1e-12 * 5, th + shift + 1e-12 * 5), (-5e-12, 5e-12))
        c = kt.certify(po, box=box)
        rows.append((f"{shift:.0e}", "1e-11", c.proved, c.status, c.message))
        all_fail &= not c.proved
    rep.heading("2. Boxes off the orbit, and parameter balls")
    rep.table(("theta shift", "box width", "proved", "status", "message"), rows,
              "The 1.6 omega0 centre; a box of width 1e-11 centred off the orbit by the shift.")
    rep.check(f"a box moved off the orbit fails the Krawczyk test ({len(rows)} shifts)",
              all_fail)


def _balls(rep: Report, quick: bool) -> dict[str, list[tuple[float, bool, float]]]:
    rod = kt.Rod.paper(omega_ratio=1.6)
    po = kt.fixed_point(rod, (2.0218, 0.0))
    radii = (1e-12, 1e-2) if quick else (1e-14, 1e-12, 1e-10, 1e-8, 1e-7, 1e-6, 1e-5, 3e-5,
                                         1e-4, 3e-4, 1e-3, 1e-2)
    out: dict[str, list[tuple[float, bool, float]]] = {}
    rows = []
    for name in ("alpha",) if quick else ("alpha", "omega"):
        out[name] = []
        for rad in radii:
            c = kt.certify(po, param_radius={name: rad})
            out[name].append((rad, c.proved, c.width))
            tr = "-" if c.trace is None else f"[{c.trace[0]:.6f}, {c.trace[1]:.6f}]"
            rows.append((name, f"{rad:.0e}", c.proved, c.width, tr, c.stability or "-",
                         c.status))
    rep.table(("parameter", "ball radius", "proved", "box width", "trace interval",
               "stability", "status"), rows,
              "The 1.6 omega0 centre with one parameter a ball (alpha = 0.1 +- r, or omega ="
              " 1.6 omega0 +- r); the automatic box grows (up to 3 times) with the Newton"
              " correction. A proof covers every parameter in the ball.")
    for name, res in out.items():
        proved = [r for r, ok, _ in res if ok]
        failed = [r for r, ok, _ in res if not ok]
        rep.para(f"{name}: proved up to a ball radius of {max(proved):.0e}" if proved else
                 f"{name}: never proved")
        if failed:
            rep.para(f"{name}: first failure at a ball radius of {min(failed):.0e}")
        rep.check(f"a widened {name} ball eventually fails, a thin one is proved",
                  bool(proved) and bool(failed) and max(proved) < min(failed))
    return out


def _random_starts(rep: Report, quick: bool) -> None:
    r = 1.6 if quick else 0.6
    rod = kt.Rod.paper(omega_ratio=r)
    rng = np.random.default_rng(2026)
    n = 2 if quick else 20
    starts = np.c_[rng.uniform(1.9, 2.3, n), rng.uniform(-0.01, 0.01, n)]
    # T = 2 pi / omega for the double omega the rod holds, in real128
    t_end = kt.Options(fp_type=hy.real128).fp.period(rod.modulus.omega)
    rows, ok_all, off = [], True, []
    for x in starts:
        enc = kt.enclose_strobe(rod, x)
        bare = _bare_real128(rod, x, t_end)
        sm = kt.strobe(rod, np.array([exact_fp(x, hy.real128)], dtype=object), 1,
                       fp_type=hy.real128, tol=1e-32)
        kt_pt = sm.points[0, 1]
        inside, kt_inside = enc.contains(*bare), enc.contains(*kt_pt)
        dist = max(abs(float(kt_pt[i] - bare[i])) for i in range(2))
        off.append(dist)
        ok_all &= enc.ok and inside and kt_inside
        rows.append((f"{x[0]:.6f}", f"{x[1]:+.6f}", enc.steps, enc.width, inside, kt_inside,
                     dist, f"{enc.elapsed:.2f}"))
    rep.heading("3. The one-period enclosure against real128 strobe points")
    rep.table(("theta0", "p0", "steps", "enclosure width", "bare real128 point inside",
               "kt.strobe real128 point inside", "|kt.strobe - bare| (real128)", "time (s)"),
              rows, f"{n} random starts near the main island at {r} omega0, over one period"
              " T = 2 pi / omega of the double omega the rod holds. 'bare': a heyoka real128"
              " taylor_adaptive built here from the equations, propagate_until(T);"
              " kt.strobe at fp_type=heyoka.real128, tol=1e-32.")
    rep.check(f"the enclosure holds the real128 strobe points of kt.strobe and of a bare"
              f" integrator for {n} random starts", ok_all,
              f"|kt.strobe - bare| <= {max(off):.1e}")
    rep.para("Before the fix of the conversion of doubles to wider types (a double was read"
             " through its shortest repr, another number in real128), kt.strobe's real128"
             " points lay 2e-17 to 2e-16 from these, outside the enclosures: this comparison"
             " found it.")
    if not quick:
        import mpmath as mp

        x = starts[0]
        with mp.workdps(40):
            s_end = 2 * mp.pi / mp.mpf(rod.modulus.omega)
        ref = _mpmath_strobe(rod, x, s_end)
        enc = kt.enclose_strobe(rod, x)
        rep.check("mpmath odefun (30 digits) strobe point inside the enclosure (one start)",
                  enc.contains(*ref), f"mpmath theta = {ref[0]}")


def _widths(rep: Report, quick: bool) -> dict[tuple[str, float], list[tuple[int, float]]]:
    r, x = (1.6, (2.0217613748334773, 0.0)) if quick else (0.6, (2.0878437170521034, 0.0))
    rod = kt.Rod.paper(omega_ratio=r)
    counts = (16, 32) if quick else (24, 48, 96, 192, 384)
    res: dict[tuple[str, float], list[tuple[int, float]]] = {}
    rows = []
    for radius in (0.0, 1e-10):
        for m in kt.WRAPPING_METHODS:
            res[(m, radius)] = []
            for n in counts:
                enc = kt.enclose_strobe(rod, x, radius=radius, steps=n, method=m)
                w = enc.width if enc.ok else math.nan
                jw = float(np.max(enc.jacobian[..., 1] - enc.jacobian[..., 0])) if enc.ok \
                    else math.nan
                res[(m, radius)].append((n, w))
                rows.append((f"{radius:.0e}", m, n, w, jw, enc.status, f"{enc.elapsed:.2f}"))
    rep.heading("4. Wrapping control: width against the number of steps")
    rep.table(("input radius", "method", "steps", "image width", "Jacobian width", "status",
               "time (s)"), rows,
              f"The {r} omega0 centre (one period s = 0 .. {rod.period:.1f}), equal steps,"
              " Taylor order 20,"
              " 128 bits. Input radius 0: a point (the width is rounding plus remainders);"
              " 1e-10: a box (the image width is then the box stretched by the flow plus"
              " wrapping).")
    return res


def _period2(rep: Report) -> None:
    rod = kt.Rod.paper(omega_ratio=0.6)
    found = [p for p in kt.find_fixed_points(rod, order=2, theta_range=(0.3, 0.7))
             if p.stability == "elliptic"]
    rep.heading("5. The period-2 island at 0.6 omega0 (parallel shooting)")
    if not found:
        rep.check("period-2 island found", False)
        return
    po = found[0]
    po128 = kt.fixed_point(rod, (po.theta, po.p_theta), order=2, fp_type=hy.real128)
    c, cpu = _certify(po)
    rep.table(HEAD, [_cert_row(0.6, po, c, po128, cpu)])
    rep.check("period-2 island at 0.6 omega0 proved elliptic, real128 solution in the box",
              c.proved and c.stability == "elliptic" and c.contains(po128.theta,
                                                                      po128.p_theta),
              c.message)


def _cache(rep: Report) -> list[float]:
    """Certify every centre the main job reports; write the cache with the proof logs."""
    entries, rows, times = [], [], []
    todo: list[tuple[float, kt.PeriodicOrbit]] = []
    for r in FIG1_RATIOS:
        rod = kt.Rod.paper(omega_ratio=r, alpha=0.1)
        todo += [(r, po) for po in kt.find_fixed_points(rod)
                 if THETA_WINDOW[0] < float(po.theta) < THETA_WINDOW[1]]
    rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    todo += [(0.6, po) for po in kt.find_fixed_points(rod, order=2, theta_range=(0.3, 0.7))
             if po.stability == "elliptic" and abs(float(po.p_theta)) < 1e-9]
    for r, po in todo:
        c, cpu = _certify(po)
        if po.order == 1 and c.proved:
            times.append(cpu)
        row = _cert_row(r, po, c, None, cpu)
        rows.append(row[:5] + row[6:])
        entries.append({"omega_ratio": r, "alpha": 0.1, "order": po.order,
                        "theta": float(po.theta), "p_theta": float(po.p_theta),
                        "trace_double": float(po.trace), "proved": c.proved,
                        "status": c.status, "message": c.message,
                        "box": [list(b) for b in c.boxes[0]],
                        "trace": None if c.trace is None else list(c.trace),
                        "stability": c.stability, "elapsed": c.elapsed, "log": list(c.log),
                        "provenance": c.provenance})
    CACHE.write_text(json.dumps({"generated_by": "python -m validation.certify",
                                 "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                                 "certificates": entries}, indent=1, default=str) + "\n")
    rep.heading("6. Every island centre of the main job (cached for `kirchtaylor reproduce`)")
    rep.table(HEAD[:5] + HEAD[6:], rows, f"All symmetric orbits with theta in {THETA_WINDOW} at"
              " the nine frequencies of Fig. 1 and the period-2 island at 0.6; written with"
              f" their proof logs to kirchtaylor/{CACHE.name}.")
    n_ok = sum(e["proved"] for e in entries)
    rep.check("every island centre of the main job is certified (existence and uniqueness)",
              n_ok == len(entries), f"{n_ok} of {len(entries)}")
    return times


def _plot(widths: dict[tuple[str, float], list[tuple[int, float]]],
          balls: dict[str, list[tuple[float, bool, float]]], quick: bool) -> Any:
    fig = figure(figsize=(11, 4.2))
    ax1, ax2 = fig.subplots(1, 2)
    styles = {"lohner": ("o-", "tab:blue"), "mean-value": ("s--", "tab:orange"),
              "direct": ("^:", "tab:red")}
    for (m, radius), pts in widths.items():
        n, w = zip(*pts, strict=True)
        mk, col = styles[m]
        ax1.loglog(n, w, mk, color=col, alpha=1.0 if radius == 0 else 0.5,
                   label=f"{m}, {'point' if radius == 0 else 'box r = 1e-10'}")
    counts = [n for n, _ in next(iter(widths.values()))]
    ax1.set_xticks(counts, [str(n) for n in counts])
    ax1.minorticks_off()
    ax1.set_xlabel("equal steps per period")
    ax1.set_ylabel("width of the enclosure of P(X)")
    ax1.set_title(f"{0.6 if not quick else 1.6} omega0 centre: width against steps")
    ax1.legend(fontsize=7)
    ax1.grid(True, which="both", alpha=0.3)
    for name, mk in (("alpha", "o-"), ("omega", "s--"))[:len(balls)]:
        rad = [r for r, _, _ in balls[name]]
        w = [wd if ok else np.nan for _, ok, wd in balls[name]]
        ax2.loglog(rad, w, mk, label=f"{name} ball: box width when proved")
        bad = [r for r, ok, _ in balls[name] if not ok]
        if bad:
            ax2.axvline(min(bad), color="tab:red" if name == "alpha" else "tab:purple",
                        ls=":" if name == "alpha" else "--", lw=2 if name == "alpha" else 1,
                        label=f"{name}: first failure ({min(bad):.0e})")
    ax2.set_xlabel("radius of the parameter ball")
    ax2.set_ylabel("width of the proved box")
    ax2.set_title("1.6 omega0 centre: one proof for a parameter range")
    ax2.legend(fontsize=7)
    ax2.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    return fig


def main(quick: bool = False) -> int:
    rep = Report(NAME, "Certified periodic orbits: interval proofs against independent"
                 " computations",
                 "kt.certify (Krawczyk test on rigorous arb-ball Taylor enclosures of the strobe"
                 " map) against kt.fixed_point in double and real128; kt.enclose_strobe against"
                 " an independent heyoka real128 integrator, mpmath's odefun and kt.strobe;"
                 " the three wrapping controls against each other.", quick=quick)
    import flint

    rep.para(f"python-flint {flint.__version__}.")
    times = _shows(rep, quick)
    _shifted(rep, quick)
    balls = _balls(rep, quick)
    _random_starts(rep, quick)
    widths = _widths(rep, quick)
    if not quick:
        _period2(rep)
        times += _cache(rep)
    rep.heading("Time per certified period-1 orbit")
    rep.para(f"median {statistics.median(times):.1f} s, max {max(times):.1f} s of CPU time"
             f" over {len(times)} proved period-1 orbits (default settings).")
    rep.check("CPU time per certified period-1 orbit under a minute (median)",
              statistics.median(times) < 60, f"{statistics.median(times):.1f} s")

    return rep.write(_plot(widths, balls, quick))


if __name__ == "__main__":
    sys.exit(main(quick="--quick" in sys.argv))
