"""DeployRunner on the simulated fleet: the control loop, its log, and every safety stop.

"Stopped within one control period" is measured on the fleet's own command log (virtual clock): the
time of the first ``stop_all`` after the cause minus the time the cause became detectable.
"""

from __future__ import annotations

import math
import os
import signal
from collections.abc import Callable

import numpy as np
import pytest

from pursuit_evasion.episode_log import load_episode_log
from pursuit_evasion.observations import encircle_observation
from sb3_maddpg.application.policies import ScriptedPursuerPolicy as ScriptedPolicy
from sb3_maddpg.deploy.clock import VirtualClock
from sb3_maddpg.deploy.fleet_config import (
    FleetConfig,
    build_backend,
    build_pose_source,
    build_simulated_fleet,
    fleet_config_from_dict,
    load_fleet_config,
)
from sb3_maddpg.deploy.runner import (
    DeployInterrupted,
    DeployRunner,
    random_placement,
    run_simulated_episodes,
)
from sb3_maddpg.deploy.simulated import Fault, SimRobot, SimulatedFleet, SimulationParams

EPS = 1e-9
NAMES = ("p0", "p1", "p2")


def make_config(evader_mode: str = "tracked", safety: dict | None = None, **sim) -> FleetConfig:
    robots = [{"name": n, "tag_id": i + 1, "role": "pursuer"} for i, n in enumerate(NAMES)]
    robots.append({"name": "e", "tag_id": 0, "role": "evader", "evader_mode": evader_mode})
    data = {"robots": robots, "simulation": {"preset": "ideal", **sim}, "safety": safety or {}}
    return fleet_config_from_dict(data)


class ConstantPolicy:
    """Fixed turns (default: circle in place); ``hook(tick)`` runs before each decision."""

    name = "constant"
    observation = None

    def __init__(self, turns=(1.0, 1.0, 1.0), hook: Callable[[int], object] | None = None) -> None:
        self.turns = np.asarray(turns, dtype=float)
        self.hook = hook
        self.calls = 0

    def check_pursuer_count(self, n_pursuers):
        pass

    def act(self, observations, pursuer_poses, evader_pose, config):
        tick = self.calls
        self.calls += 1
        out = self.hook(tick) if self.hook is not None else None
        return (self.turns.copy() if out is None else np.asarray(out, dtype=float))[None]


#: pursuers on a 1.2 m circle facing the centre, evader at the centre (tracking frame = arena frame)
START = {n: (1.2 * math.cos(a), 1.2 * math.sin(a), a + math.pi) for n, a in zip(NAMES, (0, 2.1, 4.2), strict=True)}
START["e"] = (0.0, 0.0, 0.3)
#: far apart and circling in place: nothing happens unless a fault does
IDLE = {"p0": (1.0, 0.0, 0.0), "p1": (-0.5, 0.8, 0.0), "p2": (-0.5, -0.8, 0.0), "e": (0.0, 0.0, 0.0)}


def setup(config: FleetConfig, policy=None, faults=(), start=IDLE, seed: int = 0):
    clock = VirtualClock()
    fleet = build_simulated_fleet(config, clock=clock, seed=seed)
    fleet.reset(start)
    for fault in faults:
        fleet.inject(fault)
    runner = DeployRunner(config, policy or ConstantPolicy(), fleet, fleet, clock=clock)
    return runner, fleet, clock


def run(runner: DeployRunner, **kwargs) -> object:
    """One episode, then 1 s more inside the ``with`` block, so that a stop owed by the episode cannot be
    mistaken for the stop sent on exit."""
    with runner:
        result = runner.run_episode(**kwargs)
        runner.clock.sleep(1.0)
    return result


def first_stop(fleet: SimulatedFleet, after: float) -> float:
    times = [r.time for r in fleet.command_log if r.stop and r.time >= after - EPS]
    assert times, f"no stop_all after t={after}"
    return times[0]


def moving_commands(fleet: SimulatedFleet, start: float, end: float = math.inf) -> list:
    """Non-zero commands sent after the first stop at or after ``start`` and up to ``end``."""
    log = fleet.command_log
    first = next((i for i, r in enumerate(log) if r.stop and r.time >= start - EPS), len(log))
    return [r for r in log[first:] if r.time <= end and not r.stop and (r.left or r.right)]


