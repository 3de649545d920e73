"""MADDPG hyper-parameter sweeps with Optuna through rl-baselines3-zoo (``python -m sb3_maddpg.zoo train --optimize``).

Needs the ``[zoo]`` extra (``rl_zoo3``, ``optuna``); a PostgreSQL storage needs the ``[sweeps]`` extra (``psycopg2``).

The zoo runs the study; this module adds what MADDPG needs to it:

* a **search space** (:data:`DEFAULT_SEARCH_SPACE`, replaceable per parameter from a YAML file with
  ``--search-space FILE``) and the **sampler** :func:`sample_maddpg_params`, registered in the zoo's
  ``HYPERPARAMS_SAMPLER`` table (with its converter in ``HYPERPARAMS_CONVERTER``, used by the zoo's ``--trial-id``);
* the **objective**: the capture rate of the zoo's periodic evaluation (:class:`CaptureRateTrialEvalCallback`, the
  zoo's ``TrialEvalCallback`` reporting the eval episodes' ``is_success`` rate instead of the mean reward), so the
  pruner compares capture rates;
* a **study storage** every worker process can share: by default a SQLite file in the zoo's log folder, or any
  database URL (PostgreSQL for workers on several machines). Workers record a heartbeat, so a worker that dies
  (``SIGKILL``, a lost machine) leaves its trial ``FAIL`` once the grace period has passed and the next trial any
  worker starts sees it, and the study goes on;
* after the worker's trials, the **best trial as a zoo-format YAML** (``<study>_best.yml``) that both
  ``sb3-maddpg train`` and the zoo train again, and the study's trials as CSV.

Bad input fails before any study is created (:func:`check_study_storage`, :func:`load_search_space`): an unreachable
database, a study of that name maximising something else (it exists with direction ``minimize``), an empty range.
"""

from __future__ import annotations

import copy
import csv
import math
import os
import socket
import time
import warnings
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import optuna
import yaml
from rl_zoo3.callbacks import TrialEvalCallback
from rl_zoo3.exp_manager import ExperimentManager
from rl_zoo3.hyperparams_opt import HYPERPARAMS_SAMPLER
from rl_zoo3.utils import ALGOS, get_callback_list
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

__all__ = [
    "DEFAULT_SEARCH_SPACE",
    "NOISE_CHOICES",
    "Parameter",
    "SweepError",
    "SweepOptions",
    "best_entry",
    "check_study_storage",
    "configure_sweep",
    "default_storage_url",
    "load_search_space",
    "open_storage",
    "register_maddpg_sampler",
    "sample_maddpg_params",
    "search_space_record",
    "suggest_entry",
]

#: Every worker of one study must agree on the direction: the capture rate is maximised.
DIRECTION = "maximize"
#: The exploration noises the sampler chooses from: ``paper-ou`` is the paper's OU process (``action_noise:
#: ornstein-uhlenbeck``, sigma 0.2), ``normal`` the zoo's Gaussian noise with a sampled ``noise_std``.
NOISE_CHOICES: tuple[str, ...] = ("paper-ou", "normal")


class SweepError(ValueError):
    """Bad sweep input (storage URL, study, search space): the message names the value."""


@dataclass(frozen=True)
class Parameter:
    """One searched hyper-parameter: a float or int range (``low`` to ``high``, ``log`` for a log-uniform draw) or a
    list of ``choices``.

    :param kind: ``"float"``, ``"int"`` or ``"categorical"``.
    :param low: smallest value of a range (``None`` for choices).
    :param high: largest value of a range (``None`` for choices).
    :param log: draw a range log-uniformly (needs ``low > 0``).
    :param choices: the values of a categorical parameter (``None`` for a range).
    """

    kind: str
    low: float | None = None
    high: float | None = None
    log: bool = False
    choices: tuple[Any, ...] | None = None

    def suggest(self, trial: Any, name: str) -> Any:
        """Draw this parameter for ``trial`` (an ``optuna.Trial`` or ``FixedTrial``) under ``name``."""
        if self.kind == "float":
            return trial.suggest_float(name, self.low, self.high, log=self.log)
        if self.kind == "int":
            return trial.suggest_int(name, int(self.low), int(self.high), log=self.log)
        return trial.suggest_categorical(name, list(self.choices))


