"""Matplotlib drawing of arenas (paper Figs. 2-3): arena, agents with headings, trails, control circle and the
evader's Voronoi cell. matplotlib is imported only when something is drawn."""

from __future__ import annotations

from typing import Any

import numpy as np

from pursuit_evasion.config import ArenaConfig
from pursuit_evasion.geometry import voronoi_cell

__all__ = ["draw_arena", "figure_to_rgb", "render_rgb"]

PURSUER_COLOR = "tab:green"
EVADER_COLOR = "tab:red"


def draw_arena(
    ax: Any,
    config: ArenaConfig,
    pursuer_poses: np.ndarray,
    evader_pose: np.ndarray,
    circle: np.ndarray | None = None,
    pursuer_trails: np.ndarray | None = None,
    evader_trail: np.ndarray | None = None,
    show_cell: bool = True,
    title: str | None = None,
) -> None:
    """Draw one arena on a matplotlib axis.

    :param ax: the axis.
    :param config: the scenario.
    :param pursuer_poses: ``[N, 3]``; ``evader_pose``: ``[3]``.
    :param circle: control circle ``[3]`` (x, y, r) or ``None``.
    :param pursuer_trails: ``[T, N, 2]`` past positions; ``evader_trail``: ``[T, 2]``.
    :param show_cell: shade the evader's Voronoi cell.
    :param title: axis title.
    """
    import matplotlib.patches as mpatches

    radius = config.arena_radius
    ax.add_patch(mpatches.Circle((0, 0), radius, fill=False, color="black", lw=1.5))
    if show_cell and np.hypot(*evader_pose[:2]) < radius:
        vertices, counts = voronoi_cell(
            evader_pose[None, :2], pursuer_poses[None, :, :2], radius, config.n_boundary_points
        )
        ax.add_patch(mpatches.Polygon(vertices[0, : counts[0]], closed=True, color=EVADER_COLOR, alpha=0.12, lw=0))
    if circle is not None:
        ax.add_patch(mpatches.Circle(circle[:2], circle[2], fill=False, ls="--", color="tab:blue", lw=1.2))
        ax.plot(*circle[:2], marker="+", color="tab:blue")
    if pursuer_trails is not None and len(pursuer_trails) > 1:
        for i in range(pursuer_trails.shape[1]):
            ax.plot(pursuer_trails[:, i, 0], pursuer_trails[:, i, 1], color=PURSUER_COLOR, lw=1, alpha=0.6)
    if evader_trail is not None and len(evader_trail) > 1:
        ax.plot(evader_trail[:, 0], evader_trail[:, 1], color=EVADER_COLOR, lw=1, alpha=0.6)
    for poses, color in ((pursuer_poses, PURSUER_COLOR), (evader_pose[None], EVADER_COLOR)):
        for x, y, yaw in poses:
            ax.add_patch(mpatches.Circle((x, y), config.agent_radius, color=color))
            ax.arrow(
                x,
                y,
                2.5 * config.agent_radius * np.cos(yaw),
                2.5 * config.agent_radius * np.sin(yaw),
                width=0.4,
                head_width=2.0,
                color=color,
                length_includes_head=True,
            )
    ax.set_xlim(-1.05 * radius, 1.05 * radius)
    ax.set_ylim(-1.05 * radius, 1.05 * radius)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title)


def figure_to_rgb(fig: Any) -> np.ndarray:
    """``[H, W, 3]`` uint8 pixels of a matplotlib figure drawn on an Agg canvas."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def render_rgb(
    config: ArenaConfig, pursuer_poses: np.ndarray, evader_pose: np.ndarray, size: int = 480, **kwargs: Any
) -> np.ndarray:
    """Render one arena to an ``[size, size, 3]`` uint8 image (keyword arguments go to :func:`draw_arena`)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size / 100, size / 100), dpi=100)
    ax = fig.add_axes((0, 0, 1, 1))
    draw_arena(ax, config, pursuer_poses, evader_pose, **kwargs)
    return figure_to_rgb(fig)