def assert_all_stopped(fleet: SimulatedFleet, names=(*NAMES,)) -> None:
    speeds = fleet.tread_speeds()
    for name in names:
        np.testing.assert_allclose(speeds[name], [0.0, 0.0], err_msg=name)


# --- the loop -------------------------------------------------------------------------------------
def test_captures_and_logs_in_the_simulators_format(tmp_path):
    config = make_config("scripted")
    runner, fleet, clock = setup(config, ScriptedPolicy("pure_pursuit"), start=START)
    result = run(runner, log_path=tmp_path / "ep")
    assert result.status == "captured" and result.captured and not result.aborted
    assert result.time_to_capture_sim == pytest.approx(runner.scale.time_to_sim(result.time_to_capture))
    assert result.saturation_events == 0 and set(result.event_kinds()) <= {"geofence"}
    assert_all_stopped(fleet, (*NAMES, "e"))
    log = load_episode_log(tmp_path / "ep.npz")
    t = result.steps
    assert log["pursuer_poses"].shape == (t, 3, 3) and log["evader_pose"].shape == (t, 3)
    # simulation units: the 2 m arena is the 70 m one
    np.testing.assert_allclose(log["pursuer_poses"][0, 0, :2], [1.2 * 35, 0.0], atol=1e-9)
    assert np.all(np.hypot(log["pursuer_poses"][..., 0], log["pursuer_poses"][..., 1]) <= 70.0)
    assert bool(log["captured"]) and str(log["deploy_status"]) == "captured"
    assert float(log["dt"]) == pytest.approx(0.1) and float(log["agent_radius"]) == 2.5  # one frame per tick
    assert log["control_circle"].shape == (t, 3)  # the simulator's replay can draw it
    assert log["deploy_observations"].shape == (t, 3, 11)
    assert log["deploy_treads"].shape == (t, 4, 2) and log["deploy_actions"].shape == (t, 3)
    assert float(log["deploy_control_period"]) == pytest.approx(runner.period)
    gaps = np.diff(log["deploy_time"])
    np.testing.assert_allclose(gaps, runner.period, atol=1e-9)  # fixed rate
    final = np.hypot(*(log["deploy_pursuer_poses_real"][-1, :, :2] - log["deploy_evader_pose_real"][-1, :2]).T)
    assert final.min() <= runner.scale.capture_distance


def test_observations_come_from_the_simulators_function():
    config = make_config("scripted")
    runner, fleet, _ = setup(config, ScriptedPolicy("pure_pursuit"), start=START)
    result = run(runner, max_steps=15)
    log = result.log
    moving = ~log["deploy_hold"]
    expected = encircle_observation(log["pursuer_poses"][moving], log["evader_pose"][moving], runner.arena)
    np.testing.assert_array_equal(log["deploy_observations"][moving], expected)


def test_trajectory_matches_the_simulators_scaled_kinematics():
    """With a perfect fleet, real arcs are the simulated unicycle arcs scaled by L (sim units, dt=0.1)."""
    config = make_config("tracked", camera_fps=5000.0)
    turns = np.array([1.0, -0.4, 0.0])
    runner, fleet, clock = setup(config, ConstantPolicy(turns), start=IDLE)
    result = run(runner, max_steps=12)
    start = runner.scale.pose_to_sim(np.array([IDLE[n] for n in NAMES]))
    arena = runner.arena
    expected = start.copy()
    for _ in range(11):
        w = turns * arena.pursuer_max_turn_rate
        half = 0.5 * w * arena.dt
        chord = arena.pursuer_speed * arena.dt * np.where(half == 0, 1.0, np.sin(half) / np.where(half == 0, 1, half))
        expected[:, 0] += chord * np.cos(expected[:, 2] + half)
        expected[:, 1] += chord * np.sin(expected[:, 2] + half)
        expected[:, 2] += 2 * half
    truth = runner.scale.pose_to_sim(np.array([fleet.true_poses()[n] for n in NAMES]))
    # the run ends (and stops) at the start of the 12th tick: 11 periods of motion
    np.testing.assert_allclose(truth[:, :2], expected[:, :2], atol=0.02)  # 2 cm of 70 m
    assert result.status == "timeout"


