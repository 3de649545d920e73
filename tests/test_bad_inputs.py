"""Every bad input gets a one-line error that names the value or the file, and no traceback from inside the library.

Cases as a new user makes them: command-line values (``sb3_maddpg.cli.main`` in-process), YAML configs written to
``tmp_path`` (``train CONFIG --dry-run`` validates without training), run directories, model zips, episode logs,
and the Python API. A CLI case passes when the command exits with 1 or 2 and its stderr has exactly one
``error:`` line holding every expected fragment and no ``Traceback``; an API case when the library raises a
``ValueError`` (``ConfigError``, ``ModelFileError`` ...) or ``FileNotFoundError`` whose message is one line holding
the fragments. The count of cases is in docs/cli.md ("Bad inputs").
"""

from __future__ import annotations

import json
import math
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from sb3_maddpg.cli import main

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "trained_agents" / "standard-c3" / "model.zip"  # 3 pursuers, standard observation
ENV_ID = "PursuitEvasion-v0"
BASE = {"n_timesteps": 1000, "policy_kwargs": "dict(net_arch=[8])", "buffer_size": 1000}


def _cli(argv: list[str], capsys) -> tuple[int, str]:
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    return code, capsys.readouterr().err


def _assert_one_line_error(code: int, err: str, fragments: tuple[str, ...]) -> None:
    assert "Traceback" not in err, err
    assert code in (1, 2), (code, err)
    lines = [line for line in err.splitlines() if "error:" in line]
    assert len(lines) == 1, err
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])


def _api_error(call, fragments: tuple[str, ...]) -> None:
    with pytest.raises((ValueError, FileNotFoundError)) as info:
        call()
    message = str(info.value)
    assert "\n" not in message and message, message
    for fragment in fragments:
        assert fragment in message, (fragment, message)


# ---------------------------------------------------------------------------------------------------------------
# Command-line values (argparse and the commands' own checks)

ARGUMENT_CASES: list[tuple[list[str], tuple[str, ...]]] = [
    *[
        (["train", "c.yml", flag, value], (flag, value))
        for flag in ("--seed", "--eval-freq", "--save-freq")
        for value in ("-1", "x", "1.5")
    ],
    *[
        (["train", "c.yml", flag, value], (flag, value))
        for flag in ("--n-timesteps", "--n-envs", "--eval-episodes")
        for value in ("0", "-3", "ten")
    ],
    *[
        (["train", "c.yml", "--save-interval-s", value], ("--save-interval-s", value))
        for value in ("-1", "nan", "inf", "soon")
    ],
    *[(["train", "c.yml", "--stop-at-capture", value], ("--stop-at-capture", value)) for value in ("-0.5", "x")],
    (["train", "c.yml", "--verbose", "3"], ("--verbose", "3")),
    *[
        (["evaluate", "--policy", "encircle", flag, value], (flag, value))
        for flag in ("--episodes", "--max-steps")
        for value in ("0", "x")
    ],
    (["evaluate", "--policy", "encircle", "--seed", "-2"], ("--seed", "-2")),
    *[
        (["evaluate", "--policy", "encircle", "--condition", value], ("--condition", value))
        for value in ("0", "4", "x")
    ],
    (["evaluate", "--policy", "bogus"], ("--policy", "bogus")),
    (["evaluate", "--policy", "encircle", "--evader", "teleporting"], ("--evader", "teleporting")),
    (["evaluate", "--policy", "encircle", "--n-pursuers", "three"], ("--n-pursuers", "three")),
    *[
        (["record", "--policy", "encircle", flag, value], (flag, value))
        for flag in ("--stride", "--snapshots")
        for value in ("0", "x")
    ],
    (["record", "--policy", "encircle", "--format", "avi"], ("--format", "avi")),
    (["record", "--policy", "encircle", "--fps", "fast"], ("--fps", "fast")),
    *[
        (["plot", "run", flag, value], (flag, value))
        for flag in ("--window", "--capture-window")
        for value in ("0", "x")
    ],
    (["bogus-command"], ("bogus-command",)),
]


@pytest.mark.parametrize(
    ("argv", "fragments"), ARGUMENT_CASES, ids=lambda v: " ".join(v) if isinstance(v, list) else None
)
def test_bad_command_line_values(argv, fragments, capsys):
    _assert_one_line_error(*_cli(argv, capsys), fragments)


