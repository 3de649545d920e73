"""Pursuer policies behind one interface, so scripted baselines go wherever a trained model goes.

Every policy has ``act(observations, pursuer_poses, evader_pose, config) -> turns [B, N]`` (what the batched
evaluation and recording call) and SB3's ``predict(observation, state, episode_start, deterministic)`` (what
SB3's ``evaluate_policy``, a VecEnv loop or the zoo's ``enjoy`` call). The scripted ones read the poses; their
``predict`` decodes the poses from the observation (both the eq. 13 and the standard observation carry the
own pose and the evader's), so they also run on a plain ``PursuitEvasion-v0`` VecEnv.
"""

from __future__ import annotations

import pickle
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple, Protocol, runtime_checkable

import numpy as np

from pursuit_evasion.config import REWARD_KINDS, ArenaConfig
from pursuit_evasion.geometry import wrap_angle
from pursuit_evasion.observations import (
    N_INDEPENDENT_OBSERVATIONS,
    OBSERVATION_KINDS,
    check_observation,
    observation_dim,
)
from pursuit_evasion.registration import is_pursuit_evasion_id
from pursuit_evasion.scripted import (
    SCRIPTED_POLICIES,
    add_residual,
    check_base_policy,
    make_scripted_policy,
    with_base_turns,
)
from sb3_maddpg.application.config_checks import ConfigError
from sb3_maddpg.application.run_config import RunConfig, load_yaml, validate_env_kwargs
from sb3_maddpg.application.safe_loading import (
    load_policy_without_unpickling,
    load_vecnormalize_without_unpickling,
    read_model_data,
)
from sb3_maddpg.common.utils import resolve_device
from sb3_maddpg.maddpg import load_policy

__all__ = [
    "SCRIPTED_POLICY_NAMES",
    "ModelPursuerPolicy",
    "ObservationNormalizer",
    "PursuerPolicy",
    "ScriptedPursuerPolicy",
    "decode_poses",
    "infer_observation_kind",
    "run_config_path",
    "TrainedScenario",
    "trained_scenario",
    "scenario_of_entry",
    "SCENARIO_ATTRIBUTE",
    "record_env_scenario",
    "record_scenario",
    "recorded_scenario",
    "training_env_base",
    "load_pursuer_policy",
    "resolve_model_path",
]

#: Names accepted wherever a model path is.
SCRIPTED_POLICY_NAMES: tuple[str, ...] = tuple(sorted(SCRIPTED_POLICIES))


@runtime_checkable
class PursuerPolicy(Protocol):
    """What evaluation, recording and the deploy loop drive: ``name`` (for tables), ``observation`` (the
    observation kind the policy reads, :data:`~pursuit_evasion.observations.OBSERVATION_KINDS`, or ``None`` when it
    reads only poses), :meth:`check_pursuer_count` and :meth:`act`. Optionally ``reward``: the reward it was trained
    with, which evaluation then scores its returns with (a model's, from its run's ``config.yml``)."""

    name: str
    observation: str | None

    def check_pursuer_count(self, n_pursuers: int) -> None:
        """Raise ``ValueError`` if the policy cannot drive ``n_pursuers`` pursuers (checked before anything
        moves)."""
        ...

    def act(
        self, observations: np.ndarray, pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig
    ) -> np.ndarray:
        """Turn commands ``[B, N]`` in [-1, 1] from observations ``[B, N, obs_dim]`` and poses ``[B, N, 3]``,
        ``[B, 3]``."""
        ...