def test_random_placement_and_simulated_episodes(tmp_path):
    config = make_config("scripted")
    rng = np.random.default_rng(0)
    place = random_placement(config, rng)
    assert set(place) == {*NAMES, "e"}
    radius = np.hypot(*np.array([p[:2] for p in place.values()]).T)
    assert np.all(radius <= config.arena_radius * (67.5 / 70) + 1e-12)  # the simulator's starts, scaled
    gaps = np.hypot(*(np.array([place[n][:2] for n in NAMES]) - place["e"][:2]).T)
    assert np.all(gaps > 5 / 35)
    results = run_simulated_episodes(config, ScriptedPolicy("pure_pursuit"), 2, seed=1, log_dir=tmp_path)
    assert len(results) == 2 and all(r.status in ("captured", "timeout") for r in results)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["episode_000.npz", "episode_001.npz"]


# --- safety ---------------------------------------------------------------------------------------
def test_stale_pose_stops_within_one_period_then_resumes():
    config = make_config()
    runner, fleet, _ = setup(config, faults=[Fault("occluded", "p1", start=2.0, duration=1.0)])
    result = run(runner, max_steps=30)
    stale_at = 2.0 + 3 / 30  # the third frame without p1
    t_stop = first_stop(fleet, 2.0)
    assert t_stop - stale_at <= runner.period + EPS
    assert "stale_pose" in result.event_kinds() and "resume" in result.event_kinds()
    event = result.events[result.event_kinds().index("stale_pose")]
    assert event.robot == "p1" and "missing from" in event.message
    resumed = [r.time for r in fleet.command_log if not r.stop and r.time > t_stop]
    assert not moving_commands(fleet, t_stop, 3.0)  # held while stale
    assert resumed and resumed[0] <= 3.0 + 3 / 30 + runner.period  # driving again once fresh
    assert result.status == "timeout"


def test_default_stale_frames_is_three_and_configurable():
    assert make_config().safety.stale_frames == 3
    config = make_config(safety={"stale_frames": 6})
    runner, fleet, _ = setup(config, faults=[Fault("occluded", "p1", start=2.0, duration=1.0)])
    run(runner, max_steps=20)
    assert 2.0 + 5 / 30 <= first_stop(fleet, 2.0) <= 2.0 + 6 / 30 + runner.period


def test_stale_for_too_long_aborts():
    config = make_config(safety={"stale_abort_after": 1.0})
    runner, fleet, _ = setup(config, faults=[Fault("occluded", "p0", start=1.0)])
    result = run(runner, max_steps=100)
    assert result.status == "aborted" and result.event_kinds()[-1] == "stale_abort"
    assert 2.0 <= result.events[-1].time <= 2.2 + runner.period
    assert_all_stopped(fleet)


def test_camera_freeze_stops_on_pose_age():
    config = make_config(safety={"max_pose_age": 0.3})
    runner, fleet, _ = setup(config, faults=[Fault("camera_freeze", None, start=2.0, duration=0.5)])
    result = run(runner, max_steps=25)
    assert first_stop(fleet, 2.0) - (2.0 + 0.3) <= runner.period + EPS
    assert any("old" in e.message for e in result.events if e.kind == "stale_pose")


@pytest.mark.parametrize(
    ("kind", "event", "text"),
    [
        ("disconnect", "disconnect", "disconnected"),
        ("control_lost", "control_lost", "control lost"),
        ("sdk_exception", "fleet_error", "SDK exception"),
        ("battery_low", "battery_low", "battery low"),
    ],
)
def test_robot_faults_stop_everything_within_one_period(kind, event, text):
    config = make_config()
    runner, fleet, _ = setup(config, faults=[Fault(kind, "p2", start=2.0)])
    result = run(runner, max_steps=50)
    assert result.status == "aborted"
    assert result.events[-1].kind == event and result.events[-1].robot == "p2"
    assert text in result.events[-1].message
    assert first_stop(fleet, 2.0) - 2.0 <= runner.period + EPS
    assert not moving_commands(fleet, first_stop(fleet, 2.0))
    assert_all_stopped(fleet, ("p0", "p1"))  # a disconnected p2 cannot be reached: docs/hardware.md