# ---------------------------------------------------------------------------------------------------------------
# YAML configs: `train CONFIG --dry-run` validates everything without training

YAML_ENTRY_CASES: list[tuple[dict[str, Any], tuple[str, ...]]] = [
    # reserved and unknown keys
    *[({key: 1}, (repr(key),)) for key in ("env", "seed", "verbose", "tensorboard_log", "device", "_init_setup_model")],
    ({"bufer_size": 10}, ("bufer_size",)),
    ({"env_wrapper": "x.Y"}, ("env_wrapper",)),
    # n_timesteps and n_envs
    *[({"n_timesteps": value}, ("n_timesteps", repr(value))) for value in (0, -5, 1.5, "many", True, None)],
    *[({"n_envs": value}, ("n_envs", repr(value))) for value in (0, -1, 2.5, "four", True)],
    # policy and policy_kwargs
    *[({"policy": value}, ("policy", repr(value))) for value in ("CnnPolicy", 5, None)],
    ({"policy_kwargs": "dict(activation_fn=5)"}, ("policy_kwargs", "'activation_fn': 5")),
    ({"policy_kwargs": "dict(net_arch=[-3])"}, ("policy_kwargs", "[-3]")),
    ({"policy_kwargs": "dict(net_arch='x')"}, ("policy_kwargs", "'x'")),
    ({"policy_kwargs": "dict(critic_input='z')"}, ("policy_kwargs", "'z'")),
    ({"policy_kwargs": "dict(optimizer_class=5)"}, ("policy_kwargs", "'optimizer_class': 5")),
    ({"policy_kwargs": "dict(net_arch=dict(pi=[8]))"}, ("policy_kwargs", "'pi': [8]")),
    *[
        ({"policy_kwargs": value}, ("policy_kwargs",))
        for value in (
            "5",
            "[1, 2]",
            "dict(bogus=1)",
            "dict(net_arch=[64",
            "__import__('os').system('true')",
            "dict(a=open('x'))",
            "lambda: 0",
            "dict(net_arch=[x for x in range(3)])",
            "dict(**{'a': 1})",
            "().__class__",
        )
    ],
    ({"policy_kwargs": {"bogus": 1}}, ("policy_kwargs", "bogus")),
    ({"policy_kwargs": 5}, ("policy_kwargs", "5")),
    # algorithm keyword arguments: type and range
    *[({"learning_rate": value}, ("learning_rate", repr(value))) for value in (0, -1e-3, "lin_x", "fast", True)],
    *[({"critic_learning_rate": value}, ("critic_learning_rate", repr(value))) for value in (0, -1, "x")],
    *[({"buffer_size": value}, ("buffer_size", repr(value))) for value in (0, -1, 2.5, "big")],
    *[({"learning_starts": value}, ("learning_starts", repr(value))) for value in (-1, 0.5, "soon")],
    *[({"batch_size": value}, ("batch_size", repr(value))) for value in (0, -256, 1.5)],
    *[({key: value}, (key, repr(value))) for key in ("tau", "gamma") for value in (-0.1, 1.5, "x", float("nan"))],
    *[({"train_freq": value}, ("train_freq",)) for value in (0, [1, "bogus"], "x", [0, "step"])],
    *[({"gradient_steps": value}, ("gradient_steps", repr(value))) for value in (0, -2, 1.5)],
    ({"action_noise": "bogus"}, ("action_noise", "'bogus'")),
    *[
        ({"replay_buffer_class": value}, ("replay_buffer_class", repr(value)))
        for value in ("nowhere.Buffer", "builtins.dict", 5)
    ],
    *[
        ({"replay_buffer_kwargs": value}, ("replay_buffer_kwargs",))
        for value in ("dict(bogus=1)", "5", {"buffer_size": 3}, {"bogus": 1}, 7)
    ],
    ({"optimize_memory_usage": "yes"}, ("optimize_memory_usage", "'yes'")),
    *[
        ({key: 0}, (key, "0"))
        for key in ("target_update_interval", "policy_delay", "stats_window_size", "torch_threads")
    ],
    *[
        ({key: -1}, (key, "-1"))
        for key in ("target_policy_noise", "target_noise_clip", "action_l2", "preactivation_l2", "critic_burn_in")
    ],
    ({"warmup_policy": "bogus"}, ("warmup_policy", "'bogus'")),
    ({"flush_denormal": "x"}, ("flush_denormal", "'x'")),
    ({"gradients": "bogus"}, ("'gradients'", "accepted")),  # removed with the hand-written gradients
    ({"matmul_precision": "fp8"}, ("matmul_precision", "'fp8'")),
    # memory the machine does not have (refused before anything is allocated)
    ({"buffer_size": 10**12}, ("buffer_size=1000000000000", "available")),
    ({"n_envs": 10**9, "buffer_size": 10**9}, ("1000000000 arenas", "available")),
    ({"policy_kwargs": "dict(net_arch=[10000000, 10000000])"}, ("networks", "available")),
    # normalize and the zoo's noise keys
    *[({"normalize": value}, ("normalize",)) for value in (True, "dict(norm_reward=True)", "5", "exec('x')", 3)],
    ({"noise_type": "bogus", "noise_std": 0.1}, ("noise_type", "'bogus'")),
    ({"noise_type": "normal"}, ("noise_std",)),
    ({"noise_std": 0.1}, ("noise_type",)),
    ({"noise_type": "normal", "noise_std": -1}, ("noise_std", "-1")),
    ({"noise_type": "normal", "noise_std": 0.1, "action_noise": "ornstein-uhlenbeck"}, ("action_noise",)),
    # callbacks: the class and its keyword arguments are checked at validation
    *[({"callback": value}, ("callback",)) for value in ("nodot", 5, [5])],
    ({"callback": "nowhere.Callback"}, ("callback", "'nowhere.Callback'")),
    ({"callback": "builtins.dict"}, ("callback", "'builtins.dict'")),
    ({"callback": "os.path"}, ("callback", "'os.path'")),
    (
        {"callback": {"stable_baselines3.common.callbacks.StopTrainingOnMaxEpisodes": {"bogus": 1}}},
        ("callback", "bogus"),
    ),
    ({"callback": {"stable_baselines3.common.callbacks.StopTrainingOnMaxEpisodes": {}}}, ("callback", "max_episodes")),
    ({"callback": {"stable_baselines3.common.callbacks.StopTrainingOnMaxEpisodes": [1]}}, ("callback", "[1]")),
    # env_kwargs
    ({"env_kwargs": [1]}, ("env_kwargs", "[1]")),
    ({"env_kwargs": {"bogus": 1}}, ("env_kwargs", "bogus")),
    *[({"env_kwargs": {"condition": value}}, ("env_kwargs.condition", repr(value))) for value in (0, 4, "x", True)],
    ({"env_kwargs": {"reward": "dense"}}, ("env_kwargs.reward", "'dense'")),
    ({"env_kwargs": {"evader": "teleporting"}}, ("env_kwargs.evader", "'teleporting'")),
    ({"env_kwargs": {"render_mode": "ascii"}}, ("env_kwargs.render_mode", "'ascii'")),
    *[
        ({"env_kwargs": {key: value}}, (f"env_kwargs.{key}", repr(value)))
        for key in ("n_pursuers", "n_boundary_points")
        for value in (2, "x", 3.5)
    ],
    *[({"env_kwargs": {"max_steps": value}}, ("env_kwargs.max_steps", repr(value))) for value in (0, "x")],
    *[
        ({"env_kwargs": {"c": value}}, ("env_kwargs.c", repr(value)))
        for value in ("abc", float("nan"), float("inf"), [1])
    ],
    ({"env_kwargs": {"c": "abc", "reward": "standard"}}, ("env_kwargs.c", "'abc'")),
    *[
        ({"env_kwargs": {key: value}}, (f"env_kwargs.{key}", repr(value)))
        for key in (
            "arena_radius",
            "dt",
            "agent_radius",
            "pursuer_speed",
            "evader_speed",
            "w_c",
            "alpha",
            "capture_bonus",
            "w_spread",
        )
        for value in ("x", float("nan"))
    ],
    ({"env_kwargs": {"w_spread": -0.5}}, ("w_spread", "-0.5")),
    *[
        ({"env_kwargs": {key: value}}, (key, repr(value)))
        for key in ("arena_radius", "dt", "pursuer_speed")
        for value in (0, -1)
    ],
    ({"env_kwargs": {"evader_training_scale": 0}}, ("evader_training_scale", "0")),
    ({"env_kwargs": {"evader_training_scale": 2}}, ("evader_training_scale", "2")),
    ({"env_kwargs": {"evader_training_scale": "0.5+1"}}, ("evader_training_scale", "'0.5+1'", "2 entries")),
    (
        {"env_kwargs": {"condition": "3+1+1", "evader_training_scale": "0.5+1"}},
        ("evader_training_scale", "'0.5+1'", "'3+1+1'"),
    ),
    (
        {"env_kwargs": {"condition": "3+1+1", "evader_training_scale": "0.5+x+1"}},
        ("evader_training_scale", "'0.5+x+1'", "(0, 1]"),
    ),
    ({"env_kwargs": {"agent_radius": 50}}, ("agent_radius",)),
]


