"""Fleet YAML: the example file, validation messages, derived values, and the backend builders."""

from __future__ import annotations

import copy
import importlib.util
import re
from pathlib import Path

import pytest
import yaml

from sb3_maddpg.deploy.fleet_config import (
    FleetConfigError,
    build_backend,
    build_pose_source,
    build_simulated_fleet,
    fleet_config_from_dict,
    load_fleet_config,
)
from sb3_maddpg.deploy.simulated import SimulatedFleet, SimulationParams

EXAMPLE = Path(__file__).resolve().parents[2] / "deploy" / "fleet.example.yaml"


def minimal() -> dict:
    robots = [{"name": f"p{i}", "tag_id": i + 1, "role": "pursuer"} for i in range(3)]
    return {"robots": [*robots, {"name": "e", "tag_id": 0, "role": "evader"}]}


def test_example_file_loads_with_documented_values():
    config = load_fleet_config(EXAMPLE)
    assert [r.name for r in config.pursuers] == ["pursuer0", "pursuer1", "pursuer2"]
    assert config.evader.name == "evader" and config.evader.driven
    assert config.pursuers[0].vector.serial == "00a10001" and config.pursuers[0].vector.ip == "192.168.1.41"
    assert config.pursuers[0].vector.name == "pursuer0"
    assert config.arena_radius == 1.0 and config.condition == 1
    assert config.camera.calibration == EXAMPLE.parent / "calibration.json"  # relative to the YAML
    assert config.safety.stale_frames == 3
    assert config.simulation == SimulationParams.realistic(yaw_noise=0.01745)
    assert config.control_period == pytest.approx(0.1086, abs=5e-4)
    assert config.camera.decimate == 1.5 and config.camera.model.resolution == (1920, 1080)
    assert config.command_timeout is None and config.safety.max_tick_overrun == 0.25
    assert config.arena_config().n_pursuers == 3


def test_defaults_from_a_minimal_file():
    config = fleet_config_from_dict(minimal())
    assert config.observation == "paper" and config.pursuer_speed is None
    assert config.simulation == SimulationParams.realistic()
    assert config.safety.geofence_mode == "pivot"


def test_explicit_speed_and_rate():
    data = minimal() | {"speeds": {"pursuer": 0.1}, "control": {"rate": 10}}
    config = fleet_config_from_dict(data)
    assert config.scale_map().pursuer_speed == 0.1
    assert config.control_period == pytest.approx(0.1)
    auto = fleet_config_from_dict(minimal() | {"speeds": {"pursuer": "auto"}})
    assert auto.scale_map().pursuer_speed == pytest.approx(0.158, abs=5e-4)


def test_tracked_evader_is_not_driven():
    data = minimal()
    data["robots"][3]["evader_mode"] = "tracked"
    config = fleet_config_from_dict(data)
    assert not config.evader.driven
    assert [r.name for r in config.driven_robots] == ["p0", "p1", "p2"]
    # an undriven evader does not bind the fitted speed
    assert (
        config.with_changes(condition=3).scale_map().pursuer_speed
        > fleet_config_from_dict(minimal() | {"scenario": {"condition": 3}}).scale_map().pursuer_speed
    )


def _with(path: list, value) -> dict:
    data = copy.deepcopy(minimal())
    node = data
    for key in path[:-1]:
        node = node.setdefault(key, {}) if isinstance(key, str) else node[key]
    node[path[-1]] = value
    return data


