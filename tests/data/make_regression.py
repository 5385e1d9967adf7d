"""Reference numbers for the engine regression test (tests/test_regression.py).

Run with the package of a named commit installed or on the path:

    python tests/data/make_regression.py tests/data/regression.npz [NOTE]

The stored file was made by commit 0e484a5 (the last before the engine refactor) with two
deliberate changes applied, each a patch beside this script:

* tangent_from_var_ode_sys.patch: the tangent equations of the chaos indicators taken from
  heyoka's var_ode_sys, as the engine now builds them, in place of the hand-differentiated
  ones (the same equations, rounded differently: indicators moved by up to 1e-9 at alpha =
  0.3);
* exact_binary_inputs.patch: a double handed to a wider type (long double, real128, real) is
  converted exactly instead of through its shortest repr, which is another number there
  (the long-double strobe points moved by up to 5e-14 over 40 periods).

Without the patches everything else was bit-identical to 0e484a5 too.

It calls only the public API, with every restart schedule given explicitly, so the same
script run on later code must reproduce the file bit for bit (on the same kind of machine:
the file records the SIMD width and the heyoka version it was made with).
"""

from __future__ import annotations

import json
import platform
import subprocess
import sys
from pathlib import Path

import heyoka as hy
import numpy as np

import kirchtaylor as kt


def cases() -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    isl = np.array([[2.06, 0.0], [2.10, 0.0], [2.08, 0.005], [0.5, 0.0]])
    many = np.c_[np.linspace(0.4, 2.7, 11), np.linspace(-0.01, 0.01, 11)]
    for method in ("event", "grid"):
        for batch in (False, True):
            sm = kt.strobe(rod, many, 250, method=method, batch=batch, restart_every=100)
            out[f"strobe_{method}_{'batch' if batch else 'scalar'}"] = sm.points
            out[f"strobe_{method}_{'batch' if batch else 'scalar'}_steps"] = sm.steps
    # NOTE: batch=True as the reference was made: batch=None chooses by the machine's SIMD
    # width (4 orbits are a batch where it is 4, scalar where it is 8), and the scalar and
    # batch integrators round differently (5.9e-12 after 60 periods on the orbit at 0.5).
    sm = kt.strobe(rod, isl, 60, first_period=40, restart_every=25, batch=True)
    out["strobe_first_period"] = sm.points
    sm = kt.strobe(rod, isl, 40, fp_type=np.longdouble, restart_every=100)
    out["strobe_longdouble"] = sm.points.astype(float)
    out["strobe_longdouble_lo"] = (sm.points - sm.points.astype(float)).astype(float)
    hom = kt.Rod(kt.RodParameters())
    sm = kt.strobe(hom, isl[:3], 30, period=31.0, restart_every=100)
    out["strobe_homogeneous_period"] = sm.points

    for batch in (False, True):
        ci = kt.indicators(rod, many, 120, renorm=10, batch=batch)
        tag = "batch" if batch else "scalar"
        for name in ("lyapunov", "fli", "megno", "log_norm", "fli_history", "megno_history",
                     "final"):
            out[f"ind_{tag}_{name}"] = np.asarray(getattr(ci, name), dtype=float)
    imap = kt.indicator_map(kt.Rod.paper(omega_ratio=1.0, alpha=0.3),
                            np.linspace(0.5, 2.5, 5), np.linspace(-0.02, 0.02, 3), 60)
    out["map_fli"], out["map_megno"] = imap.fli, imap.megno

    po = kt.fixed_point(rod, (2.08, 0.0))
    out["fp_main"] = np.array([po.theta, po.p_theta, po.trace, *po.monodromy.ravel()])
    pos = kt.find_fixed_points(kt.Rod.paper(omega_ratio=0.82), theta_range=(0.3, 2.75))
    out["ffp_082"] = np.array([[p.theta, p.p_theta, p.trace] for p in pos])
    mj = kt.map_jacobian(rod, (2.0, 0.01), 1)
    out["map_jacobian"] = np.concatenate([mj.x, mj.jacobian.ravel()])
    mj = kt.map_jacobian(rod, (2.0, 0.01), 0.5)
    out["map_jacobian_half"] = np.concatenate([mj.x, mj.jacobian.ravel()])

    o = kt.orbit(rod, (2.0, 0.0), 5 * rod.period, 101)
    out["orbit_theta"], out["orbit_xyz"], out["orbit_K"] = o.theta, o.xyz, o.K
    o = kt.orbit(rod, (2.0, 0.0), 2 * rod.period, 21, fp_type=np.longdouble)
    out["orbit_longdouble_xyz"] = o.xyz.astype(float)

    br = kt.continuation(rod, po, np.linspace(0.55, 0.7, 4))
    out["branch_theta"] = np.asarray(br.theta, dtype=float)
    out["branch_trace"] = np.asarray(br.trace, dtype=float)
    return out


def main() -> None:
    path = Path(sys.argv[1] if len(sys.argv) > 1 else "tests/data/regression.npz")
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                                check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    meta = {"commit": commit, "note": " ".join(sys.argv[2:]), "heyoka": hy.__version__,
            "simd": hy.recommended_simd_size(), "machine": platform.machine(),
            "kirchtaylor": kt.__version__}
    np.savez_compressed(path, meta=np.array(json.dumps(meta)), **cases())
    print(f"wrote {path}: {meta}")


if __name__ == "__main__":
    main()