def _layers(text: str) -> list[int]:
    """``"64-64"`` -> ``[64, 64]`` (layer sizes as a categorical choice Optuna can store)."""
    return [int(size) for size in text.split("-")]


def _is_layers(value: Any) -> bool:
    return isinstance(value, str) and all(part.isdigit() and int(part) > 0 for part in value.split("-"))


#: The default search space, around the paper's Table 1 values (``zoo_configs/maddpg.yml``). The replay ratio is
#: ``gradient_steps / (train_freq * n_envs)`` gradient steps per collected transition.
DEFAULT_SEARCH_SPACE: dict[str, Parameter] = {
    "learning_rate": Parameter("float", 1e-5, 1e-3, log=True),
    "critic_learning_rate": Parameter("float", 3e-5, 3e-3, log=True),
    "tau": Parameter("float", 1e-4, 0.05, log=True),
    "target_update_interval": Parameter("categorical", choices=(1, 10, 100)),
    "batch_size": Parameter("categorical", choices=(64, 128, 256, 512)),
    "train_freq": Parameter("int", 1, 4),
    "gradient_steps": Parameter("int", 1, 4),
    "noise": Parameter("categorical", choices=NOISE_CHOICES),
    "noise_std": Parameter("float", 0.05, 0.5),
    "actor_layers": Parameter("categorical", choices=("64-64", "128-128", "256-256")),
    "critic_layers": Parameter("categorical", choices=("256-128", "256-256", "400-300")),
    "share_actor": Parameter("categorical", choices=(False, True)),
    "share_critic": Parameter("categorical", choices=(False, True)),
}

#: Which values each categorical parameter may take (checked when a search-space file sets its choices).
_CHOICE_CHECKS: dict[str, tuple[str, Any]] = {
    "target_update_interval": ("ints >= 1", lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 1),
    "batch_size": ("ints >= 1", lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 1),
    "noise": (f"names in {list(NOISE_CHOICES)}", lambda v: v in NOISE_CHOICES),
    "actor_layers": ("layer sizes like '64-64'", _is_layers),
    "critic_layers": ("layer sizes like '256-128'", _is_layers),
    "share_actor": ("true or false", lambda v: isinstance(v, bool)),
    "share_critic": ("true or false", lambda v: isinstance(v, bool)),
}
#: Range parameters that may start at 0 (the others must be > 0): a noise_std of 0 is no noise.
_ZERO_ALLOWED: tuple[str, ...] = ("noise_std",)


def _parse_parameter(name: str, spec: Any, default: Parameter, source: str) -> Parameter:
    """Validate one search-space file entry against the parameter's kind (the one place ranges are checked)."""
    where = f"{source}: {name}"
    if not isinstance(spec, Mapping):
        raise SweepError(f"{where}: expected a mapping such as {{low: 1e-5, high: 1e-3}} or {{choices: [...]}}, "
                         f"got {spec!r}")  # fmt: skip
    if default.kind == "categorical":
        if set(spec) != {"choices"}:
            raise SweepError(f"{where}: a categorical parameter takes only 'choices', got keys {sorted(spec)}")
        choices = spec["choices"]
        if not isinstance(choices, list):
            raise SweepError(f"{where}: choices must be a list, got {choices!r}")
        if not choices:
            raise SweepError(f"{where}: choices [] is empty; give a non-empty list")
        accepted, check = _CHOICE_CHECKS[name]
        bad = [value for value in choices if not check(value)]
        if bad:
            raise SweepError(f"{where}: choices {bad} are not {accepted}")
        return Parameter("categorical", choices=tuple(choices))
    unknown = set(spec) - {"low", "high", "log"}
    if unknown or not {"low", "high"} <= set(spec):
        raise SweepError(f"{where}: a range takes 'low', 'high' and optionally 'log', got keys {sorted(spec)}")
    low, high, log = _yaml_float(spec["low"]), _yaml_float(spec["high"]), spec.get("log", default.log)
    number = int if default.kind == "int" else (int, float)
    for key, value in (("low", low), ("high", high)):
        if isinstance(value, bool) or not isinstance(value, number) or not math.isfinite(value):
            raise SweepError(f"{where}: {key} must be {'an int' if default.kind == 'int' else 'a number'}, "
                             f"got {value!r}")  # fmt: skip
    if low > high:
        raise SweepError(f"{where}: the range [{low}, {high}] is empty (low > high)")
    if not isinstance(log, bool):
        raise SweepError(f"{where}: log must be true or false, got {log!r}")
    if (log or name not in _ZERO_ALLOWED) and low <= 0:
        raise SweepError(f"{where}: low must be > 0{' for a log range' if log else ''}, got {low!r}")
    if low < 0:
        raise SweepError(f"{where}: low must be >= 0, got {low!r}")
    if name == "tau" and high > 1:
        raise SweepError(f"{where}: tau must be in (0, 1], got high {high!r}")
    return Parameter(default.kind, low, high, log=log)


