"""Optuna sweeps through the zoo (``python -m sb3_maddpg.zoo train --optimize``): search space, sampler, capture-rate
objective and pruning, bad input, and a study shared by worker processes in SQLite and in a real PostgreSQL."""

from __future__ import annotations

import multiprocessing
import os
import pwd
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import yaml

optuna = pytest.importorskip("optuna")
pytest.importorskip("rl_zoo3")

from stable_baselines3.common.vec_env import DummyVecEnv, VecEnvWrapper  # noqa: E402

from sb3_maddpg import MADDPG  # noqa: E402
from sb3_maddpg.common.envs import MultiAgentNavigationEnv  # noqa: E402
from sb3_maddpg.sweeps import (  # noqa: E402
    DEFAULT_SEARCH_SPACE,
    CaptureRateTrialEvalCallback,
    SweepError,
    best_entry,
    check_study_storage,
    convert_maddpg_params,
    load_search_space,
    open_storage,
    sample_maddpg_params,
    search_space_record,
    suggest_entry,
)

ENV_ID = "PursuitEvasion-Encircle-C1-v0"
#: Trials of ~150 steps: the study machinery is under test, not what it finds.
TINY = {
    "n_timesteps": 150,
    "policy": "MlpPolicy",
    "policy_kwargs": "dict(net_arch=dict(pi=[16], qf=[32, 16]), critic_action_layer=1)",
    "buffer_size": 1000,
    "learning_starts": 50,
    "batch_size": 16,
    "action_noise": "ornstein-uhlenbeck",
    "normalize": False,
    "env_kwargs": {"evader_training_scale": 0.5, "max_steps": 40},
}
#: Small networks and batches only, so every trial is quick.
TINY_SPACE = {
    "batch_size": {"choices": [16, 32]},
    "actor_layers": {"choices": ["16"]},
    "critic_layers": {"choices": ["32-16", "16-16"]},
    "gradient_steps": {"low": 1, "high": 1},
}


def _write(folder: Path) -> tuple[Path, Path]:
    config, space = folder / "tiny.yml", folder / "space.yml"
    config.write_text(yaml.safe_dump({ENV_ID: TINY}))
    space.write_text(yaml.safe_dump(TINY_SPACE))
    return config, space


def _worker_args(folder: Path, n_trials: int, *extra: str) -> list[str]:
    config, space = _write(folder)
    return [
        "train", "--env", ENV_ID, "-conf", str(config), "-f", str(folder / "logs"), "--optimize",
        "--n-trials", str(n_trials), "--n-evaluations", "1", "--eval-episodes", "1",
        "--eval-env-kwargs", "max_steps:20", "--search-space", str(space), "--verbose", "0", *extra,
    ]  # fmt: skip


# ------------------------------------------------------------------------------------------ search space, sampler


def test_search_space_file_replaces_ranges_and_names_bad_ones(tmp_path):
    path = tmp_path / "space.yml"
    path.write_text(yaml.safe_dump({"tau": {"low": 0.001, "high": 0.01, "log": True}, "batch_size": {"choices": [8]}}))
    space = load_search_space(path)
    assert (space["tau"].low, space["tau"].high, space["tau"].log) == (0.001, 0.01, True)
    assert space["batch_size"].choices == (8,) and space["learning_rate"] == DEFAULT_SEARCH_SPACE["learning_rate"]
    path.write_text("learning_rate: {low: 1e-5, high: 1e-4, log: true}\n")  # PyYAML reads 1e-5 as a string
    assert (load_search_space(path)["learning_rate"].low, load_search_space(path)["learning_rate"].high) == (1e-5, 1e-4)
    bad = {
        "tau: {low: 0.01, high: 0.001}": "tau: the range [0.01, 0.001] is empty (low > high)",
        "batch_size: {choices: []}": "batch_size: choices [] is empty",
        "batch_size: {choices: 64}": "batch_size: choices must be a list, got 64",
        "noise: {choices: [pink]}": "noise: choices ['pink'] are not names in ['paper-ou', 'normal']",
        "learning_rate: {low: 0, high: 0.1, log: true}": "learning_rate: low must be > 0 for a log range, got 0",
        "train_freq: {low: 1.5, high: 3}": "train_freq: low must be an int, got 1.5",
        "gamma: {low: 0.9, high: 0.99}": "unknown parameter 'gamma'",
    }
    for text, message in bad.items():
        path.write_text(text)
        with pytest.raises(SweepError, match=message.replace("[", r"\[").replace("(", r"\(").replace(")", r"\)")):
            load_search_space(path)


