"""Figures: strobe maps and 3D rod shapes (matplotlib, headless)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["figure", "plot_shape", "plot_strobe", "save"]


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
    fig.savefig(out[0], dpi=dpi, bbox_inches="tight")
    if pdf:
        out.append(p.with_suffix(".pdf"))
        fig.savefig(out[1], bbox_inches="tight")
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
    styles = {"elliptic": ("o", "tab:green"), "hyperbolic": ("x", "tab:red"),
              "flip": ("s", "tab:purple"), "parabolic": ("D", "tab:orange")}
    for fp in fixed_points:
        m, c = styles.get(getattr(fp, "stability", ""), ("*", "k"))
        ax.plot(float(fp.theta), float(fp.p_theta), m, color=c, ms=6, mfc="none", mew=1.5)
    ax.set_xlabel(r"$\theta$ (rad)")
    ax.set_ylabel(r"$P_\theta$ (scaled units)")
    if title:
        ax.set_title(title)


def plot_shape(ax: Any, xyz: np.ndarray, *, title: str = "", colour: str = "tab:blue") -> None:
    """Draw a rod centreline on a 3D axis with equal aspect."""
    x = np.asarray(xyz, dtype=float)
    ax.plot(x[:, 0], x[:, 1], x[:, 2], color=colour, lw=0.8)
    lo, hi = x.min(0), x.max(0)
    ax.set_box_aspect(tuple(np.maximum(hi - lo, 1e-9 * max(1.0, float(np.ptp(x))))))
    ax.tick_params(labelsize=6, pad=0)
    ax.set_xlabel("x", fontsize=7, labelpad=-6)
    ax.set_ylabel("y", fontsize=7, labelpad=-6)
    ax.set_zlabel("z (along F)", fontsize=7, labelpad=-4)
    if title:
        ax.set_title(title)


def _colours(n: int) -> list[Any]:
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    return [cmap(v) for v in np.linspace(0, 1, max(n, 1))]
