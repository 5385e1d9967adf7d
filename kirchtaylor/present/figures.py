"""Every figure of the package (matplotlib, headless), with one style table.

Strobe maps, indicator maps, continuation branches, the resonance chart and rods drawn as
shaded tubes; `STABILITY_STYLE`, `BIFURCATION_STYLE` and the locus styles give every figure
the same marker and colour for the same thing.

Rods: the tube is projected orthographically onto the plane that contains the force axis and
drawn on an ordinary (2-D) matplotlib axes, with the force axis along the page. A 3-D axes
would fit the box of a long rod into a square panel (a rod 300 long and 13 wide becomes a
thin column), crowd its tick labels and draw a helix seen at a slant as a cusped curve; on
a 2-D axes the scale is equal in both directions, the panel can be as wide as the rod, the
ticks are ordinary ticks in scaled units, and the depth is carried by the shading and by
occlusion (faces sorted back to front, back faces culled).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from ..io.atomic import write_with
from ..io.export import default_radius

__all__ = ["BIFURCATION_STYLE", "CODIM2_MARK", "LOCUS_STYLE", "STABILITY_STYLE",
           "default_radius", "figure", "plot_branches", "plot_chart", "plot_convergence",
           "plot_indicator_grid", "plot_indicator_map",
           "plot_rod", "plot_rod_figure", "plot_strobe", "save", "save_rod_figure", "tube_mesh"]

#: Marker, colour and line style of a periodic orbit by its stability.
STABILITY_STYLE: dict[str, tuple[str, str, str]] = {
    "elliptic": ("o", "tab:green", "-"),
    "hyperbolic": ("x", "tab:red", "--"),
    "flip": ("s", "tab:purple", ":"),
    "parabolic": ("D", "tab:orange", "-"),
    "unknown": ("*", "tab:gray", "-"),
}
#: Marker and colour of a bifurcation point by its kind.
BIFURCATION_STYLE: dict[str, tuple[str, str]] = {
    "fold": ("o", "k"),
    "period-doubling": ("s", "tab:purple"),
    "pitchfork": ("^", "tab:blue"),
    "branch-point": ("D", "tab:gray"),
}


def mark_fixed_points(ax: Any, fixed_points: Sequence[Any], *, ms: float = 6,
                      on_dark: bool = False) -> None:
    """Mark periodic orbits (objects with ``.theta``, ``.p_theta``, ``.stability``) by
    stability; ``on_dark`` lightens the colours for a dark image."""
    for fp in fixed_points:
        m, c, _ = STABILITY_STYLE.get(getattr(fp, "stability", ""), STABILITY_STYLE["unknown"])
        if on_dark and c in ("tab:red", "tab:green"):
            c = {"tab:red": "tab:cyan", "tab:green": "lime"}[c]
        ax.plot(float(fp.theta), float(fp.p_theta), m, color=c, ms=ms, mfc="none", mew=1.5)


def figure(*args: Any, **kwargs: Any) -> Any:
    """A matplotlib figure on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt.figure(*args, **kwargs)


def save(fig: Any, path: str | Path, *, pdf: bool = False, dpi: int = 300, tight: bool = True,
         colours: int | None = None, pdf_dpi: float | None = None) -> list[Path]:
    """Write ``fig`` as PNG (and a vector PDF beside it when ``pdf``); close it.

    ``tight`` crops both files to what is drawn (matplotlib's ``bbox_inches="tight"``);
    ``colours`` quantises the PNG to that many colours; ``pdf_dpi`` is the resolution of
    the PDF's rasterised parts (default: the figure's).

    # NOTE: ``savefig`` runs a dry draw before the real one when the figure has a layout
    # engine or a tight box. The PDF keeps the layout (and box) of the PNG's draw, which
    # skips its dry draw; an uncropped PNG is drawn on the canvas (the layout runs inside
    # that one draw) and encoded from memory. Measured (CPU, median of 5-6): Fig. 1's two
    # files 1.68 s against 2.18 s; a rod figure's 1.92 s against 2.63 s. Files are written
    # under temporary names and renamed: a kill never leaves a truncated figure.
    """
    import matplotlib.pyplot as plt
    from matplotlib import rcParams
    from PIL import Image

    p = Path(path)
    out = [p.with_suffix(".png")]
    own_dpi = fig.get_dpi()
    box = None
    try:
        if tight:
            write_with(out[0], lambda tmp: fig.savefig(tmp, dpi=dpi, bbox_inches="tight"))
            box = fig.get_tightbbox().padded(rcParams["savefig.pad_inches"])
        else:
            fig.set_dpi(dpi)
            fig.canvas.draw()
            img = Image.fromarray(np.asarray(fig.canvas.buffer_rgba())[..., :3])
            if colours is not None:
                img = img.quantize(colors=colours, method=Image.Quantize.MEDIANCUT,
                                   dither=Image.Dither.NONE)
            write_with(out[0], lambda tmp: img.save(tmp, format="PNG",
                                                    optimize=colours is not None))
        if pdf:
            out.append(p.with_suffix(".pdf"))
            fig.set_layout_engine(None)  # no engine: no dry draw ("none" keeps a placeholder)
            write_with(out[1], lambda tmp: fig.savefig(tmp, dpi=pdf_dpi or own_dpi,
                                                       bbox_inches=box))
    finally:
        plt.close(fig)
    return out


