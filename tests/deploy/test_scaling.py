"""The sim <-> real scale map keeps the scenario's dimensionless ratios."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pursuit_evasion import ArenaConfig
from sb3_maddpg.deploy.drive import DriveLimits, unicycle_to_treads
from sb3_maddpg.deploy.scaling import ScaleMap


@pytest.mark.parametrize("condition", [1, 2, 3])
@pytest.mark.parametrize("fit", [True, False])
def test_dimensionless_ratios_preserved(condition, fit):
    sim = ArenaConfig.from_condition(condition)
    scale = ScaleMap.fit(sim, 2.0) if fit else ScaleMap(sim, 1.3, 0.09, centre=(0.4, -0.2))
    real, simulated = scale.ratios(real=True), scale.ratios(real=False)
    assert real.keys() == simulated.keys()
    for key in real:
        assert real[key] == pytest.approx(simulated[key], rel=1e-12), key


def test_numbers_for_a_2m_arena_condition_1():
    scale = ScaleMap.fit(ArenaConfig.from_condition(1), 2.0)
    assert scale.length_scale == pytest.approx(1 / 35)
    assert scale.capture_distance == pytest.approx(5 / 35)  # 0.143 m
    assert scale.agent_radius == pytest.approx(2.5 / 35)
    assert scale.pursuer_speed / scale.pursuer_turn_rate == pytest.approx(10 / math.pi / 35)  # 0.091 m
    # fitted: the full turn uses exactly 90% of the tread limit
    cmd = unicycle_to_treads(scale.pursuer_speed * 1000, scale.pursuer_turn_rate, DriveLimits())
    assert max(abs(cmd.left), abs(cmd.right)) == pytest.approx(0.9 * 220.0)
    assert scale.pursuer_speed == pytest.approx(0.158, abs=5e-4)
    assert scale.control_period == pytest.approx(0.1808, abs=5e-4)
    assert scale.time_scale == pytest.approx(scale.control_period / 0.1)


def test_fit_keeps_the_driven_evader_within_the_treads():
    sim = ArenaConfig.from_condition(3)
    scale = ScaleMap.fit(sim, 2.0)
    limits = DriveLimits()
    pursuer = unicycle_to_treads(scale.pursuer_speed * 1000, scale.pursuer_turn_rate, limits)
    evader = unicycle_to_treads(scale.evader_speed * 1000, scale.evader_turn_rate, limits)
    assert not pursuer.saturated and not evader.saturated
    assert max(abs(evader.left), abs(evader.right)) == pytest.approx(0.9 * 220.0)  # the evader binds
    faster = ScaleMap.fit(sim, 2.0, drive_evader=False)
    assert faster.pursuer_speed > scale.pursuer_speed
    assert scale.evader_speed / scale.pursuer_speed == pytest.approx(1.25)


def test_fit_respects_the_firmware_turn_cap_in_a_small_arena():
    limits = DriveLimits()
    scale = ScaleMap.fit(ArenaConfig(), 0.3, limits, margin=0.9)
    assert scale.pursuer_turn_rate == pytest.approx(0.9 * limits.max_turn_rate)
    assert not unicycle_to_treads(scale.pursuer_speed * 1000, scale.pursuer_turn_rate, limits).saturated


def test_pose_round_trip_with_centre_and_yaw_wrap():
    scale = ScaleMap(ArenaConfig(), 2.0, 0.15, centre=(1.0, 0.5))
    real = np.array([[1.0, 0.5, 0.0], [3.0, 0.5, 4.0], [1.0, -1.5, -1.0]])
    sim = scale.pose_to_sim(real)
    np.testing.assert_allclose(sim[:, :2], [[0, 0], [70, 0], [0, -70]], atol=1e-12)
    assert sim[1, 2] == pytest.approx(4.0 - 2 * math.pi)
    np.testing.assert_allclose(scale.pose_to_real(sim)[:, :2], real[:, :2], atol=1e-12)
    np.testing.assert_allclose(scale.radius_from_centre(real), [0.0, 2.0, 2.0])
    assert real[1, 2] == 4.0  # inputs untouched


def test_time_conversions():
    scale = ScaleMap(ArenaConfig(), 2.0, 0.1)  # L = 1/35, V = 0.01 -> T = 2.857
    assert scale.time_scale == pytest.approx(100 / 35)
    assert scale.time_to_real(22.33) == pytest.approx(22.33 * 100 / 35)
    assert scale.time_to_sim(scale.time_to_real(7.0)) == pytest.approx(7.0)
    assert scale.pursuer_turn_rate == pytest.approx(math.pi * 35 / 100)


def test_summary_rows_cover_the_documented_quantities():
    rows = {name: (s, r) for name, s, r, _ in ScaleMap.fit(ArenaConfig(), 2.0).summary_rows()}
    assert rows["arena radius"] == (70.0, 2.0)
    assert rows["control period"][0] == 0.1
    assert rows["episode time limit"][1] == pytest.approx(2500 * rows["control period"][1])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"arena_radius": 0.0}, "arena_radius"),
        ({"pursuer_speed": -1.0}, "pursuer_speed"),
        ({"pursuer_speed": math.nan}, "pursuer_speed"),
        ({"centre": (0.0, math.inf)}, "centre"),
    ],
)
def test_bad_values_name_the_field(kwargs, match):
    values = {"sim": ArenaConfig(), "arena_radius": 2.0, "pursuer_speed": 0.1} | kwargs
    with pytest.raises(ValueError, match=match):
        ScaleMap(**values)


def test_fit_rejects_a_bad_margin():
    with pytest.raises(ValueError, match="margin"):
        ScaleMap.fit(ArenaConfig(), 2.0, margin=1.5)
