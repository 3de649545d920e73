"""Unicycle integration, arena boundary, capture."""

import numpy as np
import pytest

from pursuit_evasion.config import ArenaConfig
from pursuit_evasion.core import captured_mask, simulate_step
from pursuit_evasion.dynamics import project_into_arena, step_unicycle


def test_step_order_turn_then_move():
    pose = np.array([[0.0, 0.0, 0.0]])
    new = step_unicycle(pose, np.array([0.5]), speed=10.0, max_turn_rate=np.pi, dt=0.1, arena_radius=70.0)
    yaw = 0.5 * np.pi * 0.1
    np.testing.assert_allclose(new[0], [np.cos(yaw), np.sin(yaw), yaw], atol=1e-12)


def test_turn_is_clipped_and_yaw_wrapped():
    pose = np.array([[0.0, 0.0, np.pi - 0.01]])
    new = step_unicycle(pose, np.array([5.0]), speed=1.0, max_turn_rate=1.0, dt=0.1, arena_radius=70.0)
    assert -np.pi <= new[0, 2] < np.pi
    assert new[0, 2] == pytest.approx(np.pi - 0.01 + 0.1 - 2 * np.pi)


def test_full_turn_traces_circle_of_radius_v_over_omega():
    speed, omega, dt = 10.0, np.pi, 0.01
    pose = np.array([[0.0, 0.0, 0.0]])
    points = []
    for _ in range(int(round(2 * np.pi / omega / dt))):
        pose = step_unicycle(pose, np.array([1.0]), speed, omega, dt, arena_radius=70.0)
        points.append(pose[0, :2])
    points = np.array(points)
    # The discrete path is a regular polygon inscribed in a circle of radius (v dt / 2) / sin(omega dt / 2),
    # which tends to v / omega; its centre is (0, v / omega) up to O(dt).
    radius = speed * dt / 2 / np.sin(omega * dt / 2)
    centre = points.mean(axis=0)
    np.testing.assert_allclose(np.linalg.norm(points - centre, axis=1), radius, rtol=1e-9)
    assert radius == pytest.approx(speed / omega, rel=1e-3)
    np.testing.assert_allclose(points[-1], [0.0, 0.0], atol=1e-9)  # closes after one period


def test_boundary_projection_keeps_agent_on_circle():
    pose = np.array([[69.5, 0.0, 0.0]])
    new = step_unicycle(pose, np.array([0.0]), 10.0, np.pi, 0.1, 70.0)
    np.testing.assert_allclose(new[0], [70.0, 0.0, 0.0])
    xy = project_into_arena(np.array([[100.0, 100.0], [1.0, 2.0]]), 70.0)
    np.testing.assert_allclose(np.hypot(*xy[0]), 70.0)
    np.testing.assert_allclose(xy[1], [1.0, 2.0])
    # Driving along the wall: stays on the circle, never outside.
    pose = np.array([[70.0, 0.0, np.pi / 2 - 0.2]])
    for _ in range(100):
        pose = step_unicycle(pose, np.array([0.0]), 10.0, np.pi, 0.1, 70.0)
        assert np.hypot(*pose[0, :2]) <= 70.0 + 1e-9


def test_capture_at_five_metres_on_new_positions():
    evader = np.array([[0.0, 0.0]])
    assert captured_mask(np.array([[[5.0, 0.0], [30, 0]]]), evader, 5.0)[0]
    assert not captured_mask(np.array([[[5.001, 0.0], [30, 0]]]), evader, 5.0)[0]
    config = ArenaConfig(evader_speed=10.0)
    # A pursuer 5.5 m behind... in front of the evader, heading at it: captured after one step, not before.
    pursuers = np.array([[[6.5, 0.0, np.pi], [-40, 0, 0], [0, 40, 0]]])
    evader_pose = np.array([[0.0, 0.0, np.pi]])
    _, _, captured = simulate_step(config, pursuers, evader_pose, np.zeros((1, 3)), np.zeros(1))
    assert not captured[0]  # both moved 1 m in the same direction: still 6.5 m
    evader_pose = np.array([[0.0, 0.0, 0.0]])
    _, _, captured = simulate_step(config, pursuers, evader_pose, np.zeros((1, 3)), np.zeros(1))
    assert captured[0]  # head-on: 6.5 - 2 = 4.5 m


@pytest.mark.parametrize("n_pursuers", [3, 5, 8])
def test_any_pursuer_captures_not_only_the_first(n_pursuers):
    """Each pursuer in turn is the only one within capture distance: the arena is captured every time, and
    never when all stand just outside it."""
    for capturer in range(n_pursuers):
        pursuers = np.array([[[40.0 * np.cos(a), 40.0 * np.sin(a)] for a in np.linspace(0, 6, n_pursuers)]])
        pursuers[0, capturer] = [4.999, 0.0]
        assert captured_mask(pursuers, np.zeros((1, 2)), 5.0)[0], capturer
        pursuers[0, capturer] = [5.001, 0.0]
        assert not captured_mask(pursuers, np.zeros((1, 2)), 5.0)[0], capturer
    # The same through the simulator: the last pursuer closes in head-on and the arena terminates.
    config = ArenaConfig(n_pursuers=n_pursuers, evader_speed=10.0)
    poses = np.array([[[-40.0, 40.0 - 10.0 * k, 0.0] for k in range(n_pursuers)]])
    poses[0, -1] = [6.5, 0.0, np.pi]
    _, _, captured = simulate_step(config, poses, np.array([[0.0, 0.0, 0.0]]), np.zeros((1, n_pursuers)), np.zeros(1))
    assert captured[0]