def test_sampler_is_registered_and_its_params_replay_as_yaml():
    import rl_zoo3.hyperparams_opt
    import rl_zoo3.train

    from sb3_maddpg.application.run_config import validate_entry
    from sb3_maddpg.zoo import register_maddpg

    register_maddpg()
    assert rl_zoo3.hyperparams_opt.HYPERPARAMS_SAMPLER["maddpg"] is sample_maddpg_params
    assert rl_zoo3.hyperparams_opt.HYPERPARAMS_CONVERTER["maddpg"] is convert_maddpg_params
    assert rl_zoo3.train.ExperimentManager.__name__ == "MADDPGExperimentManager"
    study = optuna.create_study(direction="maximize", sampler=optuna.samplers.RandomSampler(seed=3))
    seen_noises = set()
    for _ in range(12):
        trial = study.ask()
        kwargs = sample_maddpg_params(trial, n_actions=6, n_envs=1, additional_args={})
        entry = convert_maddpg_params(trial.params)
        assert entry == suggest_entry(optuna.trial.FixedTrial(trial.params), DEFAULT_SEARCH_SPACE)
        assert kwargs["learning_rate"] == entry["learning_rate"] == trial.params["learning_rate"]
        seen_noises.add(trial.params["noise"])
        if trial.params["noise"] == "normal":  # the zoo's Gaussian noise object, sized to the joint action
            assert kwargs["action_noise"]._sigma.tolist() == [trial.params["noise_std"]] * 6
            assert "noise_std" in trial.params
        else:
            assert kwargs["action_noise"] == "ornstein-uhlenbeck" and "noise_std" not in trial.params
        merged = best_entry(TINY, entry)
        validate_entry(ENV_ID, merged, source="best")  # the written YAML is a valid entry
        assert merged["policy_kwargs"].startswith("dict(net_arch=dict(pi=")  # flat: every base value is literal
        assert "critic_action_layer=1" in merged["policy_kwargs"]  # the base's other options stay
        assert ("noise_type" in merged) == (trial.params["noise"] == "normal") and (
            ("action_noise" in merged) != ("noise_type" in merged)
        )
        study.tell(trial, 0.0)
    assert seen_noises == {"paper-ou", "normal"}


# ------------------------------------------------------------------------------------------ objective and pruner


class _EveryOtherEpisodeCaptured(VecEnvWrapper):
    """Reports ``is_success`` True on every second finished episode (and ends episodes after 5 steps), so the capture
    rate (0.5) differs from anything the rewards give."""

    def __init__(self, venv):
        super().__init__(venv)
        self.finished, self.steps = 0, 0

    def reset(self):
        self.steps = 0
        return self.venv.reset()

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        self.steps += 1
        if self.steps % 5 == 0:
            dones = np.ones_like(dones)
        for i, done in enumerate(dones):
            infos[i]["is_success"] = bool(done and self.finished % 2 == 1)
            self.finished += int(done)
        return obs, rewards, dones, infos


def _capture_rate_trial(pruner):
    study = optuna.create_study(direction="maximize", pruner=pruner)
    trial = study.ask()
    model = MADDPG("MlpPolicy", MultiAgentNavigationEnv(), learning_starts=20, batch_size=16, buffer_size=500,
                   policy_kwargs={"net_arch": {"pi": [8], "qf": [8]}}, seed=0)  # fmt: skip
    eval_env = _EveryOtherEpisodeCaptured(DummyVecEnv([MultiAgentNavigationEnv]))
    callback = CaptureRateTrialEvalCallback(eval_env, trial, n_eval_episodes=4, eval_freq=30)
    model.learn(90, callback=callback)
    return study, callback


