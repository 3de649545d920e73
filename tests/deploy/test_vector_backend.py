"""VectorFleet on the unmodified Vector SDK against fake robots (gRPC + TLS on 127.0.0.1).

Every wait is bounded; the fault tests assert how long the backend took to notice.
"""

from __future__ import annotations

import importlib.util
import math
import sys
import threading
import time

import numpy as np
import pytest

pytest.importorskip("anki_vector")
grpc = pytest.importorskip("grpc")

from fake_vector_robot import FakeVector, integrate_treads  # noqa: E402 (after the importorskip)

from sb3_maddpg.deploy.interfaces import FleetBackend, FleetError, RobotHealth  # noqa: E402
from sb3_maddpg.deploy.vector import VectorFleet, VectorRobotConfig  # noqa: E402

pytestmark = []
if importlib.util.find_spec("pytest_timeout") is not None:
    pytestmark.append(pytest.mark.timeout(30))

FAST = dict(stop_timeout=0.3, close_timeout=2.0, battery_timeout=0.5, state_timeout=0.5)


def wait_until(predicate, timeout: float, interval: float = 0.02) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(interval)
    return bool(predicate())


def sdk_threads() -> int:
    names = ("gRPC Connection Handler Thread", "Event Stream Handler Thread")
    return sum(t.name in names for t in threading.enumerate())


@pytest.fixture
def home(tmp_path, monkeypatch):
    monkeypatch.setenv("HOME", str(tmp_path))
    return tmp_path


@pytest.fixture
def fake(home):
    with FakeVector(home / "fake", name="Vector-T3ST", serial="00a1b2c3") as robot:
        robot.write_sdk_config(home)
        yield robot


@pytest.fixture
def fleet(fake):
    backend = VectorFleet([{"name": "p0", "serial": fake.serial}], **FAST)
    backend.connect(timeout=3.0)
    yield backend
    backend.close()


def test_connect_takes_control_and_reports_health(fake, fleet):
    assert isinstance(fleet, FleetBackend)
    assert fleet.robot_names == ("p0",)
    assert fake.has_control
    health = fleet.health()["p0"]
    assert health.ok and health.connected and health.has_control
    assert health.battery_volts == pytest.approx(3.9, abs=1e-3)
    assert not health.battery_low
    assert health.last_error is None


def test_send_moves_the_robot_and_stop_all_stops_it(fake, fleet):
    fleet.send({"p0": (100.0, 100.0)}, timeout=0.5)
    assert fake.treads == (100.0, 100.0)
    t0 = fake.commands[-1][0]
    time.sleep(0.4)
    fleet.send({"p0": (-23.0, 23.0)}, timeout=0.5)  # spin in place at 1 rad/s
    t1 = fake.commands[-1][0]
    time.sleep(0.4)
    assert fleet.stop_all() == {}  # confirmed
    assert fake.treads == (0.0, 0.0)
    t2 = fake.commands[-1][0]
    expected = integrate_treads(np.zeros(3), 100.0, 100.0, t1 - t0, 46.0)
    expected = integrate_treads(expected, -23.0, 23.0, t2 - t1, 46.0)
    stopped = fake.pose()
    np.testing.assert_allclose(stopped, expected, atol=1e-6)
    assert stopped[0] == pytest.approx(40.0, abs=8.0)  # 0.4 s at 100 mm/s, sleep jitter allowed
    assert stopped[2] == pytest.approx(0.4, abs=0.08)
    time.sleep(0.1)
    np.testing.assert_array_equal(fake.pose(), stopped)


def test_hang_gives_fleet_error_within_the_deadline_and_recovers(fake, fleet):
    fake.hang()
    t0 = time.monotonic()
    with pytest.raises(FleetError, match="no reply within 0.2 s") as info:
        fleet.send({"p0": (50.0, 50.0)}, timeout=0.2)
    assert time.monotonic() - t0 < 0.4
    assert info.value.robot == "p0"
    assert not fleet.health()["p0"].connected
    t0 = time.monotonic()
    with pytest.raises(FleetError, match="link lost"):  # refused at once, no second wait
        fleet.send({"p0": (50.0, 50.0)}, timeout=0.2)
    assert time.monotonic() - t0 < 0.05
    t0 = time.monotonic()
    fleet.stop_all()
    assert time.monotonic() - t0 < FAST["stop_timeout"] + 0.15
    fake.unhang()
    assert wait_until(lambda: fleet.health()["p0"].connected, 2.0)
    fleet.send({"p0": (10.0, 10.0)}, timeout=0.5)
    assert fake.treads == (10.0, 10.0)