def _yaml_float(value: Any) -> Any:
    """YAML 1.1 (PyYAML) reads ``1e-5`` without a dot as a string: take such a string as the number it spells."""
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def load_search_space(path: str | Path | None = None) -> dict[str, Parameter]:
    """The search space: :data:`DEFAULT_SEARCH_SPACE` with the parameters ``path`` (a YAML mapping of parameter name
    to ``{low, high[, log]}`` or ``{choices: [...]}``) replaces. A parameter with one choice (or ``low == high``) is
    fixed.

    :param path: the search-space YAML, or ``None`` for the default space.
    :raises SweepError: an unknown parameter, a bad or empty range or choice list (the message names the value).
    """
    space = dict(DEFAULT_SEARCH_SPACE)
    if path is None:
        return space
    path = Path(path)
    if not path.is_file():
        raise SweepError(f"search space file {str(path)!r} does not exist")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise SweepError(f"{path}: not valid YAML: {exc}") from exc
    if not isinstance(data, Mapping):
        raise SweepError(f"{path}: expected a mapping of parameter name -> range, got {type(data).__name__}")
    for name, spec in data.items():
        if name not in DEFAULT_SEARCH_SPACE:
            raise SweepError(f"{path}: unknown parameter {name!r}; accepted: {sorted(DEFAULT_SEARCH_SPACE)}")
        space[name] = _parse_parameter(name, spec, DEFAULT_SEARCH_SPACE[name], str(path))
    return space


def suggest_entry(trial: Any, space: Mapping[str, Parameter]) -> dict[str, Any]:
    """Draw one configuration and return it as zoo-format YAML keys (``policy_kwargs`` as an expression string).

    The same function turns a finished trial's ``params`` back into YAML (with ``optuna.trial.FixedTrial``), so the
    written best config is exactly what the trial trained.

    :param trial: an ``optuna.Trial`` (sampling) or ``optuna.trial.FixedTrial`` (replaying ``params``).
    :param space: the search space (:func:`load_search_space`).
    :return: the YAML keys this space sets.
    """
    entry: dict[str, Any] = {
        name: space[name].suggest(trial, name)
        for name in ("learning_rate", "critic_learning_rate", "tau", "target_update_interval", "batch_size")
    }
    entry["train_freq"] = space["train_freq"].suggest(trial, "train_freq")
    entry["gradient_steps"] = space["gradient_steps"].suggest(trial, "gradient_steps")
    # noise_std is drawn only for the Gaussian noise: the paper's OU process has its own sigma (Table 1)
    if space["noise"].suggest(trial, "noise") == "normal":
        entry.update(action_noise=None, noise_type="normal", noise_std=space["noise_std"].suggest(trial, "noise_std"))
    else:
        entry["action_noise"] = "ornstein-uhlenbeck"
    actor = _layers(space["actor_layers"].suggest(trial, "actor_layers"))
    critic = _layers(space["critic_layers"].suggest(trial, "critic_layers"))
    share_actor = space["share_actor"].suggest(trial, "share_actor")
    share_critic = space["share_critic"].suggest(trial, "share_critic")
    entry["policy_kwargs"] = (
        f"dict(net_arch=dict(pi={actor}, qf={critic}), share_actor={share_actor}, share_critic={share_critic})"
    )
    return entry