@pytest.mark.filterwarnings("ignore:Training and eval env are not of the same type", "ignore:Evaluation environment")
def test_objective_is_the_capture_rate_and_the_pruner_stops_a_trial():
    study, callback = _capture_rate_trial(optuna.pruners.NopPruner())
    assert callback.last_capture_rate == 0.5 and callback.last_mean_reward != 0.5
    assert study.trials[0].intermediate_values == {1: 0.5, 2: 0.5, 3: 0.5}  # one report per evaluation
    assert not callback.is_pruned and callback.num_timesteps == 90
    # a pruner that wants a capture rate >= 0.9 stops training at the first evaluation
    study, callback = _capture_rate_trial(optuna.pruners.ThresholdPruner(lower=0.9))
    assert callback.is_pruned and callback.num_timesteps == 30
    assert study.trials[0].intermediate_values == {1: 0.5}


# ------------------------------------------------------------------------------------------ bad input


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def test_bad_storage_and_search_space_fail_in_one_line_and_leave_no_study(tmp_path, capsys):
    from sb3_maddpg.zoo import main

    pytest.importorskip("psycopg2", reason="psycopg2 (the [sweeps] extra) is needed for a PostgreSQL storage")
    url = f"postgresql+psycopg2://sweeper:s3cret@127.0.0.1:{_free_port()}/studies"  # nothing listens there
    with pytest.raises(
        SweepError, match=r"storage postgresql\+psycopg2://sweeper:\*\*\*@127\.0\.0\.1.*OperationalError"
    ):
        check_study_storage(url, "s")
    assert main(_worker_args(tmp_path, 1, "--storage", url)) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith("sb3_maddpg.zoo train: error: cannot open the study storage") and "s3cret" not in error
    assert len(error.splitlines()) == 1
    # a study of that name minimising something else
    sqlite = f"sqlite:///{tmp_path / 'studies.db'}"
    optuna.create_study(storage=sqlite, study_name="losses", direction="minimize")
    assert main(_worker_args(tmp_path, 1, "--storage", sqlite, "--study-name", "losses")) == 2
    error = capsys.readouterr().err
    assert "study 'losses' in sqlite:///" in error and "exists with direction minimize" in error
    # a worker joining a study with another search space
    joined = optuna.create_study(storage=sqlite, study_name="joined", direction="maximize")
    joined.set_user_attr("search_space", search_space_record(load_search_space(_write(tmp_path)[1])))
    check_study_storage(sqlite, "joined", search_space=load_search_space(tmp_path / "space.yml"))  # the same: fine
    differ = "actor_layers, batch_size, critic_layers, gradient_steps differ"
    with pytest.raises(SweepError, match=f"started with another search space: {differ}"):
        check_study_storage(sqlite, "joined", search_space=DEFAULT_SEARCH_SPACE)
    # an empty range: refused before any storage is opened, so no default SQLite file appears
    (tmp_path / "empty.yml").write_text("noise_std: {low: 0.5, high: 0.1}\n")
    args = _worker_args(tmp_path, 1)
    args[args.index("--search-space") + 1] = str(tmp_path / "empty.yml")
    assert main(args) == 2
    assert "noise_std: the range [0.5, 0.1] is empty (low > high)" in capsys.readouterr().err
    assert not (tmp_path / "logs").exists()
    assert sorted(optuna.study.get_all_study_names(sqlite)) == ["joined", "losses"]


# ------------------------------------------------------------------------------------------ PostgreSQL


