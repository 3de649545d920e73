"""Files from others: models load without unpickling by default, payloads never run, policy_kwargs need no eval."""

from __future__ import annotations

import base64
import io
import json
import pickle
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest
import torch as th
import yaml

from sb3_maddpg.application.policies import ModelPursuerPolicy, ObservationNormalizer, load_pursuer_policy
from sb3_maddpg.application.safe_expressions import ExpressionError, parse_expression
from sb3_maddpg.application.safe_loading import (
    ModelFileError,
    UntrustedModelError,
    load_policy_without_unpickling,
    load_vecnormalize_without_unpickling,
)
from sb3_maddpg.cli import main
from sb3_maddpg.maddpg import load_policy

ROOT = Path(__file__).resolve().parents[1]
SHIPPED_MODELS = [
    ROOT / "tests" / "data" / "maddpg_golden_v1.zip",
    *sorted((ROOT / "trained_agents").glob("*/model.zip")),
]
PURSUIT_MODEL = ROOT / "trained_agents" / "standard-c3" / "model.zip"


class _WritesFile:
    """A pickle payload: unpickling it writes ``path`` (harmless, and visible to the test)."""

    def __init__(self, path: Path) -> None:
        self.path = str(path)

    def __reduce__(self):
        return (exec, (f"open({self.path!r}, 'w').write('payload ran')",))


def _rewrite_zip(source: Path, target: Path, replace: dict[str, bytes]) -> Path:
    with zipfile.ZipFile(source) as old, zipfile.ZipFile(target, "w") as new:
        for name in old.namelist():
            new.writestr(name, replace.get(name, old.read(name)))
    return target


def _with_data_payload(source: Path, target: Path, key: str, marker: Path) -> Path:
    with zipfile.ZipFile(source) as archive:
        data = json.loads(archive.read("data"))
    payload = base64.b64encode(pickle.dumps(_WritesFile(marker))).decode()
    data[key] = {":type:": "<class 'type'>", ":serialized:": payload}
    return _rewrite_zip(source, target, {"data": json.dumps(data).encode()})


@pytest.mark.parametrize("path", SHIPPED_MODELS, ids=lambda p: p.parent.name + "/" + p.name)
def test_shipped_models_load_safely_with_the_same_actions(path):
    safe, full = load_policy_without_unpickling(path), load_policy(path)
    assert safe.observation_space == full.observation_space and safe.action_space == full.action_space
    obs = np.random.default_rng(0).uniform(-1, 1, (32, *full.observation_space.shape)).astype(np.float32)
    assert np.array_equal(safe.predict(obs)[0], full.predict(obs)[0])
    for key, value in full.state_dict().items():
        assert th.equal(safe.state_dict()[key], value), key


@pytest.mark.parametrize("key", ["policy_class", "observation_space", "action_space", "policy_kwargs"])
def test_a_payload_in_a_constructor_entry_is_refused_and_never_runs(tmp_path, key):
    marker = tmp_path / "pwned.txt"
    zip_path = _with_data_payload(PURSUIT_MODEL, tmp_path / "payload.zip", key, marker)
    with pytest.raises(UntrustedModelError, match=r"payload\.zip: .*--trust-model"):
        load_policy_without_unpickling(zip_path)
    with pytest.raises(UntrustedModelError):
        load_pursuer_policy(zip_path)
    assert not marker.exists()


def test_a_payload_in_an_entry_the_policy_does_not_need_is_ignored(tmp_path):
    marker = tmp_path / "pwned.txt"
    zip_path = _with_data_payload(PURSUIT_MODEL, tmp_path / "payload.zip", "action_noise", marker)
    policy = load_pursuer_policy(zip_path)
    assert policy.n_pursuers == 3 and not marker.exists()
    load_policy(zip_path)  # the full (unpickling) load runs it: the payload is real
    assert marker.read_text() == "payload ran"


