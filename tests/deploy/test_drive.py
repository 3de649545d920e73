"""Differential drive: (v, omega) -> treads, saturation policy, and the forward integrator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pursuit_evasion.geometry import wrap_angle
from sb3_maddpg.deploy.drive import (
    VECTOR_MAX_TURN_RATE,
    DriveLimits,
    integrate_treads,
    treads_to_unicycle,
    unicycle_to_treads,
)

LIMITS = DriveLimits()


def test_defaults_are_the_vector():
    assert LIMITS.track_width == 46.0
    assert LIMITS.tread_limit == 220.0
    assert LIMITS.max_turn_rate == pytest.approx(math.radians(300.0))


def test_unsaturated_command_is_the_kinematic_formula():
    cmd = unicycle_to_treads(100.0, 1.5, LIMITS)
    assert cmd.left == pytest.approx(100.0 - 1.5 * 23.0)
    assert cmd.right == pytest.approx(100.0 + 1.5 * 23.0)
    assert not cmd.saturated and not cmd.turn_clipped
    assert cmd.n_saturated == 0
    np.testing.assert_allclose(cmd.treads, [[100.0 - 34.5, 100.0 + 34.5]][0])


def test_saturation_keeps_omega_and_lowers_speed():
    cmd = unicycle_to_treads(200.0, 2.0, LIMITS)  # right tread would be 246 mm/s
    assert cmd.saturated and not cmd.turn_clipped
    assert cmd.turn_rate == pytest.approx(2.0)
    assert cmd.speed == pytest.approx(220.0 - 46.0)
    assert max(abs(cmd.left), abs(cmd.right)) == pytest.approx(220.0)
    v, w = treads_to_unicycle(cmd.left, cmd.right, LIMITS.track_width)
    assert w == pytest.approx(2.0) and v == pytest.approx(174.0)


def test_negative_speed_and_turn_saturate_symmetrically():
    pos = unicycle_to_treads(200.0, 2.0, LIMITS)
    neg = unicycle_to_treads(-200.0, -2.0, LIMITS)
    assert neg.speed == pytest.approx(-pos.speed)
    assert neg.left == pytest.approx(-pos.left) and neg.right == pytest.approx(-pos.right)


def test_turn_alone_saturating_is_clipped_and_reported():
    limits = DriveLimits(max_turn_rate=100.0)  # let the tread limit bind, not the firmware cap
    cmd = unicycle_to_treads(150.0, 12.0, limits)  # 12 * 23 = 276 > 220
    assert cmd.turn_clipped and cmd.saturated
    assert cmd.turn_rate == pytest.approx(220.0 / 23.0)
    assert cmd.speed == pytest.approx(0.0)
    assert cmd.right == pytest.approx(220.0) and cmd.left == pytest.approx(-220.0)


def test_firmware_turn_cap_clips_omega():
    cmd = unicycle_to_treads(50.0, 6.0, LIMITS)
    assert cmd.turn_clipped
    assert cmd.turn_rate == pytest.approx(VECTOR_MAX_TURN_RATE)
    assert cmd.speed == pytest.approx(50.0)  # 50 + 5.236 * 23 = 170 < 220: speed kept


def test_design_fact_max_turn_rate_at_150():
    # DESIGN.md: with constant v, the largest unsaturated turn rate is (220 - v) / (b / 2): 3.0 rad/s at 150
    assert LIMITS.max_unsaturated_turn_rate(150.0) == pytest.approx(70.0 / 23.0)
    assert not unicycle_to_treads(150.0, 70.0 / 23.0 - 1e-9, LIMITS).saturated
    assert unicycle_to_treads(150.0, 70.0 / 23.0 + 1e-3, LIMITS).saturated


def test_vectorised_over_any_shape_and_counts_events():
    speeds = np.full((2, 3), 200.0)
    turns = np.array([[0.0, 0.5, 2.0], [-2.0, 1.0, -0.1]])
    cmd = unicycle_to_treads(speeds, turns, LIMITS)
    assert cmd.left.shape == (2, 3) and cmd.treads.shape == (2, 3, 2)
    # 200 + |w| * 23 > 220  <=>  |w| > 0.87
    np.testing.assert_array_equal(cmd.saturated, np.abs(turns) > 20.0 / 23.0)
    assert cmd.n_saturated == 3
    np.testing.assert_allclose(cmd.turn_rate, turns)
    assert np.all(np.abs(cmd.treads) <= 220.0 + 1e-9)


def test_configurable_track_width():
    cmd = unicycle_to_treads(0.0, 1.0, DriveLimits(track_width=100.0))
    assert cmd.right == pytest.approx(50.0) and cmd.left == pytest.approx(-50.0)


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_non_finite_input_raises(bad):
    with pytest.raises(ValueError, match="finite"):
        unicycle_to_treads(bad, 0.0, LIMITS)
    with pytest.raises(ValueError, match="finite"):
        unicycle_to_treads(100.0, np.array([0.0, bad]), LIMITS)


@pytest.mark.parametrize("field", ["track_width", "tread_limit", "max_turn_rate"])
def test_limits_validation_names_the_field(field):
    with pytest.raises(ValueError, match=field):
        DriveLimits(**{field: -1.0})


def test_straight_line():
    pose = integrate_treads(np.array([0.1, 0.2, math.pi / 2]), 100.0, 100.0, 2.0, 46.0)
    np.testing.assert_allclose(pose, [0.1, 0.4, math.pi / 2], atol=1e-12)


def test_spin_in_place():
    pose = integrate_treads(np.zeros(3), -23.0, 23.0, 0.5, 46.0)  # omega = 1 rad/s
    np.testing.assert_allclose(pose, [0.0, 0.0, 0.5], atol=1e-12)


def test_full_circle_returns_to_start_with_radius_v_over_omega():
    v, w = 100.0, 2.0  # mm/s, rad/s -> radius 50 mm
    left, right = v - w * 23.0, v + w * 23.0
    quarter = integrate_treads(np.zeros(3), left, right, (math.pi / 2) / w, 46.0)
    np.testing.assert_allclose(quarter, [0.05, 0.05, math.pi / 2], atol=1e-12)
    full = integrate_treads(np.zeros(3), left, right, 2 * math.pi / w, 46.0)
    np.testing.assert_allclose(full[:2], [0.0, 0.0], atol=1e-12)


def test_exact_arcs_compose():
    start = np.array([0.3, -0.2, 2.5])
    one = integrate_treads(start, 40.0, 170.0, 1.0, 46.0)
    many = start
    for _ in range(100):
        many = integrate_treads(many, 40.0, 170.0, 0.01, 46.0)
    np.testing.assert_allclose(one, many, atol=1e-12)


def test_matches_fine_euler_integration():
    pose = np.array([0.0, 0.0, 0.3])
    left, right, dt = 90.0, 140.0, 0.7
    v, w = 0.115, 50.0 / 46.0
    x, y, th = pose
    n = 200_000
    h = dt / n
    mids = th + w * h * (np.arange(n) + 0.5)  # midpoint rule on the heading
    x += np.sum(v * np.cos(mids)) * h
    y += np.sum(v * np.sin(mids)) * h
    np.testing.assert_allclose(integrate_treads(pose, left, right, dt, 46.0), [x, y, th + w * dt], atol=1e-9)


def test_turn_efficiency_models_slip():
    pose = integrate_treads(np.zeros(3), -23.0, 23.0, 1.0, 46.0, turn_efficiency=0.8)
    assert pose[2] == pytest.approx(0.8)


def test_integrator_batches_and_wraps():
    poses = np.array([[0.0, 0.0, 3.0], [1.0, 1.0, -3.0]])
    out = integrate_treads(poses, np.array([-23.0, 23.0]), np.array([23.0, -23.0]), 1.0, 46.0)
    assert out.shape == (2, 3)
    np.testing.assert_allclose(out[:, 2], wrap_angle(np.array([4.0, -4.0])))
    assert np.all((out[:, 2] >= -math.pi) & (out[:, 2] < math.pi))
    per_robot_dt = integrate_treads(poses, 100.0, 100.0, np.array([1.0, 2.0]), 46.0)
    assert per_robot_dt[1, 0] - poses[1, 0] == pytest.approx(0.2 * math.cos(-3.0))


def test_negative_dt_raises():
    with pytest.raises(ValueError, match="dt"):
        integrate_treads(np.zeros(3), 1.0, 1.0, -0.1, 46.0)