@pytest.fixture(scope="module")
def postgres_url() -> Iterator[str]:
    """A PostgreSQL server in a temporary directory on a loopback port, stopped at the end. PostgreSQL refuses to
    run as root, so as root (CI) the server runs as ``nobody``."""
    if shutil.which("initdb") is None or shutil.which("pg_ctl") is None:
        pytest.skip("initdb / pg_ctl not found: PostgreSQL is not installed")
    pytest.importorskip("psycopg2", reason="psycopg2 (the [sweeps] extra) is needed for a PostgreSQL storage")
    folder = Path(tempfile.mkdtemp(prefix="sb3-maddpg-pg-"))  # not under pytest's 0700 root-owned tmp folders
    run_as = {}
    if os.geteuid() == 0:
        nobody = pwd.getpwnam("nobody")
        os.chown(folder, nobody.pw_uid, nobody.pw_gid)
        run_as = {"user": nobody.pw_uid, "group": nobody.pw_gid, "extra_groups": []}
    data, port = folder / "data", _free_port()
    env = {"PATH": os.environ["PATH"], "LC_ALL": "C"}

    def pg(*args: str) -> None:
        result = subprocess.run(args, cwd=folder, env=env, capture_output=True, text=True, timeout=120, **run_as)
        assert result.returncode == 0, f"{' '.join(args)}: {result.stdout[-1000:]}{result.stderr[-1000:]}"

    try:
        pg("initdb", "-D", str(data), "-U", "postgres", "--auth=trust", "-E", "UTF8", "--locale=C")
        options = f"-c listen_addresses=127.0.0.1 -c port={port} -c unix_socket_directories={folder} -c fsync=off"
        pg("pg_ctl", "-D", str(data), "-l", str(folder / "server.log"), "-o", options, "-w", "-t", "60", "start")
        yield f"postgresql+psycopg2://postgres@127.0.0.1:{port}/postgres"
    finally:
        if (data / "postmaster.pid").exists():
            pg("pg_ctl", "-D", str(data), "-m", "immediate", "-w", "stop")
        shutil.rmtree(folder, ignore_errors=True)


def _zoo_worker(args: list[str], log: str) -> None:
    """A worker process (forked: the imports are already done) running the zoo command, output into ``log``."""
    with open(log, "w") as out:
        os.dup2(out.fileno(), 1)
        os.dup2(out.fileno(), 2)
        sys.stdout, sys.stderr = os.fdopen(1, "w", buffering=1), os.fdopen(2, "w", buffering=1)
        os._exit(__import__("sb3_maddpg.zoo").zoo.main(args))


def _trials(url: str, study_name: str) -> list:
    """The study's trials, read through a storage that is closed again (forked workers must not share its
    connections)."""
    storage = open_storage(url)  # retries while the workers race to create Optuna's tables, as they do
    try:
        return optuna.load_study(study_name=study_name, storage=storage).get_trials()
    except KeyError:
        return []
    finally:
        storage.engine.dispose()


def test_postgresql_study_two_workers_a_killed_one_and_the_best_config_retrained(postgres_url, tmp_path):
    import torch

    from sb3_maddpg.cli import main as cli_main

    # the first optimizer a process builds imports torch's compiler (seconds): once here, not in every forked worker
    torch.optim.Adam([torch.zeros(1, requires_grad=True)])
    fork = multiprocessing.get_context("fork")
    study, common = "pg-tiny", ["--storage", postgres_url, "--study-name", "pg-tiny", "--heartbeat-interval", "1"]

    def start(name: str, n_trials: int, *extra: str):
        args = _worker_args(tmp_path, n_trials, *common, *extra)
        process = fork.Process(target=_zoo_worker, args=(args, tmp_path / name))
        process.start()
        return process

    def logs() -> str:
        return "".join(f"--- {p.name}\n{p.read_text()[-3000:]}" for p in sorted(tmp_path.glob("worker-*")))

    # the doomed worker's trials train for minutes, not the others' half second, so that it is killed inside its
    # first trial: with short trials it could finish one before the kill, which then is not the trial that fails
    first, doomed = start("worker-a", 2), start("worker-b", 2, "--n-timesteps", "1000000")
    worker_of = lambda process: f"{socket.gethostname()}:{process.pid}"  # noqa: E731  (the objective's user attr)
    deadline = time.monotonic() + 120
    while not any(t.user_attrs.get("worker") == worker_of(doomed) for t in _trials(postgres_url, study)):
        assert time.monotonic() < deadline and doomed.is_alive(), "worker b never started a trial\n" + logs()
        time.sleep(0.2)
    os.kill(doomed.pid, signal.SIGKILL)  # mid-trial: its trial stays RUNNING, with no heartbeat any more
    doomed.join()
    time.sleep(2.5)  # past the grace period (2 heartbeat intervals)
    joining = start("worker-c", 1)  # a worker that joins later fails the stale trial and goes on
    for process in (first, joining):
        process.join(timeout=240)
        assert process.exitcode == 0, logs()
    trials = _trials(postgres_url, study)
    assert sorted(t.number for t in trials) == list(range(len(trials)))  # every trial recorded once
    by_state = {state: [t for t in trials if t.state.name == state] for state in ("COMPLETE", "FAIL", "RUNNING")}
    assert [t.user_attrs["worker"] for t in by_state["FAIL"]] == [worker_of(doomed)], logs()
    assert not by_state["RUNNING"]
    done = [t.user_attrs["worker"] for t in trials if t.state.name in ("COMPLETE", "PRUNED")]
    assert sorted(done) == sorted([worker_of(first)] * 2 + [worker_of(joining)]), logs()
    params = [tuple(sorted(t.params.items())) for t in trials]
    assert len(set(params)) == len(params), "workers drew the same configuration"
    # the best trial's config, written by the command, trains again
    best_yaml = tmp_path / "logs" / "maddpg" / f"{study}_best.yml"
    entry = yaml.safe_load(best_yaml.read_text())[ENV_ID]
    best = optuna.load_study(study_name=study, storage=postgres_url).best_trial
    assert entry["learning_rate"] == best.params["learning_rate"] and entry["tau"] == best.params["tau"]
    run_dir = tmp_path / "retrained"
    assert (
        cli_main(["train", str(best_yaml), "--n-timesteps", "60", "--eval-freq", "0", "--run-dir", str(run_dir)]) == 0
    )
    assert (run_dir / "final_model.zip").is_file()
    trained = MADDPG.load(run_dir / "final_model.zip", device="cpu")
    assert trained.lr_schedule(1.0) == best.params["learning_rate"] and trained.batch_size == best.params["batch_size"]


