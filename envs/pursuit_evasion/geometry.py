"""Small pure geometry functions, batched over a leading arena axis B.

Conventions: points are ``[..., 2]`` arrays in metres; angles are radians wrapped to ``[-pi, pi)``.
"""

from __future__ import annotations

import itertools
from functools import lru_cache
from typing import NamedTuple

import numpy as np

__all__ = [
    "CellEdges",
    "boundary_points",
    "control_circle",
    "incircle",
    "largest_inscribed_circle",
    "polygon_area_centroid",
    "voronoi_area_gradient",
    "voronoi_cell",
    "voronoi_cell_segments",
    "voronoi_centroid",
    "wrap_angle",
]


def wrap_angle(angle: np.ndarray | float) -> np.ndarray:
    """Wrap angles to ``[-pi, pi)``."""
    return (np.asarray(angle) + np.pi) % (2.0 * np.pi) - np.pi


@lru_cache(maxsize=32)
def _unit_circle(n: int) -> np.ndarray:
    angles = 2.0 * np.pi * np.arange(n) / n
    points = np.stack([np.cos(angles), np.sin(angles)], axis=-1)
    points.setflags(write=False)
    return points


def boundary_points(n_points: int, arena_radius: float) -> np.ndarray:
    """The virtual Voronoi sites of paper 3.4: ``n_points`` on the arena circle at angles 2*pi*k/K, k = 0.. K-1.

    :return: ``[K, 2]`` array.
    """
    return arena_radius * _unit_circle(n_points)