def plot_strobe(ax: Any, points: np.ndarray, *, title: str = "", marker_size: float = 0.3,
                fixed_points: Sequence[Any] = ()) -> None:
    """Scatter the strobe points of every orbit on ``ax`` (theta horizontal, P_theta
    vertical); mark fixed points by stability."""
    pts = np.asarray(points, dtype=float)
    n = pts.shape[0]
    colours = _colours(n)
    for i in range(n):
        ax.plot(pts[i, :, 0], pts[i, :, 1], ".", ms=marker_size, color=colours[i],
                rasterized=True)
    mark_fixed_points(ax, fixed_points)
    ax.set_xlabel(r"$\theta$ (rad)")
    ax.set_ylabel(r"$P_\theta$ (scaled units)")
    if title:
        ax.set_title(title)


def plot_indicator_map(ax: Any, imap: Any, *, indicator: str = "fli",
                       fixed_points: Sequence[Any] = (), title: str = "",
                       vmax: float | None = None) -> Any:
    """Draw an `IndicatorMap` on ``ax`` cell by cell (theta horizontal, P_theta vertical),
    each cell centred on its grid point, and mark ``fixed_points`` by stability. Returns
    the mesh (for a colour bar)."""
    vals = imap.values(indicator).astype(float)
    finite = vals[np.isfinite(vals)]
    top = vmax if vmax is not None else (float(np.percentile(finite, 99.5))
                                         if finite.size else 1.0)
    bottom = 0.0 if indicator != "megno" else min(0.0, float(finite.min()) if finite.size
                                                  else 0.0)
    mesh = ax.pcolormesh(imap.theta_edges, imap.p_theta_edges, vals, cmap="magma",
                         vmin=bottom, vmax=top, shading="flat", rasterized=True)
    mark_fixed_points(ax, fixed_points, ms=7, on_dark=True)
    ax.set_xlabel(r"$\theta$ (rad)")
    ax.set_ylabel(r"$P_\theta$ (scaled units)")
    if title:
        ax.set_title(title)
    return mesh


