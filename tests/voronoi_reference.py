"""A slow, obviously correct reference for the evader's Voronoi cell (tests only).

The cell of the evader ``e`` is the set of points of the arena that are at least as close to ``e`` as to every
other site. Every other site ``s`` contributes the half-plane ``|q - e|^2 <= |q - s|^2``, i.e.
``(s - e) . q <= (|s|^2 - |e|^2) / 2``; the arena is the regular polygon circumscribing the arena circle with
``n_arena_sides`` tangents at angles ``2 pi m / n`` (the simulator's arena bound). The reference starts from that
polygon and clips it by every half-plane in turn (Sutherland-Hodgman), one state at a time, in plain Python:
no batching, no closed forms, no pruning of sites. A half-plane whose site coincides with the evader
(``s = e``) is the whole plane and clips nothing, and a site repeated twice clips the same half-plane twice,
which changes nothing: the degenerate cases need no special handling here.
"""

from __future__ import annotations

import math

import numpy as np

from pursuit_evasion.geometry import boundary_points


def _clip(polygon: list[tuple[float, float]], nx: float, ny: float, c: float) -> list[tuple[float, float]]:
    """Sutherland-Hodgman: the part of a convex polygon with ``nx x + ny y <= c``."""
    out: list[tuple[float, float]] = []
    for k, p in enumerate(polygon):
        q = polygon[(k + 1) % len(polygon)]
        fp, fq = nx * p[0] + ny * p[1] - c, nx * q[0] + ny * q[1] - c
        if fp <= 0:
            out.append(p)
        if (fp < 0 < fq) or (fq < 0 < fp):
            t = fp / (fp - fq)
            out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
    return out


def arena_polygon(arena_radius: float, n_sides: int) -> list[tuple[float, float]]:
    """Vertices (counter-clockwise) of the regular polygon whose sides touch the arena circle at 2 pi m / n."""
    vertex_radius = arena_radius / math.cos(math.pi / n_sides)
    return [
        (
            vertex_radius * math.cos(2 * math.pi * (m + 0.5) / n_sides),
            vertex_radius * math.sin(2 * math.pi * (m + 0.5) / n_sides),
        )
        for m in range(n_sides)
    ]


def reference_cell(
    evader: np.ndarray,
    pursuers: np.ndarray,
    arena_radius: float,
    n_boundary_points: int,
    n_arena_sides: int = 64,
) -> list[tuple[float, float]]:
    """The evader's cell among the pursuers and the boundary sites, bounded by the arena polygon.

    :param evader: ``[2]``; ``pursuers``: ``[N, 2]``.
    :return: the cell's vertices, counter-clockwise.
    """
    ex, ey = float(evader[0]), float(evader[1])
    polygon = arena_polygon(arena_radius, n_arena_sides)
    sites = np.concatenate([np.asarray(pursuers, dtype=float), boundary_points(n_boundary_points, arena_radius)])
    for sx, sy in sites.tolist():
        nx, ny = sx - ex, sy - ey
        if nx == 0.0 and ny == 0.0:
            continue  # a site on the evader: the half-plane is the whole plane
        polygon = _clip(polygon, nx, ny, 0.5 * (sx * sx + sy * sy - ex * ex - ey * ey))
        if not polygon:
            break
    return polygon


def reference_area_centroid(polygon: list[tuple[float, float]]) -> tuple[float, np.ndarray]:
    """Shoelace area and centroid of a polygon given counter-clockwise (summed relative to its first vertex)."""
    ox, oy = polygon[0]
    area = cx = cy = 0.0
    for k, (x0, y0) in enumerate(polygon):
        x1, y1 = polygon[(k + 1) % len(polygon)]
        x0, y0, x1, y1 = x0 - ox, y0 - oy, x1 - ox, y1 - oy
        cross = x0 * y1 - x1 * y0
        area += cross
        cx += (x0 + x1) * cross
        cy += (y0 + y1) * cross
    area *= 0.5
    return area, np.array([cx, cy]) / (6.0 * area) + np.array([ox, oy])