def test_silent_event_stream_marks_the_link_lost(fake, fleet):
    fake.hang()
    t0 = time.monotonic()
    assert wait_until(lambda: not fleet.health()["p0"].connected, 2.0)
    assert time.monotonic() - t0 < FAST["state_timeout"] + 0.3
    with pytest.raises(FleetError, match="no robot_state event"):
        fleet.send({"p0": (50.0, 50.0)}, timeout=0.2)


def test_disconnect_is_detected_and_stop_all_never_raises(fake, fleet):
    fleet.send({"p0": (80.0, 80.0)}, timeout=0.5)
    fake.disconnect()
    t0 = time.monotonic()
    with pytest.raises(FleetError) as info:
        fleet.send({"p0": (50.0, 50.0)}, timeout=0.5)
    assert time.monotonic() - t0 < 0.6
    assert info.value.robot == "p0"
    assert "unreachable" in str(info.value) or "link lost" in str(info.value)
    health = fleet.health()["p0"]
    assert not health.connected and not health.has_control and not health.ok
    t0 = time.monotonic()
    assert list(fleet.stop_all()) == ["p0"]  # tried, and reported as not confirmed
    assert "p0" in fleet.stop_all()
    assert time.monotonic() - t0 < 2 * FAST["stop_timeout"] + 0.2
    threads_before_close = sdk_threads()
    t0 = time.monotonic()
    fleet.close()
    fleet.close()
    assert time.monotonic() - t0 < FAST["close_timeout"] + 0.3
    assert wait_until(lambda: sdk_threads() <= threads_before_close - 2, 2.0)


def test_control_loss_is_detected_and_refused_at_once(fake, fleet):
    fake.take_control()
    assert wait_until(lambda: not fleet.health()["p0"].has_control, 1.0)
    health = fleet.health()["p0"]
    assert health.connected and not health.ok
    n_commands = len(fake.commands)
    t0 = time.monotonic()
    with pytest.raises(FleetError, match="behaviour control lost") as info:
        fleet.send({"p0": (50.0, 50.0)}, timeout=1.0)
    assert time.monotonic() - t0 < 0.05  # the SDK alone would wait 10 s for control
    assert info.value.robot == "p0"
    assert len(fake.commands) == n_commands
    stops = fake.calls("StopAllMotors")
    t0 = time.monotonic()
    unreached = fleet.stop_all()  # skipped: the SDK would hold it up to 10 s waiting for control
    assert time.monotonic() - t0 < 0.05
    assert "behaviour control lost" in unreached["p0"]
    assert fake.calls("StopAllMotors") == stops
    t0 = time.monotonic()
    fleet.close()
    assert time.monotonic() - t0 < FAST["close_timeout"] + 0.3


def test_sdk_exception_becomes_fleet_error_naming_the_robot(fake, fleet):
    fake.fail("DriveWheels", grpc.StatusCode.INTERNAL, count=1)
    with pytest.raises(FleetError, match=r"^p0: wheel command failed \(VectorConnectionException"):
        fleet.send({"p0": (50.0, 50.0)}, timeout=0.5)
    health = fleet.health()["p0"]
    assert health.connected and health.has_control
    assert "VectorConnectionException" in health.last_error
    fleet.send({"p0": (20.0, 30.0)}, timeout=0.5)
    assert fake.treads == (20.0, 30.0)


def test_close_releases_control_is_idempotent_and_ends_sdk_threads(fake, home):
    baseline = sdk_threads()
    fleet = VectorFleet([VectorRobotConfig(name="p0", serial=fake.serial)], **FAST)
    fleet.connect(timeout=3.0)
    assert sdk_threads() == baseline + 2
    fleet.send({"p0": (60.0, 60.0)}, timeout=0.5)
    fleet.close()
    assert fake.treads == (0.0, 0.0)
    assert fake.calls("BehaviorControl.control_release") == 1
    assert not fake.has_control
    fleet.close()
    assert fake.calls("BehaviorControl.control_release") == 1
    assert wait_until(lambda: sdk_threads() == baseline, 2.0)
    with pytest.raises(FleetError, match="before connect"):
        fleet.send({"p0": (1.0, 1.0)}, timeout=0.5)
    fleet.stop_all()  # after close: nothing to stop, no error
    fleet.connect(timeout=3.0)  # a closed fleet can connect again
    assert fleet.health()["p0"].ok
    fleet.close()


