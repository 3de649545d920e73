"""Gymnasium front, evaders, seeding, reset options."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pursuit_evasion
from pursuit_evasion import PursuitEvasionEnv
from pursuit_evasion.config import make_config
from pursuit_evasion.evaders import EVADERS, EvaderContext, evader_context, make_evader, voronoi_evader
from pursuit_evasion.geometry import voronoi_centroid


def test_registered_and_make_with_module_prefix():
    env = gym.make("pursuit_evasion:PursuitEvasion-v0", condition=2, reward="standard")
    obs, info = env.reset(seed=0)
    assert env.observation_space.shape == (3, 12) and env.action_space.shape == (3,)
    assert obs.shape == (3, 12)
    assert set(info) >= {"pursuer_poses", "evader_pose", "control_circle"}
    assert "PursuitEvasion-v0" in gym.registry


@pytest.mark.parametrize("reward", ["encircle", "standard"])
def test_gymnasium_and_sb3_checkers(reward):
    check_env(PursuitEvasionEnv(reward=reward, render_mode="rgb_array"), skip_render_check=False)
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    sb3_check_env(PursuitEvasionEnv(reward=reward), warn=True)


def test_step_info_and_team_reward():
    env = PursuitEvasionEnv()
    env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(np.zeros(3, dtype=np.float32))
    assert env.observation_space.contains(obs)
    assert info["agent_rewards"].shape == (3,) and info["agent_rewards"].dtype == np.float32
    assert reward == pytest.approx(float(info["agent_rewards"].mean()), rel=1e-6)
    assert info["is_success"] is False and not terminated and not truncated
    assert info["pursuer_poses"].shape == (3, 3) and info["evader_pose"].shape == (3,)
    assert info["control_circle"].shape == (3,)


def test_seeding_is_deterministic_and_different_seeds_differ():
    def rollout(seed):
        env = PursuitEvasionEnv(condition=3)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        rng = np.random.default_rng(0)
        for _ in range(50):
            out.append(env.step(rng.uniform(-1, 1, 3))[0])
        return np.array(out)

    np.testing.assert_array_equal(rollout(5), rollout(5))
    assert not np.array_equal(rollout(5), rollout(6))


def test_random_starts_respect_arena_and_capture_distance():
    env = PursuitEvasionEnv()
    for seed in range(200):
        env.reset(seed=seed)
        p, e = env.simulator.pursuers[0], env.simulator.evader[0]
        assert np.all(np.hypot(p[:, 0], p[:, 1]) <= 70.0 - 2.5)
        assert np.hypot(*e[:2]) <= 70.0 - 2.5
        assert np.all(np.linalg.norm(p[:, :2] - e[:2], axis=1) > 5.0)


def test_reset_options_exact_start_and_errors():
    env = PursuitEvasionEnv(evader="static")
    pursuers = np.array([[10.0, 0.0, np.pi], [-20.0, 5.0, 0.0], [0.0, -30.0, np.pi / 2]])
    evader = np.array([0.0, 0.0, 0.0])
    _, info = env.reset(seed=0, options={"pursuers": pursuers, "evader": evader})
    np.testing.assert_array_equal(info["pursuer_poses"], pursuers)
    # Pursuer 0 heads at the evader, which heads at it: 10 m apart, closing 2 m per step -> capture at step 3.
    results = [env.step(np.zeros(3)) for _ in range(3)]
    assert [r[2] for r in results] == [False, False, True]
    assert results[-1][4]["is_success"] is True
    assert results[-1][4]["agent_rewards"].min() > 50  # the +100 capture bonus
    with pytest.raises(ValueError, match=r"shape \(3, 3\)"):
        env.reset(options={"pursuers": np.zeros((2, 3)), "evader": evader})
    with pytest.raises(ValueError, match="outside the arena"):
        env.reset(options={"pursuers": pursuers, "evader": np.array([80.0, 0.0, 0.0])})
    with pytest.raises(ValueError, match="both 'pursuers'"):
        env.reset(options={"pursuers": pursuers})


def test_truncation_at_max_steps():
    env = PursuitEvasionEnv(max_steps=5)
    env.reset(seed=0, options={"pursuers": [[60, 0, 0], [-60, 0, 0], [0, 60, 0]], "evader": [0, -60, 0]})
    flags = [env.step(np.zeros(3))[2:4] for _ in range(5)]
    assert flags[-1] == (False, True) and all(f == (False, False) for f in flags[:-1])


def test_bad_arguments_name_the_value():
    with pytest.raises(ValueError, match="unknown reward 'dense'"):
        PursuitEvasionEnv(reward="dense")
    with pytest.raises(ValueError, match="unknown evader 'smart'"):
        PursuitEvasionEnv(evader="smart")
    with pytest.raises(ValueError, match="unknown condition 7"):
        PursuitEvasionEnv(condition=7)
    with pytest.raises(ValueError, match="render_mode"):
        PursuitEvasionEnv(render_mode="ascii")
    env = PursuitEvasionEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0, 0]))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(4))


def test_training_scale_halves_evader_turn_rate():
    env = PursuitEvasionEnv(condition=2, evader_training_scale=0.5)
    assert env.simulator.evader_ctx.max_turn_rate == pytest.approx(0.55 * np.pi)
    assert PursuitEvasionEnv(condition=2).simulator.evader_ctx.max_turn_rate == pytest.approx(1.1 * np.pi)


def test_voronoi_evader_steers_to_cell_centroid():
    ctx = EvaderContext(arena_radius=70.0, dt=0.1, speed=10.0, max_turn_rate=np.pi)
    evader = np.array([[0.0, 0.0, 0.0]])
    pursuers = np.array([[[20.0, 0.0, 0.0], [15.0, 15.0, 0.0], [15.0, -15.0, 0.0]]])  # all on the +x side
    turn = voronoi_evader(evader, pursuers, ctx)
    _, centroid = voronoi_centroid(evader[:, :2], pursuers[..., :2], 70.0, 64)
    assert centroid[0, 0] < 0  # the cell's mass is behind it
    assert abs(turn[0]) == pytest.approx(1.0)  # heading error ~ pi: full turn
    # Already heading at the centroid: no turn.
    heading = np.arctan2(centroid[0, 1], centroid[0, 0])
    assert voronoi_evader(np.array([[0.0, 0.0, heading]]), pursuers, ctx)[0] == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("name", sorted(EVADERS))
def test_every_registered_evader_returns_valid_turns(name):
    env = PursuitEvasionEnv(evader=name)
    env.reset(seed=3)
    ctx = evader_context(env.config)
    turn = make_evader(name)(env.simulator.evader, env.simulator.pursuers, ctx)
    assert turn.shape == (1,) and np.all(np.abs(turn) <= 1)
    for _ in range(30):
        env.step(np.zeros(3))


def test_callable_evader_and_its_context():
    seen = {}

    def circling(evader_pose, pursuer_poses, ctx):
        seen["ctx"] = ctx
        return np.ones(evader_pose.shape[0])

    env = PursuitEvasionEnv(condition=3, evader=circling, evader_training_scale=0.5)
    env.reset(seed=0)
    yaw0 = env.simulator.evader[0, 2]
    env.step(np.zeros(3))
    assert seen["ctx"].max_turn_rate == pytest.approx(1.25 * np.pi * 0.5)
    assert seen["ctx"].speed == 12.5 and seen["ctx"].arena_radius == 70.0 and seen["ctx"].dt == 0.1
    dyaw = (env.simulator.evader[0, 2] - yaw0 + np.pi) % (2 * np.pi) - np.pi
    assert dyaw == pytest.approx(1.25 * np.pi * 0.5 * 0.1)


def test_evader_avoids_wall_thanks_to_boundary_points():
    """The paper's reason for the virtual boundary sites: they keep the evader's cell, and so the evader, off
    the wall. Over long uncaptured episodes (three pure-pursuit pursuers, 16 arenas, 100 s), the evader keeps on
    average ~48 m from the wall with 64 boundary points and ~33 m with 3 (the fewest the cell allows)."""
    from pursuit_evasion.core import PursuitEvasionSimulator
    from pursuit_evasion.geometry import wrap_angle

    def mean_wall_distance(n_boundary):
        config = make_config(3, n_boundary_points=n_boundary, max_steps=10**6)
        simulator = PursuitEvasionSimulator(config, n_arenas=16)
        simulator.reset_arenas(range(16), [np.random.default_rng(k) for k in range(16)])
        captured, distances = np.zeros(16, dtype=bool), []
        for _ in range(1000):
            delta = simulator.evader[:, None, :2] - simulator.pursuers[..., :2]
            error = wrap_angle(np.arctan2(delta[..., 1], delta[..., 0]) - simulator.pursuers[..., 2])
            simulator.step(np.clip(error / (config.pursuer_max_turn_rate * config.dt), -1, 1))
            captured |= simulator.captured
            distances.append(np.where(captured, np.nan, 70.0 - np.hypot(*simulator.evader[:, :2].T)))
        assert np.count_nonzero(~captured) >= 12  # long, uncaptured episodes
        return np.nanmean(distances)

    assert mean_wall_distance(64) > mean_wall_distance(3) + 8.0


def test_rgb_render_shape():
    env = PursuitEvasionEnv(render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.zeros(3))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 5  # something is drawn


def test_n_pursuers_four_uses_inscribed_circle():
    env = pursuit_evasion.PursuitEvasionEnv(n_pursuers=4)
    obs, info = env.reset(seed=0)
    assert obs.shape == (4, 11) and env.action_space.shape == (4,)
    square = {"pursuers": [[20, 20, 0], [-20, 20, 0], [-20, -20, 0], [20, -20, 0]], "evader": [0, 0, 0]}
    _, info = env.reset(options=square)
    np.testing.assert_allclose(info["control_circle"], [0, 0, 20], atol=1e-9)


def test_human_render_draws_without_a_display(monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    monkeypatch.setattr(plt, "pause", lambda interval: None)  # no event loop on a headless machine
    env = PursuitEvasionEnv(render_mode="human")
    env.reset(seed=0)
    env.step(np.zeros(3))
    figure = env._figure
    assert figure is not None and len(figure.axes) == 1
    assert len(figure.axes[0].patches) >= 5  # arena, cell, control circle, 4 agent discs
    env.close()
    assert env._figure is None


def test_a_mixture_of_evaders_runs_each_on_its_own_arenas():
    """ "voronoi+flee": even arenas turn as the Voronoi evader alone would, odd ones as the flee evader, and an
    arena's turn does not depend on the batch it is in."""
    from pursuit_evasion import PursuitEvasionVecEnv
    from pursuit_evasion.core import sample_start
    from pursuit_evasion.evaders import flee_evader

    config = make_config(3)
    rng = np.random.default_rng(5)
    starts = [sample_start(rng, config) for _ in range(6)]
    pursuers, evader = np.stack([s[0] for s in starts]), np.stack([s[1] for s in starts])
    ctx = evader_context(config)
    mixed = make_evader("voronoi+flee")(evader, pursuers, ctx)
    np.testing.assert_array_equal(mixed[0::2], voronoi_evader(evader[0::2], pursuers[0::2], ctx))
    np.testing.assert_array_equal(mixed[1::2], flee_evader(evader[1::2], pursuers[1::2], ctx))
    assert not np.array_equal(voronoi_evader(evader, pursuers, ctx), flee_evader(evader, pursuers, ctx))
    with pytest.raises(ValueError, match="a mixture needs two or more of"):
        make_evader("voronoi+teleporting")
    env = PursuitEvasionVecEnv(n_envs=4, seed=0, evader="voronoi+flee")
    env.reset()
    env.step(np.zeros((4, 3), dtype=np.float32))


