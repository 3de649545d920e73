"""Geometry: hand-computed cases, the Voronoi cell against scipy and against the slow reference cell."""

import zlib

import numpy as np
import pytest
from scipy.spatial import Voronoi
from voronoi_reference import reference_area_centroid, reference_cell

from pursuit_evasion.config import make_config
from pursuit_evasion.core import PursuitEvasionSimulator
from pursuit_evasion.evaders import evader_context, steer_towards
from pursuit_evasion.geometry import (
    boundary_points,
    control_circle,
    incircle,
    largest_inscribed_circle,
    polygon_area_centroid,
    voronoi_area_gradient,
    voronoi_cell,
    voronoi_centroid,
    wrap_angle,
)

R = 70.0


def test_wrap_angle_range():
    angles = np.array([-3 * np.pi, -np.pi, 0.0, np.pi, 2.5 * np.pi])
    wrapped = wrap_angle(angles)
    assert np.all(wrapped >= -np.pi) and np.all(wrapped < np.pi)
    np.testing.assert_allclose(np.cos(wrapped), np.cos(angles), atol=1e-12)
    assert wrap_angle(np.pi) == pytest.approx(-np.pi)


def test_incircle_345_triangle():
    # Right triangle with legs 3, 4: inradius (3 + 4 - 5) / 2 = 1, centre (1, 1).
    centre, radius = incircle(np.array([[[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]]]))
    np.testing.assert_allclose(centre, [[1.0, 1.0]], atol=1e-12)
    np.testing.assert_allclose(radius, [1.0], atol=1e-12)


def test_incircle_equilateral_and_degenerate():
    side = 2.0
    tri = np.array([[[0.0, 0.0], [side, 0.0], [side / 2, side * np.sqrt(3) / 2]]])
    centre, radius = incircle(tri)
    np.testing.assert_allclose(radius, [side / (2 * np.sqrt(3))], atol=1e-12)
    np.testing.assert_allclose(centre, [[1.0, side / (2 * np.sqrt(3))]], atol=1e-12)
    _, radius = incircle(np.array([[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]]))
    assert radius[0] == pytest.approx(0.0, abs=1e-12)


def test_largest_inscribed_circle_equals_incircle_for_triangles():
    rng = np.random.default_rng(1)
    tri = rng.uniform(-50, 50, size=(200, 3, 2))
    c1, r1 = incircle(tri)
    c2, r2 = largest_inscribed_circle(tri)
    np.testing.assert_allclose(r2, r1, atol=1e-8)
    np.testing.assert_allclose(c2, c1, atol=1e-7)


def test_largest_inscribed_circle_square_and_rectangle():
    square = np.array([[[0, 0], [2, 0], [2, 2], [0, 2]]], dtype=float)
    centre, radius = control_circle(square)
    np.testing.assert_allclose(centre, [[1, 1]], atol=1e-9)
    np.testing.assert_allclose(radius, [1], atol=1e-9)
    # A 4 x 2 rectangle with an interior point: the hull is the rectangle, radius 1 (any centre on y = 1).
    rect = np.array([[[0, 0], [4, 0], [4, 2], [0, 2], [1, 1]]], dtype=float)
    centre, radius = control_circle(rect)
    np.testing.assert_allclose(radius, [1], atol=1e-9)
    assert centre[0, 1] == pytest.approx(1.0) and 1.0 - 1e-9 <= centre[0, 0] <= 3.0 + 1e-9


def test_polygon_area_centroid_unit_square():
    square = np.array([[[0, 0], [1, 0], [1, 1], [0, 1], [9, 9]]], dtype=float)
    area, centroid = polygon_area_centroid(square, np.array([4]))
    np.testing.assert_allclose(area, [1.0])
    np.testing.assert_allclose(centroid, [[0.5, 0.5]])


def test_boundary_points_angles():
    points = boundary_points(8, R)
    np.testing.assert_allclose(points[0], [R, 0.0])
    np.testing.assert_allclose(np.arctan2(points[2, 1], points[2, 0]), np.pi / 2)


def _random_configurations(n, seed):
    rng = np.random.default_rng(seed)
    radius = R * np.sqrt(rng.random((n, 4)))
    theta = rng.uniform(-np.pi, np.pi, (n, 4))
    points = np.stack([radius * np.cos(theta), radius * np.sin(theta)], axis=-1)
    return points[:, 0], points[:, 1:]