def test_one_hung_robot_does_not_block_the_others(home):
    with (
        FakeVector(home / "a", name="Vector-AAA1", serial="00aaaaa1") as a,
        FakeVector(home / "b", name="Vector-BBB2", serial="00bbbbb2") as b,
    ):
        a.write_sdk_config(home, extra_sections={b.serial: b.sdk_config_section()})
        with VectorFleet([{"name": "a", "serial": a.serial}, {"name": "b", "serial": b.serial}], **FAST) as fleet:
            fleet.connect(timeout=3.0)
            fleet.send({"a": (40.0, 40.0), "b": (40.0, 40.0)}, timeout=0.5)
            assert abs(a.commands[-1][0] - b.commands[-1][0]) < 0.05
            a.hang()
            t0 = time.monotonic()
            with pytest.raises(FleetError) as info:
                fleet.send({"a": (70.0, 70.0), "b": (70.0, 70.0)}, timeout=0.2)
            assert time.monotonic() - t0 < 0.4
            assert info.value.robot == "a"
            assert b.treads == (70.0, 70.0)
            t0 = time.monotonic()
            fleet.stop_all()
            assert time.monotonic() - t0 < FAST["stop_timeout"] + 0.15
            assert b.treads == (0.0, 0.0)
            health = fleet.health()
            assert not health["a"].connected and health["b"].ok


def test_connect_failures_name_the_robot_within_the_timeout(fake, home):
    fake.hang()
    fleet = VectorFleet([{"name": "p0", "serial": fake.serial}], **FAST)
    t0 = time.monotonic()
    with pytest.raises(FleetError, match="no connection within 0.5 s") as info:
        fleet.connect(timeout=0.5)
    assert time.monotonic() - t0 < 0.8
    assert info.value.robot == "p0"
    fake.unhang()

    bad_guid = VectorFleet([{"name": "p0", "serial": fake.serial, "guid": "wrong"}], **FAST)
    with pytest.raises(FleetError, match="p0: connect failed: cannot connect .*Unauthenticated"):
        bad_guid.connect(timeout=1.0)

    missing = VectorFleet([{"name": "p9", "serial": "00999999"}], **FAST)
    with pytest.raises(FleetError, match=r"p9: .*\[00999999\] section of .*sdk_config.ini"):
        missing.connect(timeout=1.0)

    fake.disconnect()
    gone = VectorFleet([{"name": "p0", "serial": fake.serial}], **FAST)
    t0 = time.monotonic()
    with pytest.raises(FleetError, match="p0: connect failed"):
        gone.connect(timeout=0.5)
    assert time.monotonic() - t0 < 0.8
    for backend in (fleet, bad_guid, missing, gone):
        backend.close()


def test_robot_config_overrides_the_sdk_config_section(home):
    with FakeVector(home / "fake", name="Vector-OVR1", serial="00c0ffee") as fake:
        # The SDK insists on a section for the serial; stale values in it are overridden by the config.
        ini = home / ".anki_vector" / "sdk_config.ini"
        ini.parent.mkdir(parents=True)
        ini.write_text(f"[{fake.serial}]\nip = 127.0.0.1\nguid = stale\ncert = {home / 'missing.cert'}\n")
        config = VectorRobotConfig(
            name="p0",
            serial=fake.serial,
            port=fake.port,
            vector_name=fake.name,
            cert=str(fake.cert_path),
            guid=fake.guid,
        )
        with VectorFleet([config], **FAST) as fleet:
            fleet.connect(timeout=3.0)
            fleet.send({"p0": (30.0, -30.0)}, timeout=0.5)
            assert fake.treads == (30.0, -30.0)


def test_battery_is_cached_and_refreshed_in_the_background(fake, home):
    with VectorFleet([{"name": "p0", "serial": fake.serial}], battery_period=0.3, **FAST) as fleet:
        fleet.connect(timeout=3.0)
        reads = fake.calls("BatteryState")
        assert reads == 1
        for _ in range(50):
            fleet.health()
        assert fake.calls("BatteryState") == reads
        fake.battery_level, fake.battery_volts = 1, 3.55
        assert wait_until(lambda: fleet.health()["p0"].battery_low, 2.0)
        health = fleet.health()["p0"]
        assert health.battery_volts == pytest.approx(3.55, abs=1e-3)
        assert not health.ok
        assert fake.calls("BatteryState") <= reads + 1 + math.ceil(2.0 / 0.3)


