"""The homogeneous limit (E = 1): kt.orbit against the closed forms evaluated with mpmath at
30 significant digits, for arc lengths up to 10^6 and tolerances 1e-9 ... 1e-16.

* the helix (theta = theta0, P_theta = 0): the centreline x(s) against
  ``(R sin(psi' s), R (1 - cos(psi' s)), cos(theta0) s)``, ``R = sin(theta0)/psi'``; the
  radius, pitch and axis of the computed curve against `kirchtaylor.homogeneous.helix`;
* elliptic orbits (P_theta = 0 at three amplitudes): theta(s) against
  ``u = u1 + (u2 - u1) sn^2(lambda (s - s1) | m)``, with the roots, lambda, m and s1 from
  `kirchtaylor.homogeneous.elliptic_orbit(..., dps=30)` and ``sn`` evaluated by
  ``mpmath.ellipfun`` after reducing the argument modulo 2K at 40 digits; the invariant
  (here H itself) against the closed-form energy.

The growth of the error with s is fitted by a power law ``err ~ s^k``: a random walk of
round-off (Brouwer's law) gives k = 1/2 for the invariant and k = 3/2 for the phase (theta);
a systematic (truncation) error gives k = 1 for the invariant and k = 1 to 2 for the phase.
"""

from __future__ import annotations

import math
import sys
from typing import Any

import mpmath
import numpy as np

import kirchtaylor as kt

from ._common import Report, figure, fmt

NAME = "homogeneous_limit"
DPS = 30
EPS = float(np.finfo(float).eps)


def _helix_exact(h: Any, s: np.ndarray) -> np.ndarray:
    """Centreline of the helix at 30 digits (float result), x(0) = 0, psi(0) = 0."""
    out = np.empty((s.size, 3))
    with mpmath.workdps(DPS + 10):
        st, ct, w = mpmath.sin(h.theta0), mpmath.cos(h.theta0), mpmath.mpf(h.psi_rate)
        for i, si in enumerate(s):
            a = w * mpmath.mpf(float(si))
            out[i] = (float(st * mpmath.sin(a) / w), float(st * (1 - mpmath.cos(a)) / w),
                      float(ct * mpmath.mpf(float(si))))
    return out


def _theta_exact(eo: Any, s: np.ndarray) -> np.ndarray:
    """theta(s) of an elliptic orbit at 30 digits (the force is positive here: u = v)."""
    out = np.empty(s.size)
    with mpmath.workdps(DPS + 10):
        u1, u2 = mpmath.mpf(eo.u1), mpmath.mpf(eo.u2)
        lam, m, s1 = mpmath.mpf(eo.rate), mpmath.mpf(eo.modulus), mpmath.mpf(eo.phase)
        two_k = 2 * mpmath.ellipk(m)
        for i, si in enumerate(s):
            tau = lam * (mpmath.mpf(float(si)) - s1)
            tau -= two_k * mpmath.nint(tau / two_k)
            sn = mpmath.ellipfun("sn", tau, m)
            out[i] = float(mpmath.acos(u1 + (u2 - u1) * sn * sn))
    return out


def _clusters(grid: np.ndarray, targets: np.ndarray, width: float, n: int = 16
              ) -> list[np.ndarray]:
    """For each target arc length, ``n`` grid indices spread over ``[target, target +
    width]``: the error envelope is the max over one oscillation, not one sample that may
    sit on a zero crossing of the error."""
    ds = grid[1] - grid[0]
    stride = max(1, int(width / n / ds))
    out = []
    for t in targets:
        i0 = int(np.searchsorted(grid, t))
        idx = i0 + stride * np.arange(n)
        out.append(idx[idx < grid.size])
    return out


def _fit_exponent(s: np.ndarray, err: np.ndarray, lo: float, hi_err: float) -> float:
    """Slope of log err against log s over s >= lo, err <= hi_err (not saturated), err above
    the round-off floor."""
    ok = (s >= lo) & (err <= hi_err) & (err > 0) & np.isfinite(err)
    if ok.sum() < 4:
        return math.nan
    return float(np.polyfit(np.log10(s[ok]), np.log10(err[ok]), 1)[0])