def infer_observation_kind(obs_dim: int, n_pursuers: int) -> str:
    """The observation kind (:data:`OBSERVATION_KINDS`) from a per-pursuer observation size (``"paper"`` 11,
    ``"standard"`` 3 + 3N, ``"body"`` 25, ``"pooled"`` 23, ``"relative"`` 16, ``"nearest"`` 17, ``"angular"`` 19,
    ``"neighbours"`` 12, ``"neighbours_speed"`` 13; with 3 pursuers size 12 is ``"standard"``, which
    ``"neighbours"`` then equals)."""
    matches = [kind for kind in OBSERVATION_KINDS if observation_dim(kind, n_pursuers) == obs_dim]
    if "standard" in matches and "neighbours" in matches:  # with 3 pursuers they are the same observation
        matches.remove("neighbours")
    if len(matches) != 1:
        sizes = {kind: observation_dim(kind, n_pursuers) for kind in OBSERVATION_KINDS}
        raise ValueError(
            f"cannot tell the observation kind of size {obs_dim} with {n_pursuers} pursuers; expected one of {sizes}"
        )
    return matches[0]


def decode_poses(observations: np.ndarray, config: ArenaConfig) -> tuple[np.ndarray, np.ndarray]:
    """Pursuer poses ``[B, N, 3]`` and evader pose ``[B, 3]`` from observations ``[B, N, obs_dim]`` of either kind
    (inverse of :func:`pursuit_evasion.observations.observe` on those fields; float32 precision)."""
    obs = np.asarray(observations, dtype=np.float64)
    if obs.ndim != 3:
        raise ValueError(f"observations must have shape [B, N, obs_dim], got {obs.shape}")
    radius = config.arena_radius
    pursuers = np.empty(obs.shape[:2] + (3,))
    pursuers[..., :2] = obs[..., 0:2] * radius
    kind = infer_observation_kind(obs.shape[2], obs.shape[1])
    if kind == "neighbours_speed":  # "neighbours" and the evader's speed as the last value
        obs, kind = obs[..., :-1], "neighbours"
    evader = np.empty((obs.shape[0], 3))
    if (
        kind in N_INDEPENDENT_OBSERVATIONS and kind != "neighbours"
    ):  # headings as cos/sin; the evader in pursuer 0's frame
        first = 12 if kind in ("nearest", "angular") else 4  # forward, left, cos and sin of its relative heading
        pursuers[..., 2] = np.arctan2(obs[..., 3], obs[..., 2])
        yaw = pursuers[:, 0, 2]
        forward, left = obs[:, 0, first] * config.max_distance, obs[:, 0, first + 1] * config.max_distance
        evader[:, 0] = pursuers[:, 0, 0] + np.cos(yaw) * forward - np.sin(yaw) * left
        evader[:, 1] = pursuers[:, 0, 1] + np.sin(yaw) * forward + np.cos(yaw) * left
        evader[:, 2] = wrap_angle(yaw + np.arctan2(obs[:, 0, first + 3], obs[:, 0, first + 2]))
        return pursuers, evader
    pursuers[..., 2] = obs[..., 2] * np.pi
    if kind == "paper":
        evader[:, :2] = obs[:, 0, 3:5] * radius
        evader[:, 2] = obs[:, 0, 5] * np.pi
        return pursuers, evader
    # standard and neighbours: the evader is the last "other" agent of pursuer 0, in its body frame scaled by 1 / (2R)
    forward, left, heading = obs[:, 0, -3] * config.max_distance, obs[:, 0, -2] * config.max_distance, obs[:, 0, -1]
    yaw = pursuers[:, 0, 2]
    evader[:, 0] = pursuers[:, 0, 0] + np.cos(yaw) * forward - np.sin(yaw) * left
    evader[:, 1] = pursuers[:, 0, 1] + np.sin(yaw) * forward + np.cos(yaw) * left
    evader[:, 2] = np.arctan2(np.sin(yaw + heading * np.pi), np.cos(yaw + heading * np.pi))
    return pursuers, evader


