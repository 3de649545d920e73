"""The scripted pursuer policies: the steering law, the soft encircler, the wall encircler's open arc, and that each
encircler does what its docstring says (the soft one captures where the deadbeat one does not; the wall one where
the soft one stands off at the wall; the wide one's ring tightens with many pursuers)."""

from __future__ import annotations

import numpy as np
import pytest

from pursuit_evasion import make_config
from pursuit_evasion.scripted import (
    SOFT_FULL_TURN_ERROR,
    THREE_PURSUER_GAP,
    WIDE_FULL_TURN_ERROR,
    encircle,
    encircle_soft,
    encircle_wall,
    encircle_wall_pinned,
    encircle_wall_wide,
    make_scripted_policy,
    open_arc_slots,
    open_arc_unevenness,
    steer,
)
from sb3_maddpg.application.evaluation import run_episodes
from sb3_maddpg.application.policies import ScriptedPursuerPolicy


def _random_poses(seed: int, pursuer_extent: float, evader_extent: float) -> tuple[np.ndarray, np.ndarray]:
    """64 arenas of 3 pursuers and an evader, positions uniform in squares of half-width ``*_extent`` (m)."""
    rng = np.random.default_rng(seed)
    pursuers = np.concatenate(
        [rng.uniform(-pursuer_extent, pursuer_extent, (64, 3, 2)), rng.uniform(-3, 3, (64, 3, 1))], axis=2
    )
    evader = np.concatenate([rng.uniform(-evader_extent, evader_extent, (64, 2)), rng.uniform(-3, 3, (64, 1))], axis=1)
    return pursuers, evader