def incircle(triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Incircle of triangles.

    :param triangles: ``[..., 3, 2]`` vertices.
    :return: centre ``[..., 2]`` and radius ``[...]``. A degenerate (collinear) triangle gives radius 0 and the
        side-length-weighted point on its segment.
    """
    a_pt, b_pt, c_pt = triangles[..., 0, :], triangles[..., 1, :], triangles[..., 2, :]
    # Side lengths opposite each vertex weight the incentre: I = (a A + b B + c C) / (a + b + c).
    a = np.linalg.norm(b_pt - c_pt, axis=-1)
    b = np.linalg.norm(c_pt - a_pt, axis=-1)
    c = np.linalg.norm(a_pt - b_pt, axis=-1)
    perimeter = a + b + c
    safe = np.where(perimeter > 0, perimeter, 1.0)
    centre = (a[..., None] * a_pt + b[..., None] * b_pt + c[..., None] * c_pt) / safe[..., None]
    centre = np.where((perimeter > 0)[..., None], centre, a_pt)
    ab, ac = b_pt - a_pt, c_pt - a_pt
    twice_area = np.abs(ab[..., 0] * ac[..., 1] - ab[..., 1] * ac[..., 0])
    radius = np.where(perimeter > 0, twice_area / safe, 0.0)
    return centre, radius


@lru_cache(maxsize=16)
def _triples(n: int) -> np.ndarray:
    return np.array(list(itertools.combinations(range(n), 3)), dtype=np.intp)


def largest_inscribed_circle(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Largest circle inside the convex hull of each point set (its Chebyshev centre), exactly.

    The optimum of ``max_x min_j dist(x, edge_j)`` lies where three hull-edge lines are equidistant, so every
    triple of hull edges is solved and the best feasible one kept. A hull has at most N edges, which are
    compacted into N slots per arena first: C(N, 3) triples (56 for N = 8), vectorised over B.

    :param points: ``[B, N, 2]`` with N >= 3.
    :return: centre ``[B, 2]`` and radius ``[B]``; radius 0 and the mean point if the hull is degenerate.
    """
    points = np.asarray(points, dtype=np.float64)
    n_batch, n_points = points.shape[0], points.shape[1]
    i_idx, j_idx = np.nonzero(~np.eye(n_points, dtype=bool))
    start, end = points[:, i_idx], points[:, j_idx]  # every directed pair is a candidate edge [B, P, 2]
    direction = end - start
    length = np.linalg.norm(direction, axis=-1)
    # A directed pair is a counter-clockwise hull edge if no point lies strictly to its right.
    rel = points[:, None, :, :] - start[:, :, None, :]
    cross = direction[:, :, None, 0] * rel[..., 1] - direction[:, :, None, 1] * rel[..., 0]
    tol = 1e-9 * np.maximum(length, 1.0)[..., None] ** 2
    is_edge = np.all(cross >= -tol, axis=-1) & (length > 1e-12)
    # Half-plane n . x <= b with unit outward normal n (right-hand normal of a CCW edge).
    safe_length = np.where(length > 0, length, 1.0)
    normal = np.stack([direction[..., 1], -direction[..., 0]], axis=-1) / safe_length[..., None]
    offset = np.einsum("bpk,bpk->bp", normal, start)
    # Keep the (at most N) hull edges of each arena in N slots.
    slots = np.argsort(~is_edge, axis=1, kind="stable")[:, :n_points]
    is_edge = np.take_along_axis(is_edge, slots, axis=1)
    normal = np.take_along_axis(normal, slots[..., None], axis=1)
    offset = np.take_along_axis(offset, slots, axis=1)
    triples = _triples(n_points)
    n_t, b_t = normal[:, triples], offset[:, triples]  # [B, T, 3, 2], [B, T, 3]
    system = np.concatenate([n_t, np.ones(n_t.shape[:-1] + (1,))], axis=-1)  # n . x + r = b
    det = np.linalg.det(system)
    valid = np.all(is_edge[:, triples], axis=-1) & (np.abs(det) > 1e-12)
    system = np.where(valid[..., None, None], system, np.eye(3))
    solution = np.linalg.solve(system, np.where(valid[..., None], b_t, 0.0)[..., None])[..., 0]
    centre, radius = solution[..., :2], solution[..., 2]
    slack = offset[:, None, :] - np.einsum("bpk,btk->btp", normal, centre)  # distance to every edge
    slack = np.where(is_edge[:, None, :], slack, np.inf)
    feasible = valid & (radius >= 0) & np.all(slack >= radius[..., None] - 1e-7 * (1 + np.abs(radius[..., None])), -1)
    score = np.where(feasible, radius, -np.inf)
    best = np.argmax(score, axis=1)
    rows = np.arange(n_batch)
    found = np.isfinite(score[rows, best])
    out_centre = np.where(found[:, None], centre[rows, best], points.mean(axis=1))
    out_radius = np.where(found, radius[rows, best], 0.0)
    return out_centre, out_radius


def control_circle(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The pursuers' control circle (paper 3.5): the incircle of their triangle for N = 3, the largest circle
    inscribed in their convex hull for N > 3 (which equals the incircle when N = 3).

    :param points: pursuer positions ``[B, N, 2]``.
    :return: centre ``[B, 2]``, radius ``[B]``.
    """
    if points.shape[-2] == 3:
        return incircle(points)
    return largest_inscribed_circle(points)


def polygon_area_centroid(vertices: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Area and centroid of simple polygons stored padded.

    :param vertices: ``[B, V, 2]``, the first ``counts[b]`` rows of arena b are its vertices in order.
    :param counts: ``[B]`` number of valid vertices.
    :return: signed area ``[B]`` (positive for counter-clockwise) and centroid ``[B, 2]``.
    """
    n_vertices = vertices.shape[1]
    index = np.arange(n_vertices)
    nxt = np.where(index[None, :] + 1 < counts[:, None], index[None, :] + 1, 0)
    valid = index[None, :] < counts[:, None]
    p = vertices
    q = np.take_along_axis(vertices, nxt[..., None], axis=1)
    cross = np.where(valid, p[..., 0] * q[..., 1] - q[..., 0] * p[..., 1], 0.0)
    area = 0.5 * cross.sum(axis=1)
    safe = np.where(np.abs(area) > 1e-300, area, 1.0)
    centroid = ((p + q) * cross[..., None]).sum(axis=1) / (6.0 * safe[:, None])
    return area, centroid


def _clip_segments(
    start: np.ndarray,
    direction: np.ndarray,
    t_lo: np.ndarray,
    t_hi: np.ndarray,
    normal: np.ndarray,
    offset: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Restrict the parameter range of lines ``start + t direction`` to the half-planes ``normal . q <= offset``.

    :param start: ``[B, L, 2]``; ``direction``: ``[B, L, 2]``; ``t_lo``, ``t_hi``: ``[B, L]`` current ranges.
    :param normal: ``[B, H, 2]``; ``offset``: ``[B, H]``.
    :return: the new ``t_lo``, ``t_hi`` (empty where ``t_lo >= t_hi``). A line's own half-plane leaves its
        range unchanged, so a family may be clipped by a set that contains it.
    """
    # numpy's inner loops run along the last axis, so the longer of the two axes (lines L, half-planes H) goes
    # last: a last axis of 3 pursuers is ~5x slower. Broadcast products, not einsum (slower for small axes).
    # A half-plane parallel to a line (along == 0) bounds nothing, or removes the line if it lies outside
    # (beyond a rounding tolerance, so that a line's own half-plane leaves it intact).
    if normal.shape[1] > start.shape[1]:
        normal_x, normal_y = normal[:, None, :, 0], normal[:, None, :, 1]
        along = direction[..., 0, None] * normal_x + direction[..., 1, None] * normal_y
        slack = offset[:, None, :] - (start[..., 0, None] * normal_x + start[..., 1, None] * normal_y)
        axis = 2
    else:
        normal_x, normal_y = normal[:, :, 0, None], normal[:, :, 1, None]
        along = direction[:, None, :, 0] * normal_x + direction[:, None, :, 1] * normal_y
        slack = offset[:, :, None] - (start[:, None, :, 0] * normal_x + start[:, None, :, 1] * normal_y)
        axis = 1
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = slack / along
    t_hi = np.minimum(t_hi, np.where(along > 0, ratio, np.inf).min(axis=axis))
    t_lo = np.maximum(t_lo, np.where(along < 0, ratio, -np.inf).max(axis=axis))
    tolerance = 1e-9 * (1.0 + np.abs(offset))
    tolerance = tolerance[:, None, :] if axis == 2 else tolerance[:, :, None]
    outside = np.any((along == 0) & (slack < -tolerance), axis=axis)
    return t_lo, np.where(outside, -np.inf, t_hi)


def _family(normal: np.ndarray, offset: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Boundary lines of half-planes ``normal . q <= offset`` as unbounded lines, interior on their left."""
    norm2 = np.einsum("...k,...k->...", normal, normal)
    start = normal * (offset / norm2)[..., None]
    direction = np.stack([-normal[..., 1], normal[..., 0]], axis=-1)
    return start, direction, np.full(offset.shape, -np.inf), np.full(offset.shape, np.inf)


def _outside_polygon(points: np.ndarray, arena_radius: float, n_sides: int) -> np.ndarray:
    """Whether points lie outside the regular polygon circumscribing the arena circle with ``n_sides`` tangents
    at angles 2*pi*m/n: the binding tangent is the one whose angle is nearest the point's."""
    sector = 2.0 * np.pi / n_sides
    angle = np.arctan2(points[..., 1], points[..., 0])
    off = angle - np.round(angle / sector) * sector
    return np.hypot(points[..., 0], points[..., 1]) * np.cos(off) > arena_radius * (1.0 + 1e-12)


class CellEdges(NamedTuple):
    """Edges of bounded Voronoi cells (absolute coordinates).

    :param start: ``[B, L, 2]`` edge starts; each edge runs with the cell on its left.
    :param end: ``[B, L, 2]`` edge ends.
    :param present: ``[B, L]`` which edges are non-empty.
    :param centre: ``[B, 2]`` the centre used (absolute).
    The first K edges lie on the bisectors of the K boundary sites (in order), the next N on the pursuers'
    bisectors, any further ones on the arena's tangent lines.
    """

    start: np.ndarray
    end: np.ndarray
    present: np.ndarray
    centre: np.ndarray


class _Edges(NamedTuple):
    """Hot-path edge arrays ``[B, L]`` (an absent edge's coordinates are meaningless), the centre used, and
    the rows computed another way, each group as ``(rows, (start_x, start_y, end_x, end_y, present))`` with its
    own (wider) edge arrays, which replace those rows."""

    start_x: np.ndarray
    start_y: np.ndarray
    end_x: np.ndarray
    end_y: np.ndarray
    present: np.ndarray
    centre: np.ndarray
    overrides: list[tuple[np.ndarray, tuple[np.ndarray, ...]]]


#: Sites closer than this (metres) are one site. Two pursuers this close (or a pursuer this close to a boundary
#: site or to the evader) would put the same bisector, and so the same edge, into the cell twice; merging them
#: moves the cell's vertices by at most about this distance. Far below the simulator's 1e-6 m accuracy target and
#: far above the rounding of bisectors computed from coordinates of ~70 m.
COINCIDENT_SITES_M = 1e-7


def _redundant_pursuers(
    centre: np.ndarray, pursuers: np.ndarray, arena_radius: float, n_boundary_points: int
) -> np.ndarray:
    """``[B, N]``: pursuer j coincides (within :data:`COINCIDENT_SITES_M`) with an earlier pursuer, with the
    nearest boundary site or with the evader, so it adds no half-plane of its own."""
    tol2 = COINCIDENT_SITES_M**2
    dx = pursuers[:, :, None, 0] - pursuers[:, None, :, 0]
    dy = pursuers[:, :, None, 1] - pursuers[:, None, :, 1]
    earlier = np.tril(dx * dx + dy * dy <= tol2, k=-1).any(axis=2)  # [b, j]: some i < j at the same point
    to_evader_x, to_evader_y = pursuers[..., 0] - centre[:, None, 0], pursuers[..., 1] - centre[:, None, 1]
    on_evader = to_evader_x**2 + to_evader_y**2 <= tol2
    sector = 2.0 * np.pi / n_boundary_points
    nearest = np.round(np.arctan2(pursuers[..., 1], pursuers[..., 0]) / sector) * sector
    site_dx = pursuers[..., 0] - arena_radius * np.cos(nearest)
    site_dy = pursuers[..., 1] - arena_radius * np.sin(nearest)
    on_site = site_dx**2 + site_dy**2 <= tol2
    return earlier | on_evader | on_site


def _cell_edges(
    centre: np.ndarray,
    pursuers: np.ndarray,
    arena_radius: float,
    n_boundary_points: int,
    n_arena_sides: int,
) -> _Edges:
    """:func:`voronoi_cell_segments` as separate x / y arrays (numpy is several times slower on a trailing axis
    of 2), in absolute coordinates; the few arenas bounded by the arena's tangents come separately."""
    centre = np.asarray(centre, dtype=np.float64)
    pursuers = np.asarray(pursuers, dtype=np.float64)
    n_batch, n_pursuers = pursuers.shape[:2]
    radius2 = arena_radius**2
    half_sector = np.pi / n_boundary_points
    mid = _unit_circle(2 * n_boundary_points)[1::2]  # [K, 2] unit vectors at the sites' mid-angles
    chord = arena_radius * np.cos(half_sector)
    # A tracked robot (deploy) may report an evader slightly outside the arena: project it in radially first.
    norm = np.hypot(centre[:, 0], centre[:, 1])
    centre = centre * np.minimum(1.0, arena_radius / np.maximum(norm, 1e-300))[:, None]
    # Coincident sites are one site (see COINCIDENT_SITES_M): a redundant pursuer's half-plane becomes 0 . q <= 1.
    redundant = _redundant_pursuers(centre, pursuers, arena_radius, n_boundary_points)
    # An evader between an outer chord of the boundary sites' polygon and the arc (within R (1 - cos(pi / K)) of
    # the wall) has a cell that the closed form below does not describe: its rows are solved in general form
    # (_general_rows) and the hot path runs on a point just inside the chord, only to stay finite.
    chord_index = np.floor(np.arctan2(centre[:, 1], centre[:, 0]) / (2 * half_sector)).astype(np.intp)
    chord_normal = mid[chord_index % n_boundary_points]
    excess = centre[:, 0] * chord_normal[:, 0] + centre[:, 1] * chord_normal[:, 1] - chord * (1.0 - 1e-9)
    beyond_chord = excess > 0.0
    true_centre = centre
    centre = centre - np.maximum(excess, 0.0)[:, None] * chord_normal

    # Products are written out elementwise, never as matmuls or einsums: BLAS kernels pick their blocking (and
    # so their rounding) by the batch size, and an arena's trajectory must not depend on how many are stepped
    # together.
    # 1. Corners of the boundary-site cell, s_k along m_k (absolute coordinates).
    centre_norm2 = centre[:, 0] ** 2 + centre[:, 1] ** 2
    centre_along_mid = centre[:, 0, None] * mid[:, 0] + centre[:, 1, None] * mid[:, 1]  # [B, K]
    corner_scale = (radius2 - centre_norm2)[:, None] / (2.0 * (chord - centre_along_mid))  # [B, K]
    corner_x, corner_y = corner_scale * mid[:, 0], corner_scale * mid[:, 1]  # corner k: edges k and k+1 meet

    # 2. Pursuer bisectors n . q <= C (absolute): n = p - e, C = (|p|^2 - |e|^2) / 2, evaluated at the corners.
    normal = np.where(redundant[..., None], 0.0, pursuers - centre[:, None, :])
    offset = np.where(redundant, 1.0, 0.5 * (pursuers[..., 0] ** 2 + pursuers[..., 1] ** 2 - centre_norm2[:, None]))
    normal_along_mid = normal[..., 0, None] * mid[:, 0] + normal[..., 1, None] * mid[:, 1]  # [B, N, K]
    value = corner_scale[:, None, :] * normal_along_mid - offset[..., None]  # [B, N, K]
    value_prev = np.roll(value, 1, axis=2)  # at corner k-1, the start of edge k
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = value_prev / (value_prev - value)  # where edge k crosses the bisector
    t_hi = np.minimum(1.0, np.where(value > value_prev, ratio, np.inf).min(axis=1))
    t_lo = np.maximum(0.0, np.where(value < value_prev, ratio, -np.inf).max(axis=1))
    start_x, start_y = np.roll(corner_x, 1, axis=1), np.roll(corner_y, 1, axis=1)
    dir_x, dir_y = corner_x - start_x, corner_y - start_y
    present = t_lo < t_hi
    parallel = value == value_prev
    if parallel.any():  # an edge exactly parallel to a bisector and outside it (symmetric starts) is gone
        present &= ~np.any(parallel & (value > 0.0), axis=1)
    # An absent edge degenerates to a point (zero shoelace terms), so sums need no masking.
    t_lo, t_hi = np.where(present, t_lo, 0.0), np.where(present, t_hi, 0.0)

    # 3. Chords of the pursuer bisectors: the K-gon edges where the bisector's value changes sign.
    inside = value <= 0.0
    crosses = inside != np.roll(inside, 1, axis=2)
    first = np.argmax(crosses, axis=2)
    last = n_boundary_points - 1 - np.argmax(crosses[..., ::-1], axis=2)
    rows, agents = np.arange(n_batch)[:, None], np.arange(n_pursuers)[None, :]

    def crossing(k: np.ndarray) -> np.ndarray:
        t = ratio[rows, agents, k]
        t = np.where(np.isfinite(t), t, 0.0)  # no crossing (a redundant pursuer): any point, the chord is absent
        return np.stack([start_x[rows, k] + t * dir_x[rows, k], start_y[rows, k] + t * dir_y[rows, k]], axis=-1)

    direction = np.stack([-normal[..., 1], normal[..., 0]], axis=-1)  # the cell on its left
    base = crossing(first)
    span = crossing(last) - base
    along = (span[..., 0] * direction[..., 0] + span[..., 1] * direction[..., 1]) / np.maximum(
        direction[..., 0] ** 2 + direction[..., 1] ** 2, 1e-300
    )
    c_lo, c_hi = np.minimum(along, 0.0), np.where(crosses.any(axis=2), np.maximum(along, 0.0), -np.inf)
    c_lo, c_hi = _clip_segments(base, direction, c_lo, c_hi, normal, offset)  # by the other pursuers
    chord_present = c_lo < c_hi
    c_lo, c_hi = np.where(chord_present, c_lo, 0.0), np.where(chord_present, c_hi, 0.0)

    seg = (
        np.concatenate([start_x + t_lo * dir_x, base[..., 0] + c_lo * direction[..., 0]], axis=1),
        np.concatenate([start_y + t_lo * dir_y, base[..., 1] + c_lo * direction[..., 1]], axis=1),
        np.concatenate([start_x + t_hi * dir_x, base[..., 0] + c_hi * direction[..., 0]], axis=1),
        np.concatenate([start_y + t_hi * dir_y, base[..., 1] + c_hi * direction[..., 1]], axis=1),
        np.concatenate([present, chord_present], axis=1),
    )

    # 4. Arenas whose K-gon reaches outside the circle are candidates; test their cells exactly.
    overrides: list[tuple[np.ndarray, tuple[np.ndarray, ...]]] = []
    candidates = np.nonzero(np.any(np.abs(corner_scale) > arena_radius, axis=1) & ~beyond_chord)[0]
    if len(candidates):
        ends = np.stack([seg[2][candidates], seg[3][candidates]], axis=-1)
        leaves = np.any(seg[4][candidates] & _outside_polygon(ends, arena_radius, n_arena_sides), axis=1)
        rows_out = candidates[leaves]
        if len(rows_out):
            normal_rel, offset_rel = _site_half_planes(
                rows_out, centre, pursuers, redundant, arena_radius, n_boundary_points
            )
            overrides.append(
                (
                    rows_out,
                    _arena_bounded_rows(seg, rows_out, centre, normal_rel, offset_rel, arena_radius, n_arena_sides),
                )
            )
    # 5. Evaders beyond an outer chord: every site's line and every tangent, clipped by all the others.
    rows_beyond = np.nonzero(beyond_chord)[0]
    if len(rows_beyond):
        normal_rel, offset_rel = _site_half_planes(
            rows_beyond, true_centre, pursuers, redundant, arena_radius, n_boundary_points
        )
        overrides.append(
            (rows_beyond, _general_rows(true_centre[rows_beyond], normal_rel, offset_rel, arena_radius, n_arena_sides))
        )
        centre = np.where(beyond_chord[:, None], true_centre, centre)
    return _Edges(*seg, centre, overrides)


def _site_half_planes(
    rows: np.ndarray,
    centre: np.ndarray,
    pursuers: np.ndarray,
    redundant: np.ndarray,
    arena_radius: float,
    n_boundary_points: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Half-planes ``n . q <= C`` of every site of ``rows`` (the K boundary sites, then the N pursuers), relative
    to the evader: ``n = s - e``, ``C = |n|^2 / 2``. A redundant site (on another site or on the evader) becomes
    ``0 . q <= 1``, which bounds nothing."""
    c = centre[rows][:, None, :]
    boundary = np.broadcast_to(boundary_points(n_boundary_points, arena_radius), (len(rows), n_boundary_points, 2))
    sites = np.concatenate([boundary, pursuers[rows]], axis=1) - c
    squared = sites[..., 0] ** 2 + sites[..., 1] ** 2
    skip = np.concatenate([np.zeros((len(rows), n_boundary_points), dtype=bool), redundant[rows]], axis=1)
    skip |= squared <= COINCIDENT_SITES_M**2  # a boundary site under the evader (an evader on the wall)
    return np.where(skip[..., None], 0.0, sites), np.where(skip, 1.0, 0.5 * squared)


def _arena_bounded_rows(
    seg: tuple[np.ndarray, ...],
    rows: np.ndarray,
    centre: np.ndarray,
    normal: np.ndarray,
    offset: np.ndarray,
    arena_radius: float,
    n_arena_sides: int,
) -> tuple[np.ndarray, ...]:
    """Edges of the cells of ``rows`` bounded by the arena's tangents (:func:`_bound_by_arena`); ``normal`` and
    ``offset`` are the sites' half-planes relative to the evader (:func:`_site_half_planes`)."""
    c = centre[rows][:, None, :]
    present = seg[4][rows]
    start = np.where(present[..., None], np.stack([seg[0][rows], seg[1][rows]], axis=-1) - c, 0.0)
    end = np.where(present[..., None], np.stack([seg[2][rows], seg[3][rows]], axis=-1) - c, 0.0)
    sub_start, sub_end, sub_present = _bound_by_arena(
        centre[rows],
        start,
        end - start,
        np.where(present, 0.0, np.inf),
        np.where(present, 1.0, -np.inf),
        normal,
        offset,
        arena_radius,
        n_arena_sides,
    )
    return _absolute(sub_start, sub_end, sub_present, c)


def _absolute(start: np.ndarray, end: np.ndarray, present: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, ...]:
    """Relative segment arrays ``[R, L, 2]`` as the absolute ``(start_x, start_y, end_x, end_y, present)``."""
    return (
        start[..., 0] + c[..., 0],
        start[..., 1] + c[..., 1],
        end[..., 0] + c[..., 0],
        end[..., 1] + c[..., 1],
        present,
    )


def _general_rows(
    centre: np.ndarray, normal: np.ndarray, offset: np.ndarray, arena_radius: float, n_arena_sides: int
) -> tuple[np.ndarray, ...]:
    """The cell as the intersection of every site's half-plane and the arena's tangent half-planes, each line
    clipped by all the others (O(L^2) for L lines: kept for the few evaders the closed form does not cover).

    :param centre: ``[R, 2]`` evader positions; ``normal``, ``offset``: the sites' half-planes relative to them.
    """
    tangents = np.broadcast_to(_unit_circle(n_arena_sides), (len(centre), n_arena_sides, 2))
    gap = arena_radius - (centre[:, None, 0] * tangents[..., 0] + centre[:, None, 1] * tangents[..., 1])
    normal = np.concatenate([normal, tangents], axis=1)
    offset = np.concatenate([offset, gap], axis=1)
    bounding = (normal[..., 0] != 0.0) | (normal[..., 1] != 0.0)
    safe = np.where(bounding[..., None], normal, 1.0)
    start, direction, lo, hi = _family(safe, offset)
    lo, hi = _clip_segments(start, direction, lo, np.where(bounding, hi, -np.inf), normal, offset)
    present = lo < hi
    seg_start = start + np.where(present, lo, 0.0)[..., None] * direction
    seg_end = start + np.where(present, hi, 0.0)[..., None] * direction
    return _absolute(seg_start, seg_end, present, centre[:, None, :])


def voronoi_cell_segments(
    centre: np.ndarray,
    pursuers: np.ndarray,
    arena_radius: float,
    n_boundary_points: int,
    n_arena_sides: int = 64,
) -> CellEdges:
    """Edges of the evader's Voronoi cell among the pursuers and the virtual boundary sites, bounded by the arena.

    Exact, vectorised over B, without polygon clipping or compaction; the sites that cannot touch a line are
    never tested against it:

    1. Among the K boundary sites alone the cell is known in closed form: inverting the boundary circle about
       a point inside the sites' polygon gives a circle around that point, so every boundary site k
       contributes an edge, in index order, between corners k-1 and k, where corner k is the circumcentre of
       the evader and sites k, k+1: on the ray at their mid-angle ``m_k``, at ``(R^2 - |e|^2) /
       (2 (R cos(pi / K) - m_k . e))``.
    2. Those K edges are clipped by the N pursuer bisectors using the bisectors' values at the corners.
    3. Each pursuer bisector meets that convex K-gon in the chord between the two edges where its value
       changes sign; the chord is then clipped by the other pursuers.
    4. Only arenas whose cell leaves the arena (an evader within a few metres of the wall) also get the
       arena's tangent lines. The arena is the circumscribed regular polygon with ``n_arena_sides`` tangents:
       at most ``R (1 / cos(pi / n) - 1)`` (8 cm for n = 64, R = 70 m) outside the circle.

    An evader between an outer chord of the boundary-site polygon and the arc (at most
    ``R (1 - cos(pi / K))``, 8 cm for K = 64, from the wall) has an unbounded cell among the sites; it is
    moved just inside that chord first.

    :param centre: ``[B, 2]`` evader positions, inside the arena.
    :param pursuers: ``[B, N, 2]`` pursuer positions.
    :param arena_radius: the arena radius R.
    :param n_boundary_points: K virtual sites at angles 2*pi*k/K on the arena circle.
    :param n_arena_sides: number of tangent lines that bound the cell by the arena.
    :return: the cell's edges (:class:`CellEdges`).
    """
    edges = _cell_edges(centre, pursuers, arena_radius, n_boundary_points, n_arena_sides)
    width = max([edges.present.shape[1]] + [arrays[0].shape[1] for _, arrays in edges.overrides])
    arrays = []
    for k, array in enumerate(edges[:5]):
        array = np.pad(array, ((0, 0), (0, width - array.shape[1])))
        for rows, override in edges.overrides:
            array[rows] = np.pad(override[k], ((0, 0), (0, width - override[k].shape[1])))
        arrays.append(array)
    start_x, start_y, end_x, end_y, present = arrays
    start = np.where(present[..., None], np.stack([start_x, start_y], -1), 0.0)
    end = np.where(present[..., None], np.stack([end_x, end_y], -1), 0.0)
    return CellEdges(start, end, present, edges.centre)


def _bound_by_arena(
    centre: np.ndarray,
    start: np.ndarray,
    direction: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    normal: np.ndarray,
    offset: np.ndarray,
    arena_radius: float,
    n_sides: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Add the arena's tangent lines to cells that leave it, most violated first, until none is violated.

    A convex cell satisfies a half-plane iff all its vertices do, so a tangent that no vertex violates cannot
    touch the cell; a sliver reaching far outside violates half of the tangents, but the two or three nearest
    the evader already cut it off. Coordinates are relative to ``centre``; returns segment starts, ends and
    the presence mask.
    """
    tangents = _unit_circle(n_sides)
    rows = np.arange(centre.shape[0])
    while True:
        present = lo < hi
        ends = start + np.where(present, hi, 0.0)[..., None] * direction + centre[:, None, :]
        sector = 2.0 * np.pi / n_sides
        angle = np.arctan2(ends[..., 1], ends[..., 0])
        nearest = np.round(angle / sector)
        excess = np.where(present, np.hypot(ends[..., 0], ends[..., 1]) * np.cos(angle - nearest * sector), 0.0)
        worst = np.argmax(excess, axis=1)
        violated = excess[rows, worst] > arena_radius * (1.0 + 1e-12)
        if not violated.any():
            break
        tangent = tangents[nearest[rows, worst].astype(np.intp) % n_sides][:, None, :]  # [R, 1, 2]
        gap = arena_radius - np.einsum("rk,rk->r", centre, tangent[:, 0])
        gap = np.where(violated, gap, 1e30)[:, None]  # rows already inside get a constraint that never binds
        lo, hi = _clip_segments(start, direction, lo, hi, tangent, gap)
        t_start, t_dir, t_lo, t_hi = _family(tangent, gap)
        t_lo, t_hi = _clip_segments(t_start, t_dir, t_lo, t_hi, normal, offset)
        t_hi = np.where(violated[:, None], t_hi, -np.inf)
        start, direction = (
            np.concatenate([start, t_start], axis=1),
            np.concatenate([direction, t_dir], axis=1),
        )
        lo, hi = np.concatenate([lo, t_lo], axis=1), np.concatenate([hi, t_hi], axis=1)
        normal, offset = np.concatenate([normal, tangent], axis=1), np.concatenate([offset, gap], axis=1)
    present = lo < hi
    seg_start = start + np.where(present, lo, 0.0)[..., None] * direction
    seg_end = start + np.where(present, hi, 0.0)[..., None] * direction
    return seg_start, seg_end, present


def voronoi_centroid(
    centre: np.ndarray,
    pursuers: np.ndarray,
    arena_radius: float,
    n_boundary_points: int,
    n_arena_sides: int = 64,
) -> tuple[np.ndarray, np.ndarray]:
    """Area and centroid of the evader's bounded Voronoi cell (see :func:`voronoi_cell_segments`).

    The shoelace sums run over the cell's edges directly: ``A = 1/2 sum a x b``,
    ``C = 1/(6A) sum (a + b)(a x b)`` for every edge a -> b with the cell on its left.

    :return: area ``[B]`` (m^2) and centroid ``[B, 2]`` (absolute coordinates).
    """
    edges = _cell_edges(centre, pursuers, arena_radius, n_boundary_points, n_arena_sides)
    used = edges.centre
    area, centroid = _shoelace(*edges[:5], used)
    for rows, override in edges.overrides:
        area[rows], centroid[rows] = _shoelace(*override, used[rows])
    return area, used + centroid


def _shoelace(
    start_x: np.ndarray,
    start_y: np.ndarray,
    end_x: np.ndarray,
    end_y: np.ndarray,
    present: np.ndarray,
    centre: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Area and centroid (relative to ``centre``) from a cell's edges; absent edges are points (zero terms).

    Absolute coordinates (|q| <= ~70 m) keep the rounding of the cross products near 1e-12 m^2, far below the
    1e-6 m asked of the centroid, and save four array subtractions on the hot path.
    """
    cross = start_x * end_y - start_y * end_x
    area = 0.5 * cross.sum(axis=1)
    safe = 6.0 * np.maximum(area, 1e-300)
    centroid_x = ((start_x + end_x) * cross).sum(axis=1) / safe - centre[:, 0]
    centroid_y = ((start_y + end_y) * cross).sum(axis=1) / safe - centre[:, 1]
    return area, np.stack([centroid_x, centroid_y], axis=-1)


def voronoi_area_gradient(
    centre: np.ndarray,
    pursuers: np.ndarray,
    arena_radius: float,
    n_boundary_points: int,
    n_arena_sides: int = 64,
) -> np.ndarray:
    """Gradient of the evader's cell area with respect to its position (Zhou et al. 2016, eq. 9):
    ``dA/de = sum_j (l_j / d_j) (m_j - e)`` over the edges shared with site j (length l_j, midpoint m_j,
    site distance d_j). The arena's fixed tangent edges do not move and contribute nothing.

    :return: ``[B, 2]`` gradient (m).
    """
    edges = voronoi_cell_segments(centre, pursuers, arena_radius, n_boundary_points, n_arena_sides)
    sites = np.concatenate(
        [
            np.broadcast_to(boundary_points(n_boundary_points, arena_radius), (len(centre), n_boundary_points, 2)),
            np.asarray(pursuers, dtype=np.float64),
        ],
        axis=1,
    )
    distance = np.full(edges.present.shape, np.inf)
    distance[:, : sites.shape[1]] = np.linalg.norm(sites - edges.centre[:, None, :], axis=-1)
    length = np.linalg.norm(edges.end - edges.start, axis=-1)
    weight = np.where(edges.present, length / distance, 0.0)
    midpoint = 0.5 * (edges.start + edges.end) - edges.centre[:, None, :]
    return (midpoint * weight[..., None]).sum(axis=1)


def voronoi_cell(
    centre: np.ndarray,
    pursuers: np.ndarray,
    arena_radius: float,
    n_boundary_points: int,
    n_arena_sides: int = 64,
) -> tuple[np.ndarray, np.ndarray]:
    """The evader's bounded Voronoi cell as polygons, for drawing and tests (the evader uses
    :func:`voronoi_centroid`, which never builds them).

    :return: vertices ``[B, V, 2]`` absolute, counter-clockwise, padded with zeros, and counts ``[B]``.
    """
    edges = voronoi_cell_segments(centre, pursuers, arena_radius, n_boundary_points, n_arena_sides)
    used_centre, present = edges.centre, edges.present
    seg_start = edges.start - used_centre[:, None, :]
    angle = np.where(present, np.arctan2(seg_start[..., 1], seg_start[..., 0]), np.inf)
    order = np.argsort(angle, axis=1)
    counts = present.sum(axis=1)
    vertices = np.take_along_axis(seg_start, order[..., None], axis=1)[:, : max(int(counts.max()), 1)]
    valid = np.arange(vertices.shape[1])[None, :] < counts[:, None]
    return np.where(valid[..., None], vertices + used_centre[:, None, :], 0.0), counts