class ScriptedPursuerPolicy:
    """A scripted pursuer controller of :mod:`pursuit_evasion.scripted` as a policy.

    :param name: ``"pure_pursuit"`` (every pursuer turns toward the evader) or ``"encircle"`` (evenly spaced slots
        on a shrinking circle around the evader).
    :param config: the scenario :meth:`predict` steers in (turn rate, ``dt``, arena radius to decode the
        observation); :meth:`act` uses the config it is given.
    """

    observation: str | None = None
    reward: str | None = None  # trained with none: scored with the incircle reward by default

    def __init__(self, name: str, config: ArenaConfig | None = None) -> None:
        self.name = name
        self._fn = make_scripted_policy(name)
        self.config = config if config is not None else ArenaConfig()

    def check_pursuer_count(self, n_pursuers: int) -> None:
        """A scripted controller drives any number of pursuers (the scenario requires N >= 3)."""

    def act(
        self, observations: np.ndarray, pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig
    ) -> np.ndarray:
        """The controller's turns ``[B, N]`` for the poses (observations unused)."""
        return np.asarray(self._fn(pursuer_poses, evader_pose, config), dtype=np.float64)

    def predict(
        self,
        observation: np.ndarray,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]:
        """SB3-style: flat actions ``[B, N]`` (or ``[N]`` for one observation ``[N, obs_dim]``) from observations."""
        obs = np.asarray(observation)
        single = obs.ndim == 2
        batch = obs[None] if single else obs
        pursuers, evader = decode_poses(batch, self.config)
        actions = self.act(batch, pursuers, evader, self.config).astype(np.float32)
        return (actions[0] if single else actions), None

    def __repr__(self) -> str:
        return f"ScriptedPursuerPolicy({self.name!r})"


class ObservationNormalizer:
    """The observation part of saved ``VecNormalize`` statistics: ``clip((obs - mean) / sqrt(var + eps))``.

    :param mean: running mean of the observations.
    :param var: running variance.
    :param clip_obs: clipping bound.
    :param epsilon: added to the variance.
    """

    def __init__(self, mean: np.ndarray, var: np.ndarray, clip_obs: float, epsilon: float) -> None:
        self.mean = np.asarray(mean, dtype=np.float64)
        self.var = np.asarray(var, dtype=np.float64)
        self.clip_obs = float(clip_obs)
        self.epsilon = float(epsilon)

    def __call__(self, observations: np.ndarray) -> np.ndarray:
        normed = (np.asarray(observations, dtype=np.float64) - self.mean) / np.sqrt(self.var + self.epsilon)
        return np.clip(normed, -self.clip_obs, self.clip_obs).astype(np.float32)

    @classmethod
    def load(cls, path: str | Path, trust_model: bool = False) -> ObservationNormalizer | None:
        """From a ``vecnormalize.pkl`` written by ``VecNormalize.save``; ``None`` if it does not normalise
        observations.

        :param path: the pickle.
        :param trust_model: unpickle it fully (runs any code it carries); by default an unpickler restricted to
            ``VecNormalize``'s own classes reads it (:mod:`sb3_maddpg.application.safe_loading`).
        """

        if trust_model:
            with open(path, "rb") as file:
                vec_normalize = pickle.load(file)  # noqa: S301  (asked for: the caller trusts the file)
        else:
            vec_normalize = load_vecnormalize_without_unpickling(path)
        return cls.of(vec_normalize)

    @classmethod
    def of(cls, vec_normalize: Any) -> ObservationNormalizer | None:
        """The statistics of a ``VecNormalize`` as they are now (a loaded one, or a training model's
        ``get_vec_normalize_env()``); ``None`` for ``None`` or one that does not normalise observations."""
        if not getattr(vec_normalize, "norm_obs", False):
            return None
        rms = vec_normalize.obs_rms
        return cls(rms.mean, rms.var, vec_normalize.clip_obs, vec_normalize.epsilon)