def _facing(error_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """One pursuer at the origin, heading 0, and a target at ``error_deg`` degrees of heading error."""
    angle = np.deg2rad(error_deg)
    return np.zeros((1, 1, 3)), np.array([[[10 * np.cos(angle), 10 * np.sin(angle)]]])


@pytest.mark.parametrize(("error_deg", "deadbeat", "soft"), [(9, 0.5, 1 / 12), (-54, -1.0, -0.5), (150, 1.0, 1.0)])
def test_steer_turns_in_proportion_to_the_heading_error_up_to_its_full_turn_error(error_deg, deadbeat, soft):
    poses, target = _facing(error_deg)
    rate, dt = np.pi, 0.1  # one step's full turn: 18 degrees
    np.testing.assert_allclose(steer(poses, target, rate, dt), [[deadbeat]])
    np.testing.assert_allclose(steer(poses, target, rate, dt, SOFT_FULL_TURN_ERROR), [[soft]])


def test_the_soft_encircler_is_the_encircler_with_a_wider_full_turn_error():
    pursuers, evader = _random_poses(0, 30, 30)
    config = make_config(3)
    soft = encircle_soft(pursuers, evader, config)
    assert np.array_equal(soft, encircle(pursuers, evader, config, full_turn_error=SOFT_FULL_TURN_ERROR))
    deadbeat = encircle(pursuers, evader, config)
    assert np.all(np.abs(soft) <= np.abs(deadbeat) + 1e-12)  # never turns harder, same direction
    assert np.all(np.sign(soft) == np.sign(deadbeat))
    assert np.mean(np.abs(deadbeat) == 1.0) > 2 * np.mean(np.abs(soft) == 1.0)
    assert make_scripted_policy("encircle_soft") is encircle_soft


def test_the_soft_encircler_captures_in_condition_3_where_the_deadbeat_one_misses():
    """docs/experiments.md, session 16: 100% against 51.6% over the protocol's 500 starts; 24 starts here."""
    config = make_config(3)
    soft = run_episodes(ScriptedPursuerPolicy("encircle_soft"), config, n_episodes=24, seed=0)
    deadbeat = run_episodes(ScriptedPursuerPolicy("encircle"), config, n_episodes=24, seed=0)
    assert soft.captured.mean() >= 0.95
    assert deadbeat.captured.mean() <= 0.75


def test_the_open_arc_spreads_the_slots_over_the_part_of_the_ring_inside_the_arena():
    # evader 10 m from a 60 m reach on the +x axis, ring of 20 m: the ring leaves the disc where
    # cos(beta) = (60^2 - 50^2 - 20^2) / (2 * 50 * 20) = 0.35, so the open arc is 2 pi - 2 arccos(0.35)
    evader = np.array([[50.0, 0.0, 0.0]])
    beta = np.arccos(0.35)
    angle = np.array([[0.5, 2.0, -2.0]])  # bearings from the evader: ranks 0, 1, 2 counted from the wall (+x)
    slots = open_arc_slots(angle, np.zeros((1, 3)), evader, np.array([20.0]), 60.0)
    spacing = (2 * np.pi - 2 * beta) / 3
    np.testing.assert_allclose(slots, [[beta + spacing / 2, beta + 1.5 * spacing, beta + 2.5 * spacing]])
    ring = evader[:, None, :2] + 20.0 * np.stack([np.cos(slots), np.sin(slots)], axis=-1)
    assert np.all(np.linalg.norm(ring, axis=-1) < 60.0)  # every slot reachable
    # a ring inside the arena keeps its slots
    kept = np.array([[0.1, 0.2, 0.3]])
    assert np.array_equal(open_arc_slots(angle, kept, evader, np.array([5.0]), 60.0), kept)


def test_the_wall_encircler_is_the_soft_one_away_from_the_wall():
    pursuers, evader = _random_poses(1, 10, 10)
    config = make_config(3)  # 19.1 m at most from the evader: every ring inside 67.5 m
    assert np.array_equal(encircle_wall(pursuers, evader, config), encircle_soft(pursuers, evader, config))
    assert make_scripted_policy("encircle_wall") is encircle_wall


def test_the_wall_encircler_captures_the_flee_evader_where_the_soft_one_stands_off():
    """docs/experiments.md, session 18: 100% against 85% over 100 of the protocol's starts; 40 starts here."""
    config = make_config(3)
    wall = run_episodes(ScriptedPursuerPolicy("encircle_wall"), config, evader="flee", n_episodes=40, seed=0)
    soft = run_episodes(ScriptedPursuerPolicy("encircle_soft"), config, evader="flee", n_episodes=40, seed=0)
    assert wall.captured.mean() >= 0.95
    assert soft.captured.mean() <= 0.9


def test_the_wide_wall_encircler_is_the_wall_one_with_a_wider_ring_and_softer_steering():
    pursuers, evader = _random_poses(2, 60, 45)
    config = make_config(3)
    wide = encircle_wall_wide(pursuers, evader, config)
    radius = 8 * config.evader_speed / config.evader_max_turn_rate  # 25.5 m
    expected = encircle(
        pursuers, evader, config, wide_radius=radius, full_turn_error=WIDE_FULL_TURN_ERROR, open_arc=True
    )
    assert np.array_equal(wide, expected)
    assert not np.array_equal(wide, encircle_wall(pursuers, evader, config))
    assert make_scripted_policy("encircle_wall_wide") is encircle_wall_wide


def test_the_wide_wall_encircler_captures_four_pursuers_episodes_where_the_soft_one_trails():
    """docs/experiments.md, session 18: 100% against encircle_soft's 77.2% with 4 pursuers over the protocol's 500
    starts; 40 starts here."""
    config = make_config(3, n_pursuers=4)
    wide = run_episodes(ScriptedPursuerPolicy("encircle_wall_wide"), config, n_episodes=40, seed=0)
    soft = run_episodes(ScriptedPursuerPolicy("encircle_soft"), config, n_episodes=40, seed=0)
    assert wide.captured.mean() == 1.0
    assert soft.captured.mean() <= 0.9


def test_the_reference_gap_sets_how_far_the_largest_gap_widens_the_ring():
    # 8 pursuers 20 m from the evader at the origin, bearings 0, 105, 141.4, ..., 323.6 degrees: the largest gap is
    # 105 degrees, 60 over the even 45. In units of the even gap that is 1.33, clipped to 1: the ring is at its wide
    # radius. In units of THREE_PURSUER_GAP (120 degrees) it is 0.5: the ring is halfway from half the capture
    # distance (2.5 m) to the wide radius, as an even-gap ring whose wide radius is that halfway point.
    config = make_config(3, n_pursuers=8)
    bearings = np.deg2rad(np.r_[0.0, 105.0 + np.arange(7) * 255.0 / 7])
    pursuers = np.stack([20 * np.cos(bearings), 20 * np.sin(bearings), np.zeros(8)], axis=-1)[None]
    evader = np.zeros((1, 3))
    wide, tight = 25.0, 0.5 * config.capture_distance
    as_three = encircle(pursuers, evader, config, wide_radius=wide, reference_gap=THREE_PURSUER_GAP)
    halfway = encircle(pursuers, evader, config, wide_radius=tight + 0.5 * (wide - tight))
    np.testing.assert_allclose(as_three, halfway)
    assert np.array_equal(
        encircle(pursuers, evader, config, wide_radius=wide),
        encircle(pursuers, evader, config, wide_radius=wide, reference_gap=2 * np.pi / 8),
    )
    assert not np.allclose(as_three, encircle(pursuers, evader, config, wide_radius=wide))


class _EvenGapWideEncircler:
    """``encircle_wall_wide`` as session 18 had it: the largest gap measured in units of the even gap."""

    name = "encircle_wall_wide, even-gap units"
    observation = None

    def check_pursuer_count(self, n_pursuers):
        pass

    def act(self, observations, pursuer_poses, evader_pose, config):
        radius = 8 * config.evader_speed / config.evader_max_turn_rate
        return encircle(
            pursuer_poses, evader_pose, config, wide_radius=radius, full_turn_error=WIDE_FULL_TURN_ERROR, open_arc=True
        )


def test_the_wide_wall_encircler_tightens_its_ring_with_eight_pursuers():
    """docs/experiments.md, session 19: with 8 pursuers the even gap's units (45 degrees) keep the ring wide by the
    wall; on the protocol's 500 starts the wide encircler captures in 10.2 s on average, against 33.3 s with them."""
    config = make_config(3, n_pursuers=8)
    wide = run_episodes(ScriptedPursuerPolicy("encircle_wall_wide"), config, n_episodes=40, seed=0)
    before = run_episodes(_EvenGapWideEncircler(), config, n_episodes=40, seed=0)
    assert wide.captured.all()
    mean_time = wide.steps.mean() * config.dt
    assert mean_time < 15.0
    assert before.steps.mean() * config.dt > 2 * mean_time


def test_the_open_arc_unevenness_measures_the_spread_against_the_open_arc_slots():
    # evader on the wall at (70, 0), reach 67.5 m, ring of 20 m: cos(beta) = (67.5^2 - 70^2 - 20^2) / (2 * 70 * 20)
    # = -0.265625, beta = 105.4 degrees; three pursuers on the open-arc slots (spacing s = (360 - 2 beta) / 3, half
    # a spacing from each end) leave gaps s, s and, across the wall, 2 beta + s: unevenness 0. Moving the last one
    # 30 degrees on opens a gap of s + 30: 30 degrees over, a quarter of THREE_PURSUER_GAP.
    evader = np.array([[70.0, 0.0, 0.0]])
    beta = np.arccos(-0.265625)
    spacing = (2 * np.pi - 2 * beta) / 3
    on_slots = beta + spacing * (np.arange(3) + 0.5)
    assert open_arc_unevenness(on_slots[None], evader, 20.0, 67.5, THREE_PURSUER_GAP) == pytest.approx([0.0], abs=1e-12)
    moved = on_slots + np.deg2rad([0.0, 0.0, 30.0])
    np.testing.assert_allclose(open_arc_unevenness(moved[None], evader, 20.0, 67.5, THREE_PURSUER_GAP), [0.25])
    # over the whole circle the same pursuers leave the closed arc as a gap: (2 beta + s - 120) / 120 > 1
    assert (2 * beta + spacing - THREE_PURSUER_GAP) / THREE_PURSUER_GAP > 1


def test_the_pinned_encircler_is_the_wide_one_unless_the_evader_is_at_the_wall():
    pursuers, evader = _random_poses(3, 60, 45)  # evaders at most 63.6 m from the centre
    config = make_config(3)
    assert np.array_equal(encircle_wall_pinned(pursuers, evader, config), encircle_wall_wide(pursuers, evader, config))
    evader[:, :2] *= 69.8 / np.linalg.norm(evader[:, :2], axis=1, keepdims=True)  # 0.2 m from the wall
    assert not np.array_equal(
        encircle_wall_pinned(pursuers, evader, config), encircle_wall_wide(pursuers, evader, config)
    )
    assert make_scripted_policy("encircle_wall_pinned") is encircle_wall_pinned


def test_the_pinned_encircler_captures_an_evader_that_stays_at_the_wall():
    """docs/experiments.md, session 19: the ``static`` evader runs straight into the wall and stays there; over the
    protocol's 500 condition-3 starts the pinned encircler captures it every time, the wide one in 17%."""
    config = make_config(3)
    pinned = run_episodes(ScriptedPursuerPolicy("encircle_wall_pinned"), config, evader="static", n_episodes=40, seed=0)
    wide = run_episodes(ScriptedPursuerPolicy("encircle_wall_wide"), config, evader="static", n_episodes=40, seed=0)
    assert pinned.captured.all()
    assert wide.captured.mean() <= 0.5