@pytest.mark.parametrize(
    ("path", "value", "patterns"),
    [
        (["camrea"], {}, ["unknown key 'camrea'", "'camera'"]),
        (["safety", "stale_frame"], 3, ["safety", "unknown key 'stale_frame'", "'stale_frames'"]),
        (["robots", 1, "tagid"], 3, [r"robots\[1\]", "unknown key 'tagid'", "'tag_id'"]),
        (["robots", 0, "role"], "hunter", [r"robots\[0\].role", "'hunter'", "'pursuer' or 'evader'"]),
        (["robots", 0, "serial"], 301234, [r"robots\[0\]: serial 301234", "quote it"]),
        (["robots", 0, "evader_mode"], "tracked", ["evader_mode", "only valid for role 'evader'"]),
        (["robots", 3, "evader_mode"], "remote", [r"robots\[3\].evader_mode", "'scripted' or 'tracked'", "'remote'"]),
        (["robots", 0, "tag_id"], -1, [r"robots\[0\].tag_id", "greater than or equal to 0", "got -1"]),
        (["scenario", "condition"], 4, ["scenario.condition", "1, 2 or 3", "got 4"]),
        (["scenario", "observation"], "full", ["scenario.observation", "'neighbours' or 'neighbours_speed'"]),
        (["speeds", "pursuer"], "fast", ["speeds.pursuer", "'auto' or a number"]),
        (["speeds", "margin"], 1.5, ["speeds.margin", "less than or equal to 1", "got 1.5"]),
        (["control", "rate"], -5, ["control.rate", "greater than 0", "got -5"]),
        (["safety", "geofence_mode"], "bounce", ["safety.geofence_mode", "'pivot' or 'stop'"]),
        (["safety", "stale_frames"], 0, ["safety.stale_frames", "greater than or equal to 1"]),
        (["safety", "geofence_margin"], 5.0, ["geofence_margin", "arena.radius"]),
        (["arena", "radius"], "big", ["arena.radius", "valid number", "got 'big'"]),
        (["arena", "centre"], [1.0], [r"arena.centre\[1\]: field required"]),
        (["camera", "source"], 1.5, ["camera.source", "index"]),
        (["camera", "fps"], 0, ["camera.fps", "greater than 0"]),
        (["drive", "track_width"], -46, ["drive.track_width", "greater than 0", "got -46"]),
        (["vector", "control_level"], "max", ["vector.control_level", "'default' or 'override'"]),
        (["simulation", "wheel_slip"], 1.5, ["simulation", "wheel_slip"]),
        (["simulation", "preset"], "harsh", ["simulation.preset", "'realistic' or 'ideal'"]),
        (["simulation", "drop_rate"], "x", ["simulation.drop_rate", "valid number"]),
        (["arena", "radius"], True, ["arena.radius", "valid number", "got True"]),
        (["arena", "radius"], float("inf"), ["arena.radius", "finite number"]),
        (["robots", 1, "name"], " ", [r"robots\[1\].name", "should match"]),
    ],
)
def test_bad_values_name_the_key_and_the_accepted_values(path, value, patterns):
    _assert_refused(_with(path, value), patterns)


@pytest.mark.parametrize(
    ("key", "value", "patterns"),
    [
        ("port", 70000, [r"robots\[0\]", "port", "1..65535"]),
        ("ip", "1.2.3.4:443", [r"robots\[0\]", "without a port"]),
        ("port", 443, [r"robots\[0\]", r"\['port'\] given without a 'serial'"]),
    ],
)
def test_bad_connection_values_name_the_robot(key, value, patterns):
    data = copy.deepcopy(minimal())
    if key != "port" or value != 443:  # the last case: a connection key without the robot's serial
        data["robots"][0]["serial"] = "00e20100"
    data["robots"][0][key] = value
    _assert_refused(data, patterns)


def _assert_refused(data, patterns):
    with pytest.raises(FleetConfigError) as info:
        fleet_config_from_dict(data, source="fleet.yaml")
    message = str(info.value)
    assert message.startswith("fleet.yaml")
    for pattern in patterns:
        assert re.search(pattern, message), (pattern, message)


