"""Every figure of the package (matplotlib, headless), with one style table.

Strobe maps, indicator maps, continuation branches and 3D rod shapes; `STABILITY_STYLE`
and `BIFURCATION_STYLE` give every figure the same marker and colour for the same thing.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .io.atomic import write_with

__all__ = ["BIFURCATION_STYLE", "CODIM2_MARK", "LOCUS_STYLE", "STABILITY_STYLE", "figure",
           "plot_branches", "plot_chart", "plot_indicator_map", "plot_strobe", "save"]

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


def save(fig: Any, path: str | Path, *, pdf: bool = False, dpi: int = 300) -> list[Path]:
    """Write ``fig`` as PNG (and a vector PDF beside it when ``pdf``); close it."""
    import matplotlib.pyplot as plt

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    out = [p.with_suffix(".png")]
    # written under temporary names and renamed: a kill never leaves a truncated figure
    try:
        write_with(out[0], lambda tmp: fig.savefig(tmp, dpi=dpi, bbox_inches="tight"))
        if pdf:
            out.append(p.with_suffix(".pdf"))
            write_with(out[1], lambda tmp: fig.savefig(tmp, bbox_inches="tight"))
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
}


def plot_chart(chart: Any, ax: Any = None) -> Any:
    """The resonance chart (`kirchtaylor.Chart`) on ``ax``: the shading, the loci by kind
    and order, their codim-2 points, the seed line with the paper's nine frequencies, and
    the roots of `kirchtaylor.axis_roots` on the axis. Returns the axes."""
    from ._chart import PAPER_RATIOS, axis_roots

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
            m, ms = CODIM2_MARK[c.kind]
            lab = None if c.kind in marked else c.kind
            marked.add(c.kind)
            ax.plot(c.omega_ratio, c.value, m, ms=ms, color="tab:red", mec="k",
                    mew=0.5, label=lab, zorder=5)
    ax.axhline(chart.alpha_line, color="0.4", lw=0.8, ls=(0, (2, 2)))
    r = [w for w in PAPER_RATIOS if chart.omega_range[0] <= w <= chart.omega_range[1]]
    ax.plot(r, [chart.alpha_line] * len(r), "|", color="k", ms=10, mew=1.5,
            label=f"the paper's nine frequencies (alpha = {chart.alpha_line:g})")
    for kind, ws in axis_roots(chart.omega_range).items():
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
    ax.set_title("Loci of the symmetric period-1 (and period-2) orbits; triangles on the"
                 " axis: where the"
                 r" helix's trace at $\alpha = 0$ meets each condition", fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=5, fontsize=8,
              frameon=False)
    return ax