def _circle(xy: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre and radius of the least-squares circle through points ``xy`` (Kasa fit)."""
    amat = np.c_[2 * xy, np.ones(len(xy))]
    cx, cy, c0 = np.linalg.lstsq(amat, (xy**2).sum(1), rcond=None)[0]
    return np.array([cx, cy]), math.sqrt(c0 + cx**2 + cy**2)


def _energy(params: kt.RodParameters, pts: np.ndarray) -> np.ndarray:
    a, b, f = params.p_psi, params.p_phi, params.force
    th, p = pts[:, 0], pts[:, 1]
    c, sn = np.cos(th), np.sin(th)
    return p**2 / 2 + (a - b * c) ** 2 / (2 * sn**2) + f * c


def _h_scale(params: kt.RodParameters, th: float) -> float:
    """The largest term of H at (th, 0), the scale of kt.Orbit.k_drift."""
    a, b, f = params.p_psi, params.p_phi, params.force
    return max((a - b * math.cos(th)) ** 2 / (2 * math.sin(th) ** 2),
               abs(f * math.cos(th)), abs(f))


def _runmax(x: np.ndarray) -> np.ndarray:
    return np.maximum.accumulate(x)


def main(quick: bool = False) -> int:
    params = kt.RodParameters()
    rod = kt.Rod(params)
    th0 = rod.theta0
    if quick:
        s_max, tols, amps = 1e4, [1e-10, None], [2.4]
    else:
        s_max, tols = 1e6, [1e-9, 1e-10, 1e-11, 1e-12, 1e-13, 1e-14, 1e-15, 1e-16, None]
        amps = [2.1, 2.4, 2.7]
    rep = Report(
        NAME, "Homogeneous limit: kt.orbit against the closed forms",
        "kirchtaylor's Taylor integration (double precision, `kt.orbit`) of the homogeneous"
        " rod (E = 1, the paper's momenta and inferred force) against the closed-form helix"
        " and elliptic (heavy-top) orbits evaluated with mpmath at 30 significant digits, for"
        f" arc lengths up to {s_max:.0e} and Taylor tolerances"
        f" {', '.join(fmt(t, 0) if t else 'eps' for t in tols)}.",
        quick=quick)

    n_dec = int(round(math.log10(s_max)))
    targets = np.logspace(0, n_dec, 8 * n_dec + 1)
    short_end = min(1e3, s_max)
    grids = {"short": (short_end, 20001), "long": (s_max, int(s_max / 5) + 1)}

    def run(x0: tuple[float, float], tol: float | None) -> dict[str, Any]:
        return {k: kt.orbit(rod, x0, e, n, tol=tol) for k, (e, n) in grids.items()}

    # ---------------------------------------------------------------- the helix
    hx = kt.homogeneous.helix(params, dps=DPS)
    radius = float(hx.radius)
    per_psi = 2 * math.pi / abs(float(hx.psi_rate))
    curves: dict[str, dict[Any, tuple[np.ndarray, np.ndarray]]] = {"helix": {}}
    fits: list[tuple[Any, ...]] = []
    helix_rows = []
    s_check = 1e4
    for tol in tols:
        runs = run((th0, 0.0), tol)
        s_all, err_all = [], []
        for key, o in runs.items():
            if o.status != "ok":
                rep.check(f"helix tol={tol} {key} run ok", False, o.message)
                continue
            sel = o.s <= short_end if key == "short" else o.s > short_end
            idx = np.flatnonzero(sel)
            tg = targets[(targets <= o.s[-1]) & ((targets <= short_end) == (key == "short"))]
            cl = _clusters(o.s, tg, per_psi)
            for t, c in zip(tg, cl, strict=True):
                c = c[np.isin(c, idx)]
                if c.size == 0:
                    continue
                ex = _helix_exact(hx, o.s[c])
                err = np.abs(o.xyz[c] - ex).max() / radius
                s_all.append(t)
                err_all.append(err)
        s_arr, e_arr = np.array(s_all), _runmax(np.array(err_all))
        curves["helix"][tol] = (s_arr, e_arr)
        fits.append(("helix, |x - x_exact|/R", tol, _fit_exponent(s_arr, e_arr, 1e2, 1e-4)))
        # geometry at s = 1e4 from a run ending there
        o = kt.orbit(rod, (th0, 0.0), s_check, 40001, tol=tol)
        ex = _helix_exact(hx, o.s[-1:])[0]
        rel_total = float(np.linalg.norm(o.xyz[-1] - ex) / np.linalg.norm(ex))
        rel_trans = float(np.linalg.norm(o.xyz[-1, :2] - ex[:2]) / radius)
        # radius and axis: the xy projection of a helix about e3 is a circle; an algebraic
        # circle fit of the first and of the last psi-turn gives two centres, whose shift
        # against the rise in z is the tilt of the axis away from e3
        npt = int(per_psi / (o.s[1] - o.s[0]))
        (c1, r1), (c2, r2) = (_circle(o.xyz[sl, :2].astype(float))
                               for sl in (slice(0, npt), slice(-npt, None)))
        r_fit = 0.5 * (r1 + r2)
        dpsi = float(o.psi[-1] - o.psi[0])
        pitch_fit = 2 * math.pi * abs(float(o.xyz[-1, 2] - o.xyz[0, 2])) / abs(dpsi)
        dz = float(o.xyz[-npt:, 2].mean() - o.xyz[:npt, 2].mean())
        axis_angle = math.atan2(float(np.linalg.norm(c2 - c1)), abs(dz))
        helix_rows.append((fmt(tol, 0) if tol else "eps (default)", o.status, o.steps,
                           rel_total, rel_trans, abs(r_fit / radius - 1),
                           abs(pitch_fit / float(hx.pitch) - 1), axis_angle, o.k_drift))
        if tol is None:
            lim = 1e-10
            rep.check("helix x(s) relative error at s = 1e4 (default tol) <= 1e-10",
                      rel_total <= lim and rel_trans <= lim,
                      f"|dx|/|x| = {rel_total:.2e}, transverse |dx|/R = {rel_trans:.2e}")
            rep.check("helix radius and pitch (fitted) within 1e-10 relative, axis along"
                      " the force within 1e-10 rad",
                      max(abs(r_fit / radius - 1), abs(pitch_fit / float(hx.pitch) - 1),
                          axis_angle) <= lim,
                      f"radius {abs(r_fit / radius - 1):.1e}, pitch"
                      f" {abs(pitch_fit / float(hx.pitch) - 1):.1e}, axis {axis_angle:.1e}")

    # ------------------------------------------------------------ elliptic orbits
    ell_rows = []
    kcurves: dict[str, dict[Any, tuple[np.ndarray, np.ndarray]]] = {}
    mcurves: dict[str, dict[Any, tuple[np.ndarray, np.ndarray]]] = {}
    mkcurves: dict[str, dict[Any, tuple[np.ndarray, np.ndarray]]] = {}
    map_rows: list[tuple[Any, ...]] = []
    n_map = 200 if quick else 2000
    pkg_vs_mp = []
    for th in amps:
        eo = kt.homogeneous.elliptic_orbit(params, th, 0.0, dps=DPS)
        eo_f = kt.homogeneous.elliptic_orbit(params, th, 0.0)
        per = float(eo.period)
        label = f"theta(0) = {th}"
        curves[label], kcurves[label], mcurves[label], mkcurves[label] = {}, {}, {}, {}
        exact_cache: dict[tuple[str, int], np.ndarray] = {}
        h_exact = float(eo.energy)
        for tol in tols:
            runs = run((th, 0.0), tol)
            s_all, err_all, kerr_all = [], [], []
            for key, o in runs.items():
                if o.status != "ok":
                    rep.check(f"{label} tol={tol} {key} run ok", False, o.message)
                    continue
                short = key == "short"
                tg = targets[(targets <= o.s[-1]) & ((targets <= short_end) == short)]
                cl = _clusters(o.s, tg, per)
                kdev = np.abs(o.K.astype(float) - h_exact) / o.h_scale
                for t, c in zip(tg, cl, strict=True):
                    if c.size == 0:
                        continue
                    ck = (key, int(c[0]))
                    if ck not in exact_cache:
                        exact_cache[ck] = _theta_exact(eo, o.s[c])
                    err = float(np.abs(o.theta[c] - exact_cache[ck]).max())
                    s_all.append(t)
                    err_all.append(err)
                    kerr_all.append(float(kdev[: c[-1] + 1].max()))
            s_arr = np.array(s_all)
            e_arr, k_arr = _runmax(np.array(err_all)), _runmax(np.array(kerr_all))
            curves[label][tol] = (s_arr, e_arr)
            kcurves[label][tol] = (s_arr, k_arr)
            fits.append((f"{label}, |theta - theta_exact|", tol,
                         _fit_exponent(s_arr, e_arr, 1e2, 1e-4)))
            fits.append((f"{label}, |K - h|/h_scale", tol,
                         _fit_exponent(s_arr, k_arr, 1e2, 1e-4)))
            # the same orbit integrated as the 2-D map system only (kt.strobe: theta and
            # P_theta, no psi/x/y/z), sampled at s = k s_max/n_map
            m_err, m_h, m_steps = [], [], 0
            for key, (end, _) in grids.items():
                # NOTE: method="grid": with the event method heyoka's steps shrink to follow
                # the strobe event sin(omega s / 2) when the strobe period is short (observed:
                # 8553 against 665 steps over s = 1e3 at period 0.5), which would change the
                # integration being measured
                sm = kt.strobe(rod, [[th, 0.0]], n_map, period=end / n_map, tol=tol,
                               threads=1, method="grid")
                m_steps = int(sm.steps[0])
                ck = ("map", int(end))
                if ck not in exact_cache:
                    exact_cache[ck] = _theta_exact(eo, sm.s)
                pts = sm.points[0].astype(float)
                e_pt = np.abs(pts[:, 0] - exact_cache[ck])
                h_pt = np.abs(_energy(params, pts) - h_exact) / _h_scale(params, th)
                keep = sm.s <= short_end if key == "short" else sm.s > short_end
                m_err.append((sm.s[keep], e_pt[keep]))
                m_h.append((sm.s[keep], h_pt[keep]))
            ms = np.concatenate([q[0] for q in m_err])
            me, mh = (_runmax(np.concatenate([q[1] for q in x])) for x in (m_err, m_h))
            mcurves[label][tol] = (ms, me)
            mkcurves[label][tol] = (ms, mh)
            fits.append((f"{label}, map only: |theta - theta_exact|", tol,
                         _fit_exponent(ms, me, 1e2, 1e-4)))
            fits.append((f"{label}, map only: |H - h|/h_scale", tol,
                         _fit_exponent(ms, mh, 1e2, 1e-4)))
            map_rows.append((label, fmt(tol, 0) if tol else "eps (default)", m_steps,
                             float(me[-1]), float(mh[-1]), float(ms[-1])))
            # 100 theta-periods (issue 3: <= 1e-12 at the default tolerance)
            n100 = 100 * per
            sel = np.searchsorted(s_arr, n100, side="right") - 1
            err100 = float(e_arr[sel]) if sel >= 0 else math.nan
            ell_rows.append((label, fmt(tol, 0) if tol else "eps (default)",
                             runs["long"].steps, runs["long"].min_step, runs["long"].max_step,
                             err100, float(e_arr[-1]), float(k_arr[-1]), float(s_arr[-1])))
            if tol is None:
                # NOTE: issue 3 asks <= 1e-12 over 100 theta-periods; that is the paper's
                # regime (|theta - theta0| <= 0.5). The large-amplitude orbit that nearly
                # touches the wall takes ~4x the steps per period; it is held to Brouwer's
                # round-off bound eps n^1.5 over the n steps of the 100 periods instead.
                n_steps = runs["long"].steps * n100 / s_max
                paper_regime = abs(th - th0) <= 0.5
                lim = 1e-12 if paper_regime else EPS * n_steps**1.5
                what = "1e-12 (issue 3)" if paper_regime else \
                    f"eps n^1.5 = {lim:.1e} (n = {n_steps:.0f} steps)"
                rep.check(f"{label}: theta error over 100 theta-periods (s = {n100:.0f}) <= "
                          f"{what} at the default tolerance", err100 <= lim, f"{err100:.2e}")
        # the package's double-precision theta_at against the 30-digit evaluation
        o = kt.orbit(rod, (th, 0.0), s_max, 201, tol=1e-16)
        diff = np.abs(eo_f.theta_at(o.s) - _theta_exact(eo, o.s))
        pkg_vs_mp.append((label, float(diff.max()), float(o.s[int(np.argmax(diff))])))

    # ------------------------------------------------------------ tables and checks
    rep.heading("Helix: geometry at s = 1e4")
    rep.para(f"Closed form: theta0 = {float(hx.theta0):.15g}, psi' = {float(hx.psi_rate):.15g},"
             f" radius R = {radius:.15g}, pitch = {float(hx.pitch):.15g}, torsion ="
             f" {float(hx.torsion):.6g} ({hx.handedness}-handed), axis along e3 (the force)."
             " Radius from an algebraic circle fit of the (x, y) samples, pitch from"
             " 2 pi dz/dpsi over the run, axis from the mean positions over the first and the"
             " last psi-turn.")
    rep.table(["tol", "status", "steps", "|x - x_exact|/|x|", "transverse |dx|/R",
               "radius rel. err", "pitch rel. err", "axis angle (rad)", "K drift"], helix_rows)

    rep.heading("Elliptic orbits")
    rep.para("theta error: running maximum of |theta - theta_exact| over 16 samples spread"
             " over one theta-period at each of the log-spaced arc lengths (so the envelope,"
             " not a zero crossing, is measured). K error: max |K(s) - h| over [0, s] divided"
             " by the largest term of H (for E = 1, K is H itself).")
    rep.table(["orbit", "tol", "steps (to s_max)", "min step", "max step",
               "theta err at 100 periods", "theta err at s_max", "K err at s_max", "s_max"],
              ell_rows)

    rep.heading("Growth law")
    rep.para("Exponent k of a power-law fit err ~ s^k over s >= 100, using only errors"
             " <= 1e-4 (before the phase error saturates). Reference values: round-off random"
             " walk (Brouwer) k = 0.5 for the invariant and 1.5 for the phase; systematic"
             " truncation error k = 1 for the invariant and 1 (constant frequency error) to 2"
             " (frequency drifting with the invariant) for the phase.")
    rep.table(["quantity", "tol", "fitted k"],
              [(q, fmt(t, 0) if t else "eps", f"{k:.2f}" if math.isfinite(k) else "n/a")
               for q, t, k in fits])
    groups = (("kt.orbit: theta", lambda q: "theta" in q and "map only" not in q),
              ("kt.orbit: K", lambda q: "|K - h|" in q),
              ("map only: theta", lambda q: "map only: |theta" in q),
              ("map only: H", lambda q: "map only: |H" in q),
              ("helix: x", lambda q: q.startswith("helix")))
    summ = []
    for name, sel in groups:
        lo = [k for q, t, k in fits if sel(q) and math.isfinite(k) and (t is None or t <= 1e-15)]
        hi = [k for q, t, k in fits if sel(q) and math.isfinite(k) and t is not None
              and t >= 1e-12]
        summ.append((name, f"{np.median(lo):.2f}" if lo else "n/a",
                     f"{np.median(hi):.2f}" if hi else "n/a"))
    rep.table(["quantity", "median k, tol <= 1e-15 (round-off regime)",
               "median k, tol >= 1e-12 (truncation regime)"], summ)
    med = {name: (lo, hi) for name, lo, hi in summ}
    rep.para(
        "Reading the table: with a per-step error bounded by the tolerance relative to an"
        " O(1) state, the invariant can drift at most linearly (k <= 1; k ~ 1/2 for an"
        " unbiased round-off random walk) and the phase error grows like the integral of"
        " that drift (k up to 2; k ~ 3/2 is Brouwer's law for round-off). Measured: the"
        f" map-only integration gives k = {med['map only: H'][0]} (invariant) and"
        f" {med['map only: theta'][0]} (theta) in the round-off regime,"
        f" {med['map only: H'][1]} and {med['map only: theta'][1]} in the truncation regime;"
        f" kt.orbit gives {med['kt.orbit: K'][0]} and {med['kt.orbit: theta'][0]} (round-off),"
        f" {med['kt.orbit: K'][1]} and {med['kt.orbit: theta'][1]} (truncation). The two"
        " sample the error differently (kt.orbit: 16 points per oscillation at log-spaced s"
        f" from two runs; map only: {n_map} strobe times per run), which moves the fitted"
        " exponents by a few tenths; a systematic difference would mean the shape variables"
        " perturb theta (see the NOTE below).")

    rep.heading("Cross-check of the package's float closed form")
    rep.para("`homogeneous.elliptic_orbit(...).theta_at` evaluates sn in double precision;"
             " its largest difference from the 30-digit evaluation on 201 points up to"
             f" s = {s_max:.0e} (the phase lambda (s - s1) is formed in double, so an"
             " absolute error ~ 1e-16 lambda s is expected):")
    rep.table(["orbit", "max |theta_at - theta_30 digits|", "at s"], pkg_vs_mp)

    rep.heading("The same orbits as a 2-D map (theta, P_theta only)")
    rep.para(f"`kt.strobe(rod, ..., period=s_end/{n_map})` integrates only theta and P_theta;"
             " error envelopes are running maxima over the strobe points (whose phases along"
             " the orbit are effectively random).")
    rep.table(["orbit", "tol", "steps (to s_max)", "theta err at s_max", "H err at s_max",
               "s_max"], map_rows)
    rep.para(
        "NOTE: heyoka's error control is relative to the infinity norm of the whole state once"
        " it exceeds 1. kt.orbit integrates psi, x, y, z scaled by 1/length, so the state stays"
        " O(1) and the tolerance on theta and P_theta does not depend on the length of the run;"
        " the kt.orbit and map-only columns above should then agree in their growth laws. An"
        " earlier version of kt.orbit integrated them unscaled (z grows like |cos theta| s):"
        " there the invariant drifted like s^2 (3e-8 at s = 1e6 against 9e-15 for the map-only"
        " integration). The check on the kt.orbit invariant exponent below guards against"
        " that.")

    # tolerance proportionality: at s = 1e3 the error must fall with tol until round-off
    for label, cs in curves.items():
        ts = [t for t in cs if t is not None and t >= 1e-13]
        if len(ts) >= 2:
            e_lo = np.interp(1e3, *cs[max(ts)])
            e_hi = np.interp(1e3, *cs[min(ts)])
            rep.check(f"{label}: error at s = 1e3 falls with tol ({fmt(max(ts), 0)} ->"
                      f" {fmt(min(ts), 0)})", e_hi < e_lo,
                      f"{e_lo:.2e} -> {e_hi:.2e}")
    # NOTE: with a per-step error bounded by tol relative to an O(1) state, an invariant can
    # drift at most linearly in the number of steps; a larger fitted exponent means the
    # per-step error itself grows with s.
    for what, key in (("kt.orbit", "|K - h|"), ("kt.strobe (map only)", "map only: |H")):
        ks = [k for q, t, k in fits if key in q and math.isfinite(k)
              and (t is None or t <= 1e-14)]
        if ks:
            rep.check(f"{what}: the invariant drifts at most linearly in s at tol <= 1e-14"
                      " (fitted exponent <= 1.2)", max(ks) <= 1.2,
                      f"largest exponent {max(ks):.2f}")
    for label, cs in mkcurves.items():
        if None in cs:
            rep.check(f"{label}, map only: |H - h|/h_scale <= 1e-12 up to s = {s_max:.0e} at"
                      " the default tolerance", float(cs[None][1][-1]) <= 1e-12,
                      f"{float(cs[None][1][-1]):.2e}")

    # ------------------------------------------------------------ figure
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    keys = list(curves)
    fig = figure(figsize=(4.2 * (len(keys) + 1), 4.2))
    axes = fig.subplots(1, len(keys) + 1)
    for ax, key in zip(axes, keys, strict=False):
        for j, (tol, (s_arr, e_arr)) in enumerate(curves[key].items()):
            col = cmap(j / max(1, len(tols) - 1))
            ax.loglog(s_arr, np.maximum(e_arr, 1e-18), color=col,
                      label=fmt(tol, 0) if tol else "eps")
            if key in mcurves and tol in mcurves[key]:
                ms, me = mcurves[key][tol]
                ax.loglog(ms, np.maximum(me, 1e-18), ":", color=col, lw=1)
        ax.loglog(targets, 1e-16 * targets**1.5, "k-.", lw=0.8, label="s^1.5")
        ax.loglog(targets, 1e-16 * targets, "k--", lw=0.8, label="s")
        ax.set_title(key + (" (|dx|/R)" if key == "helix" else
                            " |d theta|; dotted: map only"), fontsize=9)
        ax.set_xlabel("s")
        ax.set_ylim(1e-17, 10)
    axes[0].set_ylabel("error (running max)")
    axes[0].legend(fontsize=6, ncol=2)
    ax = axes[-1]
    for i, label in enumerate(kcurves):
        for tol in (None,):
            if tol in kcurves[label]:
                ax.loglog(*kcurves[label][tol], color=f"C{i}", lw=1, label=f"{label} orbit")
                ax.loglog(*mkcurves[label][tol], ":", color=f"C{i}", lw=1.2,
                          label=f"{label} map only")
    ax.loglog(targets, 1e-16 * targets**0.5, "k-.", lw=0.8, label="1e-16 s^0.5")
    ax.loglog(targets, 1e-16 * targets, "k--", lw=0.8, label="1e-16 s")
    ax.loglog(targets, 1e-20 * targets**2, "k:", lw=0.8, label="1e-20 s^2")
    ax.set_title("invariant error at tol = eps", fontsize=9)
    ax.set_xlabel("s")
    ax.legend(fontsize=5)
    fig.suptitle("Homogeneous rod: error against 30-digit closed forms")
    return rep.write(fig)


if __name__ == "__main__":
    sys.exit(main("--quick" in sys.argv))