def test_parse_conditions_accepts_one_or_a_mixture_and_names_a_bad_value():
    from pursuit_evasion.config import parse_conditions

    assert parse_conditions(3) == (3,)
    assert parse_conditions("3+1+2") == (3, 1, 2)
    assert parse_conditions([2, 3]) == (2, 3)
    assert parse_conditions("3+1+1") == (3, 1, 1)  # a repeat weights a condition
    from pursuit_evasion.config import CONDITIONS
    from pursuit_evasion.core import make_simulator

    speeds = make_simulator("3+1+1", evader="voronoi+flee", n_arenas=8).evader_ctx.speed
    assert list(speeds) == [CONDITIONS[c][0] for c in (3, 1, 1, 3, 1, 1, 3, 1)]  # 3 arenas of 8 on condition 3
    assert parse_conditions(np.int64(2)) == (2,)  # numpy's integers are integers
    for bad in (4, "3+4", "3+3", [1, 1, 1], [], True, np.True_, 1.0, [3, np.True_], "fast"):  # not what equals one
        with pytest.raises(ValueError, match=r"unknown condition .*expected one of \[1, 2, 3\]"):
            parse_conditions(bad)


def test_mixture_of_conditions_runs_each_arena_as_its_own_condition():
    """Arena b of a '3+1+2' mixture with the evaders 'voronoi+flee' steps exactly as a single-condition simulator of
    condition (3, 1, 2)[b mod 3] from the same start, with evader b mod 2; so each arena's evader has its own speed
    and turn rate, every (evader, condition) pair occurs, and an evader mixture hands each member its arenas'
    limits."""
    from pursuit_evasion.core import make_simulator

    def run(condition, n_arenas, starts):
        sim = make_simulator(condition, evader="voronoi+flee", evader_training_scale=0.5, n_arenas=n_arenas)
        sim.reset_arenas(range(n_arenas), [None] * n_arenas, [dict(pursuers=p, evader=e) for p, e in starts])
        turns = np.tile([0.3, -0.2, 0.1], (n_arenas, 1))
        for _ in range(40):
            sim.step(turns)
        return sim

    rng = np.random.default_rng(0)
    starts = []
    for _ in range(6):
        evader = np.array([*rng.uniform(-20, 20, 2), rng.uniform(-np.pi, np.pi)])
        pursuers = np.array([[*(evader[:2] + rng.uniform(15, 30, 2) * rng.choice([-1, 1], 2)), 0.0] for _ in range(3)])
        starts.append((pursuers, evader))
    mixed = run("3+1+2", 6, starts)
    conditions = [3, 1, 2, 3, 1, 2]
    np.testing.assert_allclose(mixed.evader_ctx.speed, [{1: 10.0, 2: 11.0, 3: 12.5}[c] for c in conditions])
    turn_rates = [{1: 1.0, 2: 1.1, 3: 1.25}[c] for c in conditions]
    np.testing.assert_allclose(mixed.evader_ctx.max_turn_rate, 0.5 * np.pi * np.array(turn_rates))
    # Arena b runs evader b mod 2 (voronoi, flee, ...) in condition conditions[b]: all six pairs.
    for b, condition in enumerate(conditions):
        single = run(condition, 2, [starts[b - b % 2], starts[b - b % 2 + 1]])  # its arena b % 2 is arena b
        np.testing.assert_allclose(mixed.evader[b], single.evader[b % 2], atol=1e-12)
        np.testing.assert_allclose(mixed.pursuers[b], single.pursuers[b % 2], atol=1e-12)
    assert not np.allclose(mixed.evader[0], run(1, 2, starts[:2]).evader[0])  # the condition matters


def test_mixture_of_conditions_refuses_evader_overrides_and_single_arena_runs_the_first():
    from pursuit_evasion.core import make_simulator

    with pytest.raises(ValueError, match=r"'3\+1' sets the evader's speed and turn rate; drop \['evader_speed'\]"):
        make_simulator("3+1", evader_speed=5.0)
    never = (
        r"\(2 evaders\) and condition '3\+1' \(2 entries\) never run voronoi with condition 1, flee with condition 3"
    )
    with pytest.raises(ValueError, match=never):
        make_simulator("3+1", evader="voronoi+flee", n_arenas=4)
    make_simulator("3+3+1+1", evader="voronoi+flee", n_arenas=4)  # sizes share a factor, yet every pair meets
    with pytest.raises(ValueError, match=r"is not condition 3's"):
        from pursuit_evasion.config import make_config
        from pursuit_evasion.core import PursuitEvasionSimulator

        PursuitEvasionSimulator(make_config(1), conditions=[3, 1])
    env = PursuitEvasionEnv(condition="2+1")
    assert env.config.evader_speed == 11.0 and env.simulator.evader_ctx.speed.tolist() == [11.0]