def plot_indicator_grid(ax: Any, theta_edges: Any, p_theta_edges: Any, values: Any, *,
                        vmin: float, vmax: float, label: str,
                        marks: dict[str, float] | None = None,
                        fixed_points: Sequence[Any] = (), title: str = "") -> Any:
    """An indicator on a grid of cells (arrays only: edges (nt + 1,), (np + 1,), values
    (np, nt)) with a colour bar on the fixed scale ``[vmin, vmax]`` (values beyond it
    saturate, NaN cells grey) and ``marks`` (name -> value) drawn as lines on the bar.
    Returns the axes (a new figure when ``ax`` is None)."""
    import matplotlib as mpl

    if ax is None:
        ax = figure(figsize=(7.5, 5)).add_subplot(111)
    cmap = mpl.colormaps["magma"].with_extremes(bad="0.6")
    vals = np.ma.masked_invalid(np.asarray(values, dtype=float))
    mesh = ax.pcolormesh(np.asarray(theta_edges, float), np.asarray(p_theta_edges, float),
                         vals, cmap=cmap, vmin=vmin, vmax=vmax, shading="flat",
                         rasterized=True)
    shown = {name: v for name, v in (marks or {}).items() if vmin <= v <= vmax}
    colours = ("cyan", "lime", "white")
    if shown:
        label += "\nlines: " + ", ".join(f"{name} {colours[i % 3]}"
                                          for i, name in enumerate(shown))
    bar = ax.figure.colorbar(mesh, ax=ax, pad=0.02, extend="max", label=label)
    for i, v in enumerate(shown.values()):
        bar.ax.axhline(v, color=colours[i % 3], lw=2)
    mark_fixed_points(ax, fixed_points, ms=7, on_dark=True)
    ax.set_xlabel(r"$\theta$ (rad)")
    ax.set_ylabel(r"$P_\theta$ (scaled units)")
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def plot_convergence(ax: Any, periods: Any, running: Any, final: Any, error: Any = None, *,
                     period: float, ylabel: str, labels: Sequence[str] | None = None) -> Any:
    """Running estimates of an exponent (arrays: periods (m,), running (n, m), final (n,),
    error (n,) or None) against the period count on log axes, each ending in its error bar,
    with the regular orbit's ``log(k) / (k T)`` (grey) for reference. Returns the axes (a
    new figure when ``ax`` is None)."""
    if ax is None:
        ax = figure(figsize=(7.5, 4.5)).add_subplot(111)
    k = np.asarray(periods, dtype=float)
    run = np.atleast_2d(np.asarray(running, dtype=float))
    fin = np.atleast_1d(np.asarray(final, dtype=float))
    colours = _colours(run.shape[0])
    for i in range(run.shape[0]):
        lab = labels[i] if labels is not None else (f"orbit {i}" if run.shape[0] <= 8 else None)
        ax.plot(k, np.abs(run[i]), color=colours[i], lw=1.0, label=lab)
        if error is not None and np.isfinite(error[i]):
            ax.errorbar([k[-1]], [abs(fin[i])], yerr=[[min(error[i], 0.99 * abs(fin[i]))],
                                                      [error[i]]],
                        fmt="o", ms=3, color=colours[i], capsize=3)
    ref = np.log(np.maximum(k, 2.0)) / (k * period)
    ax.plot(k, ref, color="0.5", ls="--", lw=1.0, label=r"$\log(k)/(kT)$ (regular)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("periods k")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7, loc="lower left")
    return ax


def plot_branches(ax: Any, branches: Sequence[Any], theta0: float,
                  window: tuple[float, float]) -> None:
    """Continuation branches: theta of the orbit against omega/omega0, the line style by
    stability, bifurcations marked, theta0 dotted."""
    seen: set[str] = set()
    for br in branches:
        w, th, st = br.omega_ratio, br.theta, br.stability
        start = 0
        for i in range(1, len(w) + 1):
            if i == len(w) or st[i] != st[start]:
                _, colour, ls = STABILITY_STYLE.get(str(st[start]), STABILITY_STYLE["unknown"])
                seg = slice(start, min(i + 1, len(w)))  # overlap one point: no gaps
                label = str(st[start]) if st[start] not in seen else None
                seen.add(str(st[start]))
                ax.plot(w[seg], th[seg], ls, color=colour, lw=1.4, label=label)
                start = i
        for b in br.bifurcations:
            m, c = BIFURCATION_STYLE[b.kind]
            label = b.kind if b.kind not in seen else None
            seen.add(b.kind)
            ax.plot(b.omega_ratio, b.theta, m, color=c, mfc="none", ms=7, label=label)
    ax.axhline(theta0, color="k", ls=":", lw=1, label=r"$\theta_0$")
    ax.set_ylim(*window)
    ax.set_xlabel(r"$\omega/\omega_0$")
    ax.set_ylabel(r"$\theta$ of the fixed point (rad)")
    ax.legend(fontsize=8, loc="best")


def _colours(n: int) -> list[Any]:
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    return [cmap(v) for v in np.linspace(0, 1, max(n, 1))]


#: Colour and line style of a locus by its kind (`plot_chart`).
LOCUS_STYLE: dict[str, tuple[str, Any]] = {
    "fold": ("k", "-"), "period-doubling": ("tab:purple", "--"),
    "pitchfork": ("tab:blue", "-."), "1:3": ("tab:orange", ":"),
    "1:4": ("tab:green", (0, (5, 2, 1, 2))),
}
#: Marker and size of a codim-2 point of a locus by its kind.
CODIM2_MARK: dict[str, tuple[str, float]] = {
    "cusp": ("*", 11), "turn-omega": ("<", 6), "turn-parameter": ("v", 6), "root": ("o", 6),
    "M=-I": ("D", 7), "M=+I": ("s", 7),
}


def plot_chart(chart: Any, ax: Any = None, *, marks: Sequence[float] = (),
               roots: dict[str, list[float]] | None = None) -> Any:
    """The resonance chart (`kirchtaylor.Chart`) on ``ax``: the shading, the loci by kind
    and order, their codim-2 points, the seed line with ``marks`` (the paper's nine
    frequencies) on it, and ``roots`` (`kirchtaylor.axis_roots`, by kind) on the axis.
    Returns the axes."""
    if ax is None:
        ax = figure(figsize=(10, 7)).add_subplot(111)
    sh = np.ma.masked_invalid(chart.shade)
    mesh = ax.pcolormesh(chart.shade_omega, chart.shade_alpha, sh, shading="nearest",
                         cmap="Blues", vmin=0.0, vmax=max(0.05, float(np.nanmax(
                             chart.shade)) if np.isfinite(chart.shade).any() else 1.0),
                         rasterized=True)
    ax.figure.colorbar(mesh, ax=ax, pad=0.01,
                       label=r"helix-born orbit: $\max_s|\theta-\theta_0|$ (rad)")
    seen: set[str] = set()
    for loc in chart.loci:
        col, ls = LOCUS_STYLE[loc.kind]
        name = loc.kind if loc.order == 1 else f"{loc.kind} (period {loc.order})"
        lab = None if name in seen else name
        seen.add(name)
        ax.plot(loc.omega_ratio, loc.values, color=col, ls=ls, label=lab,
                lw=1.3 if loc.order == 1 else 0.8, alpha=1.0 if loc.order == 1 else 0.55)
    marked: set[str] = set()
    for loc in chart.loci:
        for c in loc.codim2:
            m, ms = CODIM2_MARK.get(c.kind, ("P", 7))
            failed = getattr(c, "status", "refined") == "failed"
            name = c.kind + (" (not refined)" if failed else "")
            lab = None if name in marked else name
            marked.add(name)
            ax.plot(c.omega_ratio, c.value, m, ms=ms, color="white" if failed else "tab:red",
                    mec="k", mew=0.5, label=lab, zorder=5)
    stopped = 0
    for loc in chart.loci:
        ends = getattr(loc, "ends", ("", ""))
        for j, how in zip((0, -1), ends, strict=False):
            if how in ("", "left", "root", "closed") or not len(loc.omega_ratio):
                continue
            stopped += 1
            w, v = loc.omega_ratio[j], loc.values[j]
            ax.plot(w, v, "X", ms=10, color="red", mec="k", mew=0.7, zorder=7,
                    label=None if stopped > 1 else "a locus stopped here")
            ax.annotate(f"{loc.kind} locus stopped ({how})", (w, v), xytext=(6, 6),
                        textcoords="offset points", fontsize=7, color="red")
    ax.axhline(chart.alpha_line, color="0.4", lw=0.8, ls=(0, (2, 2)))
    r = [w for w in marks if chart.omega_range[0] <= w <= chart.omega_range[1]]
    ax.plot(r, [chart.alpha_line] * len(r), "|", color="k", ms=10, mew=1.5,
            label=f"the paper's nine frequencies (alpha = {chart.alpha_line:g})")
    for kind, ws in (roots or {}).items():
        col = LOCUS_STYLE[kind][0]
        ax.plot(ws, [0.0] * len(ws), "^", color=col, ms=5, clip_on=False, zorder=6)
    ax.set_xscale("log")
    ax.set_xlim(*chart.omega_range)
    ax.set_ylim(*chart.alpha_range)
    ticks = [t for t in (0.2, 0.25, 1 / 3, 0.4, 0.5, 2 / 3, 1, 2, 3, 4, 5)
             if chart.omega_range[0] <= t <= chart.omega_range[1]]
    ax.set_xticks(ticks)
    ax.set_xticklabels([f"{t:.3g}" for t in ticks])
    ax.minorticks_off()
    ax.set_xlabel(r"$\omega/\omega_0$")
    ax.set_ylabel(r"$\alpha$")
    status = getattr(chart, "status", "ok")
    ax.set_title("Loci of the symmetric period-1 (and period-2) orbits; triangles on the"
                 " axis: where the"
                 r" helix's trace at $\alpha = 0$ meets each condition"
                 + ("" if status == "ok" else f"\nchart {status}: {stopped} locus end(s)"
                    " stopped before leaving the window (red X)"), fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=5, fontsize=8,
              frameon=False)
    return ax


# --------------------------------------------------------------------------- rods

_TUBE = np.array([0.62, 0.74, 0.86])  # light steel blue
_STRIPE = np.array([0.80, 0.25, 0.10])  # brick red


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
    """Write a figure of rods as a 256-colour PNG (and a PDF beside it when ``pdf``).

    # NOTE: the shaded tubes make a full-colour PNG ~3x larger than a 256-colour one that
    # looks the same (Figs. 2-4: 2.0 MB against 0.7 MB at 120 dpi), and report.html embeds
    # every figure: this keeps it under 10 MB with the 3D viewer. Not cropped (the
    # constrained layout already fits the page).
    """
    return save(fig, path, pdf=pdf, dpi=dpi, tight=False, colours=256, pdf_dpi=dpi)
