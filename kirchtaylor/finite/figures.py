"""Figures of finite rods: an equilibrium's shape and a branch's curves (matplotlib,
headless, through the presentation stage's `figure`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["STABLE_STYLE", "plot_branch", "plot_shape"]

#: Line style of branch points by stability: stable solid green, unstable dashed red,
#: unknown grey dotted.
STABLE_STYLE = {True: ("tab:green", "-"), False: ("tab:red", "--"), None: ("tab:gray", ":")}


def _figure(**kw: Any) -> Any:
    from ..present.figures import figure

    return figure(**kw)


def plot_shape(eq: Any, ax: Any = None, *, plane: str = "xz", label: str | None = None,
               **kw: Any) -> Any:
    """The centreline of ``eq`` projected on ``plane`` ("xz", "yz" or "xy"), equal axes;
    returns the axes."""
    if ax is None:
        ax = _figure(figsize=(5, 5)).add_subplot(1, 1, 1)
    i, j = ("xyz".index(plane[0]), "xyz".index(plane[1]))
    colour = STABLE_STYLE[eq.stable][0]
    ax.plot(eq.xyz[:, i], eq.xyz[:, j], color=kw.pop("color", colour), label=label, **kw)
    ax.plot([eq.xyz[0, i]], [eq.xyz[0, j]], "ko", ms=3)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(plane[0])
    ax.set_ylabel(plane[1])
    return ax


def _runs(stable: np.ndarray) -> list[tuple[int, int, Any]]:
    out, start = [], 0
    for k in range(1, len(stable) + 1):
        if k == len(stable) or stable[k] != stable[start]:
            out.append((start, k, stable[start]))
            start = k
    return out


def plot_branch(branches: Any, axes: Sequence[Any] | None = None, *,
                quantities: tuple[str, ...] = ("extension", "end_torque")) -> Any:
    """``quantities`` of one branch or several against their parameter, one panel each,
    coloured by stability; folds (black circles) and bifurcations (blue triangles) marked.
    Returns the figure."""
    brs = branches if isinstance(branches, (list, tuple)) else [branches]
    if axes is None:
        fig = _figure(figsize=(5.5 * len(quantities), 4.2))
        axes = [fig.add_subplot(1, len(quantities), k + 1) for k in range(len(quantities))]
    fig = axes[0].figure
    for ax, q in zip(axes, quantities, strict=True):
        for br in brs:
            y = np.asarray(getattr(br, q))
            for a, b, st in _runs(br.stable):
                c, ls = STABLE_STYLE[st]
                sl = slice(max(a - 1, 0), b)
                ax.plot(br.values[sl], y[sl], color=c, ls=ls, lw=1.6)
            for sp in br.folds:
                ax.plot(sp.value, getattr(sp, q), "o", mfc="none", mec="k", ms=7)
            for sp in br.bifurcations:
                ax.plot(sp.value, getattr(sp, q), "^", color="tab:blue", ms=7)
        ax.set_xlabel(brs[0].parameter)
        ax.set_ylabel(q.replace("_", " "))
        ax.grid(alpha=0.3)
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color="tab:green", ls="-", label="stable"),
               Line2D([], [], color="tab:red", ls="--", label="unstable")]
    # the markers in the legend only where a branch has them
    if any(br.folds for br in brs):
        handles.append(Line2D([], [], marker="o", mfc="none", mec="k", ls="", label="fold"))
    if any(br.bifurcations for br in brs):
        handles.append(Line2D([], [], marker="^", color="tab:blue", ls="",
                              label="bifurcation"))
    axes[0].legend(handles=handles, fontsize=8)
    return fig