def _entry_id(value: Any) -> str | None:
    return json.dumps(value, default=str)[:80] if isinstance(value, dict) else None


@pytest.mark.parametrize(("change", "fragments"), YAML_ENTRY_CASES, ids=_entry_id)
def test_bad_yaml_entries(tmp_path, change, fragments, capsys):
    path = tmp_path / "bad.yml"
    path.write_text(yaml.safe_dump({ENV_ID: {**BASE, **change}}))
    code, err = _cli(["train", path, "--dry-run"], capsys)
    _assert_one_line_error(code, err, fragments)
    assert str(path) in err


def test_the_scenario_ids_fix_their_condition(tmp_path, capsys):
    path = tmp_path / "bad.yml"
    path.write_text(yaml.safe_dump({"PursuitEvasion-Encircle-C1-v0": {**BASE, "env_kwargs": {"condition": 2}}}))
    _assert_one_line_error(*_cli(["train", path, "--dry-run"], capsys), ("env_kwargs.condition=2", "contradicts"))


YAML_FILE_CASES: list[tuple[bytes, tuple[str, ...]]] = [
    (b"\xff\xfe\x00\x81binary", ("not a UTF-8 text file",)),
    ("PursuitEvasion-v0:\n  n_timesteps: 100\n  policy: 'Mlp\xe9'\n".encode("latin-1"), ("not a UTF-8 text file",)),
    (b"\x89PNG\r\n\x1a\n\x00\x00", ("not a UTF-8 text file",)),
    (b"", ("expected a mapping",)),
    (b"- 1\n- 2\n", ("expected a mapping", "list")),
    (b"just a string\n", ("expected a mapping", "str")),
    (b"5:\n  n_timesteps: 100\n", ("top-level key 5",)),
    (b"PursuitEvasion-v0:\n  1: 2\n  n_timesteps: 100\n", ("key(s) [1]",)),
    (b"PursuitEvasion-v0: 5\n", ("entry 'PursuitEvasion-v0'", "5")),
    (b"PursuitEvasion-v0:\n  n_timesteps: [1\n", ("not valid YAML",)),
    (b"PursuitEvasion-v0:\n\tn_timesteps: 1\n", ("not valid YAML",)),
    (b"a: {n_timesteps: 1}\nb: {n_timesteps: 1}\n", ("choose one with --env-id",)),
    (b"CartPole-v1:\n  n_timesteps: 100\n", ("'CartPole-v1'", "python -m sb3_maddpg.zoo")),
]