def _scipy_centroid(evader, pursuers, n_boundary):
    sites = np.concatenate([evader[None], pursuers, boundary_points(n_boundary, R)])
    vor = Voronoi(sites)
    region = vor.regions[vor.point_region[0]]
    if -1 in region:
        return None
    poly = vor.vertices[region]
    if np.hypot(poly[:, 0], poly[:, 1]).max() > R * np.cos(np.pi / 64):
        return None  # the cell touches the arena edge: the arena bound applies, scipy does not know it
    angle = np.arctan2(poly[:, 1] - poly[:, 1].mean(), poly[:, 0] - poly[:, 0].mean())
    poly = poly[np.argsort(angle)]
    return polygon_area_centroid(poly[None], np.array([len(poly)]))


@pytest.mark.parametrize("n_boundary", [16, 64])
def test_voronoi_centroid_matches_scipy(n_boundary):
    evader, pursuers = _random_configurations(400, seed=n_boundary)
    area, centroid = voronoi_centroid(evader, pursuers, R, n_boundary)
    checked = 0
    for b in range(len(evader)):
        expected = _scipy_centroid(evader[b], pursuers[b], n_boundary)
        if expected is None:
            continue
        checked += 1
        assert area[b] == pytest.approx(expected[0][0], rel=1e-9)
        np.testing.assert_allclose(centroid[b], expected[1][0], atol=1e-6)
    assert checked > 250


def test_voronoi_cell_polygon_consistent_with_centroid():
    evader, pursuers = _random_configurations(300, seed=7)
    vertices, counts = voronoi_cell(evader, pursuers, R, 64)
    area_poly, centroid_poly = polygon_area_centroid(vertices, counts)
    area, centroid = voronoi_centroid(evader, pursuers, R, 64)
    np.testing.assert_allclose(area_poly, area, rtol=1e-9)
    np.testing.assert_allclose(centroid_poly, centroid, atol=1e-7)
    # Every cell vertex is closer to the evader than to any pursuer (up to rounding) and inside the arena
    # polygon (circumscribed 64-gon: radius at most R / cos(pi / 64)).
    valid = np.arange(vertices.shape[1])[None] < counts[:, None]
    d_evader = np.linalg.norm(vertices - evader[:, None], axis=-1)
    d_pursuer = np.linalg.norm(vertices[:, :, None] - pursuers[:, None], axis=-1).min(-1)
    assert np.all(d_evader[valid] <= d_pursuer[valid] + 1e-6)
    assert np.all(np.linalg.norm(vertices, axis=-1)[valid] <= R / np.cos(np.pi / 64) + 1e-6)


def test_voronoi_near_wall_is_bounded_and_evader_on_wall():
    # Evader on the wall itself (after a radial projection) and just inside it, pursuers far away.
    evader = np.array([[R, 0.0], [0.0, -R + 1e-3], [R * np.cos(0.3), R * np.sin(0.3)]])
    pursuers = np.tile(np.array([[-30.0, 0.0], [-20.0, 20.0], [-20.0, -20.0]]), (3, 1, 1))
    area, centroid = voronoi_centroid(evader, pursuers, R, 64)
    assert np.all(np.isfinite(centroid)) and np.all(area > 0)
    assert np.all(np.hypot(centroid[:, 0], centroid[:, 1]) < R)
    vertices, counts = voronoi_cell(evader, pursuers, R, 64)
    valid = np.arange(vertices.shape[1])[None] < counts[:, None]
    assert np.all(np.linalg.norm(vertices, axis=-1)[valid] <= R / np.cos(np.pi / 64) + 1e-6)


def test_voronoi_evader_at_centre_regular_polygon_and_parallel_bisectors():
    # Evader at the centre, K = 8: the boundary sites alone give the regular octagon of apothem R / 2.
    evader = np.zeros((2, 2))
    far = np.array([[[-R, 1.0], [1.0, -R], [R * 0.7, R * 0.7]]]) * 0.9999
    # Second arena: pursuers just inside boundary sites 0 and 2, their bisectors exactly parallel to those sites'.
    near_sites = np.array([[[R * 0.999, 0.0], [0.0, R * 0.999], [-R * 0.999, 0.0]]])
    area, centroid = voronoi_centroid(evader, np.concatenate([far, near_sites]), R, 8)
    octagon = 8 * (R / 2) ** 2 * np.tan(np.pi / 8)
    assert area[0] < octagon and area[0] > 0.9 * octagon
    # Three sides moved in by 0.035 m: the octagon minus three thin strips.
    vertices, counts = voronoi_cell(evader, np.concatenate([far, near_sites]), R, 8)
    poly_area, poly_centroid = polygon_area_centroid(vertices, counts)
    np.testing.assert_allclose(area, poly_area, rtol=1e-9)
    np.testing.assert_allclose(centroid, poly_centroid, atol=1e-9)
    side = R * np.tan(np.pi / 8)  # octagon side length for apothem R / 2
    assert area[1] == pytest.approx(octagon - 3 * side * 0.035, rel=1e-3)