class ModelPursuerPolicy:
    """A trained policy (an SB3 model or policy with ``predict``, e.g. ``MADDPGPolicy``), deterministic.

    :param policy: the model or policy; its ``observation_space`` is ``Box(N, obs_dim)``.
    :param name: label in result tables.
    :param normalizer: observation normalisation the model was trained with (``VecNormalize``), if any.
    :param observation: the observation kind the model was trained on (:meth:`load` reads it from the run's
        ``config.yml``, :func:`trained_scenario`); its size must be the model's. ``None``: told from the size
        (:func:`infer_observation_kind`). With 3 pursuers a shared actor without index on ``"standard"`` is read as
        ``"neighbours"`` (the same values), so that it drives any number of pursuers.
    :param reward: the reward the model was trained with (:meth:`load` reads it from the run's ``config.yml``,
        :func:`trained_scenario`): what evaluation scores its returns with by default
        (:func:`~sb3_maddpg.application.evaluation.default_reward`). ``None``: unknown.
    :param base_policy: for a residual policy, the scripted policy its actions are added to (its run's
        ``env_kwargs.base_policy``, :func:`trained_scenario`): :meth:`act` returns
        ``clip(base(poses) + actions, -1, 1)`` (:func:`~pursuit_evasion.scripted.residual_turns`); ``None``: the
        actions are the turns.
    :param observe_base: the actors also read each pursuer's base turn, appended to its observation
        (:func:`~pursuit_evasion.scripted.with_base_turns`, as the training env's ``observe_base`` did); the model's
        observation size is then the kind's plus one.
    """

    def __init__(
        self,
        policy: Any,
        name: str = "model",
        normalizer: ObservationNormalizer | None = None,
        observation: str | None = None,
        reward: str | None = None,
        base_policy: str | None = None,
        observe_base: bool = False,
    ) -> None:
        if reward is not None and reward not in REWARD_KINDS:
            raise ValueError(f"{name}: unknown reward {reward!r}; expected None or one of {list(REWARD_KINDS)}")
        try:
            check_base_policy(base_policy, observe_base)
        except ValueError as exc:
            raise ValueError(f"{name}: {exc}") from None
        self.base_policy = base_policy
        self.observe_base = bool(observe_base)
        space = getattr(policy, "observation_space", None)
        shape = getattr(space, "shape", None)
        if shape is None or len(shape) != 2:
            raise ValueError(f"the policy needs an observation_space of shape (N, obs_dim), got {space!r}")
        self.policy = policy
        self.name = name
        self.normalizer = normalizer
        self.n_pursuers = int(shape[0])
        kind_size = int(shape[1]) - self.observe_base  # the base turn is the last value
        if observation is None:
            observation = infer_observation_kind(kind_size, self.n_pursuers)
        elif observation_dim(observation, self.n_pursuers) != kind_size:
            size = observation_dim(observation, self.n_pursuers) + self.observe_base
            base = " plus the base turn" if self.observe_base else ""
            raise ValueError(
                f"{name}: observation {observation!r}{base} has {size} values per pursuer with {self.n_pursuers} "
                f"pursuers; the model reads {int(shape[1])}"
            )
        self.observation: str | None = observation
        self.reward = reward
        if self.observation == "standard" and self._shared_without_id and self.n_pursuers == 3:
            # With 3 pursuers "standard" is "neighbours" (the same values); reading it as "neighbours" lets the
            # shared actor drive any number of pursuers.
            self.observation = "neighbours"

    @classmethod
    def load(
        cls, path: str | Path, device: str = "cpu", name: str | None = None, trust_model: bool = False
    ) -> ModelPursuerPolicy:
        """Load only the policy of a MADDPG zip (no replay buffer), with ``vecnormalize.pkl`` statistics when
        they lie next to it.

        :param path: the model zip.
        :param device: torch device of the networks.
        :param name: label in result tables (default: from the path).
        :param trust_model: read the files by full unpickling (runs any code they carry); by default they are read
            without unpickling (:mod:`sb3_maddpg.application.safe_loading`), and a file that needs it is refused with
            :class:`~sb3_maddpg.application.safe_loading.UntrustedModelError`.
        """

        device = str(resolve_device(device))
        path = Path(path)
        policy = load_policy(path, device=device) if trust_model else load_policy_without_unpickling(path, device)
        stats = _find_vecnormalize(path)
        normalizer = ObservationNormalizer.load(stats, trust_model) if stats is not None else None
        record = read_model_data(path).get(SCENARIO_ATTRIBUTE)  # read once: the statistics' flag and the scenario
        if stats is None and isinstance(record, dict) and record.get("normalizes_observations") is True:
            warnings.warn(
                f"{path} was trained on normalised observations (VecNormalize) and no vecnormalize.pkl lies beside "
                "it: its actors read raw observations; put the run's vecnormalize.pkl next to the zip",
                stacklevel=2,
            )
        config_path = run_config_path(path)
        trained = trained_scenario(config_path) if config_path is not None else None
        trained_from_config = trained is not None
        try:
            recorded = _scenario_of_record(record, path)
        except ConfigError as exc:
            if not trained_from_config:
                raise
            warnings.warn(f"{exc}; reading it as {config_path} says", stacklevel=2)
            recorded = None
        if trained is None:  # handed over without its run's config.yml: what the zip itself records, if anything
            trained = recorded
        elif recorded is not None and recorded != trained:
            warnings.warn(
                f"{path} records {recorded._asdict()} but {config_path} beside it says {trained._asdict()}; "
                f"reading it as {config_path} says (is the zip in another run's folder?)",
                stacklevel=2,
            )
        observation, reward, base_policy, observe_base = trained or (None, None, None, False)
        try:
            return cls(
                policy,
                name=name or _model_label(path),
                normalizer=normalizer,
                observation=observation,
                reward=reward,
                base_policy=base_policy,
                observe_base=observe_base,
            )
        except ValueError as exc:
            if observation is None:
                raise
            source = f"{config_path} (the run of {path})" if trained_from_config else str(path)
            raise ValueError(f"{source}: {exc}") from None

    def act(
        self, observations: np.ndarray, pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig
    ) -> np.ndarray:
        """Deterministic turns ``[B, N]``; actor ``i`` sees only row ``i`` of the observations. A residual policy's
        actions are added to its base policy's turns (``base_policy``).

        A model whose pursuers share one actor (without an agent index) and read an N-independent observation
        (:data:`~pursuit_evasion.observations.N_INDEPENDENT_OBSERVATIONS`) drives any number of pursuers: that
        actor runs on every row.
        """
        base = None
        if self.base_policy is not None:
            base = make_scripted_policy(self.base_policy)(pursuer_poses, evader_pose, config)
            if self.observe_base:
                observations = with_base_turns(observations, base)
        if config.n_pursuers != self.n_pursuers:
            self.check_pursuer_count(config.n_pursuers)
            obs = np.asarray(observations, dtype=np.float32)
            if self.normalizer is not None:
                obs = self.normalizer(obs)
            rows = self.policy.agent_action(0, obs.reshape(-1, obs.shape[-1]))
            actions = np.asarray(rows, dtype=np.float64).reshape(obs.shape[0], obs.shape[1])
        else:
            flat, _ = self.predict(observations, deterministic=True)
            actions = np.asarray(flat, dtype=np.float64).reshape(observations.shape[0], self.n_pursuers)
        if base is None:
            return actions
        return add_residual(base, actions)

    def check_pursuer_count(self, n_pursuers: int) -> None:
        """Raise ``ValueError`` unless the model was trained with ``n_pursuers`` or :attr:`drives_any_number`, and,
        for another number, unless it reads raw observations (``VecNormalize`` keeps statistics per trained pursuer,
        which no other number of pursuers has)."""
        if n_pursuers == self.n_pursuers:
            return
        if not self.drives_any_number:
            raise ValueError(
                f"the model controls {self.n_pursuers} pursuers, the scenario has {n_pursuers} (only a shared "
                "actor without agent index on an N-independent observation, one of "
                f"{list(N_INDEPENDENT_OBSERVATIONS)}, drives another number)"
            )
        if self.normalizer is not None:
            raise ValueError(
                f"the model normalises its observations with VecNormalize statistics of shape "
                f"{self.normalizer.mean.shape}, one row per trained pursuer: it drives {self.n_pursuers} pursuers, "
                f"not {n_pursuers}"
            )

    @property
    def _shared_without_id(self) -> bool:
        """Whether one actor drives every pursuer without reading the pursuer's index."""
        actor = getattr(self.policy, "actor", None)
        return bool(getattr(actor, "share_parameters", False) and not getattr(actor, "id_dim", 1))

    @property
    def drives_any_number(self) -> bool:
        """Whether the model can drive a number of pursuers other than the one it was trained with."""
        return self._shared_without_id and self.observation in N_INDEPENDENT_OBSERVATIONS

    def predict(
        self,
        observation: np.ndarray,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """SB3's ``predict`` of the wrapped policy (which refuses a NaN or infinite observation), after the
        observation normalisation: the network's actions, for a residual policy the residual that the env adds to
        its base (:meth:`act` returns the turns)."""
        obs = np.asarray(observation, dtype=np.float32)
        if self.normalizer is not None:
            obs = self.normalizer(obs)
        return self.policy.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)

    def __repr__(self) -> str:
        base = f", base_policy={self.base_policy!r}" if self.base_policy is not None else ""
        base += ", observe_base=True" if self.observe_base else ""
        return f"ModelPursuerPolicy({self.name!r}, observation={self.observation!r}{base})"