@pytest.mark.parametrize(
    ("raw", "fragments"), YAML_FILE_CASES, ids=lambda v: repr(v)[:40] if isinstance(v, bytes) else None
)
def test_bad_yaml_files(tmp_path, raw, fragments, capsys):
    path = tmp_path / "bad.yml"
    path.write_bytes(raw)
    code, err = _cli(["train", path, "--dry-run"], capsys)
    _assert_one_line_error(code, err, (*fragments, str(path)))


COMMAND_CASES: list[tuple[list[Any], tuple[str, ...]]] = [
    (["train", "missing.yml", "--dry-run"], ("missing.yml", "does not exist")),
    (["train", ".", "--dry-run"], ("'.'", "does not exist")),
    (["train", "{config}", "--env-id", "Nope-v0", "--dry-run"], ("'Nope-v0'",)),
    (["train"], ("give a CONFIG",)),
    (["train", "{config}", "--resume", "somewhere"], ("either CONFIG or --resume",)),
    (["train", "--resume", "somewhere", "--n-envs", "2"], ("--n-envs",)),
    (["train", "--resume", "no-such-run"], ("'no-such-run'", "not a run directory")),
    (["train", "{config}", "--device", "foo", "--run-dir", "{tmp}/r"], ("'foo'", "not a torch device")),
    (["train", "{config}", "--device", "cuda:99", "--run-dir", "{tmp}/r"], ("'cuda:99'",)),
    (["train", "{config}", "--device", "tpu", "--run-dir", "{tmp}/r"], ("'tpu'",)),
    (["train", "{config}", "--device", "", "--run-dir", "{tmp}/r"], ("''",)),
    (["evaluate", "--policy", "encircle", "--device", "foo"], ("'foo'",)),
    (["evaluate", MODEL, "--device", "cuda:99", "--episodes", "1"], ("'cuda:99'",)),
    (["record", MODEL, "--device", "gpu", "--no-video"], ("'gpu'",)),
    (["evaluate"], ("give a MODEL",)),
    (["evaluate", "no-such.zip"], ("'no-such.zip'", "does not exist")),
    (["evaluate", "{tmp}"], ("neither best_model.zip nor final_model.zip",)),
    (["evaluate", MODEL, "--n-pursuers", "4", "--episodes", "1"], ("3 pursuers", "4")),
    (["evaluate", MODEL, "--n-pursuers", "2", "--episodes", "1"], ("n_pursuers", "2")),
    (["record", "--policy", "encircle", "--policy", "pure_pursuit", "--no-video"], ("one policy at a time",)),
    (["record", "--policy", "encircle", "--from-log", "x.npz"], ("--from-log",)),
    (["record", "--from-log", "{tmp}/missing.npz"], ("missing.npz", "does not exist")),
    (["plot", "{tmp}/no-run"], ("no-run",)),
]