def test_hang_times_out_and_stops_within_the_tick():
    config = make_config()
    runner, fleet, _ = setup(config, faults=[Fault("hang", "p0", start=2.0)])
    result = run(runner, max_steps=50)
    assert result.events[-1].kind == "fleet_error" and "timed out" in result.events[-1].message
    hung_tick = len(result.log["deploy_time"])  # the tick whose command went unanswered (not logged)
    tick_start = float(result.log["deploy_clock_start"]) + hung_tick * runner.period
    assert min(r.time for r in fleet.command_log if r.time >= 2.0 - EPS and not r.delivered) > tick_start
    assert first_stop(fleet, 2.0) - tick_start <= runner.period + EPS
    assert_all_stopped(fleet, ("p1", "p2"))


def test_low_battery_from_voltage_threshold():
    config = make_config(safety={"min_battery_volts": 3.9}, battery_volts=4.0, battery_drain=0.05)
    runner, fleet, _ = setup(config)
    result = run(runner, max_steps=100)
    assert result.events[-1].kind == "battery_low"
    assert result.events[-1].time == pytest.approx(2.0, abs=runner.period + EPS)  # 0.1 V at 0.05 V/s


@pytest.mark.parametrize("bad", [math.nan, 1.5, -1.01])
def test_bad_action_stops_in_the_same_tick(bad):
    config = make_config()
    policy = ConstantPolicy(hook=lambda tick: [0.5, bad, 0.5] if tick == 10 else None)
    runner, fleet, clock = setup(config, policy)
    result = run(runner, max_steps=50)
    assert result.status == "aborted" and result.events[-1].kind == "bad_action"
    assert result.events[-1].robot == "p1"
    assert len(result.log["deploy_time"]) == 11  # tick 10 is logged, with the bad action, as a hold
    assert bool(result.log["deploy_hold"][-1]) and np.isnan(result.log["deploy_treads"][-1]).all()
    np.testing.assert_array_equal(result.log["deploy_actions"][-1], [0.5, bad, 0.5])
    tick_10 = result.log["deploy_time"][-1]  # episode time of tick 10
    assert result.events[-1].time == pytest.approx(tick_10)  # detected in that tick
    stops = [r.time for r in fleet.command_log if r.stop]
    assert stops[0] - (float(result.log["deploy_clock_start"]) + tick_10) <= EPS  # stopped in that tick
    assert not moving_commands(fleet, stops[0])


def test_wrong_number_of_actions_is_a_bad_action():
    policy = ConstantPolicy(hook=lambda tick: [0.0, 0.0] if tick == 3 else None)
    runner, fleet, _ = setup(make_config(), policy)
    result = run(runner, max_steps=10)
    assert result.events[-1].kind == "bad_action" and "shape" in result.events[-1].message


def test_tick_overrun_stops():
    config = make_config()
    clock_box = {}
    policy = ConstantPolicy(hook=lambda tick: clock_box["clock"].advance(0.25) if tick == 7 else None)
    runner, fleet, clock = setup(config, policy)
    clock_box["clock"] = clock
    result = run(runner, max_steps=50)
    assert result.events[-1].kind == "tick_overrun"
    assert len(result.log["deploy_time"]) == 8
    overrun_tick_start = result.log["deploy_time"][-1] + float(result.log["deploy_clock_start"])
    assert first_stop(fleet, 0.0) - (overrun_tick_start + 0.25) <= EPS  # stopped as soon as it ended


def test_tick_overrun_tolerance_is_configurable():
    config = make_config(safety={"max_tick_overrun": 0.5})
    clock = VirtualClock()
    policy = ConstantPolicy(hook=lambda tick: clock.advance(0.25) if tick == 7 else None)
    fleet = build_simulated_fleet(config, clock=clock)
    fleet.reset(IDLE)
    with DeployRunner(config, policy, fleet, fleet, clock=clock) as runner:
        result = runner.run_episode(max_steps=12)
    assert result.status == "timeout" and "tick_overrun" not in result.event_kinds()


def test_keyboard_interrupt_stops_writes_the_log_and_reraises(tmp_path):
    def hook(tick):
        if tick == 5:
            raise KeyboardInterrupt

    runner, fleet, clock = setup(make_config(), ConstantPolicy(hook=hook))
    with pytest.raises(KeyboardInterrupt), runner:
        runner.run_episode(log_path=tmp_path / "ep.npz")
    result = runner.last_result
    assert result.status == "interrupted" and result.events[-1].kind == "keyboard_interrupt"
    stops = [r.time for r in fleet.command_log if r.stop]
    assert stops[0] == pytest.approx(clock.now()) or stops[0] <= result.log["deploy_time"][-1] + 2 * runner.period
    assert_all_stopped(fleet)
    assert list(load_episode_log(tmp_path / "ep.npz")["deploy_event_kind"]) == ["keyboard_interrupt"]