def test_a_payload_in_the_weights_is_refused(tmp_path):
    marker = tmp_path / "pwned.txt"
    buffer = io.BytesIO()
    th.save({"weight": th.zeros(1), "extra": _WritesFile(marker)}, buffer)
    zip_path = _rewrite_zip(PURSUIT_MODEL, tmp_path / "payload.zip", {"policy.pth": buffer.getvalue()})
    with pytest.raises(UntrustedModelError, match="policy.pth holds more than tensors"):
        load_policy_without_unpickling(zip_path)
    assert not marker.exists()


def test_a_payload_in_vecnormalize_is_refused(tmp_path):
    marker = tmp_path / "pwned.txt"
    (tmp_path / "run").mkdir()
    shutil.copy(PURSUIT_MODEL, tmp_path / "run" / "best_model.zip")
    (tmp_path / "run" / "vecnormalize.pkl").write_bytes(pickle.dumps(_WritesFile(marker)))
    with pytest.raises(UntrustedModelError, match=r"vecnormalize\.pkl: it references builtins\.exec"):
        load_pursuer_policy(tmp_path / "run")
    assert not marker.exists()
    load_pursuer_policy(tmp_path / "run", trust_model=True)  # the flag is the only way it runs
    assert marker.exists()


def test_vecnormalize_statistics_load_through_the_restricted_unpickler(tmp_path):
    from stable_baselines3.common.vec_env import VecNormalize

    from pursuit_evasion import PursuitEvasionVecEnv

    env = VecNormalize(PursuitEvasionVecEnv(n_envs=2, seed=0), norm_reward=False)
    env.reset()
    for _ in range(5):
        env.step(np.zeros((2, *env.action_space.shape), dtype=np.float32))
    env.save(str(tmp_path / "vecnormalize.pkl"))
    loaded = load_vecnormalize_without_unpickling(tmp_path / "vecnormalize.pkl")
    assert np.array_equal(loaded.obs_rms.mean, env.obs_rms.mean)
    safe, full = (
        ObservationNormalizer.load(tmp_path / "vecnormalize.pkl"),
        ObservationNormalizer.load(tmp_path / "vecnormalize.pkl", trust_model=True),
    )
    obs = np.ones(env.observation_space.shape)
    assert np.array_equal(safe(obs), full(obs))