@pytest.mark.parametrize(
    ("argv", "fragments"), COMMAND_CASES, ids=lambda v: " ".join(map(str, v))[:60] if isinstance(v, list) else None
)
def test_bad_commands(tmp_path, monkeypatch, argv, fragments, capsys):
    config = tmp_path / "c.yml"
    config.write_text(yaml.safe_dump({ENV_ID: BASE}))
    monkeypatch.chdir(tmp_path)
    argv = [str(a).format(config=config, tmp=tmp_path) for a in argv]
    _assert_one_line_error(*_cli(argv, capsys), fragments)


def test_device_cuda_without_cuda_is_an_error_not_the_cpu(tmp_path, capsys):
    import torch as th

    if th.cuda.is_available():
        pytest.skip("this machine has CUDA")
    config = tmp_path / "c.yml"
    config.write_text(yaml.safe_dump({ENV_ID: BASE}))
    for argv in (
        ["train", config, "--device", "cuda", "--run-dir", tmp_path / "r"],
        ["evaluate", MODEL, "--device", "cuda"],
    ):
        _assert_one_line_error(*_cli(argv, capsys), ("'cuda'", "CUDA is not available"))
    assert not (tmp_path / "r").exists()  # nothing was trained on the CPU under the name cuda


# ---------------------------------------------------------------------------------------------------------------
# Run directories

RUN_KEYS = {"env_id": ENV_ID, "seed": 0, "eval_freq": 1, "eval_episodes": 1, "save_freq": 1, "sessions": []}
RUN_JSON_CASES: list[tuple[bytes, tuple[str, ...]]] = [
    (b"{not json", ("run.json", "not valid JSON")),
    (b"\xff\xfe", ("run.json", "not valid JSON")),
    (b"[1, 2]", ("run.json", "JSON object")),
    (b"{}", ("run.json", "env_id")),
    (b'{"env_id": 5}', ("run.json", "env_id", "5")),
    (json.dumps({**RUN_KEYS, "seed": "x"}).encode(), ("seed", "'x'")),
    (json.dumps({**RUN_KEYS, "sessions": 5}).encode(), ("sessions", "5")),
    (json.dumps({**RUN_KEYS, "eval_freq": None}).encode(), ("eval_freq", "None")),
]


@pytest.mark.parametrize(
    ("raw", "fragments"), RUN_JSON_CASES, ids=lambda v: repr(v)[:30] if isinstance(v, bytes) else None
)
def test_corrupt_run_json(tmp_path, raw, fragments, capsys):
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "config.yml").write_text(yaml.safe_dump({ENV_ID: BASE}))
    (run_dir / "run.json").write_bytes(raw)
    _assert_one_line_error(*_cli(["train", "--resume", run_dir], capsys), (*fragments, str(run_dir)))