def training_env_base(model: Any) -> tuple[str | None, bool]:
    """``(base_policy, observe_base)`` of the pursuit-evasion env a model trains in (a residual policy's scripted
    base, :mod:`pursuit_evasion.scripted`), for the callbacks that run the model being trained; ``(None, False)``
    for a model without such an env."""
    try:
        simulator = model.get_env().get_attr("simulator")[0]
    except (AttributeError, IndexError):  # no env, or not a pursuit-evasion front
        return None, False
    return getattr(simulator, "base_policy", None), bool(getattr(simulator, "observe_base", False))


def _model_label(path: Path) -> str:
    stem = path.stem
    return f"{path.parent.name}/{stem}" if stem in ("best_model", "final_model") and path.parent.name else stem


def run_config_path(model_path: str | Path) -> Path | None:
    """The ``config.yml`` of a model's run: beside the model (a run directory's ``best_model.zip`` and
    ``final_model.zip``, a ``trained_agents/`` folder), or one folder up for a model in ``checkpoints/``."""
    model_path = Path(model_path)
    beside = model_path.parent / "config.yml"
    if beside.is_file():
        return beside
    above = model_path.parent.parent / "config.yml"
    return above if model_path.parent.name == "checkpoints" and above.is_file() else None


class TrainedScenario(NamedTuple):
    """What a model's run trained with, as :func:`trained_scenario` reads it from the run's ``config.yml``."""

    observation: str
    reward: str
    base_policy: str | None
    observe_base: bool


