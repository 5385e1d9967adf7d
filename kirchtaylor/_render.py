"""A rod drawn as a shaded tube with a stripe along its material direction d1.

The tube is projected orthographically onto the plane that contains the force axis and
drawn on an ordinary (2-D) matplotlib axes, with the force axis along the page. A 3-D axes
would fit the box of a long rod into a square panel (a rod 300 long and 13 wide becomes a
thin column), crowd its tick labels and draw a helix seen at a slant as a cusped curve; on
a 2-D axes the scale is equal in both directions, the panel can be as wide as the rod, the
ticks are ordinary ticks in scaled units, and the depth is carried by the shading and by
occlusion (faces sorted back to front, back faces culled).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["default_radius", "plot_rod", "plot_rod_figure", "save_rod_figure", "tube_mesh"]

_TUBE = np.array([0.62, 0.74, 0.86])  # light steel blue
_STRIPE = np.array([0.80, 0.25, 0.10])  # brick red


def default_radius(orbit: Any) -> float:
    """Tube radius for drawing ``orbit``: 8% of its smallest radius of curvature (a
    helix of the paper's rod gets 0.67, a tube that never folds into itself), at least
    0.1% of the arc length (a straight rod)."""
    length = float(abs(orbit.s[-1] - orbit.s[0])) if orbit.s.size else 1.0
    kappa = float(np.max(orbit.curvature)) if orbit.s.size else 0.0
    return max(0.08 / kappa if kappa > 0 else 0.0, 1e-3 * length, 1e-6)


def tube_mesh(xyz: np.ndarray, frame: np.ndarray, radius: float, n_around: int = 16
              ) -> tuple[np.ndarray, np.ndarray]:
    """Points and outward normals of a tube of ``radius`` about ``xyz`` built on the
    material frame: ``x + r (cos u d1 + sin u d2)``, ``u = 2 pi j / n_around``.

    Returns
    -------
    points, normals : ndarray, shape (m, n_around, 3)
        ``u = 0`` (j = 0) is the direction d1, where the stripe runs.
    """
    u = 2 * math.pi * np.arange(n_around) / n_around
    d1, d2 = frame[:, 0], frame[:, 1]
    normals = np.cos(u)[None, :, None] * d1[:, None, :] + np.sin(u)[None, :, None] * d2[:, None, :]
    return xyz[:, None, :] + radius * normals, normals


def plot_rod(orbit: Any, ax: Any = None, *, radius: float | None = None, azimuth: float = -90.0,
             elevation: float = 0.0, stripe: bool = True, n_around: int = 16,
             max_rings: int = 600,
             colour: Any = None, stripe_colour: Any = None, title: str = "") -> Any:
    """Draw ``orbit``'s rod as a shaded tube with a stripe along d1 (the twist made visible).

    Parameters
    ----------
    orbit : Orbit
        Needs ``xyz``, ``theta``, ``psi`` and ``phi`` (any `kirchtaylor.orbit` result).
    ax : matplotlib Axes, optional
        A 2-D axes; a new wide figure when omitted.
    radius : float, optional
        Tube radius in scaled units; by default 8% of the smallest radius of curvature
        (at least 0.1% of the arc length).
    azimuth, elevation : float
        Direction of view, degrees: ``azimuth`` about the force axis (default -90: the
        viewer looks along +y, so x runs up the page), ``elevation`` towards -e3 (default 0:
        side-on, so the horizontal coordinate is z itself; a tilt makes the far and near
        halves of a coil separate but bends the arcs of an extended helix into arches
        that read as cusps, and mixes depth into the horizontal coordinate).
    stripe : bool
        Paint the faces nearest d1 (``phi`` enters here and only here).
    n_around, max_rings : int
        Faces around the tube; rings along it (the samples are thinned to at most this).
    colour, stripe_colour : colour, optional
    title : str

    Returns
    -------
    matplotlib Axes

    Raises
    ------
    ValueError
        For fewer than two samples, a non-positive radius, ``n_around < 4``.

    Notes
    -----
    The material frame is ``R = Rz(psi) Ry(theta) Rz(phi)``: ``d3`` is the tangent of the
    paper's eq. (7) and phi obeys ``phi' = P_phi/(Gamma0 mu) - psi' cos theta`` with
    ``mu = 1`` (the centreline does not depend on mu). The stripe rotates about the
    centreline at the twist density ``u3 = P_phi/Gamma0`` relative to a frame that does not
    twist. Shading is Lambertian plus a little ambient light, from the upper left in front,
    darkened with depth (the far side of a coil is darker).

    Examples
    --------
    >>> import kirchtaylor as kt
    >>> rod = kt.Rod(kt.RodParameters())
    >>> ax = kt.plot_rod(kt.orbit(rod, (rod.theta0, 0.0), 100.0, 401))
    """
    from matplotlib.collections import PolyCollection

    xyz = np.asarray(orbit.xyz, dtype=float)
    if xyz.ndim != 2 or xyz.shape[0] < 2:
        raise ValueError(f"orbit must have at least two samples, but it has {xyz.shape[0]}")
    if int(n_around) < 4:
        raise ValueError(f"n_around must be at least 4, but it is {n_around!r} instead")
    keep = np.unique(np.linspace(0, xyz.shape[0] - 1, min(int(max_rings), xyz.shape[0]))
                     .round().astype(int))
    xyz = xyz[keep]
    frame = np.asarray(orbit.frame, dtype=float)[keep]
    a, el = math.radians(azimuth), math.radians(elevation)
    side = np.array([math.cos(a), math.sin(a), 0.0])
    e3 = np.array([0.0, 0.0, 1.0])
    # NOTE: the view turns from side-on towards -e3 (the way the paper's rods run, cos theta0
    # < 0), so the horizontal page direction stays close to e3.
    view = math.cos(el) * side - math.sin(el) * e3  # towards the viewer
    across = math.cos(el) * e3 + math.sin(el) * side  # page horizontal
    up = np.array([-math.sin(a), math.cos(a), 0.0])  # page vertical
    if radius is None:
        radius = default_radius(orbit)
    if not (math.isfinite(radius) and radius > 0):
        raise ValueError(f"radius must be positive, but it is {radius!r} instead")
    pts, nrm = tube_mesh(xyz, frame, float(radius), int(n_around))
    # quads between ring i and i+1, faces j and j+1 (mod n_around)
    j0 = np.arange(n_around)
    j1 = (j0 + 1) % n_around
    quads = np.stack([pts[:-1, j0], pts[1:, j0], pts[1:, j1], pts[:-1, j1]], axis=2)
    normal = nrm[:-1, j0] + nrm[1:, j0] + nrm[:-1, j1] + nrm[1:, j1]
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    facing = normal @ view
    front = facing > -0.05  # back faces are hidden by the front ones
    quads, normal = quads[front], normal[front]
    depth = quads.mean(axis=1) @ view
    centre = np.broadcast_to(((xyz[:-1] + xyz[1:]) @ view / 2)[:, None], front.shape)[front]
    order = np.argsort(depth)
    quads, normal, centre = quads[order], normal[order], centre[order]
    light = 0.6 * view + 0.6 * up - 0.4 * across
    light /= np.linalg.norm(light)
    shade = 0.35 + 0.65 * np.clip(normal @ light, 0.0, 1.0)
    # depth cue: the far side of a coil darker, so the strands in front read as in front
    near = (centre - centre.min()) / max(float(np.ptp(centre)), 1e-12)
    shade *= 0.5 + 0.5 * near
    base = np.broadcast_to(_rgb(colour, _TUBE), (quads.shape[0], 3)).copy()
    if stripe:
        band = np.broadcast_to(j0, front.shape)[front][order]
        on = (band == 0) | (band == n_around - 1)  # the faces either side of d1
        base[on] = _rgb(stripe_colour, _STRIPE)
    rgb = np.clip(base * shade[:, None], 0, 1)
    verts = np.stack([quads @ across, quads @ up], axis=-1)
    if ax is None:
        from ._plot import figure

        width, length = (float(np.ptp(verts[..., i])) for i in (1, 0))
        fig = figure(figsize=(10, min(10.0, 10 * width / max(length, 1e-9)) + 1.0))
        ax = fig.add_subplot()
    coll = PolyCollection(list(verts), facecolors=rgb, edgecolors=rgb, linewidths=0.25)
    coll.set_rasterized(True)  # thousands of faces: a vector PDF would be slow to open
    coll.set_in_layout(False)  # inside the limits anyway; measuring its faces is slow
    ax.add_collection(coll)
    ax.set_aspect("equal", adjustable="box")
    pad = 1.5 * radius
    ax.set_xlim(verts[..., 0].min() - pad, verts[..., 0].max() + pad)
    ax.set_ylim(verts[..., 1].min() - pad, verts[..., 1].max() + pad)
    if xyz[-1] @ across < xyz[0] @ across:
        ax.invert_xaxis()  # the rod starts on the left
    ax.set_xlabel("z, along the force (scaled units)" if elevation == 0 else
                  f"along the force (scaled units; view {elevation:g} deg off side-on)")
    ax.set_ylabel(_axis_name(azimuth) + " (scaled units)")
    if title:
        ax.set_title(title)
    return ax


def _axis_name(azimuth: float) -> str:
    a = azimuth % 360
    names = {270.0: "x", 90.0: "-x", 0.0: "y", 180.0: "-y"}
    return names.get(round(a, 9), f"across (view azimuth {azimuth:g} deg)")


def _rgb(colour: Any, default: np.ndarray) -> np.ndarray:
    if colour is None:
        return default
    from matplotlib.colors import to_rgb

    return np.array(to_rgb(colour))


def plot_rod_figure(cases: list[tuple[str, Any]], theta0: float, *, suptitle: str = "") -> Any:
    """One row per case: the rod (along the page) paired with ``theta(s) - theta0``.

    A long rod spans the width above its theta panel (cut into up to six pieces drawn one
    under another when it is over ~12 times longer than wide); a compact one sits beside it.

    ``cases`` holds ``(label, orbit or None)``; a missing orbit leaves a note in its row.
    Each theta panel has its own vertical scale, so a deviation of 1e-3 is as visible as one
    of 0.5 (the title gives its size).
    """
    from ._plot import figure

    # a long rod: its panel spans the ~10 inch width, as tall as equal scale needs (plus
    # title, ticks and label), theta below; a compact one (it would be over 3.5 inches
    # tall): the rod on the left, theta beside it; a missing orbit: a thin row
    rows: list[tuple[str, float, float, int]] = []
    for _, o in cases:
        if o is None or o.s.size < 2:
            rows.append(("none", 0.5, 0.0, 0))
            continue
        x = o.xyz.astype(float)
        tube = 3 * default_radius(o)
        aspect = (float(np.ptp(x[:, 0])) + tube) / max(float(np.ptp(x[:, 2])) + tube, 1e-9)
        if 10.0 * aspect > 3.5:
            rows.append(("beside", 3.9, min(6.0, 3.1 / aspect), 1))
            continue
        # a rod over ~12 times longer than wide is cut into pieces drawn one under another
        # (like lines of text), each at most ~12 times longer than wide
        pieces = min(6, max(1, math.ceil(0.08 / aspect)))
        rod_h = pieces * (10.0 * pieces * aspect + 0.9)
        rows.append(("stacked", rod_h + 1.2, rod_h, pieces))
    fig = figure(figsize=(11, sum(r[1] for r in rows) + 0.5), layout="constrained")
    subs = np.atleast_1d(fig.subfigures(len(rows), 1, height_ratios=[r[1] for r in rows]))
    for sub, (label, o), (kind, height, size, pieces) in zip(subs, cases, rows, strict=True):
        if kind == "none":
            sub.suptitle(f"{label}: no such orbit found", x=0.01, ha="left", fontsize=10)
            continue
        dev = o.theta.astype(float) - theta0
        sub.suptitle(f"{label}    max|theta - theta0| = {np.max(np.abs(dev)):.3g},"
                     f"  Wr = {o.writhe:.3f}, Tw = {o.twist_number:.3f} turns",
                     x=0.01, ha="left", fontsize=10)
        cell = (sub.add_gridspec(pieces + 1, 1, height_ratios=[size / pieces] * pieces
                                 + [height - size])
                if kind == "stacked" else
                sub.add_gridspec(1, 2, width_ratios=[size, 10.2 - size]))
        # NOTE: no sharex across subfigures: matplotlib redraws the whole figure on every
        # limit change of an axis shared with another (sub)figure (6 s for Fig. 3)
        ax_th = sub.add_subplot(cell[-1])
        radius = default_radius(o)
        cuts = np.linspace(0, o.s.size - 1, pieces + 1).round().astype(int)
        rod_axes = []
        for i in range(pieces):
            ax_rod = sub.add_subplot(cell[i])
            rod_axes.append(ax_rod)
            a, b = cuts[i], cuts[i + 1] + 1
            piece = o if pieces == 1 else replace(
                o, s=o.s[a:b], theta=o.theta[a:b], p_theta=o.p_theta[a:b], psi=o.psi[a:b],
                phi=o.phi[a:b], xyz=o.xyz[a:b], K=o.K[a:b])
            plot_rod(piece, ax_rod, radius=radius)
            if pieces > 1:
                ax_rod.set_title(f"s = {float(o.s[a]):.4g} to {float(o.s[b - 1]):.4g}",
                                 loc="left", fontsize=8)
        for ax in (*rod_axes, ax_th):
            ax.tick_params(labelsize=8)
        for ax_rod in rod_axes:
            ax_rod.xaxis.label.set_size(8)
            ax_rod.yaxis.label.set_size(8)
        ax_th.plot(o.s.astype(float), dev, lw=0.9, color="tab:blue")
        ax_th.axhline(0.0, color="0.6", lw=0.6, ls=":")
        lo, hi = min(float(dev.min()), -1e-3), max(float(dev.max()), 1e-3)
        ax_th.set_ylim(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo))
        ax_th.set_ylabel(r"$\theta - \theta_0$ (rad)", fontsize=8)
        ax_th.set_xlabel("arc length s (scaled units)", fontsize=8)
        ax_th.set_xlim(float(o.s[0]), float(o.s[-1]))
    if suptitle:
        fig.suptitle(suptitle, fontsize=12)
    return fig


def save_rod_figure(fig: Any, path: Any, *, pdf: bool = False, dpi: int = 150) -> list[Path]:
    """Write ``fig`` as a 256-colour PNG (and a PDF beside it when ``pdf``); close it.

    # NOTE: the shaded tubes make a full-colour PNG ~3x larger than a 256-colour one that
    # looks the same (Figs. 2-4: 2.0 MB against 0.7 MB at 120 dpi), and report.html embeds
    # every figure: this keeps it under 10 MB with the 3D viewer. No ``bbox_inches="tight"``
    # (the constrained layout already fits the page): it would draw every figure twice,
    # about 1 s of CPU each for Figs. 2-4.
    """
    import matplotlib.pyplot as plt
    from PIL import Image

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    out = [p.with_suffix(".png")]
    fig.savefig(out[0], dpi=dpi)
    if pdf:
        out.append(p.with_suffix(".pdf"))
        fig.savefig(out[1], dpi=dpi)
    plt.close(fig)
    with Image.open(out[0]) as im:
        small = im.convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT,
                                           dither=Image.Dither.NONE)
    small.save(out[0], optimize=True)
    return out