def test_resume_a_directory_killed_while_being_created(tmp_path, capsys):
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "config.yml").write_text(yaml.safe_dump({ENV_ID: BASE}))  # run.json never written
    _assert_one_line_error(*_cli(["train", "--resume", run_dir], capsys), ("--run-dir", str(run_dir)))


# ---------------------------------------------------------------------------------------------------------------
# Model zips and episode logs


def _zip(path: Path, members: dict[str, bytes]) -> Path:
    with zipfile.ZipFile(path, "w") as archive:
        for name, raw in members.items():
            archive.writestr(name, raw)
    return path


def _model_members() -> dict[str, bytes]:
    with zipfile.ZipFile(MODEL) as archive:
        return {name: archive.read(name) for name in archive.namelist()}


def _with_data(change) -> dict[str, bytes]:
    members = _model_members()
    data = json.loads(members["data"])
    change(data)
    return {**members, "data": json.dumps(data).encode()}


MODEL_CASES: list[tuple[Any, tuple[str, ...]]] = [
    (lambda: {k: v for k, v in _model_members().items() if k != "policy.pth"}, ("no policy.pth",)),
    (lambda: {k: v for k, v in _model_members().items() if k != "data"}, ("no data",)),
    (lambda: {**_model_members(), "data": b"\x80\x04garbage"}, ("'data' member is not JSON",)),
    (lambda: {**_model_members(), "data": b"[]"}, ("not a JSON object",)),
    (lambda: {**_model_members(), "policy.pth": b"truncated"}, ("policy.pth cannot be read",)),
    (lambda: _with_data(lambda d: d.pop("policy_class")), ("no policy_class",)),
    (lambda: _with_data(lambda d: d.update(maddpg_format_version=99)), ("format version 99",)),
    (
        lambda: _with_data(lambda d: d["observation_space"].update({":type:": "<class 'gymnasium.spaces.dict.Dict'>"})),
        ("observation_space", "not a gymnasium Box"),
    ),
    (lambda: _with_data(lambda d: d["observation_space"].update(_shape=[3, 5])), ("observation_space",)),
    (lambda: _with_data(lambda d: d["action_space"].update(low="[a b c]")), ("action_space", "not numbers")),
    (lambda: _with_data(lambda d: d.update(policy_kwargs={"net_arch": [7]})), ("policy.pth does not fit",)),
    (lambda: _with_data(lambda d: d.update(policy_kwargs={"bogus": 1})), ("policy_kwargs", "bogus")),
]


@pytest.mark.parametrize(("members", "fragments"), MODEL_CASES)
def test_bad_model_zips(tmp_path, members, fragments, capsys):
    path = _zip(tmp_path / "model.zip", members())
    _assert_one_line_error(*_cli(["evaluate", path, "--episodes", "1"], capsys), (*fragments, str(path)))


@pytest.mark.parametrize(
    "raw", [b"", b"not a zip at all", b"PK\x03\x04truncated"], ids=["empty", "text", "truncated-zip"]
)
def test_files_that_are_not_zips(tmp_path, raw, capsys):
    path = tmp_path / "model.zip"
    path.write_bytes(raw)
    _assert_one_line_error(*_cli(["evaluate", path, "--episodes", "1"], capsys), (str(path), "not a readable zip"))


@pytest.mark.parametrize(
    ("make", "fragments"),
    [
        (lambda p: p.write_bytes(b"garbage"), ("not an episode log",)),
        (lambda p: p.write_text("pursuer_poses: 1\n"), ("not an episode log",)),
        (lambda p: np.savez(p, a=np.zeros(3)), ("missing key(s)",)),
        (lambda p: np.savez(p, pursuer_poses=np.array([object()], dtype=object)), ()),
    ],
)
def test_record_from_a_file_that_is_not_an_episode_log(tmp_path, make, fragments, capsys):
    path = tmp_path / "log.npz"
    make(path)
    if not path.exists():  # np.savez adds .npz to a name without it
        path = path.with_name(path.name + ".npz")
    _assert_one_line_error(*_cli(["record", "--from-log", path, "--no-video"], capsys), (*fragments, str(path)))


# ---------------------------------------------------------------------------------------------------------------
# Python API


API_CASE_COUNT = 19