def trained_scenario(config_path: str | Path) -> TrainedScenario | None:
    """The observation kind, the reward and the base policy of a residual policy that a run's ``config.yml``
    (:func:`run_config_path`) trained with: ``sb3-maddpg train`` writes it as ``{env id: {..., env_kwargs:
    {observation: ..., reward: ..., base_policy: ...}}}``, and ``trained_agents/`` ship it. Read with the run
    configuration's own reader and checked by its ``env_kwargs`` validator (:func:`scenario_of_entry`).

    :return: ``None`` for a file that is not one entry of a pursuit-evasion id in plain YAML (e.g. rl_zoo3's own,
        which it writes as a ``!!python/object/apply:collections.OrderedDict`` under ``<run>/<env id>/``): the
        kind is then told from the size, and the reward from the kind.
    :raises ConfigError: naming the file, for a file of that shape whose ``env_kwargs`` the validator refuses.
    """
    try:
        data = load_yaml(config_path)
    except ConfigError:
        return None
    if len(data) != 1 or not is_pursuit_evasion_id(next(iter(data))):
        return None
    ((env_id, entry),) = data.items()
    return scenario_of_entry(env_id, entry, str(config_path))


def scenario_of_entry(env_id: str, entry: Mapping[str, Any], source: str) -> TrainedScenario:
    """What a run's entry trains: the id's registered kwargs first (a ``PursuitEvasion-Standard-*`` id trains the
    standard reward), then the entry's ``env_kwargs``, checked by the run configuration's ``env_kwargs`` validator
    (:func:`~sb3_maddpg.application.run_config.validate_env_kwargs`); a missing reward is the env's default
    (``"encircle"``), a missing observation the reward's own
    (:func:`~pursuit_evasion.observations.check_observation`), a missing base policy ``None``.

    :param source: the entry's file, named in errors.
    :raises ConfigError: naming ``source``, for ``env_kwargs`` the validator refuses.
    """
    validate_env_kwargs(env_id, entry.get("env_kwargs"), source)
    env_kwargs = RunConfig(env_id=env_id, hyperparams=dict(entry), source=source).env_kwargs
    reward = env_kwargs.get("reward", "encircle")
    observation = check_observation(env_kwargs.get("observation"), reward)
    return TrainedScenario(
        observation, reward, env_kwargs.get("base_policy"), bool(env_kwargs.get("observe_base", False))
    )