@pytest.mark.parametrize(
    ("robots", "pattern"),
    [
        (lambda r: r[:2] + r[3:], "at least 3 robots with role 'pursuer'"),
        (lambda r: r[:3], "exactly one robot with role 'evader'"),
        (lambda r: [*r, {"name": "x", "tag_id": 1, "role": "pursuer"}], "duplicate tag_id '1'"),
        (lambda r: [*r, {"name": "p0", "tag_id": 9, "role": "pursuer"}], "duplicate name 'p0'"),
        (lambda r: [{"name": "p9", "role": "pursuer"}, *r], r"robots\[0\].tag_id: field required"),
        (lambda r: [{**r[0], "ip": "10.0.0.1"}, *r[1:]], r"\['ip'\] given without a 'serial'"),
        (lambda r: [], "robots: List should have at least 1 item"),
    ],
)
def test_robot_list_rules(robots, pattern):
    data = minimal()
    data["robots"] = robots(data["robots"])
    with pytest.raises(FleetConfigError, match=pattern):
        fleet_config_from_dict(data)


def test_file_errors(tmp_path):
    with pytest.raises(FleetConfigError, match="does not exist"):
        load_fleet_config(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("robots: [unclosed\n")
    with pytest.raises(FleetConfigError, match="not valid YAML"):
        load_fleet_config(bad)
    good = tmp_path / "fleet.yaml"
    good.write_text(yaml.safe_dump(minimal() | {"camera": {"calibration": "cal/c.json"}}))
    assert load_fleet_config(good).camera.calibration == tmp_path / "cal" / "c.json"
    with pytest.raises(FleetConfigError, match="^fleet config: robots: field required$"):
        fleet_config_from_dict({})
    with pytest.raises(FleetConfigError, match="expected a mapping of sections"):
        fleet_config_from_dict([1, 2])


def test_build_simulated_fleet():
    config = fleet_config_from_dict(minimal() | {"simulation": {"preset": "ideal", "camera_fps": 20, "seed": 4}})
    fleet = build_simulated_fleet(config)
    assert isinstance(fleet, SimulatedFleet)
    assert fleet.robot_names == ("p0", "p1", "p2", "e")
    assert fleet.tag_ids == {"p0": 1, "p1": 2, "p2": 3, "e": 0}
    assert fleet.params == SimulationParams(camera_fps=20.0)
    assert fleet.limits == config.drive and config.seed == 4
    assert build_simulated_fleet(config, tracking_latency=0.2).params.tracking_latency == 0.2


def test_build_backend_needs_serials():
    with pytest.raises(FleetConfigError, match=r"\['p0', 'p1', 'p2', 'e'\] are driven and need a 'serial'"):
        build_backend(fleet_config_from_dict(minimal()))


def test_build_pose_source_needs_a_calibration():
    with pytest.raises((FleetConfigError, RuntimeError), match="calibration|camera"):
        build_pose_source(fleet_config_from_dict(minimal()))


@pytest.mark.skipif(importlib.util.find_spec("anki_vector") is None, reason="needs the [vector] extra")
def test_build_backend_makes_a_vector_fleet_of_the_driven_robots():
    data = _with(["robots", 3, "evader_mode"], "tracked")
    for i, robot in enumerate(data["robots"][:3]):
        robot.update(serial=f"00a1000{i}", ip=f"10.0.0.{i + 1}")
    data["vector"] = {"control_level": "override", "stop_timeout": 0.2}
    fleet = build_backend(fleet_config_from_dict(data))
    assert fleet.robot_names == ("p0", "p1", "p2")
    assert [c.serial for c in fleet.configs] == ["00a10000", "00a10001", "00a10002"]
    assert fleet.configs[1].ip == "10.0.0.2" and fleet.stop_timeout == 0.2
    assert fleet.max_tread_speed == 220.0


# --- the tag-size budget at load time ---------------------------------------------------------------
NOMINAL_1080P = {"resolution": [1920, 1080], "horizontal_fov": 70, "height": 5.5}


def test_tags_too_small_at_the_arena_edge_are_refused():
    data = minimal() | {"arena": {"radius": 2.0}, "camera": {"tag_size": 0.04, "model": NOMINAL_1080P}}
    with pytest.raises(FleetConfigError) as info:
        fleet_config_from_dict(data, source="fleet.yaml")
    message = str(info.value)
    assert message.startswith("fleet.yaml: camera: tags of 40 mm are 10.1 px at the arena's edge (from camera.model)")
    assert "needs >= 22 px" in message
    data["camera"]["tag_size"] = 0.09  # the same lab with 9 cm tags passes
    assert fleet_config_from_dict(data).camera.tag_size == 0.09
    data["camera"]["min_tag_pixels"] = 30
    with pytest.raises(FleetConfigError, match="needs >= 30 px"):
        fleet_config_from_dict(data)


def test_an_arena_outside_the_view_is_refused():
    low = NOMINAL_1080P | {"height": 2.0}
    data = minimal() | {"arena": {"radius": 1.0}, "camera": {"tag_size": 0.05, "model": low}}
    with pytest.raises(FleetConfigError, match="not entirely in the camera's view"):
        fleet_config_from_dict(data)


@pytest.mark.parametrize(
    ("model", "pattern"),
    [
        ({"resolution": [1920, 1080], "height": 3}, "camera.model.horizontal_fov: field required"),
        (NOMINAL_1080P | {"resolution": [1920.5, 1080]}, r"resolution\[0\]: Input should be a valid integer"),
        (NOMINAL_1080P | {"horizontal_fov": 200}, "camera.model.horizontal_fov: Input should be less than 180"),
        (NOMINAL_1080P | {"lens": "wide"}, "unknown key 'lens'"),
    ],
)
def test_bad_camera_model(model, pattern):
    with pytest.raises(FleetConfigError, match=pattern):
        fleet_config_from_dict(minimal() | {"camera": {"model": model}})


def test_the_calibration_gives_the_same_budget_as_the_nominal_camera(tmp_path):
    pytest.importorskip("cv2")
    import numpy as np

    from sb3_maddpg.deploy.calibration import FloorCalibration
    from sb3_maddpg.deploy.camera_model import CameraExtrinsics, CameraIntrinsics
    from sb3_maddpg.deploy.tag_budget import NominalCamera

    nominal = NominalCamera((1920, 1080), 70.0, 2.9)
    intrinsics = CameraIntrinsics.pinhole((1920, 1080), nominal.focal_px)
    extrinsics = CameraExtrinsics.look_at(np.array([0.0, 0.0, 2.9]), np.zeros(3))
    FloorCalibration(intrinsics, extrinsics).save(tmp_path / "calibration.json")
    data = minimal() | {"arena": {"radius": 1.0}, "camera": {"tag_size": 0.05, "calibration": "calibration.json"}}
    fleet = tmp_path / "fleet.yaml"
    fleet.write_text(yaml.safe_dump(data))
    from sb3_maddpg.deploy.fleet_config import tag_budget

    budget = tag_budget(load_fleet_config(fleet))
    assert budget.basis == "calibration" and budget.in_view
    assert budget.min_pixels == pytest.approx(1371.1 * 0.05 / 2.83, rel=0.02)  # f * size / depth
    data["camera"]["tag_size"] = 0.04
    fleet.write_text(yaml.safe_dump(data))
    with pytest.raises(FleetConfigError, match=r"tags of 40 mm are 19\.\d px .*\(from calibration\)"):
        load_fleet_config(fleet)


def test_camera_settings_for_opencv():
    config = fleet_config_from_dict(minimal() | {"camera": {"fps": 60, "exposure": 50, "focus": 0}})
    assert config.camera.capture_settings() == {
        "FPS": 60.0,
        "AUTO_EXPOSURE": 1.0,
        "EXPOSURE": 50.0,
        "AUTOFOCUS": 0.0,
        "FOCUS": 0.0,
    }
    assert fleet_config_from_dict(minimal()).camera.capture_settings() == {"FPS": 30.0}


def test_every_error_is_reported_on_its_own_line():
    data = _with(["safety", "stale_frames"], 0)
    data["robots"][2]["serial"] = None
    data["robots"][1].pop("role")
    with pytest.raises(FleetConfigError) as info:
        fleet_config_from_dict(data, source="f.yaml")
    assert str(info.value).splitlines() == [
        "f.yaml: robots[1].role: field required",
        "f.yaml: safety.stale_frames: Input should be greater than or equal to 1, got 0",
    ]