def test_area_gradient_matches_finite_difference():
    evader, pursuers = _random_configurations(50, seed=3)
    inner = np.hypot(evader[:, 0], evader[:, 1]) < 0.6 * R
    evader, pursuers = evader[inner], pursuers[inner]
    gradient = voronoi_area_gradient(evader, pursuers, R, 64)
    h = 1e-5
    for axis in range(2):
        step = np.zeros(2)
        step[axis] = h
        plus, _ = voronoi_centroid(evader + step, pursuers, R, 64)
        minus, _ = voronoi_centroid(evader - step, pursuers, R, 64)
        np.testing.assert_allclose(gradient[:, axis], (plus - minus) / (2 * h), rtol=1e-4, atol=1e-3)


def test_voronoi_evader_outside_arena_is_projected_in():
    evader = np.array([[90.0, 10.0], [0.0, -71.0]])
    pursuers = np.tile(np.array([[-30.0, 0.0], [-20.0, 20.0], [-20.0, -20.0]]), (2, 1, 1))
    with np.errstate(all="raise"):
        area, centroid = voronoi_centroid(evader, pursuers, R, 64)
    assert np.all(area > 0) and np.all(np.hypot(centroid[:, 0], centroid[:, 1]) < R)


def test_largest_inscribed_circle_is_optimal_for_six_points():
    from scipy.spatial import ConvexHull

    rng = np.random.default_rng(5)
    points = rng.uniform(-60, 60, (15, 6, 2))
    centre, radius = largest_inscribed_circle(points)
    for b in range(len(points)):
        equations = ConvexHull(points[b]).equations  # n . x + d <= 0 inside, |n| = 1
        distance = -(equations[:, :2] @ centre[b] + equations[:, 2])
        assert distance.min() == pytest.approx(radius[b], abs=1e-7)  # touches the hull, stays inside
        samples = rng.uniform(-60, 60, (5000, 2))
        best_sampled = (-(samples @ equations[:, :2].T + equations[:, 2])).min(axis=1).max()
        assert best_sampled <= radius[b] + 1e-9


# --- The fast cell against the slow reference (tests/voronoi_reference.py) -----------------------------------
# Tolerances: centroid within 1e-6 m and area within 1e-9 relative (1e-5 m and 1e-7 for nearly coincident
# pursuers, where merging or intersecting two almost identical bisectors is ill-conditioned), and the evader's
# turn command within 1e-4 wherever the centroid is more than 1 m from the evader (closer than that the
# heading to the centroid is itself ill-conditioned).


def _reference(evader, pursuers, n_boundary):
    return [reference_area_centroid(reference_cell(evader[b], pursuers[b], R, n_boundary)) for b in range(len(evader))]


def _degenerate_states(kind, n, n_pursuers, rng):
    radius = (R - 1e-3) * np.sqrt(rng.random((n, n_pursuers + 1)))
    theta = rng.uniform(-np.pi, np.pi, (n, n_pursuers + 1))
    points = np.stack([radius * np.cos(theta), radius * np.sin(theta)], axis=-1)
    evader, pursuers = points[:, 0].copy(), points[:, 1:].copy()
    if kind == "all_coincident":
        pursuers[:] = pursuers[:, :1]
    elif kind == "some_coincident":
        pursuers[:, 1] = pursuers[:, 0]
        pursuers[:, -1] = pursuers[:, -2]
    elif kind == "nearly_coincident":
        spread = 10.0 ** rng.uniform(-14, -2, (n, 1, 1))
        pursuers[:] = pursuers[:, :1] + spread * rng.normal(size=pursuers.shape)
    elif kind == "collinear_with_evader":
        direction = rng.normal(size=(n, 1, 2))
        direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
        pursuers[:] = evader[:, None] + rng.uniform(-60, 60, (n, n_pursuers, 1)) * direction
    elif kind == "pursuer_on_wall":
        pursuers[:, 0] *= R / np.linalg.norm(pursuers[:, 0], axis=-1, keepdims=True)
    elif kind == "pursuer_on_boundary_site":
        site = rng.integers(0, 64, n)
        pursuers[:, 0] = R * np.stack([np.cos(2 * np.pi * site / 64), np.sin(2 * np.pi * site / 64)], axis=-1)
    elif kind == "evader_near_wall":  # the cells that the scipy comparison skips, and those beyond a chord
        evader *= (R - rng.uniform(0, 3, (n, 1))) / np.linalg.norm(evader, axis=-1, keepdims=True)
    elif kind == "evader_on_wall":
        evader *= R / np.linalg.norm(evader, axis=-1, keepdims=True)
    pursuers *= np.minimum(1.0, R / np.linalg.norm(pursuers, axis=-1, keepdims=True))
    return evader, pursuers