def test_cli_refuses_a_payload_model_without_the_flag(tmp_path, capsys):
    marker = tmp_path / "pwned.txt"
    zip_path = _with_data_payload(PURSUIT_MODEL, tmp_path / "payload.zip", "policy_class", marker)
    for command in (["evaluate", str(zip_path), "--episodes", "1"], ["record", str(zip_path), "--no-video"]):
        assert main([*command, "--out", str(tmp_path / "out")]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "payload.zip" in err and "--trust-model" in err, err
    assert not marker.exists()


def test_cli_evaluate_reads_a_shipped_model_safely_and_with_the_flag(capsys):
    args = ["evaluate", str(PURSUIT_MODEL), "--condition", "1", "--episodes", "2", "--max-steps", "30", "--json"]
    assert main(args) == 0
    safe = json.loads(capsys.readouterr().out)
    assert main([*args, "--trust-model"]) == 0
    full = json.loads(capsys.readouterr().out)
    drop = ("elapsed_s", "wall_time_s")
    assert [{k: v for k, v in row.items() if k not in drop} for row in safe] == [
        {k: v for k, v in row.items() if k not in drop} for row in full
    ]


@pytest.mark.parametrize(
    ("members", "message"),
    [
        ({"data": b"{}"}, "no policy.pth"),
        ({"policy.pth": b""}, "no data"),
        ({"data": b"\x80\x04not json", "policy.pth": b""}, "'data' member is not JSON"),
        ({"data": b"[1, 2]", "policy.pth": b""}, "not a JSON object"),
        ({"data": b"{}", "policy.pth": b""}, "no policy_class"),
    ],
)
def test_broken_zips_name_the_file(tmp_path, members, message):
    zip_path = tmp_path / "broken.zip"
    with zipfile.ZipFile(zip_path, "w") as archive:
        for name, raw in members.items():
            archive.writestr(name, raw)
    with pytest.raises(ModelFileError, match=message) as info:
        ModelPursuerPolicy.load(zip_path)
    assert str(zip_path) in str(info.value)


def test_truncated_weights_name_the_file(tmp_path):
    with zipfile.ZipFile(PURSUIT_MODEL) as archive:
        weights = archive.read("policy.pth")
    zip_path = _rewrite_zip(PURSUIT_MODEL, tmp_path / "cut.zip", {"policy.pth": weights[: len(weights) // 2]})
    with pytest.raises(ModelFileError, match=r"cut\.zip: its policy.pth cannot be read"):
        load_policy_without_unpickling(zip_path)


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1)", None),
        ("dict(net_arch=[64, 64], activation_fn=nn.Tanh)", {"net_arch": [64, 64], "activation_fn": th.nn.Tanh}),
        ("dict(activation_fn=th.nn.ReLU, optimizer_class=th.optim.AdamW)", None),
        ("{'net_arch': [8], 'share_actor': True, 'optimizer_kwargs': {'eps': -1e-5}}", None),
        ("dict(net_arch=(8, 8), activation_fn=torch.nn.ELU)", None),
    ],
)
def test_zoo_expressions_parse_without_eval(text, value):
    parsed = parse_expression(text)
    expected = eval(text, {"nn": th.nn, "th": th, "torch": th, "dict": dict})  # noqa: S307  (the reference)
    assert parsed == expected and (value is None or parsed == value)


@pytest.mark.parametrize(
    "text",
    [
        "__import__('os').system('echo hi')",
        "dict(a=__import__('os'))",
        "dict(a=open('x'))",
        "dict(activation_fn=nn.Module)",
        "dict(net_arch=[2 ** 100])",
        "dict(net_arch=[x for x in range(3)])",
        "dict(**{'a': 1})",
        "dict([('a', 1)])",
        "lambda: 0",
        "th.load",
        "np.float32",
        "dict(a=nn.ReLU())",
        "().__class__.__base__",
        "dict(a=1",
    ],
)
def test_other_expressions_are_refused(text):
    with pytest.raises(ExpressionError):
        parse_expression(text)


def test_dry_run_of_a_config_never_runs_its_policy_kwargs(tmp_path, capsys):
    marker = tmp_path / "pwned.txt"
    code = f"dict(net_arch=[8], x=exec(\"open({str(marker)!r}, 'w')\"))"
    path = tmp_path / "config.yml"
    path.write_text(yaml.safe_dump({"PursuitEvasion-v0": {"n_timesteps": 100, "policy_kwargs": code}}))
    assert main(["train", str(path), "--dry-run"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "policy_kwargs" in err and "exec(" in err, err
    assert not marker.exists()


def test_a_model_with_class_valued_policy_kwargs_loads_safely(tmp_path):
    from pursuit_evasion import PursuitEvasionVecEnv
    from sb3_maddpg import MADDPG

    kwargs = {"net_arch": [8], "activation_fn": th.nn.Tanh, "optimizer_class": th.optim.AdamW}
    model = MADDPG("MlpPolicy", PursuitEvasionVecEnv(n_envs=1, seed=0), buffer_size=10, policy_kwargs=kwargs, seed=0)
    model.save(tmp_path / "tanh.zip")
    safe, full = load_policy_without_unpickling(tmp_path / "tanh.zip"), load_policy(tmp_path / "tanh.zip")
    assert "Tanh" in repr(safe.actor) and "ReLU" not in repr(safe.actor)
    assert safe.optimizer_class is th.optim.AdamW
    obs = np.random.default_rng(1).uniform(-1, 1, (8, *full.observation_space.shape)).astype(np.float32)
    assert np.array_equal(safe.predict(obs)[0], full.predict(obs)[0])


def test_deploy_refuses_a_payload_model(tmp_path):
    from sb3_maddpg.deploy.policies import make_policy

    marker = tmp_path / "pwned.txt"
    zip_path = _with_data_payload(PURSUIT_MODEL, tmp_path / "payload.zip", "policy_class", marker)
    with pytest.raises(UntrustedModelError):
        make_policy(zip_path, None)
    assert not marker.exists()