def test_sigterm_stops_and_handlers_are_restored():
    calls = []

    def previous(signum, frame):
        calls.append(signum)

    old_term = signal.signal(signal.SIGTERM, previous)
    old_int = signal.getsignal(signal.SIGINT)
    try:

        def hook(tick):
            if tick == 4:
                os.kill(os.getpid(), signal.SIGTERM)

        runner, fleet, clock = setup(make_config(), ConstantPolicy(hook=hook))
        with pytest.raises(DeployInterrupted) as info, runner:
            assert signal.getsignal(signal.SIGTERM) is not previous  # ours while running
            runner.run_episode()
        assert info.value.signum == signal.SIGTERM
        assert runner.last_result.events[-1].kind == "sigterm"
        assert runner.last_result.steps == 4
        assert_all_stopped(fleet)
        assert signal.getsignal(signal.SIGTERM) is previous and signal.getsignal(signal.SIGINT) is old_int
        assert calls == []  # the runner's handler took it, not the previous one
    finally:
        signal.signal(signal.SIGTERM, old_term)


@pytest.mark.parametrize("mode", ["stop", "pivot"])
def test_geofence_keeps_a_robot_in_the_arena(mode):
    config = make_config(safety={"geofence_mode": mode, "geofence_margin": 0.1})
    start = dict(IDLE) | {"p0": (1.7, 0.0, 0.0)}  # heading straight out
    truth = []
    box = {}
    policy = ConstantPolicy(
        turns=(0.0 if mode == "stop" else 0.3, 1.0, 1.0),
        hook=lambda tick: truth.append(box["fleet"].true_poses()["p0"]),
    )
    runner, fleet, _ = setup(config, policy, start=start)
    box["fleet"] = fleet
    result = run(runner, max_steps=60)
    assert result.status == "timeout"
    events = [e for e in result.events if e.kind == "geofence"]
    assert events and events[0].robot == "p0"
    radius = np.hypot(*np.array(truth)[:, :2].T)
    assert radius.max() < 1.9 + 0.02  # never beyond the fence (+ one tick's motion of the prediction)
    if mode == "stop":
        assert radius[-1] == pytest.approx(radius[-10])  # stopped and staying stopped
        speeds = result.log["deploy_treads"][-1, 0]
        np.testing.assert_allclose(speeds, [0.0, 0.0])
    else:
        assert radius[-1] < radius.max() - 0.05  # turned in place, then drove back in


def test_geofence_accounts_for_the_pose_age():
    """With 0.6 s of camera latency the robot is ~10 cm further out than its newest pose says."""
    config = make_config(safety={"geofence_mode": "stop", "max_pose_age": 1.0}, tracking_latency=0.6)
    truth = []
    box = {}
    policy = ConstantPolicy(turns=(0.0, 1.0, 1.0), hook=lambda tick: truth.append(box["fleet"].true_poses()["p0"]))
    runner, fleet, _ = setup(config, policy, start=dict(IDLE) | {"p0": (1.4, 0.0, 0.0)})
    box["fleet"] = fleet
    result = run(runner, max_steps=40)
    assert "geofence" in result.event_kinds()
    assert np.hypot(*np.array(truth)[:, :2].T).max() <= 1.9 + 1e-9


def test_robots_visible_and_inside_before_the_start(tmp_path):
    runner, fleet, _ = setup(make_config(), faults=[Fault("occluded", "p2")])
    result = run(runner, log_path=tmp_path / "ep.npz")
    assert result.status == "aborted" and result.events[-1].kind == "not_visible"
    log = load_episode_log(tmp_path / "ep.npz")  # still a valid log: one frame, p2 unknown
    assert log["pursuer_poses"].shape == (1, 3, 3) and np.isnan(log["pursuer_poses"][0, 2]).all()
    assert not moving_commands(fleet, 0.0)
    runner, fleet, _ = setup(make_config(), start=dict(IDLE) | {"p1": (2.5, 0.0, 0.0)})
    with runner:
        assert runner.run_episode().events[-1].kind == "out_of_arena"


