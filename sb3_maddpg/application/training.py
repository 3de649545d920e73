"""``sb3-maddpg train``: one MADDPG run from a zoo-format YAML entry, in its own run directory.

Run directory (``runs/<name>-<timestamp>/`` by default)::

    config.yml            the resolved entry (zoo format; command-line overrides applied)
    run.json              env id, seed, evaluation/checkpoint settings, versions, command, resume history
    tensorboard/MADDPG_1/ SB3's scalars plus per-episode ``episode/*`` and ``eval/*`` scalars
    checkpoints/          model_<steps>_steps.zip (all), replay_buffer_<steps>_steps.pkl (the two latest),
                          vecnormalize_<steps>_steps.pkl (when normalising), best_<steps>_steps.json and
                          best_model_<steps>_steps.zip (the best model as it was at that checkpoint)
    best_model.zip        best periodic evaluation (capture rate, then shorter mean time to capture; with several
                          ``eval_conditions``, the lowest capture rate among them, then the shorter mean of their
                          mean times); best.json
    final_model.zip       the model at the end (a last checkpoint with the replay buffer is written too)
    summary.csv           one row per periodic evaluation

Periodic evaluations follow the paper's protocol (:mod:`sb3_maddpg.application.evaluation`): the training scenario
with the full-strength evader, deterministic actions, the same starts every time. ``--resume RUN_DIR`` loads the
latest checkpoint (model and replay buffer) and continues to ``n_timesteps`` with ``reset_num_timesteps=False``;
SIGINT and SIGTERM write a checkpoint before exiting.

A run can always go on. Checkpoints are written every ``save_freq`` steps and every ``save_interval_s`` seconds
(default 10 minutes), each file through a ``.partial-*`` name that is fsynced and then renamed, the model zip last
(a checkpoint is complete when its model zip exists); the previous complete checkpoint is kept until the next one is
complete, so a broken newest checkpoint falls back to it. A resume after a kill (SIGKILL, a crash) makes the records
true again: ``.partial-*`` leftovers are removed, ``summary.csv`` loses its rows after the checkpoint, the best model
and ``best.json`` return to what they were at the checkpoint, and ``run.json`` marks the killed session
(``"status": "killed"``, ``"discarded_after_steps"``). A run killed before its first checkpoint starts again from its
``config.yml`` with its own seed.
"""

from __future__ import annotations

import csv
import datetime as dt
import enum
import json
import math
import os
import platform
import re
import signal
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import sb3_maddpg
from pursuit_evasion.config import ArenaConfig, make_config, parse_conditions
from sb3_maddpg.application.evaluation import ConditionResult, run_episodes, summarize
from sb3_maddpg.application.policies import (
    ModelPursuerPolicy,
    ObservationNormalizer,
    ScriptedPursuerPolicy,
    record_env_scenario,
    training_env_base,
)
from sb3_maddpg.application.run_config import (
    ConfigError,
    RunConfig,
    build_callbacks,
    build_model_kwargs,
    load_run_config,
    normalize_kwargs,
)
from sb3_maddpg.common.utils import resolve_device
from sb3_maddpg.maddpg import MADDPG

__all__ = [
    "KEEP_RUN_RATE",
    "SUMMARY_FIELDS",
    "TB_LOG_NAME",
    "Checkpoint",
    "TrainOptions",
    "TrainResult",
    "check_eval_conditions",
    "check_stop_at_capture_rate",
    "default_eval_freq",
    "default_save_freq",
    "eval_conditions",
    "eval_scenario",
    "latest_checkpoint",
    "list_checkpoints",
    "make_train_env",
    "new_run_dir",
    "resume_training",
    "selection_score",
    "start_training",
    "versions",
]

TB_LOG_NAME = "MADDPG"
SUMMARY_FIELDS: tuple[str, ...] = (
    "timesteps",
    "episodes",
    "session_time_s",
    "train_ep_reward_mean",
    "train_capture_rate",
    "eval_capture_rate",
    "eval_ci95_low",
    "eval_ci95_high",
    "eval_mean_time_to_capture_s",
    "eval_median_time_to_capture_s",
    "eval_mean_reward",
    *(f"eval_c{c}_{column}" for c in (1, 2, 3) for column in ("capture_rate", "mean_time_to_capture_s")),
    "new_best",  # last: a row a kill cut short lacks it (``_summary_steps``)
)
_CHECKPOINT = re.compile(r"^model_(\d+)_steps\.zip$")
_CHECKPOINT_FILE = re.compile(r"^[a-z_]+_(\d+)_steps\.(zip|pkl|json)$")
PARTIAL_PREFIX = ".partial-"