def best_entry(base_entry: Mapping[str, Any], sampled_entry: Mapping[str, Any]) -> dict[str, Any]:
    """The YAML entry of a trial: the base config with the sampled keys replacing its own. The sampled
    ``policy_kwargs`` keep the base's other options (``critic_action_layer`` ...), as the objective merges them.

    :param base_entry: the config entry the study started from (as read from the ``-conf`` YAML).
    :param sampled_entry: :func:`suggest_entry` of the trial.
    """
    entry = copy.deepcopy(dict(base_entry))
    if "noise_type" not in sampled_entry:  # the paper's OU noise: drop a base Gaussian noise
        entry.pop("noise_type", None)
        entry.pop("noise_std", None)
    for key, value in sampled_entry.items():
        if key == "policy_kwargs" and entry.get("policy_kwargs"):
            entry[key] = _merge_policy_kwargs(entry[key], value)
        elif value is None and key == "action_noise":
            entry.pop(key, None)  # the Gaussian noise comes from noise_type / noise_std
        else:
            entry[key] = value
    return entry


def _merge_policy_kwargs(base: Any, sampled: str) -> str:
    """The base ``policy_kwargs`` with the sampled keys replacing its own, as one expression string: written out
    flat when every base value is a plain literal, else as ``dict(BASE, **SAMPLED)`` (e.g. an ``nn.Tanh`` class)."""
    from sb3_maddpg.application.run_config import eval_expression

    base_kwargs = eval_expression(base, "policy_kwargs") if isinstance(base, str) else dict(base)
    merged = {**base_kwargs, **eval_expression(sampled, "sampled policy_kwargs")}
    if all(_is_literal(value) for value in merged.values()):
        return _render(merged)
    return f"dict({base if isinstance(base, str) else repr(dict(base))}, **{sampled})"


def _is_literal(value: Any) -> bool:
    if isinstance(value, Mapping):
        return all(isinstance(key, str) and _is_literal(item) for key, item in value.items())
    if isinstance(value, list | tuple):
        return all(_is_literal(item) for item in value)
    return value is None or isinstance(value, bool | int | float | str)


def _render(value: Any) -> str:
    """A literal as Python source, mappings as ``dict(key=value)`` (the zoo's style)."""
    if isinstance(value, Mapping):
        return "dict(" + ", ".join(f"{key}={_render(item)}" for key, item in value.items()) + ")"
    if isinstance(value, list):
        return "[" + ", ".join(_render(item) for item in value) + "]"
    return repr(value)