def test_bad_input_raises_value_error_naming_the_value(fake, fleet):
    n_commands = len(fake.commands)
    with pytest.raises(ValueError, match="unknown robot 'p1'"):
        fleet.send({"p0": (1.0, 1.0), "p1": (1.0, 1.0)}, timeout=0.5)
    with pytest.raises(ValueError, match="must be finite"):
        fleet.send({"p0": (float("nan"), 1.0)}, timeout=0.5)
    with pytest.raises(ValueError, match="exceed the tread limit 220.0 mm/s"):
        fleet.send({"p0": (221.0, 0.0)}, timeout=0.5)
    with pytest.raises(ValueError, match="two numbers"):
        fleet.send({"p0": (1.0,)}, timeout=0.5)
    with pytest.raises(ValueError, match="timeout must be"):
        fleet.send({"p0": (1.0, 1.0)}, timeout=0)
    assert len(fake.commands) == n_commands
    with pytest.raises(FleetError, match="while connected"):
        fleet.connect(timeout=1.0)


@pytest.mark.parametrize(
    ("robots", "kwargs", "message"),
    [
        ([], {}, "at least one robot"),
        ("00aa", {}, "robots must be a sequence"),
        ({"a": ("00aa", "10.0.0.5")}, {}, "robots must be a sequence"),
        ([{"name": "a", "serial": "00aa"}, {"name": "a", "serial": "00bb"}], {}, r"duplicates \['a'\]"),
        ([{"name": "a", "serial": "00aa"}, {"name": "b", "serial": "00aa"}], {}, r"duplicates \['00aa'\]"),
        (
            [{"name": "a", "serial": "00aa", "colour": "red"}],
            {},
            r"unknown Vector robot config key\(s\) \['colour'\]",
        ),
        ([{"name": "a"}], {}, r"lacks \['serial'\]"),
        ([{"name": "a", "serial": 12345}], {}, "quote it in YAML"),
        ([{"name": "a", "serial": "00aa", "ip": "10.0.0.5:443"}], {}, "'10.0.0.5:443'"),
        ([{"name": "a", "serial": "00aa", "port": 70000}], {}, "70000"),
        ([{"name": "a", "serial": "00aa", "cert": "/no/such.cert"}], {}, "cert '/no/such.cert' of robot 'a'"),
        ([{"name": " ", "serial": "00aa"}], {}, "name must be a non-empty string"),
        ([{"name": "a", "serial": "00aa"}], {"control_level": "max"}, "control_level must be one of"),
        ([{"name": "a", "serial": "00aa"}], {"stop_timeout": -1}, "stop_timeout must be a finite number > 0"),
        ([{"name": "a", "serial": "00aa"}], {"battery_period": float("inf")}, "battery_period"),
    ],
)
def test_bad_configuration_raises_value_error(robots, kwargs, message):
    with pytest.raises(ValueError, match=message):
        VectorFleet(robots, **kwargs)


def test_robot_config_sdk_overrides():
    config = VectorRobotConfig.from_mapping(
        {
            "name": "p0",
            "serial": "00e20100",
            "ip": "vector-a1b2.local",
            "port": 8443,
            "vector_name": "Vector-A1B2",
        }
    )
    assert config.sdk_overrides() == {"name": "Vector-A1B2", "port": "8443"}
    assert VectorRobotConfig(name="p0", serial="00e20100").sdk_overrides() == {}


def test_fleet_takes_configs_and_mappings_of_their_fields():
    p0 = VectorRobotConfig(name="p0", serial="00e20100", ip="192.168.1.20")
    fleet = VectorFleet([p0, {"name": "p1", "serial": "00e20101", "port": 8443}])
    assert fleet.robot_names == ("p0", "p1")
    assert fleet.configs[0] == VectorRobotConfig(name="p0", serial="00e20100", ip="192.168.1.20")
    assert fleet.configs[1].port == 8443
    assert fleet.health()["p0"] == RobotHealth(connected=False, has_control=False)
    fleet.stop_all()
    fleet.close()


def test_missing_sdk_names_the_extra(monkeypatch):
    for module in ("anki_vector", "anki_vector.connection", "anki_vector.events", "anki_vector.exceptions"):
        monkeypatch.setitem(sys.modules, module, None)  # makes `import anki_vector` raise ImportError
    with pytest.raises(ImportError, match=r"pip install sb3-maddpg\[vector\]"):
        VectorFleet([{"name": "p0", "serial": "00e20100"}])