#: The attribute of a model that ``sb3-maddpg train`` sets to its run's :class:`TrainedScenario` (as a dict): SB3
#: saves an instance's attributes into the zip's JSON ``data`` and restores them on load, so a model handed over
#: without its run's ``config.yml`` still says what it reads and, for a residual policy, what base it adds to.
SCENARIO_ATTRIBUTE = "pursuit_evasion_scenario"


def record_scenario(model: Any, scenario: TrainedScenario, normalizes_observations: bool = False) -> None:
    """Store ``scenario`` on ``model`` (:data:`SCENARIO_ATTRIBUTE`) as plain ``str`` / ``bool`` / ``None`` values,
    which SB3 writes into the zip as JSON (anything else it would pickle), with whether its training env normalises
    the observations (``VecNormalize``): loading such a zip without its ``vecnormalize.pkl`` then warns."""
    observation, reward, base_policy, observe_base = scenario
    record = {
        "observation": str(observation),
        "reward": str(reward),
        "base_policy": None if base_policy is None else str(base_policy),
        "observe_base": bool(observe_base),
        "normalizes_observations": bool(normalizes_observations),
    }
    setattr(model, SCENARIO_ATTRIBUTE, record)


def record_env_scenario(model: Any) -> bool:
    """:func:`record_scenario` of what ``model``'s env reports (every front's ``pursuit_evasion_scenario``, reached
    through ``VecEnv.get_attr``), and whether its env normalises the observations: how ``sb3-maddpg train`` and the
    zoo's :class:`~sb3_maddpg.zoo.ZooMADDPG` record a model's scenario. Returns ``False`` (nothing recorded) for a
    model without an env or on an env that is not a pursuit-evasion front."""
    env = model.get_env()
    if env is None or not env.has_attr("pursuit_evasion_scenario"):
        return False
    scenario = TrainedScenario(**env.get_attr("pursuit_evasion_scenario", indices=[0])[0])
    normalizes = ObservationNormalizer.of(model.get_vec_normalize_env()) is not None
    record_scenario(model, scenario, normalizes_observations=normalizes)
    return True


def recorded_scenario(model_path: str | Path) -> TrainedScenario | None:
    """The :class:`TrainedScenario` a model zip carries (:func:`record_scenario`), read from its JSON ``data``
    without unpickling; ``None`` for a zip without one (older models, rl_zoo3's, a model built by hand). A key the
    record lacks is the env's default (as in ``config.yml``); a key it does not know (a later version's) is ignored.

    :raises ConfigError: naming the zip, for a record that is not a JSON object, or one whose values the run
        configuration's ``env_kwargs`` validator refuses.
    """
    return _scenario_of_record(read_model_data(model_path).get(SCENARIO_ATTRIBUTE), model_path)