def sample_maddpg_params(trial: Any, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
    """The zoo's sampler interface (``HYPERPARAMS_SAMPLER["maddpg"]``): draw a configuration from the active search
    space (:func:`configure_sweep`) and return it as ``MADDPG`` keyword arguments (noise object, policy dict).

    :param trial: the Optuna trial.
    :param n_actions: size of the flat joint action (for the noise object).
    :param n_envs: number of arenas (unused: ``train_freq`` counts vectorised steps, see the replay ratio above).
    :param additional_args: the zoo's extra arguments (HER options; unused by MADDPG).
    """
    from sb3_maddpg.application.run_config import build_action_noise, eval_expression

    entry = suggest_entry(trial, SWEEP_OPTIONS.search_space)
    kwargs = {key: value for key, value in entry.items() if key not in ("noise_type", "noise_std")}
    kwargs["policy_kwargs"] = eval_expression(entry["policy_kwargs"], "sampled policy_kwargs")
    if "noise_type" in entry:
        kwargs["action_noise"] = build_action_noise(entry, n_actions)
    return kwargs


def convert_maddpg_params(params: Mapping[str, Any]) -> dict[str, Any]:
    """The zoo's converter interface (``HYPERPARAMS_CONVERTER["maddpg"]``, used by ``--trial-id``): a trial's
    ``params`` as zoo-format YAML keys.

    :param params: ``trial.params`` of a finished trial.
    """
    return suggest_entry(optuna.trial.FixedTrial(dict(params)), SWEEP_OPTIONS.search_space)


# --------------------------------------------------------------------------------------------------- storage


def default_storage_url(log_folder: str | Path, study_name: str) -> str:
    """The embedded default: ``sqlite:///<log_folder>/maddpg/<study_name>.db`` (absolute, so workers started from
    other directories share it).

    :param log_folder: the zoo's ``-f`` folder.
    :param study_name: the study name.
    """
    return f"sqlite:///{(Path(log_folder) / 'maddpg' / f'{study_name}.db').resolve()}"


def _masked(url: str) -> str:
    """``url`` with its password hidden (it is printed and stored in error messages)."""
    from sqlalchemy.engine import make_url

    try:
        return make_url(url).render_as_string(hide_password=True)
    except Exception:
        return url


def open_storage(url: str, heartbeat_interval: int = 60) -> Any:
    """An Optuna ``RDBStorage`` for ``url`` with worker heartbeats (a dead worker's trial becomes ``FAIL`` after
    ``2 * heartbeat_interval`` seconds without a heartbeat).

    :param url: a SQLAlchemy URL: ``sqlite:///path.db``, ``postgresql+psycopg2://user:password@host:5432/db`` ...
    :param heartbeat_interval: seconds between a running trial's heartbeats (>= 1).
    :raises SweepError: the URL is malformed, its driver is missing, or the database cannot be reached.
    """
    import sqlalchemy.exc

    if not isinstance(heartbeat_interval, int) or heartbeat_interval < 1:
        raise SweepError(f"heartbeat interval must be an int >= 1 (seconds), got {heartbeat_interval!r}")
    if url.startswith("sqlite:///"):
        Path(url.removeprefix("sqlite:///")).parent.mkdir(parents=True, exist_ok=True)
        # several workers write one file: wait for its lock instead of failing with "database is locked"
        engine_kwargs: dict[str, Any] = {"connect_args": {"timeout": 60}}
    elif url.startswith("postgresql"):
        engine_kwargs = {"pool_pre_ping": True, "connect_args": {"connect_timeout": 10}}
    else:
        engine_kwargs = {"pool_pre_ping": True}
    for attempt in range(3):
        try:
            with warnings.catch_warnings():  # Optuna marks the heartbeat arguments experimental
                warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
                return optuna.storages.RDBStorage(
                    url,
                    engine_kwargs=engine_kwargs,
                    heartbeat_interval=heartbeat_interval,
                    grace_period=2 * heartbeat_interval,
                )
        except (sqlalchemy.exc.IntegrityError, sqlalchemy.exc.ProgrammingError, sqlalchemy.exc.OperationalError) as exc:
            # workers started together race to create Optuna's tables in a new database: the loser retries
            # (PostgreSQL says IntegrityError / ProgrammingError, SQLite "OperationalError: table ... already exists")
            creating = not isinstance(exc, sqlalchemy.exc.OperationalError) or "already exists" in str(exc)
            if not creating or attempt == 2:
                reason = str(getattr(exc, "orig", None) or exc).strip().splitlines()[0]
                raise SweepError(
                    f"cannot open the study storage {_masked(url)}: {type(exc).__name__}: {reason}"
                ) from None
            time.sleep(1.0)
        except ImportError:
            raise SweepError(f"cannot open the study storage {_masked(url)}: {_missing_driver(url)}") from None
        except (sqlalchemy.exc.SQLAlchemyError, ValueError) as exc:
            reason = str(getattr(exc, "orig", None) or exc).strip().splitlines()[0]
            raise SweepError(f"cannot open the study storage {_masked(url)}: {type(exc).__name__}: {reason}") from None
    raise AssertionError("unreachable")


def _missing_driver(url: str) -> str:
    """Which database driver ``url`` needs and lacks (Optuna's own message does not say)."""
    from sqlalchemy.engine import make_url

    try:
        make_url(url).get_dialect().import_dbapi()
    except ImportError as exc:
        hint = " (PostgreSQL: a postgresql+psycopg2:// URL with the [sweeps] extra)" if "postgres" in url else ""
        return f"its database driver is not installed: {exc}{hint}"
    except Exception as exc:  # an unknown dialect or driver name
        return f"its database driver cannot be loaded: {type(exc).__name__}: {exc}"
    return "its database driver cannot be imported"


def search_space_record(space: Mapping[str, Parameter]) -> dict[str, dict[str, Any]]:
    """``space`` as plain data (stored in the study's ``search_space`` user attribute, compared when a worker joins).

    :param space: the search space.
    """
    return {
        name: {"kind": p.kind, "low": p.low, "high": p.high, "log": p.log,
               "choices": None if p.choices is None else list(p.choices)}
        for name, p in sorted(space.items())
    }  # fmt: skip


def check_study_storage(
    url: str, study_name: str, heartbeat_interval: int = 60, search_space: Mapping[str, Parameter] | None = None
) -> Any:
    """Open ``url`` and check that study ``study_name``, if it exists, maximises (the capture rate) and was started
    with the same search space; creates no study.

    :param url: the storage URL.
    :param study_name: the study name.
    :param heartbeat_interval: see :func:`open_storage`.
    :param search_space: this worker's search space (``None``: not compared).
    :return: the opened storage.
    :raises SweepError: see :func:`open_storage`; the study exists with another direction, or with another search
        space (the message names the parameters that differ).
    """
    if not study_name:
        raise SweepError(f"study name must be a non-empty string, got {study_name!r}")
    storage = open_storage(url, heartbeat_interval)
    try:
        study_id = storage.get_study_id_from_name(study_name)
    except KeyError:
        return storage  # a new study: the zoo creates it
    directions = [direction.name.lower() for direction in storage.get_study_directions(study_id)]
    if directions != [DIRECTION]:
        raise SweepError(
            f"study {study_name!r} in {_masked(url)} exists with direction {', '.join(directions)}; the capture-rate "
            f"objective needs {DIRECTION}: choose another --study-name (or delete that study with "
            f"`optuna delete-study --study-name {study_name} --storage URL`)"
        )
    recorded = storage.get_study_user_attrs(study_id).get("search_space")
    if search_space is not None and recorded is not None:
        ours = search_space_record(search_space)
        differ = sorted(name for name in set(ours) | set(recorded) if ours.get(name) != recorded.get(name))
        if differ:
            raise SweepError(
                f"study {study_name!r} in {_masked(url)} was started with another search space: {', '.join(differ)} "
                f"differ (the study's: {', '.join(f'{n}={recorded.get(n)}' for n in differ)}); every worker of a "
                "study needs the same --search-space"
            )
    return storage


# --------------------------------------------------------------------------------------------------- the zoo side


@dataclass
class SweepOptions:
    """What ``python -m sb3_maddpg.zoo train --optimize`` adds to the zoo's arguments.

    :param search_space: the search space (:func:`load_search_space`).
    :param heartbeat_interval: seconds between worker heartbeats (see :func:`open_storage`).
    """

    search_space: dict[str, Parameter]
    heartbeat_interval: int = 60


#: The options of this process's sweep (the zoo's sampler interface has no room for them).
SWEEP_OPTIONS = SweepOptions(search_space=dict(DEFAULT_SEARCH_SPACE))


def configure_sweep(options: SweepOptions) -> None:
    """Set this process's sweep options (search space, heartbeat) before the zoo starts.

    :param options: the options.
    """
    global SWEEP_OPTIONS
    SWEEP_OPTIONS = options


def register_maddpg_sampler() -> None:
    """Register :func:`sample_maddpg_params` and :func:`convert_maddpg_params` in the zoo's tables and make the zoo's
    ``train`` use :class:`MADDPGExperimentManager` (after :func:`sb3_maddpg.zoo.register_maddpg`)."""
    import rl_zoo3.hyperparams_opt
    import rl_zoo3.train

    rl_zoo3.hyperparams_opt.HYPERPARAMS_SAMPLER["maddpg"] = sample_maddpg_params
    rl_zoo3.hyperparams_opt.HYPERPARAMS_CONVERTER["maddpg"] = convert_maddpg_params
    rl_zoo3.train.ExperimentManager = MADDPGExperimentManager


class CaptureRateTrialEvalCallback(TrialEvalCallback):
    """The zoo's ``TrialEvalCallback`` with the capture rate (the share of evaluation episodes ending with
    ``info["is_success"]``) as the value reported to the trial, so the pruner compares capture rates; the objective
    returns ``last_capture_rate``. Arguments as the zoo's: ``eval_env, trial, n_eval_episodes, eval_freq,
    deterministic, verbose, best_model_save_path, log_path``."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.last_capture_rate: float | None = None

    def _on_step(self) -> bool:
        if self.eval_freq > 0 and self.n_calls % self.eval_freq == 0:
            continue_training = EvalCallback._on_step(self)  # evaluates and fills _is_success_buffer
            if not self._is_success_buffer:
                raise RuntimeError("the evaluation env reported no info['is_success'] at episode end")
            self.last_capture_rate = float(np.mean(self._is_success_buffer))
            self.eval_idx += 1
            self.trial.report(self.last_capture_rate, self.eval_idx)
            if self.trial.should_prune():
                self.is_pruned = True
                return False
            return continue_training
        return True


class MADDPGExperimentManager(ExperimentManager):
    """The zoo's ``ExperimentManager``; for ``--algo maddpg --optimize`` its objective is the capture rate and
    its study lives in a shared storage with worker heartbeats. Other algorithms run the zoo's own code."""

    def read_hyperparameters(self) -> tuple[dict[str, Any], dict[str, Any]]:
        hyperparams, saved = super().read_hyperparameters()
        self.base_entry = copy.deepcopy(dict(saved))  # the YAML entry, before the zoo builds objects from it
        return hyperparams, saved

    def _create_sampler(self, sampler_method: str) -> optuna.samplers.BaseSampler:
        if self.algo != "maddpg":
            return super()._create_sampler(sampler_method)
        # workers started with the same --seed must not draw the same configurations: mix in the worker's identity
        zoo_seed, self.seed = self.seed, worker_seed(self.seed)
        try:
            return super()._create_sampler(sampler_method)
        finally:
            self.seed = zoo_seed

    def objective(self, trial: optuna.Trial) -> float:
        if self.algo != "maddpg":
            return super().objective(trial)
        # which worker ran it (a killed worker's FAIL trial is found by this) and the trial's seed
        trial.set_user_attr("worker", f"{socket.gethostname()}:{os.getpid()}")
        seed = self.seed + trial.number
        trial.set_user_attr("seed", seed)
        kwargs = self._hyperparams.copy()
        sampled = HYPERPARAMS_SAMPLER[self.algo](trial, self.n_actions, self.n_envs, {})
        sampled["policy_kwargs"] = {**(kwargs.get("policy_kwargs") or {}), **sampled["policy_kwargs"]}
        kwargs.update(sampled)
        env = self.create_envs(self.n_envs, no_log=True)
        eval_env = self.create_envs(n_envs=self.n_eval_envs, eval_env=True)
        try:
            model = ALGOS[self.algo](
                env=env, tensorboard_log=None, seed=seed, verbose=min(self.verbose, 1) if self.verbose >= 2 else 0,
                device=self.device, **kwargs,
            )  # fmt: skip
        except ValueError as exc:  # a combination the model refuses (e.g. a critic too shallow for its options)
            env.close()
            eval_env.close()
            raise optuna.exceptions.TrialPruned(str(exc)) from exc
        # n_evaluations evaluations over the trial; the eval callback counts vectorised steps
        eval_freq = max(self.n_timesteps // self.n_evaluations // self.n_envs, 1)
        path = None if self.optimization_log_path is None else os.path.join(
            self.optimization_log_path, f"trial_{trial.number}"
        )  # fmt: skip
        eval_callback = CaptureRateTrialEvalCallback(
            eval_env, trial, n_eval_episodes=self.n_eval_episodes, eval_freq=eval_freq,
            deterministic=self.deterministic_eval, best_model_save_path=path, log_path=path,
        )  # fmt: skip
        callbacks: list[BaseCallback] = [*get_callback_list({"callback": self.specified_callbacks}), eval_callback]
        try:
            model.learn(self.n_timesteps, callback=callbacks)
        except (AssertionError, ValueError) as exc:  # diverged (NaN): prune, as the zoo does
            raise optuna.exceptions.TrialPruned(str(exc)) from exc
        finally:
            env.close()
            eval_env.close()
        if eval_callback.is_pruned:
            raise optuna.exceptions.TrialPruned()
        if eval_callback.last_capture_rate is None:
            raise RuntimeError(f"no evaluation ran in {self.n_timesteps} steps (eval every {eval_freq} steps)")
        return eval_callback.last_capture_rate

    def hyperparameters_optimization(self) -> None:
        if self.algo != "maddpg":
            return super().hyperparameters_optimization()
        # python -m sb3_maddpg.zoo fills both in; the defaults are for a caller of rl_zoo3.train itself
        self.study_name = self.study_name or f"maddpg-{self.env_name.gym_id}"
        self.storage = self.storage or default_storage_url(self.log_folder, self.study_name)
        storage = open_storage(self.storage, SWEEP_OPTIONS.heartbeat_interval)
        study = optuna.create_study(
            sampler=self._create_sampler(self.sampler),
            pruner=self._create_pruner(self.pruner),
            storage=storage,
            study_name=self.study_name,
            load_if_exists=True,
            direction=DIRECTION,
        )
        if "env_id" not in study.user_attrs:
            study.set_user_attr("env_id", self.env_name.gym_id)
            study.set_user_attr("base_entry", _yaml_safe(self.base_entry))
            study.set_user_attr("search_space", search_space_record(SWEEP_OPTIONS.search_space))
        try:
            if self.max_total_trials is not None:
                # count running trials too, or every worker would add its own trials past the total
                states = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED,
                          optuna.trial.TrialState.RUNNING)  # fmt: skip
                if len(study.get_trials(deepcopy=False, states=states)) < self.max_total_trials:
                    study.optimize(
                        self.objective, n_jobs=self.n_jobs, gc_after_trial=True,
                        callbacks=[optuna.study.MaxTrialsCallback(self.max_total_trials, states=states)],
                    )  # fmt: skip
            else:
                study.optimize(self.objective, n_jobs=self.n_jobs, n_trials=self.n_trials, gc_after_trial=True)
        except KeyboardInterrupt:
            pass
        self._write_results(study)

    def _write_results(self, study: optuna.Study) -> None:
        folder = Path(self.log_folder) / self.algo
        folder.mkdir(parents=True, exist_ok=True)
        trials_path = folder / f"{study.study_name}_trials.csv"
        write_trials_csv(study, trials_path)
        states = {state.name: 0 for state in optuna.trial.TrialState}
        for trial in study.get_trials(deepcopy=False):
            states[trial.state.name] += 1
        print(f"study {study.study_name}: " + ", ".join(f"{n} {s.lower()}" for s, n in states.items() if n))
        print(f"trials: {trials_path}")
        try:
            best = study.best_trial
        except ValueError:
            print("no completed trial yet: no best config")
            return
        entry = best_entry(self.base_entry, convert_maddpg_params(best.params))
        best_path = folder / f"{study.study_name}_best.yml"
        header = (
            f"# Best trial of study {study.study_name!r} ({_masked(self.storage)}): trial {best.number}, "
            f"capture rate {best.value:.3f} at the last evaluation of {self.n_timesteps} steps, seed "
            f"{best.user_attrs.get('seed')}\n"
            f"#   sb3-maddpg train {best_path} --env-id {self.env_name.gym_id}\n"
        )
        best_path.write_text(header + yaml.safe_dump({self.env_name.gym_id: _yaml_safe(entry)}, sort_keys=True))
        print(f"best trial {best.number}: capture rate {best.value:.3f}; config {best_path}")


def worker_seed(seed: int) -> int:
    """The sampler seed of this worker process: ``seed`` mixed with the host name and process id.

    :param seed: the zoo's ``--seed``.
    """
    identity = [int(seed) % 2**32, os.getpid(), zlib.crc32(socket.gethostname().encode())]
    return int(np.random.SeedSequence(identity).generate_state(1)[0])


def _yaml_safe(value: Any) -> Any:
    """Plain YAML types (the zoo's ``OrderedDict`` and tuples become dicts and lists)."""
    if isinstance(value, Mapping):
        return {str(key): _yaml_safe(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_yaml_safe(item) for item in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def write_trials_csv(study: Any, path: str | Path) -> Path:
    """One row per trial: number, state, value, worker, seed, start and end times, params (without pandas).

    :param study: the Optuna study.
    :param path: the CSV file to write.
    """
    trials = study.get_trials(deepcopy=False)
    names = sorted({name for trial in trials for name in trial.params})
    path = Path(path)
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["number", "state", "value", "worker", "seed", "datetime_start", "datetime_complete", *names])
        for trial in trials:
            writer.writerow([
                trial.number, trial.state.name, "" if trial.value is None else trial.value,
                trial.user_attrs.get("worker", ""), trial.user_attrs.get("seed", ""),
                trial.datetime_start or "", trial.datetime_complete or "",
                *(trial.params.get(name, "") for name in names),
            ])  # fmt: skip
    return path