def default_eval_freq(n_timesteps: int) -> int:
    """Every 25,000 steps, but at least 10 evaluations in a run (and every >= 500 steps)."""
    return max(500, min(25_000, n_timesteps // 10))


def default_save_freq(n_timesteps: int) -> int:
    """Every 100,000 steps, but at least 4 checkpoints in a run (and every >= 500 steps)."""
    return max(500, min(100_000, n_timesteps // 4))


#: Seconds of training between checkpoints by default, whatever the step count (``--save-interval-s``).
DEFAULT_SAVE_INTERVAL_S = 600.0
#: Complete checkpoints whose replay buffer (and best-model copy) is kept: the newest and the one before it.
KEPT_COMPLETE_CHECKPOINTS = 2


@dataclass
class TrainOptions:
    """Command-line settings of a training run (the hyper-parameters are in the YAML).

    :param config: YAML path (ignored with ``resume``).
    :param env_id: entry to use (default: the file's only entry).
    :param seed: seed of the model and the arenas.
    :param n_timesteps: override of the entry's ``n_timesteps``.
    :param n_envs: override of the entry's ``n_envs``.
    :param run_dir: the run directory (default ``<runs_root>/<name>-<timestamp>``); must not hold a run.
    :param runs_root: parent of the default run directories.
    :param name: run name (default ``<env id>-seed<seed>``).
    :param eval_freq: env steps between evaluations (``None``: :func:`default_eval_freq`; 0 disables).
    :param eval_episodes: episodes per evaluation (in each of ``eval_conditions``).
    :param eval_conditions: the conditions of every evaluation (``None``: the first of the training mixture). The
        first gives ``summary.csv``'s ``eval_*`` columns; the best model is the one whose lowest capture rate among
        them is highest, then whose mean of their mean times to capture is shortest.
    :param stop_at_capture_rate: stop training at the first evaluation whose capture rate (in the first of
        ``eval_conditions``) is at least this, in [0, 1] (``None``: train the whole budget); a resumed run keeps it
        unless :func:`resume_training` is given another rate (or ``None``).
    :param save_freq: env steps between checkpoints (``None``: :func:`default_save_freq`; 0 disables).
    :param save_interval_s: seconds of training between checkpoints (0 disables), besides ``save_freq``.
    :param progress_bar: show SB3's progress bar.
    :param verbose: SB3 verbosity.
    :param device: torch device.
    :param argv: the command line, stored in ``run.json``.
    """

    config: str | None = None
    env_id: str | None = None
    seed: int = 0
    n_timesteps: int | None = None
    n_envs: int | None = None
    run_dir: str | None = None
    runs_root: str = "runs"
    name: str | None = None
    eval_freq: int | None = None
    eval_episodes: int = 50
    eval_conditions: Sequence[int] | None = None
    stop_at_capture_rate: float | None = None
    save_freq: int | None = None
    save_interval_s: float = DEFAULT_SAVE_INTERVAL_S
    progress_bar: bool = False
    verbose: int = 0
    device: str = "auto"
    argv: list[str] = field(default_factory=list)


@dataclass
class TrainResult:
    """What a finished (or interrupted) run left.

    :param run_dir: the run directory.
    :param num_timesteps: env steps done in total.
    :param interrupted: stopped by SIGINT/SIGTERM (a checkpoint was written).
    :param final_model: ``final_model.zip`` (``None`` when interrupted).
    :param best: the best periodic evaluation, if any.
    """

    run_dir: Path
    num_timesteps: int
    interrupted: bool
    final_model: Path | None
    best: dict[str, Any] | None


@dataclass(frozen=True)
class Checkpoint:
    """One checkpoint of a run.

    :param steps: env steps at the checkpoint.
    :param model: model zip.
    :param replay_buffer: replay buffer pickle (``None`` when pruned).
    :param vecnormalize: ``VecNormalize`` statistics, if the run normalises.
    """

    steps: int
    model: Path
    replay_buffer: Path | None
    vecnormalize: Path | None


def versions() -> dict[str, str]:
    """Versions of Python and of the libraries a run depends on."""
    import gymnasium
    import stable_baselines3
    import torch

    found = {
        "python": platform.python_version(),
        "platform": platform.platform(),
        "numpy": np.__version__,
        "torch": torch.__version__,
        "stable_baselines3": stable_baselines3.__version__,
        "gymnasium": gymnasium.__version__,
        "sb3_maddpg": sb3_maddpg.__version__,
    }
    try:
        import rl_zoo3

        found["rl_zoo3"] = rl_zoo3.__version__
    except ImportError:
        pass
    return found


def new_run_dir(root: str | Path, name: str, now: dt.datetime | None = None) -> Path:
    """``<root>/<name>-<YYYYmmdd-HHMMSS>`` (a ``-2``, ``-3`` ... suffix if taken)."""
    stamp = (now or dt.datetime.now()).strftime("%Y%m%d-%H%M%S")
    base = Path(root) / f"{name}-{stamp}"
    path, k = base, 1
    while path.exists():
        k += 1
        path = base.with_name(f"{base.name}-{k}")
    return path


def eval_scenario(run_config: RunConfig, condition: int | None = None) -> tuple[ArenaConfig, str, str]:
    """The evaluation scenario of a run: the training scenario with the full-strength evader and the protocol's
    time limit (2500 steps = 250 s), whatever the training episodes' ``max_steps``. A run that trains against a
    mixture of evaders (``"voronoi+flee"``) is evaluated against the first of them alone (and one that trains in a
    mixture of conditions, ``"3+1+2"``, in the first unless ``condition`` names another), so that its periodic
    figures (and its best model) stay comparable with a run's against that evader.

    :param condition: the evaluation's condition (default: the first of the training mixture).
    :return: ``(config, reward kind, evader name)``.
    """
    kwargs = dict(run_config.env_kwargs)
    first = parse_conditions(kwargs.pop("condition", 1))[0]
    reward = kwargs.pop("reward", "encircle")
    evader = kwargs.pop("evader", "voronoi").split("+")[0]
    kwargs.pop("render_mode", None)
    kwargs.pop("evader_training_scale", None)
    kwargs.pop("observation", None)  # the model's own (inferred from its observation size when it is evaluated)
    kwargs.pop("base_policy", None)  # added by the evaluated policy (from the training env, training_env_base)
    kwargs.pop("observe_base", None)
    kwargs.pop("max_steps", None)  # the protocol's 250 s limit, however long the training episodes are
    return make_config(first if condition is None else condition, **kwargs), reward, evader


def eval_conditions(run: dict[str, Any], run_config: RunConfig) -> list[int]:
    """The conditions of a run's evaluations: ``run.json``'s ``eval_conditions``, or (a run from before they were
    recorded) the first condition of the training mixture."""
    conditions = run.get("eval_conditions")
    if conditions is None:
        return [parse_conditions(run_config.env_kwargs.get("condition", 1))[0]]
    return [int(condition) for condition in conditions]


def check_eval_conditions(conditions: Any, name: str = "--eval-condition") -> None:
    """Refuse evaluation conditions that are not a non-empty list of distinct conditions 1-3 (``None`` passes).

    :param name: what the message calls them (the flag, or ``run.json``'s key).
    :raises ConfigError: naming ``name`` and the value.
    """
    if conditions is None:
        return
    valid = isinstance(conditions, list | tuple) and len(conditions) > 0
    valid = valid and all(isinstance(c, int) and not isinstance(c, bool) and c in (1, 2, 3) for c in conditions)
    if not valid or len(set(conditions)) != len(conditions):
        shown = list(conditions) if isinstance(conditions, list | tuple) else conditions
        raise ConfigError(f"{name} must be distinct conditions among 1, 2, 3, got {shown!r}")


class _KeepRunRate(enum.Enum):
    """The type of :data:`KEEP_RUN_RATE` (an enum member: it stays itself when copied or pickled)."""

    KEEP_RUN_RATE = "keep the run's rate"


#: ``resume_training``'s default ``stop_at_capture_rate``: keep the run's stopping rate (``None`` lifts it).
KEEP_RUN_RATE = _KeepRunRate.KEEP_RUN_RATE


def check_stop_at_capture_rate(rate: Any, name: str = "--stop-at-capture") -> None:
    """Refuse a stopping capture rate that is not a number in [0, 1] (``None`` passes)."""
    if rate is None:
        return
    if not (isinstance(rate, int | float) and not isinstance(rate, bool) and 0.0 <= rate <= 1.0):
        raise ConfigError(
            f"{name} must be a capture rate in [0, 1] (0.932: Table 3's 93.2%; 'off' on the command line), got {rate!r}"
        )


def attach_warmup_policy(model: Any, run_config: RunConfig) -> None:
    """Give ``model`` the entry's ``warmup_policy`` (a scripted controller name) as a controller steering in the
    training scenario; it acts for the first ``learning_starts`` steps (also after a resume during them)."""

    name = run_config.hyperparams.get("warmup_policy")
    if name is not None:
        config, _, _ = eval_scenario(run_config)  # the pursuers' side of the scenario (turn rate, dt, radius)
        model.warmup_policy = ScriptedPursuerPolicy(name, config)


def make_train_env(run_config: RunConfig, seed: int) -> Any:
    """The training VecEnv: ``PursuitEvasionVecEnv`` (``n_envs`` arenas in one batched simulator; arena i
    seeded ``seed + i``), wrapped in ``VecNormalize`` when the entry normalises."""
    from stable_baselines3.common.vec_env import VecNormalize

    from pursuit_evasion import PursuitEvasionVecEnv

    kwargs = dict(run_config.env_kwargs)
    kwargs.pop("render_mode", None)
    env = PursuitEvasionVecEnv(n_envs=run_config.n_envs, seed=seed, **kwargs)
    norm = normalize_kwargs(run_config.hyperparams.get("normalize"))
    if norm is not None:
        norm.setdefault("gamma", run_config.hyperparams.get("gamma", 0.99))
        env = VecNormalize(env, **norm)
    return env


def list_checkpoints(run_dir: str | Path) -> list[Checkpoint]:
    """The run's checkpoints, oldest first."""
    folder = Path(run_dir) / "checkpoints"
    found = []
    for path in folder.glob("model_*_steps.zip") if folder.is_dir() else []:
        match = _CHECKPOINT.match(path.name)
        if match is None:
            continue
        steps = int(match.group(1))
        buffer = folder / f"replay_buffer_{steps}_steps.pkl"
        norm = folder / f"vecnormalize_{steps}_steps.pkl"
        found.append(Checkpoint(steps, path, buffer if buffer.is_file() else None, norm if norm.is_file() else None))
    return sorted(found, key=lambda c: c.steps)


def latest_checkpoint(run_dir: str | Path) -> Checkpoint:
    """The newest checkpoint that has its replay buffer (what ``--resume`` continues from)."""
    complete = [c for c in list_checkpoints(run_dir) if c.replay_buffer is not None]
    if not complete:
        raise FileNotFoundError(f"{run_dir}: no checkpoint with a replay buffer in checkpoints/; nothing to resume")
    return complete[-1]


def _fsync(path: Path) -> None:
    """Flush a file (or a folder's entries) to the disk, so that a rename after it never points at lost data."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _atomic(path: Path, write: Callable[[Path], None]) -> None:
    """Write through a ``.partial-*`` file in the same folder, fsync it, then rename it and fsync the folder: a kill
    or a power cut never leaves half a file under ``path``."""
    tmp = path.with_name(f"{PARTIAL_PREFIX}{path.stem}{path.suffix}")
    write(tmp)
    _fsync(tmp)
    os.replace(tmp, path)
    _fsync(path.parent)


def remove_partial_files(run_dir: str | Path) -> list[Path]:
    """Delete the ``.partial-*`` files a killed write left in the run directory and ``checkpoints/``."""
    run_dir = Path(run_dir)
    folders = [run_dir, run_dir / "checkpoints", *(run_dir / "tensorboard").glob("*")]
    leftovers = [p for folder in folders for p in folder.glob(f"{PARTIAL_PREFIX}*")]
    for path in leftovers:
        path.unlink()
    return leftovers


def _tensorboard_writer(model: Any) -> Any:
    from stable_baselines3.common.logger import TensorBoardOutputFormat

    for output in model.logger.output_formats:
        if isinstance(output, TensorBoardOutputFormat):
            return output.writer
    return None


def _callback_classes() -> tuple[type, type, type]:
    """The three callbacks of a run (classes built here so that importing this module needs no SB3)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class EpisodeLogCallback(BaseCallback):
        """Write every finished training episode's reward, length and capture to tensorboard (``episode/*``),
        at the step it ended (the data of Fig. 1's training curve)."""

        def __init__(self) -> None:
            super().__init__()
            self.writer: Any = None

        def _on_training_start(self) -> None:
            self.writer = _tensorboard_writer(self.model)

        def _on_step(self) -> bool:
            if self.writer is None:
                return True
            for info, done in zip(self.locals["infos"], self.locals["dones"], strict=True):
                episode = info.get("episode")
                if done and episode is not None:
                    step = self.num_timesteps
                    self.writer.add_scalar("episode/reward", episode["r"], step)
                    self.writer.add_scalar("episode/length", episode["l"], step)
                    self.writer.add_scalar("episode/captured", float(bool(info.get("is_success"))), step)
            return True

        def _on_rollout_end(self) -> None:
            if self.writer is not None:
                self.writer.flush()

    class PaperEvalCallback(BaseCallback):
        """Every ``eval_freq`` env steps and at the end, evaluate the deterministic policy with the paper's
        protocol in each evaluation condition; log ``eval/*``, append a row to ``summary.csv``, keep
        ``best_model.zip``: the best is the highest lowest capture rate across the conditions, then the shortest
        mean of their mean times to capture (with one condition: its capture rate, then its mean time).

        :param run_dir: the run directory.
        :param configs: ``{condition: evaluation scenario}`` (full-strength evader); the first gives ``eval/*``.
        :param reward: observation kind.
        :param evader: evader name.
        :param eval_freq: env steps between evaluations.
        :param n_episodes: episodes per evaluation.
        :param seed: seed of the evaluation starts (the same every time).
        :param best: the best evaluation so far (from ``best.json`` when resuming).
        :param stop_at: stop training after an evaluation whose first condition's capture rate is at least this
            (``None``: never); the step is kept in ``stopped_at``.
        """

        def __init__(
            self,
            run_dir: Path,
            configs: dict[int, ArenaConfig],
            reward: str,
            evader: str,
            eval_freq: int,
            n_episodes: int,
            seed: int,
            best: dict[str, Any] | None = None,
            stop_at: float | None = None,
        ) -> None:
            super().__init__()
            self.run_dir = run_dir
            self.stop_at = stop_at
            self.stopped_at: int | None = None
            self.configs = configs
            self.reward = reward
            self.evader = evader
            self.eval_freq = eval_freq
            self.n_episodes = n_episodes
            self.seed = seed
            self.best = best
            self.next_eval = 0
            self.last_eval_step = -1
            self.start_time = time.time()

        def _on_training_start(self) -> None:
            self.next_eval = (self.num_timesteps // self.eval_freq + 1) * self.eval_freq
            self.start_time = time.time()

        def _on_step(self) -> bool:
            if self.num_timesteps >= self.next_eval:
                self.next_eval = (self.num_timesteps // self.eval_freq + 1) * self.eval_freq
                first = next(iter(self.evaluate().values()))
                if self.stop_at is not None and first.capture_rate >= self.stop_at:
                    self.stopped_at = self.num_timesteps
                    print(
                        f"stopping: capture rate {100 * first.capture_rate:.1f}% >= {100 * self.stop_at:.1f}% "
                        f"at {self.num_timesteps} steps",
                        flush=True,
                    )
                    return False
            return True

        def _on_training_end(self) -> None:
            if self.last_eval_step != self.num_timesteps:  # the final model gets its evaluation too
                self.evaluate()

        def evaluate(self) -> dict[int, ConditionResult]:
            normalizer = ObservationNormalizer.of(self.model.get_vec_normalize_env())
            self.last_eval_step = self.num_timesteps
            base_policy, observe_base = training_env_base(self.model)  # a residual policy runs on its base
            policy = ModelPursuerPolicy(
                self.model.policy,
                name="model",
                normalizer=normalizer,
                base_policy=base_policy,
                observe_base=observe_base,
            )
            self.model.policy.set_training_mode(False)
            results, returns = {}, None
            for condition, config in self.configs.items():
                start = time.perf_counter()
                outcomes = run_episodes(policy, config, self.reward, self.evader, self.n_episodes, self.seed)
                elapsed = time.perf_counter() - start
                results[condition] = summarize(
                    outcomes, config, "model", condition, self.reward, self.evader, self.seed, elapsed
                )
                returns = outcomes.returns if returns is None else returns  # the first condition's
            self.log(results, returns)
            return results

        def log(self, results: dict[int, ConditionResult], returns: np.ndarray) -> None:
            step = self.num_timesteps
            result = next(iter(results.values()))  # the first condition: the eval/* figures
            scalars = {
                "eval/capture_rate": result.capture_rate,
                "eval/capture_rate_ci95_low": result.capture_rate_ci95[0],
                "eval/capture_rate_ci95_high": result.capture_rate_ci95[1],
                "eval/mean_reward": result.mean_return,
            }
            if result.mean_time_to_capture_s is not None:
                scalars["eval/mean_time_to_capture"] = result.mean_time_to_capture_s
            if len(results) > 1:
                for condition, other in results.items():
                    scalars[f"eval/c{condition}/capture_rate"] = other.capture_rate
                    if other.mean_time_to_capture_s is not None:
                        scalars[f"eval/c{condition}/mean_time_to_capture"] = other.mean_time_to_capture_s
            for key, value in scalars.items():  # stdout at the next dump; tensorboard below, once per evaluation
                self.logger.record(key, value, exclude="tensorboard")
            writer = _tensorboard_writer(self.model)
            if writer is not None:
                for key, value in scalars.items():
                    writer.add_scalar(key, value, step)
                for value in returns:
                    writer.add_scalar("eval/episode_reward", float(value), step)
                writer.flush()
            score = selection_score(results, {c: config.max_steps for c, config in self.configs.items()})
            new_best = self.best is None or score > self.best["score"]
            if new_best:
                self.best = {
                    "score": score,
                    "timesteps": step,
                    "capture_rate": result.capture_rate,
                    "capture_rate_ci95": result.capture_rate_ci95,
                    "mean_time_to_capture_s": result.mean_time_to_capture_s,
                    "mean_reward": result.mean_return,
                    "n_episodes": result.n_episodes,
                }
                if len(results) > 1:
                    self.best["conditions"] = {
                        str(c): {"capture_rate": r.capture_rate, "mean_time_to_capture_s": r.mean_time_to_capture_s}
                        for c, r in results.items()
                    }
                _atomic(self.run_dir / "best_model.zip", self.model.save)
                _save_vecnormalize(self.model, self.run_dir / "vecnormalize.pkl")
                _write_json(self.run_dir / "best.json", self.best)
            ep_rewards = [e["r"] for e in self.model.ep_info_buffer or []]
            row = {
                "timesteps": step,
                "episodes": self.model._episode_num,
                "session_time_s": round(time.time() - self.start_time, 3),
                "train_ep_reward_mean": _mean(ep_rewards),
                "train_capture_rate": _mean(list(self.model.ep_success_buffer or [])),
                "eval_capture_rate": result.capture_rate,
                "eval_ci95_low": result.capture_rate_ci95[0],
                "eval_ci95_high": result.capture_rate_ci95[1],
                "eval_mean_time_to_capture_s": result.mean_time_to_capture_s,
                "eval_median_time_to_capture_s": result.median_time_to_capture_s,
                "eval_mean_reward": result.mean_return,
                "new_best": new_best,
            }
            for condition, other in results.items():
                row[f"eval_c{condition}_capture_rate"] = other.capture_rate
                row[f"eval_c{condition}_mean_time_to_capture_s"] = other.mean_time_to_capture_s
            _append_summary(self.run_dir / "summary.csv", row)
            low, high = result.capture_rate_ci95
            others = "".join(
                f"; condition {c}: {100 * r.capture_rate:.1f}% in {_fmt(r.mean_time_to_capture_s)} s"
                for c, r in list(results.items())[1:]
            )
            print(  # one line per evaluation, whatever the SB3 verbosity
                f"eval @ {step} steps: capture rate {100 * result.capture_rate:.1f}% (95% CI {100 * low:.1f}-"
                f"{100 * high:.1f}), mean time to capture {_fmt(result.mean_time_to_capture_s)} s, mean reward "
                f"{result.mean_return:.1f}{others}" + (" (new best)" if new_best else ""),
                flush=True,
            )

    class ResumableCheckpointCallback(BaseCallback):
        """Every ``save_freq`` env steps and every ``save_interval_s`` seconds, write a checkpoint (model, replay
        buffer, ``VecNormalize`` statistics, the best model so far) with :func:`save_checkpoint`.

        :param run_dir: the run directory.
        :param save_freq: env steps between checkpoints (0: none by step count).
        :param save_interval_s: seconds of training between checkpoints (0: none by time); so that the first
            checkpoint of a long run comes after minutes, not after ``save_freq`` steps.
        """

        def __init__(self, run_dir: Path, save_freq: int, save_interval_s: float = DEFAULT_SAVE_INTERVAL_S) -> None:
            super().__init__()
            self.folder = run_dir / "checkpoints"
            self.save_freq = save_freq
            self.save_interval_s = save_interval_s
            self.next_save = 0
            self.last_save_time = time.monotonic()

        def _on_training_start(self) -> None:
            if self.save_freq > 0:
                self.next_save = (self.num_timesteps // self.save_freq + 1) * self.save_freq
            self.last_save_time = time.monotonic()

        def _on_step(self) -> bool:
            due_by_steps = self.save_freq > 0 and self.num_timesteps >= self.next_save
            due_by_time = self.save_interval_s > 0 and time.monotonic() - self.last_save_time >= self.save_interval_s
            if due_by_steps or due_by_time:
                if self.save_freq > 0:
                    self.next_save = (self.num_timesteps // self.save_freq + 1) * self.save_freq
                self.save()
                self.last_save_time = time.monotonic()
            return True

        def save(self) -> Checkpoint:
            return save_checkpoint(self.model, self.folder.parent)

    return EpisodeLogCallback, PaperEvalCallback, ResumableCheckpointCallback


def selection_score(results: dict[int, ConditionResult], max_steps: dict[int, int]) -> list[float]:
    """How the best model is chosen (higher is better, compared as a list): the lowest capture rate among the
    evaluation's conditions, then minus the mean of their mean times to capture. A condition without a capture
    counts ``max_steps[condition]`` as its time (more than any time in seconds it could have). With one condition:
    its capture rate, then its shorter mean time."""
    times = [r.mean_time_to_capture_s or float(max_steps[c]) for c, r in results.items()]
    return [min(r.capture_rate for r in results.values()), -float(np.mean(times))]


def _best_snapshot_paths(folder: Path, steps: int) -> tuple[Path, Path, Path]:
    """Where checkpoint ``steps`` keeps the best model as it was then: json, zip, vecnormalize."""
    stem = f"{steps}_steps"
    return folder / f"best_{stem}.json", folder / f"best_model_{stem}.zip", folder / f"best_vecnormalize_{stem}.pkl"


def _link_or_copy(source: Path, target: Path) -> None:
    """``target`` holds ``source``'s bytes: a hard link (free; ``source`` is only ever replaced by a rename, so the
    link keeps the old bytes), or a copy where the file system has no hard links."""
    import shutil

    target.unlink(missing_ok=True)
    try:
        os.link(source, target)
    except OSError:
        _atomic(target, lambda tmp: shutil.copyfile(source, tmp))


def save_checkpoint(model: Any, run_dir: Path) -> Checkpoint:
    """Write a checkpoint at the model's step count and prune the replay buffers of older ones.

    Order: replay buffer, ``VecNormalize`` statistics, the best model's state (``best.json`` and
    ``best_model.zip`` as they are now), then the model zip, which marks the checkpoint complete; only then are the
    buffers and best-model copies of checkpoints older than the :data:`KEPT_COMPLETE_CHECKPOINTS` newest removed.

    :param model: the model (its ``num_timesteps`` names the checkpoint).
    :param run_dir: the run directory.
    :return: the checkpoint written.
    """
    run_dir = Path(run_dir)
    folder = run_dir / "checkpoints"
    folder.mkdir(parents=True, exist_ok=True)
    steps = int(model.num_timesteps)
    model_path = folder / f"model_{steps}_steps.zip"
    buffer_path = folder / f"replay_buffer_{steps}_steps.pkl"
    norm_path = folder / f"vecnormalize_{steps}_steps.pkl"
    _atomic(buffer_path, model.save_replay_buffer)
    has_norm = _save_vecnormalize(model, norm_path)
    best_json, best_zip, best_norm = _best_snapshot_paths(folder, steps)
    best = json.loads((run_dir / "best.json").read_text()) if (run_dir / "best.json").is_file() else None
    _write_json(best_json, best)  # null: no best model yet at this checkpoint
    for current, snapshot in ((run_dir / "best_model.zip", best_zip), (run_dir / "vecnormalize.pkl", best_norm)):
        if best is not None and current.is_file():
            _link_or_copy(current, snapshot)
    _atomic(model_path, model.save)
    complete = [c.steps for c in list_checkpoints(run_dir) if c.replay_buffer is not None]
    kept = set(complete[-KEPT_COMPLETE_CHECKPOINTS:]) | {steps}
    for old in complete:
        if old not in kept:
            for path in (folder / f"replay_buffer_{old}_steps.pkl", *_best_snapshot_paths(folder, old)):
                path.unlink(missing_ok=True)
    return Checkpoint(steps, model_path, buffer_path, norm_path if has_norm else None)


def _restore_records(run_dir: Path, steps: int) -> None:
    """Make the run's records those of checkpoint ``steps``: ``summary.csv`` rows after it are dropped, checkpoint
    files of later steps (a checkpoint killed while being written, or one that did not load) are removed, and
    ``best.json`` / ``best_model.zip`` / ``vecnormalize.pkl`` go back to the checkpoint's copies (removed when it had
    no best model yet), so that nothing from a discarded stretch of training remains."""
    for path in (run_dir / "checkpoints").glob("*_steps.*"):
        match = _CHECKPOINT_FILE.match(path.name)
        if match is not None and int(match.group(1)) > steps:
            path.unlink()
    _truncate_tensorboard(run_dir / "tensorboard", steps)
    summary = run_dir / "summary.csv"
    if summary.is_file():
        with open(summary, newline="") as file:
            rows = [row for row in csv.DictReader(file) if _summary_steps(row) <= steps]
        _atomic(summary, lambda tmp: _write_summary(tmp, rows))
    best_json, best_zip, best_norm = _best_snapshot_paths(run_dir / "checkpoints", steps)
    if not best_json.is_file():
        return  # a checkpoint from before best-model copies were kept: leave the records as they are
    best = json.loads(best_json.read_text())
    for snapshot, name in ((best_zip, "best_model.zip"), (best_norm, "vecnormalize.pkl")):
        if best is not None and snapshot.is_file():
            _atomic(run_dir / name, lambda tmp, source=snapshot: _copy(source, tmp))
        else:
            (run_dir / name).unlink(missing_ok=True)
    if best is None:
        (run_dir / "best.json").unlink(missing_ok=True)
    else:
        _write_json(run_dir / "best.json", best)


def _truncate_tensorboard(folder: Path, steps: int) -> None:
    """Drop the tensorboard events of steps after ``steps`` from every event file under ``folder``, so that the
    resumed session's curves do not overlap the discarded stretch's. A file is rewritten (atomically) only if it
    has such events; a record a kill cut short ends the file's reading, as in tensorboard itself."""
    from tensorboard.backend.event_processing.event_file_loader import RawEventFileLoader
    from tensorboard.compat.proto.event_pb2 import Event
    from tensorboard.summary.writer.record_writer import RecordWriter

    for path in sorted(folder.rglob("events.out.tfevents.*")):
        records = list(RawEventFileLoader(str(path)).Load())
        kept = [record for record in records if Event.FromString(record).step <= steps]
        if len(kept) == len(records):
            continue

        # not through _atomic: its partial name would keep "tfevents", and tensorboard reads any such file
        tmp = path.with_name(f"{PARTIAL_PREFIX}tensorboard-rewrite")
        with open(tmp, "wb") as file:
            writer = RecordWriter(file)
            for record in kept:
                writer.write(record)
        _fsync(tmp)
        os.replace(tmp, path)
        _fsync(path.parent)


def _summary_steps(row: dict[str, str | None]) -> float:
    """A ``summary.csv`` row's step count; infinite for a row a kill cut short (it is dropped with the stretch)."""
    try:
        complete = row.get(SUMMARY_FIELDS[-1]) is not None
        return int(row["timesteps"] or "") if complete else math.inf
    except (KeyError, ValueError):
        return math.inf


def _copy(source: Path, target: Path) -> None:
    import shutil

    shutil.copyfile(source, target)


def _save_vecnormalize(model: Any, path: Path) -> bool:
    vec_normalize = model.get_vec_normalize_env()
    if vec_normalize is None:
        return False
    _atomic(path, vec_normalize.save)
    return True


def _mean(values: Sequence[float]) -> float | None:
    return float(np.mean(values)) if len(values) else None


def _fmt(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def _write_summary(path: Path, rows: Sequence[dict[str, Any]]) -> None:
    with open(path, "w", newline="") as file:
        writer = csv.DictWriter(file, fieldnames=SUMMARY_FIELDS)
        writer.writeheader()
        writer.writerows(rows)


def _append_summary(path: Path, row: dict[str, Any]) -> None:
    new = not path.is_file()
    if not new:
        with open(path, newline="") as file:
            reader = csv.DictReader(file)
            if tuple(reader.fieldnames or ()) != SUMMARY_FIELDS:  # a run from before a column was added
                rows = list(reader)
                _atomic(path, lambda tmp: _write_summary(tmp, rows))
    with open(path, "a", newline="") as file:
        writer = csv.DictWriter(file, fieldnames=SUMMARY_FIELDS)
        if new:
            writer.writeheader()
        writer.writerow({key: "" if row.get(key) is None else row[key] for key in SUMMARY_FIELDS})


@contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """Turn SIGTERM into ``KeyboardInterrupt`` (so a killed run writes its checkpoint), restored afterwards."""

    def handler(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt(f"signal {signum}")

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _write_json(path: Path, data: Any) -> None:
    _atomic(path, lambda tmp: tmp.write_text(json.dumps(data, indent=2)))


def _write_run_json(run_dir: Path, data: dict[str, Any]) -> None:
    _write_json(run_dir / "run.json", data)


def _check_int(name: str, value: Any, low: int) -> None:
    if value is not None and (not isinstance(value, int) or isinstance(value, bool) or value < low):
        raise ConfigError(f"{name} must be an int >= {low}, got {value!r}")


def _learn(
    model: Any,
    run_dir: Path,
    run: dict[str, Any],
    run_config: RunConfig,
    best: dict[str, Any] | None,
    progress_bar: bool,
    reset_num_timesteps: bool,
) -> TrainResult:
    episode_cb, eval_cb_class, checkpoint_cb_class = _callback_classes()
    callbacks = [episode_cb()]
    eval_cb = None
    if run["eval_freq"] > 0:
        scenarios = {c: eval_scenario(run_config, c) for c in eval_conditions(run, run_config)}
        _, reward, evader = next(iter(scenarios.values()))
        configs = {c: config for c, (config, _, _) in scenarios.items()}
        eval_cb = eval_cb_class(
            run_dir,
            configs,
            reward,
            evader,
            run["eval_freq"],
            run["eval_episodes"],
            run["eval_seed"],
            best,
            run.get("stop_at_capture_rate"),
        )
        callbacks.append(eval_cb)
    save_interval_s = float(run.get("save_interval_s", DEFAULT_SAVE_INTERVAL_S))
    callbacks.append(checkpoint_cb_class(run_dir, run["save_freq"], save_interval_s))
    callbacks += build_callbacks(run_config.hyperparams.get("callback"))
    remaining = run_config.n_timesteps - (0 if reset_num_timesteps else int(model.num_timesteps))
    interrupted = False
    with _sigterm_as_interrupt():
        try:
            model.learn(
                remaining,
                callback=callbacks,
                tb_log_name=TB_LOG_NAME,
                reset_num_timesteps=reset_num_timesteps,
                progress_bar=progress_bar,
            )
        except KeyboardInterrupt:
            interrupted = True
    checkpoint = save_checkpoint(model, run_dir)
    final = None
    if not interrupted:
        final = run_dir / "final_model.zip"
        _atomic(final, model.save)
        _save_vecnormalize(model, run_dir / "vecnormalize_final.pkl")
    run["sessions"][-1].update(
        {"ended": dt.datetime.now().isoformat(timespec="seconds"), "num_timesteps": checkpoint.steps}
    )
    run["sessions"][-1]["status"] = "interrupted" if interrupted else "finished"
    if eval_cb is not None and eval_cb.stopped_at is not None:
        run["sessions"][-1]["stopped_at_capture_rate"] = eval_cb.stopped_at
    _write_run_json(run_dir, run)
    model.env.close()
    return TrainResult(run_dir, checkpoint.steps, interrupted, final, eval_cb.best if eval_cb else best)


def _record_scenario(model: Any) -> None:
    """Record the training env's scenario on the model (:func:`~sb3_maddpg.application.policies.record_env_scenario`),
    saved with every zip, so that a model handed over without config.yml still knows its observation, base and
    normalisation."""
    if not record_env_scenario(model):
        raise RuntimeError("the training env reports no pursuit_evasion_scenario")


def _new_model(run_config: RunConfig, seed: int, device: str, verbose: int, run_dir: Path) -> Any:
    """A fresh MADDPG for the entry, seeded, with its training env and warm-up policy (creates no files)."""
    import torch as th
    from stable_baselines3.common.utils import set_random_seed

    env = make_train_env(run_config, seed)
    policy, kwargs = build_model_kwargs(run_config.hyperparams, int(np.prod(env.action_space.shape)))
    set_random_seed(seed)
    th.set_num_threads(1)
    model = MADDPG(
        policy,
        env,
        seed=seed,
        verbose=verbose,
        device=device,
        tensorboard_log=str(run_dir / "tensorboard"),
        **kwargs,
    )
    attach_warmup_policy(model, run_config)
    _record_scenario(model)
    return model


def start_training(options: TrainOptions) -> TrainResult:
    """Validate the config, create the run directory, train (see the module docstring)."""
    if options.config is None:
        raise ConfigError("train needs a CONFIG (zoo-format YAML) or --resume RUN_DIR")
    _check_int("--seed", options.seed, 0)
    _check_int("--n-timesteps", options.n_timesteps, 1)
    _check_int("--n-envs", options.n_envs, 1)
    _check_int("--eval-freq", options.eval_freq, 0)
    _check_int("--eval-episodes", options.eval_episodes, 1)
    _check_int("--save-freq", options.save_freq, 0)
    check_eval_conditions(options.eval_conditions)
    check_stop_at_capture_rate(options.stop_at_capture_rate)
    if not (isinstance(options.save_interval_s, int | float) and 0 <= options.save_interval_s < float("inf")):
        raise ConfigError(f"--save-interval-s must be a finite number >= 0, got {options.save_interval_s!r}")
    device = resolve_device(options.device)
    overrides = {"n_timesteps": options.n_timesteps, "n_envs": options.n_envs}
    run_config = load_run_config(options.config, options.env_id, overrides)
    name = options.name or f"{run_config.env_id}-seed{options.seed}"
    run_dir = Path(options.run_dir) if options.run_dir else new_run_dir(options.runs_root, name)
    if run_dir.exists() and any(run_dir.iterdir()):
        raise ConfigError(f"run directory {str(run_dir)!r} is not empty; use --resume {run_dir} to continue it")
    n = run_config.n_timesteps
    run = {
        "env_id": run_config.env_id,
        "config_source": str(options.config),
        "seed": options.seed,
        "n_timesteps": n,
        "eval_freq": default_eval_freq(n) if options.eval_freq is None else options.eval_freq,
        "eval_episodes": options.eval_episodes,
        "eval_seed": options.seed,
        "eval_conditions": list(options.eval_conditions or eval_conditions({}, run_config)),
        "stop_at_capture_rate": options.stop_at_capture_rate,
        "save_freq": default_save_freq(n) if options.save_freq is None else options.save_freq,
        "save_interval_s": options.save_interval_s,
        "device": options.device,
        "device_used": str(device),
        "versions": versions(),
        "sessions": [
            {"started": dt.datetime.now().isoformat(timespec="seconds"), "argv": options.argv, "from_steps": 0}
        ],
    }
    # before the run directory exists: a value MADDPG refuses leaves nothing behind
    model = _new_model(run_config, options.seed, options.device, options.verbose, run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    _atomic(run_dir / "config.yml", lambda tmp: tmp.write_text(run_config.to_yaml()))
    _write_run_json(run_dir, run)  # last: a directory with run.json and config.yml can always be resumed
    return _learn(model, run_dir, run, run_config, None, options.progress_bar, reset_num_timesteps=True)


def read_run_json(run_dir: str | Path) -> dict[str, Any]:
    """A run directory's ``run.json``.

    :param run_dir: the run directory.
    :raises FileNotFoundError: if it is not a run directory (the message says how to start it again).
    :raises ConfigError: if ``run.json`` is not the JSON object ``sb3-maddpg train`` writes.
    """
    run_dir = Path(run_dir)
    path = run_dir / "run.json"
    if not path.is_file() or not (run_dir / "config.yml").is_file():
        raise FileNotFoundError(
            f"{str(run_dir)!r} is not a run directory (no run.json and config.yml); a run killed while its directory "
            f"was created has trained nothing: start it again with sb3-maddpg train CONFIG --run-dir {run_dir} "
            "after removing the folder"
        )
    try:
        run = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{path}: not valid JSON ({exc})") from None
    required = {"env_id": str, "seed": int, "eval_freq": int, "eval_episodes": int, "save_freq": int, "sessions": list}
    if not isinstance(run, dict):
        raise ConfigError(f"{path}: expected a JSON object, got {type(run).__name__}")
    for key, kind in required.items():
        if not isinstance(run.get(key), kind):
            raise ConfigError(f"{path}: {key} must be {kind.__name__}, got {run.get(key)!r}")
    check_eval_conditions(run.get("eval_conditions"), f"{path}: eval_conditions")
    check_stop_at_capture_rate(run.get("stop_at_capture_rate"), f"{path}: stop_at_capture_rate")
    return run


def _mark_killed_session(run: dict[str, Any], steps: int) -> None:
    """A session with no status ended abnormally (SIGKILL, a crash, a power cut): say so, and from which step on
    its training was discarded."""
    last = run["sessions"][-1] if run["sessions"] else None
    if isinstance(last, dict) and "status" not in last:
        last.update({"status": "killed", "ended_abnormally": True, "discarded_after_steps": steps})


def _load_checkpoint(checkpoint: Checkpoint, run_config: RunConfig, device: str, seed: int, kwargs: dict) -> Any:
    """The model of a checkpoint with its replay buffer and its env (``VecNormalize`` statistics restored)."""
    from stable_baselines3.common.vec_env import VecNormalize

    env = make_train_env(run_config, seed)
    try:
        if isinstance(env, VecNormalize):
            if checkpoint.vecnormalize is None:
                raise FileNotFoundError(f"{checkpoint.model}: the run normalises but has no vecnormalize checkpoint")
            env = VecNormalize.load(str(checkpoint.vecnormalize), env.venv)
        model = MADDPG.load(checkpoint.model, env=env, device=device, **kwargs)
        model.load_replay_buffer(checkpoint.replay_buffer)
    except BaseException:
        env.close()
        raise
    return model


def resume_training(
    run_dir: str | Path,
    n_timesteps: int | None = None,
    progress_bar: bool = False,
    verbose: int | None = None,
    argv: Sequence[str] = (),
    stop_at_capture_rate: float | None | _KeepRunRate = KEEP_RUN_RATE,
) -> TrainResult:
    """Continue a run from its latest checkpoint (model and replay buffer), with ``reset_num_timesteps=False``.

    A newest checkpoint that does not load falls back to the previous one (with a warning); a run killed before
    its first checkpoint starts again from its ``config.yml`` and seed. The records are made those of the
    checkpoint first (see the module docstring).

    :param run_dir: the run directory.
    :param n_timesteps: a new total (to extend a finished run); default the run's.
    :param progress_bar: show SB3's progress bar.
    :param verbose: SB3 verbosity (default: the saved model's).
    :param argv: the command line, stored in ``run.json``.
    :param stop_at_capture_rate: a new stopping capture rate for the run (``None``: none, train the whole budget);
        default :data:`KEEP_RUN_RATE`, the run's own. A new rate is stored in ``run.json`` and in the session record.
    """
    import pickle
    import sys
    import zipfile

    import torch as th
    from stable_baselines3.common.utils import set_random_seed

    run_dir = Path(run_dir)
    run = read_run_json(run_dir)
    _check_int("--n-timesteps", n_timesteps, 1)
    new_rate = stop_at_capture_rate is not KEEP_RUN_RATE
    if new_rate:
        check_stop_at_capture_rate(stop_at_capture_rate)
        run["stop_at_capture_rate"] = stop_at_capture_rate  # written to run.json with the new session
    run_config = load_run_config(run_dir / "config.yml", run["env_id"], {"n_timesteps": n_timesteps})
    try:
        resolve_device(run.get("device", "auto"))
    except ValueError as exc:
        raise ConfigError(f"{run_dir / 'run.json'}: the run's {exc}") from None
    remove_partial_files(run_dir)
    complete = [c for c in list_checkpoints(run_dir) if c.replay_buffer is not None]
    session_changes = {"stop_at_capture_rate": stop_at_capture_rate} if new_rate else {}
    if not complete:
        return _restart(run_dir, run, run_config, progress_bar, verbose, argv, session_changes)
    if complete[-1].steps >= run_config.n_timesteps:
        raise ConfigError(
            f"{run_dir}: already at {complete[-1].steps} of n_timesteps={run_config.n_timesteps} steps; "
            "pass --n-timesteps to train longer"
        )
    if n_timesteps is not None:
        run["n_timesteps"] = n_timesteps
        _atomic(run_dir / "config.yml", lambda tmp: tmp.write_text(run_config.to_yaml()))
    # A continuation, not a replay: new starts, drawn from a seed that differs per session.
    session_seed = int(run["seed"]) + 1_000_003 * len(run["sessions"])
    kwargs: dict[str, Any] = {"tensorboard_log": str(run_dir / "tensorboard")}
    if verbose is not None:
        kwargs["verbose"] = verbose
    set_random_seed(session_seed)
    th.set_num_threads(1)
    # what SB3, torch, pickle and zipfile raise on a truncated or garbled file (SB3 asserts on an empty zip)
    broken = (OSError, EOFError, ValueError, RuntimeError, KeyError, AssertionError, pickle.UnpicklingError)
    broken += (zipfile.BadZipFile,)
    failures = []
    for checkpoint in reversed(complete):
        try:
            model = _load_checkpoint(checkpoint, run_config, run.get("device", "auto"), session_seed, kwargs)
            break
        except broken as exc:
            failures.append(f"{checkpoint.model.name} ({type(exc).__name__}: {' '.join(str(exc).split())[:200]})")
            print(f"warning: checkpoint {failures[-1]} does not load; trying the one before", file=sys.stderr)
    else:
        raise ConfigError(f"{run_dir}: no checkpoint loads: {'; '.join(failures)}")
    model.set_random_seed(session_seed)
    attach_warmup_policy(model, run_config)
    _record_scenario(model)
    _mark_killed_session(run, checkpoint.steps)
    _restore_records(run_dir, checkpoint.steps)
    run["sessions"].append(
        {
            "started": dt.datetime.now().isoformat(timespec="seconds"),
            "argv": list(argv),
            "from_steps": checkpoint.steps,
            "seed": session_seed,
            **session_changes,
        }
    )
    _write_run_json(run_dir, run)
    best_path = run_dir / "best.json"
    best = json.loads(best_path.read_text()) if best_path.is_file() else None
    return _learn(model, run_dir, run, run_config, best, progress_bar, reset_num_timesteps=False)


def _restart(
    run_dir: Path,
    run: dict[str, Any],
    run_config: RunConfig,
    progress_bar: bool,
    verbose: int | None,
    argv: Sequence[str],
    session_changes: Mapping[str, Any],
) -> TrainResult:
    """Start a run that was killed before its first checkpoint again, from step 0 with its own seed: it kept
    nothing worth continuing, and its records so far are removed. ``session_changes`` (e.g. a new
    ``stop_at_capture_rate``) go into the new session's record."""
    import shutil

    seed = int(run["seed"])
    model = _new_model(run_config, seed, run.get("device", "auto"), 0 if verbose is None else verbose, run_dir)
    _mark_killed_session(run, 0)
    for name in ("tensorboard", "checkpoints"):
        shutil.rmtree(run_dir / name, ignore_errors=True)
    for name in ("summary.csv", "best.json", "best_model.zip", "vecnormalize.pkl", "final_model.zip"):
        (run_dir / name).unlink(missing_ok=True)
    run["n_timesteps"] = run_config.n_timesteps
    run["sessions"].append(
        {
            "started": dt.datetime.now().isoformat(timespec="seconds"),
            "argv": list(argv),
            "from_steps": 0,
            "seed": seed,
            "restarted": "killed before its first checkpoint: started again from config.yml",
            **session_changes,
        }
    )
    _write_run_json(run_dir, run)
    return _learn(model, run_dir, run, run_config, None, progress_bar, reset_num_timesteps=True)