def test_stop_all_is_always_sent_on_exit():
    runner, fleet, clock = setup(make_config())
    with pytest.raises(RuntimeError, match="boom"), runner:
        fleet.send({"p0": (100.0, 100.0)}, timeout=0.1)
        raise RuntimeError("boom")
    assert fleet.command_log[-1].stop
    assert_all_stopped(fleet)
    runner, fleet, clock = setup(make_config())
    with runner:
        runner.run_episode(max_steps=3)
        assert_all_stopped(fleet)  # a time-out ends with a stop too
        fleet.send({"p0": (100.0, 100.0)}, timeout=0.1)
    assert fleet.command_log[-1].stop
    assert not fleet.health()["p0"].connected  # closed


def test_misuse():
    config = make_config("scripted")
    partial = SimulatedFleet([SimRobot("p0", 1), SimRobot("p1", 2), SimRobot("p2", 3)], clock=VirtualClock())
    with pytest.raises(ValueError, match=r"robots \['e'\] are driven.*not in the backend"):
        DeployRunner(config, ConstantPolicy(), partial, partial)
    runner, _, _ = setup(config)
    with pytest.raises(RuntimeError, match="inside `with"):
        runner.run_episode()


def test_realistic_testbed_logs_latency_and_still_captures():
    config = make_config("scripted", preset="realistic")
    assert config.simulation == SimulationParams.realistic()
    runner, fleet, _ = setup(config, ScriptedPolicy("encircle"), start=START, seed=3)
    result = run(runner)
    assert result.captured
    ages = result.log["deploy_pose_age"]
    assert np.nanmin(ages) >= 0.08 - EPS  # tracking latency
    assert np.nanmax(ages) <= config.safety.max_pose_age


# --- real hardware ----------------------------------------------------------------------------------
@pytest.mark.hardware
@pytest.mark.skipif("SB3_MADDPG_FLEET" not in os.environ, reason="set SB3_MADDPG_FLEET to a fleet YAML")
def test_hardware_robots_are_tracked_and_stop():  # pragma: no cover - needs robots and a camera
    config = load_fleet_config(os.environ["SB3_MADDPG_FLEET"])
    source, backend = build_pose_source(config), build_backend(config)
    with DeployRunner(config, ConstantPolicy(turns=[0.3] * len(config.pursuers)), source, backend) as runner:
        result = runner.run_episode(max_steps=10)
        assert result.status in ("timeout", "captured"), result.events
    health = backend.health()
    assert all(not h.connected for h in health.values())


@pytest.mark.parametrize("observation", ["standard", "pooled"])
def test_a_model_for_another_number_of_pursuers_is_refused_before_anything_moves(tmp_path, observation):
    """A 3-pursuer model with one actor per pursuer on a 4-robot fleet: refused when the runner is built (before
    it connects); a shared actor on an N-independent observation drives the 4 robots."""
    from pursuit_evasion import PursuitEvasionVecEnv
    from sb3_maddpg import MADDPG
    from sb3_maddpg.deploy.fleet_config import default_fleet_config
    from sb3_maddpg.deploy.policies import make_policy
    from sb3_maddpg.deploy.runner import run_simulated_episodes

    env = PursuitEvasionVecEnv(n_envs=1, seed=0, observation=observation)
    shared = observation == "pooled"
    kwargs = {"net_arch": [8], "share_actor": shared, "append_agent_id": not shared}
    MADDPG("MlpPolicy", env, buffer_size=10, policy_kwargs=kwargs, seed=0).save(tmp_path / "model.zip")
    policy = make_policy(tmp_path / "model.zip", None)
    config = default_fleet_config(4, observation=observation, preset="ideal")
    fleet = build_simulated_fleet(config, clock=VirtualClock())
    if not shared:
        with pytest.raises(ValueError, match="the model controls 3 pursuers, the scenario has 4"):
            DeployRunner(config, policy, fleet, fleet, clock=VirtualClock(), handle_signals=False)
        return
    results = run_simulated_episodes(config, policy, n_episodes=1, seed=0, max_steps=20, handle_signals=False)
    assert results[0].steps > 0 and results[0].log["deploy_actions"].shape[1] == 4