def test_api_values(tmp_path):
    from sb3_maddpg.application.policies import ModelPursuerPolicy, ScriptedPursuerPolicy, load_pursuer_policy
    from sb3_maddpg.application.run_config import load_run_config
    from sb3_maddpg.application.training import TrainOptions, resume_training, start_training
    from sb3_maddpg.common.utils import resolve_device

    config = tmp_path / "c.yml"
    config.write_text(yaml.safe_dump({ENV_ID: BASE}))
    policy = ModelPursuerPolicy.load(MODEL)
    obs = np.zeros((1, 3, 12), dtype=np.float32)
    cases = [
        (lambda: resolve_device("foo"), ("'foo'",)),
        (lambda: resolve_device(5), ("5",)),
        (lambda: policy.predict(np.full((3, 12), np.nan)), ("nan", "finite")),
        (lambda: policy.predict(np.where(np.arange(36).reshape(3, 12) == 7, np.inf, 0.0)), ("(0, 7)", "inf")),
        (lambda: policy.act(obs, np.zeros((1, 4, 3)), np.zeros((1, 3)), _config(n_pursuers=4)), ("3 pursuers", "4")),
        (lambda: ScriptedPursuerPolicy("bogus"), ("'bogus'",)),
        (lambda: load_pursuer_policy(tmp_path / "none.zip"), ("none.zip",)),
        (lambda: load_run_config(config, "Other-v0"), ("'Other-v0'",)),
        (lambda: load_run_config(config, overrides={"n_timesteps": -1}), ("n_timesteps", "-1")),
        (lambda: start_training(TrainOptions(config=str(config), seed=-1)), ("--seed", "-1")),
        (lambda: start_training(TrainOptions(config=str(config), seed="x")), ("--seed", "'x'")),
        (lambda: start_training(TrainOptions(config=str(config), n_envs=0)), ("--n-envs", "0")),
        (lambda: start_training(TrainOptions(config=str(config), eval_episodes=0)), ("--eval-episodes", "0")),
        (lambda: start_training(TrainOptions(config=str(config), save_interval_s=-1)), ("--save-interval-s", "-1")),
        (
            lambda: start_training(TrainOptions(config=str(config), save_interval_s=math.nan)),
            ("--save-interval-s", "nan"),
        ),
        (lambda: start_training(TrainOptions(config=str(config), device="foo")), ("'foo'",)),
        (lambda: start_training(TrainOptions(config=None)), ("CONFIG",)),
        (lambda: resume_training(tmp_path / "nowhere"), ("nowhere",)),
        (lambda: resume_training(tmp_path, n_timesteps=0), ("not a run directory",)),
    ]
    assert len(cases) == API_CASE_COUNT
    for call, fragments in cases:
        _api_error(call, fragments)


def _config(**changes):
    from pursuit_evasion import make_config

    return make_config(1, **changes)


def test_api_arena_config_refuses_a_non_number_c():
    _api_error(lambda: _config(c="abc"), ("c", "'abc'"))


def test_api_reset_refuses_a_start_within_capture_distance():
    from pursuit_evasion import PursuitEvasionEnv

    env = PursuitEvasionEnv()
    options = {"pursuers": np.zeros((3, 3)), "evader": np.zeros(3)}
    _api_error(lambda: env.reset(seed=0, options=options), ("capture",))


def test_api_maddpg_policy_predict_refuses_nan():
    from sb3_maddpg.application.safe_loading import load_policy_without_unpickling

    policy = load_policy_without_unpickling(MODEL)
    _api_error(lambda: policy.predict(np.full((3, 12), np.nan, dtype=np.float32)), ("nan",))


def test_the_count_in_the_docs_is_the_count_here():
    """docs/cli.md gives the number of bad inputs this file tries; keep it true."""
    text = (ROOT / "docs" / "cli.md").read_text()
    count = (
        len(ARGUMENT_CASES)
        + len(YAML_ENTRY_CASES)
        + 1  # test_the_scenario_ids_fix_their_condition
        + len(YAML_FILE_CASES)
        + len(COMMAND_CASES)
        + 1  # test_device_cuda_without_cuda_is_an_error_not_the_cpu
        + len(RUN_JSON_CASES)
        + 1  # test_resume_a_directory_killed_while_being_created
        + len(MODEL_CASES)
        + 3  # test_files_that_are_not_zips
        + 4  # test_record_from_a_file_that_is_not_an_episode_log
        + API_CASE_COUNT
    )
    assert count >= 200
    assert f"{count} bad inputs" in text, count