DEGENERATE = [
    "random",
    "all_coincident",
    "some_coincident",
    "nearly_coincident",
    "collinear_with_evader",
    "pursuer_on_wall",
    "pursuer_on_boundary_site",
    "evader_near_wall",
    "evader_on_wall",
]


@pytest.mark.parametrize("kind", DEGENERATE)
@pytest.mark.parametrize("n_pursuers, n_boundary", [(3, 64), (5, 16), (8, 64), (4, 7)])
def test_voronoi_centroid_matches_the_reference_cell(kind, n_pursuers, n_boundary):
    rng = np.random.default_rng(zlib.crc32(f"{kind} {n_pursuers} {n_boundary}".encode()))  # hash() varies per run
    evader, pursuers = _degenerate_states(kind, 60, n_pursuers, rng)
    with np.errstate(all="raise"):
        area, centroid = voronoi_centroid(evader, pursuers, R, n_boundary)
    expected = _reference(evader, pursuers, n_boundary)
    # nearly coincident: measured up to 5e-6 m and 2.1e-7 relative over 3,600 states
    atol, rtol = (1e-5, 1e-6) if kind == "nearly_coincident" else (1e-6, 1e-9)
    for b, (ref_area, ref_centroid) in enumerate(expected):
        assert area[b] == pytest.approx(ref_area, rel=rtol, abs=1e-9), (kind, b)
        np.testing.assert_allclose(centroid[b], ref_centroid, atol=atol, err_msg=f"{kind} state {b}")


def test_voronoi_centroid_matches_the_reference_over_thousands_of_random_states():
    rng = np.random.default_rng(2026)
    evader, pursuers = _degenerate_states("random", 2000, 3, rng)
    evader[:500] *= (R - rng.uniform(0, 4, (500, 1))) / np.linalg.norm(evader[:500], axis=-1, keepdims=True)
    area, centroid = voronoi_centroid(evader, pursuers, R, 64)
    expected = _reference(evader, pursuers, 64)
    np.testing.assert_allclose(area, [a for a, _ in expected], rtol=1e-9)
    np.testing.assert_allclose(centroid, np.stack([c for _, c in expected]), atol=1e-6)
    # The turn the evader takes from it (condition 3's evader, random headings).
    config = make_config(3)
    ctx = evader_context(config)
    poses = np.concatenate([evader, rng.uniform(-np.pi, np.pi, (len(evader), 1))], axis=1)
    turn = steer_towards(poses, centroid - evader, ctx)
    ref_turn = steer_towards(poses, np.stack([c for _, c in expected]) - evader, ctx)
    far = np.linalg.norm(centroid - evader, axis=-1) > 1.0
    np.testing.assert_allclose(turn[far], ref_turn[far], atol=1e-4)


def test_coincident_pursuers_give_the_single_pursuer_cell_and_a_continuous_turn():
    """The issue's example: three pursuers on one point are one pursuer there."""
    simulator = PursuitEvasionSimulator(make_config(3), n_arenas=1)
    simulator.evader[0] = [-25.94755035, 29.05431379, 0.26050853]
    p = [-16.02304876, -6.1850223, 0.0]
    turns = []
    for pursuers in (
        [p, p, p],
        [p, [p[0] + 1e-9, p[1], 0], [p[0], p[1] + 1e-9, 0]],
        [p, p, [p[0], p[1] + 1e-9, 0]],
        [p, [p[0] + 1e-3, p[1], 0], [p[0], p[1] + 1e-3, 0]],
    ):
        simulator.pursuers[0] = pursuers
        turns.append(float(simulator.evader_turn()[0]))
    assert turns == [-1.0, -1.0, -1.0, -1.0]
    single = voronoi_centroid(simulator.evader[:, :2], np.array([[p[:2]]]), R, 64)
    merged = voronoi_centroid(simulator.evader[:, :2], np.array([[p[:2]] * 3]), R, 64)
    np.testing.assert_allclose(merged[1], single[1], atol=1e-9)


def test_pursuer_on_the_evader_gives_a_finite_cell():
    evader = np.array([[10.0, -5.0], [0.0, 0.0]])
    pursuers = np.array([[[10.0, -5.0], [30.0, 0.0], [-20.0, 10.0]], [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]]])
    with np.errstate(all="raise"):
        area, centroid = voronoi_centroid(evader, pursuers, R, 64)
    assert np.all(np.isfinite(centroid)) and np.all(area > 0)
    for b, (ref_area, ref_centroid) in enumerate(_reference(evader, pursuers, 64)):
        assert area[b] == pytest.approx(ref_area, rel=1e-9)
        np.testing.assert_allclose(centroid[b], ref_centroid, atol=1e-6)
