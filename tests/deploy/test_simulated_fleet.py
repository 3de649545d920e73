"""SimulatedFleet: PoseSource + FleetBackend over a differential-drive simulation with imperfections."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sb3_maddpg.deploy.clock import VirtualClock
from sb3_maddpg.deploy.interfaces import FleetBackend, FleetError, PoseSource
from sb3_maddpg.deploy.simulated import (
    FAULT_KINDS,
    Fault,
    SimRobot,
    SimulatedFleet,
    SimulationParams,
)

ROBOTS = [SimRobot("a", 1, (0.0, 0.0, 0.0)), SimRobot("b", 2, (0.5, 0.0, math.pi / 2))]


def make(params: SimulationParams | None = None, seed: int = 0, faults=()) -> tuple[SimulatedFleet, VirtualClock]:
    clock = VirtualClock()
    fleet = SimulatedFleet(ROBOTS, params=params, clock=clock, seed=seed, faults=faults)
    fleet.connect(timeout=1.0)
    return fleet, clock


def test_implements_both_protocols():
    fleet, _ = make()
    assert isinstance(fleet, PoseSource)
    assert isinstance(fleet, FleetBackend)
    assert fleet.robot_names == ("a", "b")
    assert fleet.tag_ids == {"a": 1, "b": 2}


def test_drives_and_reports_exact_poses_without_imperfections():
    fleet, clock = make()
    fleet.send({"a": (100.0, 100.0), "b": (-23.0, 23.0)}, timeout=0.1)
    clock.sleep(1.0)
    truth = fleet.true_poses()
    np.testing.assert_allclose(truth["a"], [0.1, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(truth["b"], [0.5, 0.0, math.pi / 2 + 1.0], atol=1e-12)
    frame = fleet.read(timeout=0.0)
    assert frame is not None and frame.timestamp == pytest.approx(1.0)
    np.testing.assert_allclose(frame.poses[1], truth["a"], atol=1e-12)
    assert fleet.read(timeout=0.0) is None  # newest frame already returned, no new one yet
    np.testing.assert_allclose(fleet.tread_speeds()["a"], [100.0, 100.0])


def test_read_returns_newest_and_waits_for_the_next_frame():
    fleet, clock = make(SimulationParams(camera_fps=10.0))
    clock.sleep(0.55)
    assert fleet.read(0.0).timestamp == pytest.approx(0.5)
    frame = fleet.read(timeout=1.0)  # waits for the 0.6 s frame
    assert frame.timestamp == pytest.approx(0.6) and clock.now() == pytest.approx(0.6)
    assert fleet.read(timeout=0.05) is None and clock.now() == pytest.approx(0.65)


def test_tracking_latency_delays_frames():
    fleet, clock = make(SimulationParams(tracking_latency=0.08))
    assert fleet.read(0.0) is None  # frame of t=0 not delivered before t=0.08
    frame = fleet.read(timeout=0.2)
    assert frame.timestamp == pytest.approx(0.0) and clock.now() == pytest.approx(0.08)


def test_command_latency_delays_the_wheels():
    fleet, clock = make(SimulationParams(command_latency=0.05))
    fleet.send({"a": (100.0, 100.0)}, timeout=0.1)
    clock.sleep(0.04)
    np.testing.assert_allclose(fleet.tread_speeds()["a"], [0.0, 0.0])
    clock.sleep(0.96)
    assert fleet.true_poses()["a"][0] == pytest.approx(0.095)


def test_noise_statistics_and_seeding():
    params = SimulationParams(position_noise=0.002, yaw_noise=0.01)
    fleet, clock = make(params, seed=3)
    xs, yaws = [], []
    for _ in range(600):
        clock.sleep(1 / 30)
        frame = fleet.read(0.0)
        xs.append(frame.poses[1][0])
        yaws.append(frame.poses[1][2])
    assert np.std(xs) == pytest.approx(0.002, rel=0.15)
    assert np.std(yaws) == pytest.approx(0.01, rel=0.15)
    assert abs(np.mean(xs)) < 3e-4

    def frames(seed):
        f, c = make(params, seed=seed)
        c.sleep(0.5)
        return f.read(0.0).poses[1]

    np.testing.assert_array_equal(frames(7), frames(7))
    assert not np.array_equal(frames(7), frames(8))


def test_dropped_frames_and_missed_tags():
    fleet, clock = make(SimulationParams(drop_rate=0.2, miss_rate=0.3), seed=1)
    delivered, seen_a = 0, 0
    for _ in range(1000):
        clock.sleep(1 / 30)
        frame = fleet.read(0.0)
        if frame is not None:
            delivered += 1
            seen_a += 1 in frame.poses
    assert delivered / 1000 == pytest.approx(0.8, abs=0.05)
    assert seen_a / delivered == pytest.approx(0.7, abs=0.05)


def test_backend_contract_refuses_bad_commands_before_sending():
    fleet, clock = make()
    fleet.send({"a": (220.0, -220.0)}, timeout=0.1)  # at the limit is fine
    for bad, match in [
        ({"a": (221.0, 0.0)}, "exceed the tread limit 220.0"),
        ({"a": (math.nan, 0.0)}, "finite"),
        ({"a": (1.0,)}, "two numbers"),
        ({"zz": (0.0, 0.0)}, r"unknown robot 'zz'; robots are \['a', 'b'\]"),
    ]:
        with pytest.raises(ValueError, match=match):
            fleet.send({"b": (50.0, 50.0), **bad}, timeout=0.1)
    np.testing.assert_allclose(fleet.tread_speeds()["b"], [0.0, 0.0])  # nothing was sent


def test_wheel_slip_lowers_the_turn_rate_and_speed_error_varies_robots():
    fleet, clock = make(SimulationParams(wheel_slip=0.25))
    fleet.send({"a": (-23.0, 23.0)}, timeout=0.1)
    clock.sleep(1.0)
    assert fleet.true_poses()["a"][2] == pytest.approx(0.75)
    fleet, clock = make(SimulationParams(speed_error=0.05), seed=2)
    fleet.send({"a": (100.0, 100.0), "b": (100.0, 100.0)}, timeout=0.1)
    clock.sleep(1.0)
    pa, pb = fleet.true_poses()["a"], fleet.true_poses()["b"]
    da, db = np.hypot(*pa[:2]), np.hypot(pb[0] - 0.5, pb[1])
    assert da != pytest.approx(db, rel=1e-3)
    assert 0.08 < da < 0.12 and 0.08 < db < 0.12


def test_battery_drains_while_driving():
    fleet, clock = make(SimulationParams(battery_volts=3.7, battery_drain=0.01, battery_low_volts=3.6))
    fleet.send({"a": (50.0, 50.0)}, timeout=0.1)
    clock.sleep(5.0)
    health = fleet.health()
    assert health["a"].battery_volts == pytest.approx(3.65)
    assert health["b"].battery_volts == pytest.approx(3.7)  # b never moved
    assert not health["a"].battery_low
    clock.sleep(6.0)
    assert fleet.health()["a"].battery_low and not fleet.health()["a"].ok
    fleet.recharge()
    assert fleet.health()["a"].ok


def test_disconnect_fault():
    fleet, clock = make(faults=[Fault("disconnect", "b", start=1.0, duration=2.0)])
    fleet.send({"a": (100.0, 100.0), "b": (100.0, 100.0)}, timeout=0.1)
    clock.sleep(1.5)
    assert not fleet.health()["b"].connected and fleet.health()["a"].connected
    with pytest.raises(FleetError, match="disconnected") as info:
        fleet.send({"a": (50.0, 50.0), "b": (0.0, 0.0)}, timeout=0.1)
    assert info.value.robot == "b"
    np.testing.assert_allclose(fleet.tread_speeds()["a"], [50.0, 50.0])  # the reachable robot obeyed
    fleet.stop_all()  # never raises; cannot reach b, which keeps its last treads (a Vector does)
    speeds = fleet.tread_speeds()
    np.testing.assert_allclose(speeds["a"], [0.0, 0.0])
    np.testing.assert_allclose(speeds["b"], [100.0, 100.0])
    assert [r.delivered for r in fleet.command_log if r.stop] == [True, False]
    clock.sleep(2.0)  # the fault is over
    fleet.send({"b": (0.0, 0.0)}, timeout=0.1)
    assert fleet.health()["b"].ok


def test_connect_fails_while_a_robot_is_down():
    fleet = SimulatedFleet(ROBOTS, clock=VirtualClock(), faults=[Fault("disconnect", "a")])
    with pytest.raises(FleetError) as info:
        fleet.connect(timeout=2.0)
    assert info.value.robot == "a"


def test_sdk_exception_and_control_lost():
    fleet, clock = make(faults=[Fault("sdk_exception", "a", 0.0, 0.5), Fault("control_lost", "b", 1.0)])
    with pytest.raises(FleetError, match="SDK exception"):
        fleet.send({"a": (10.0, 10.0)}, timeout=0.1)
    assert fleet.health()["a"].last_error.startswith("SDK exception")
    fleet.send({"b": (100.0, 100.0)}, timeout=0.1)
    clock.sleep(1.5)
    health = fleet.health()["b"]
    assert health.connected and not health.has_control and not health.ok
    with pytest.raises(FleetError, match="control lost"):
        fleet.send({"b": (100.0, 100.0)}, timeout=0.1)
    np.testing.assert_allclose(fleet.tread_speeds()["b"], [0.0, 0.0])  # its own behaviour stopped it
    assert fleet.true_poses()["b"][1] == pytest.approx(0.1)  # drove 1 s at 100 mm/s


def test_hang_blocks_until_the_timeout_and_slow_delays():
    fleet, clock = make(faults=[Fault("hang", "a", 0.0, 1.0), Fault("slow", "b", 2.0, 1.0, delay=0.04)])
    with pytest.raises(FleetError, match="timed out") as info:
        fleet.send({"a": (10.0, 10.0)}, timeout=0.25)
    assert info.value.robot == "a" and clock.now() == pytest.approx(0.25)
    fleet.stop_all()
    assert not fleet.command_log[-2].delivered  # the hung robot cannot be reached
    clock.sleep(2.0)
    t0 = clock.now()
    fleet.send({"b": (100.0, 100.0)}, timeout=0.25)
    assert clock.now() - t0 == pytest.approx(0.04)
    np.testing.assert_allclose(fleet.tread_speeds()["b"], [100.0, 100.0])
    with pytest.raises(FleetError, match="timed out"):
        fleet.send({"b": (100.0, 100.0)}, timeout=0.01)  # slower than the deadline


def test_occlusion_camera_freeze_and_battery_fault():
    faults = [Fault("occluded", "a", 0.0, 0.5), Fault("camera_freeze", None, 1.0, 0.5), Fault("battery_low", "b")]
    fleet, clock = make(faults=faults)
    clock.sleep(0.2)
    assert set(fleet.read(0.0).poses) == {2}
    clock.sleep(0.4)
    assert set(fleet.read(0.0).poses) == {1, 2}
    clock.sleep(0.5)  # t = 1.1: nothing since the freeze began at 1.0
    assert fleet.read(0.0).timestamp < 1.0
    assert fleet.read(timeout=0.3) is None and clock.now() == pytest.approx(1.4)
    assert fleet.read(timeout=0.2).timestamp == pytest.approx(1.5)
    assert fleet.health()["b"].battery_low and not fleet.health()["a"].battery_low


def test_misuse_raises_with_the_accepted_values():
    fleet = SimulatedFleet(ROBOTS, clock=VirtualClock())
    with pytest.raises(FleetError, match="before connect"):
        fleet.send({"a": (0.0, 0.0)}, timeout=0.1)
    fleet.connect(1.0)
    with pytest.raises(ValueError, match="unknown fault kind 'melt'.*disconnect"):
        Fault("melt")
    with pytest.raises(ValueError, match="unknown robot 'q'"):
        fleet.inject(Fault("hang", "q"))
    with pytest.raises(ValueError, match="wheel_slip"):
        SimulationParams(wheel_slip=1.5)
    with pytest.raises(ValueError, match="unique"):
        SimulatedFleet([SimRobot("a", 1), SimRobot("a", 2)])
    with pytest.raises(ValueError, match="pose of 'a'"):
        fleet.reset({"a": (0.0, math.nan, 0.0)})
    assert set(FAULT_KINDS) >= {"disconnect", "sdk_exception", "control_lost", "hang"}


def test_close_is_idempotent_and_stops():
    fleet, clock = make()
    fleet.send({"a": (100.0, 100.0)}, timeout=0.1)
    fleet.close()
    fleet.close()
    np.testing.assert_allclose(fleet.tread_speeds()["a"], [0.0, 0.0])
    with pytest.raises(FleetError):
        fleet.send({"a": (1.0, 1.0)}, timeout=0.1)


def test_reset_places_robots_and_restarts_fault_clock():
    fleet, clock = make(faults=[Fault("occluded", "a", 1.0, 0.5)])
    clock.sleep(5.0)
    fleet.reset({"a": (1.0, 1.0, 0.5)})
    assert fleet.elapsed == 0.0
    np.testing.assert_allclose(fleet.true_poses()["a"], [1.0, 1.0, 0.5])
    clock.sleep(1.2)
    assert 1 not in fleet.read(0.0).poses  # the fault counts from the reset


def test_wall_keeps_robots_inside():
    fleet, clock = make(SimulationParams(wall_radius=0.3))
    fleet.send({"a": (200.0, 200.0)}, timeout=0.1)
    clock.sleep(3.0)
    assert np.hypot(*fleet.true_poses()["a"][:2]) == pytest.approx(0.3)