def _scenario_of_record(record: Any, model_path: str | Path) -> TrainedScenario | None:
    """:func:`recorded_scenario` of a record already read from the zip."""
    if record is None:
        return None
    if not isinstance(record, dict) or ":serialized:" in record:
        what = "a pickled object" if isinstance(record, dict) else type(record).__name__
        raise ConfigError(
            f"{model_path}: its {SCENARIO_ATTRIBUTE!r} record must be a JSON object with keys "
            f"{list(TrainedScenario._fields)}, got {what}"
        )
    env_kwargs = {key: record[key] for key in TrainedScenario._fields if record.get(key) is not None}
    return scenario_of_entry("PursuitEvasion-v0", {"env_kwargs": env_kwargs}, str(model_path))


def _find_vecnormalize(model_path: Path) -> Path | None:
    """The ``VecNormalize`` statistics of a model: its own file in a run directory (``sb3-maddpg train`` saves
    ``final_model.zip`` with ``vecnormalize_final.pkl``, ``checkpoints/model_<k>_steps.zip`` with
    ``vecnormalize_<k>_steps.pkl`` and ``checkpoints/best_model_<k>_steps.zip`` with
    ``best_vecnormalize_<k>_steps.pkl``), else ``vecnormalize.pkl`` beside it (``best_model.zip``,
    ``trained_agents/``), else rl-zoo's ``<run>/<env id>/vecnormalize.pkl``."""
    stem = model_path.stem
    own = "vecnormalize_final.pkl" if stem == "final_model" else None
    if stem.startswith("best_model_") and stem.endswith("_steps"):
        own = f"best_vecnormalize_{stem[len('best_model_') :]}.pkl"
    elif stem.startswith("model_") and stem.endswith("_steps"):
        own = f"vecnormalize_{stem[len('model_') :]}.pkl"
    if own is not None and (model_path.parent / own).is_file():
        return model_path.parent / own
    here = model_path.parent / "vecnormalize.pkl"
    if here.is_file():
        return here
    nested = sorted(model_path.parent.glob("*/vecnormalize.pkl"))  # rl-zoo layout: <run>/<env id>/vecnormalize.pkl
    return nested[0] if len(nested) == 1 else None


def resolve_model_path(model: str | Path) -> Path:
    """A model zip from a path: the zip itself, or a run directory's ``best_model.zip`` (else
    ``final_model.zip``)."""
    path = Path(model)
    if path.is_dir():
        for name in ("best_model.zip", "final_model.zip"):
            if (path / name).is_file():
                return path / name
        raise FileNotFoundError(f"run directory {str(path)!r} has neither best_model.zip nor final_model.zip")
    if path.is_file():
        return path
    if path.with_name(path.name + ".zip").is_file():
        return path.with_name(path.name + ".zip")
    raise FileNotFoundError(
        f"model {str(model)!r} does not exist; give a .zip, a run directory, or a scripted policy "
        f"{list(SCRIPTED_POLICY_NAMES)}"
    )


def load_pursuer_policy(
    model: str | Path, config: ArenaConfig | None = None, device: str = "cpu", trust_model: bool = False
) -> PursuerPolicy:
    """A policy from a scripted name (``"pure_pursuit"``, ``"encircle"``), a MADDPG zip or a run directory.

    :param model: the scripted name, the zip or the run directory (its ``best_model.zip``, else
        ``final_model.zip``).
    :param config: the scenario a scripted policy's ``predict`` steers in.
    :param device: torch device of a model's networks.
    :param trust_model: read a model by full unpickling (see :meth:`ModelPursuerPolicy.load`); default: without.
    """
    if isinstance(model, str) and model in SCRIPTED_POLICIES:
        return ScriptedPursuerPolicy(model, config)
    return ModelPursuerPolicy.load(resolve_model_path(model), device=device, trust_model=trust_model)