# ------------------------------------------------------------------------------------------ SQLite, real processes


@pytest.mark.slow
def test_embedded_sqlite_study_shared_by_two_worker_processes(tmp_path):
    """The default storage (no --storage): two ``python -m sb3_maddpg.zoo`` processes started together share the
    SQLite file in the log folder."""
    command = [sys.executable, "-m", "sb3_maddpg.zoo", *_worker_args(tmp_path, 2)]
    workers = [subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) for _ in "ab"]
    outputs = [worker.communicate(timeout=600)[0] for worker in workers]
    assert [worker.returncode for worker in workers] == [0, 0], "\n".join(output[-3000:] for output in outputs)
    database = tmp_path / "logs" / "maddpg" / f"maddpg-{ENV_ID}.db"
    trials = optuna.load_study(study_name=f"maddpg-{ENV_ID}", storage=f"sqlite:///{database}").get_trials()
    assert sorted(t.number for t in trials) == [0, 1, 2, 3]
    assert all(t.state.name == "COMPLETE" for t in trials)
    assert sorted({t.user_attrs["worker"] for t in trials}) == sorted(
        f"{socket.gethostname()}:{worker.pid}" for worker in workers
    )
    assert (tmp_path / "logs" / "maddpg" / f"maddpg-{ENV_ID}_best.yml").is_file()


def test_sweep_command_is_the_zoo_command_with_the_embedded_sqlite_default(tmp_path, capsys):
    from sb3_maddpg.cli import main as cli_main

    config, space = _write(tmp_path)
    logs = tmp_path / "logs"
    args = ["sweep", str(config), "--trials", "1", "--n-timesteps", "100", "--evaluations", "1", "--eval-episodes", "1",
            "--search-space", str(space), "--log-folder", str(logs), "--study-name", "front"]  # fmt: skip
    assert cli_main(args) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"# python -m sb3_maddpg.zoo train --algo maddpg --env {ENV_ID} -conf {config}")
    trials = optuna.load_study(study_name="front", storage=f"sqlite:///{logs / 'maddpg' / 'front.db'}").trials
    assert [t.state.name for t in trials] == ["COMPLETE"] and trials[0].user_attrs["seed"] == 0
    assert set(trials[0].params) >= {"learning_rate", "tau", "batch_size", "noise", "share_actor"}
    best = yaml.safe_load((logs / "maddpg" / "front_best.yml").read_text())[ENV_ID]
    assert best["n_timesteps"] == TINY["n_timesteps"] and best["batch_size"] in (16, 32)  # the base entry's, as -n
    assert (logs / "maddpg" / "front_trials.csv").read_text().splitlines()[1].startswith("0,COMPLETE,")
