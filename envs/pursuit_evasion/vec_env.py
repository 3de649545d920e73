"""SB3 VecEnv front: B arenas in one batched simulator call, with SB3's VecEnv semantics (auto-reset,
``terminal_observation``, ``TimeLimit.truncated``, Monitor-style ``episode`` info). Imports stable-baselines3,
so :mod:`pursuit_evasion` loads this module only on first use of ``PursuitEvasionVecEnv``."""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from pursuit_evasion.core import EPISODE_SECONDS_KEY, SimulatorFront, check_render_mode, make_simulator
from pursuit_evasion.env import TrailRecorder, make_spaces
from pursuit_evasion.evaders import EvaderFn

__all__ = ["PursuitEvasionVecEnv"]


class PursuitEvasionVecEnv(SimulatorFront, VecEnv):
    """``n_envs`` pursuit-evasion arenas stepped by one batched simulator.

    Arena i draws its starts from its own generator, seeded like a ``DummyVecEnv`` of single
    :class:`~pursuit_evasion.env.PursuitEvasionEnv` (``seed + i``), so both give the same trajectories.

    :param n_envs: number of arenas.
    :param seed: base seed (arena i gets ``seed + i``); ``None`` draws fresh entropy.
    :param condition: Table 3 condition 1, 2 or 3 (evader speed and turn rate), or a mixture such as ``"3+1+2"``
        (arena ``b`` runs the ``b mod k``-th; a single arena the first).
    :param reward: ``"encircle"`` or ``"standard"``.
    :param n_pursuers: number of pursuers.
    :param n_boundary_points: virtual Voronoi sites on the arena circle.
    :param evader: evader name or callable.
    :param evader_training_scale: factor on the evader's max turn rate; with a mixture of conditions, one
        factor per entry (``"0.5+1+1"`` beside ``"3+1+1"``).
    :param render_mode: ``None`` or ``"rgb_array"`` (renders arena 0 ... n-1 via ``get_images``).
    :param observation: ``"paper"`` (eq. 13), ``"standard"``, or one of the N-independent body-frame kinds
        ``"body"``, ``"pooled"``, ``"relative"``, ``"nearest"``, ``"angular"``, ``"neighbours"``, ``"neighbours_speed"``
        (:data:`~.observations.OBSERVATION_KINDS`);
        ``None``: the reward's own.
    :param base_policy: ``None`` (the actions are the turn commands), or a scripted pursuer policy
        (``"encircle"``, ``"pure_pursuit"``) whose turns the actions are added to: a residual policy, each pursuer
        turning at ``clip(base(poses) + action, -1, 1)`` (:func:`~.scripted.residual_turns`).
    :param observe_base: with ``base_policy``, each pursuer's observation ends with its base turn (one more value,
        in [-1, 1]).
    :param config_overrides: other :class:`~pursuit_evasion.config.ArenaConfig` fields.
    """

    def __init__(
        self,
        n_envs: int = 1,
        seed: int | None = None,
        condition: int | str | Sequence[int] = 1,
        reward: str = "encircle",
        n_pursuers: int = 3,
        n_boundary_points: int = 64,
        evader: str | EvaderFn = "voronoi",
        evader_training_scale: float | str | Sequence[float] = 1.0,
        render_mode: str | None = None,
        observation: str | None = None,
        base_policy: str | None = None,
        observe_base: bool = False,
        **config_overrides: Any,
    ) -> None:
        check_render_mode(render_mode, ["rgb_array"])
        self.simulator = make_simulator(
            condition,
            reward,
            n_pursuers,
            n_boundary_points,
            evader,
            evader_training_scale,
            n_envs,
            observation,
            base_policy=base_policy,
            observe_base=observe_base,
            **config_overrides,
        )
        observation_space, action_space = make_spaces(self.simulator)
        self.render_mode = render_mode
        self._attributes: dict[str, list[Any]] = {}
        super().__init__(n_envs, observation_space, action_space)
        self._rngs = [seeding.np_random(None if seed is None else seed + i)[0] for i in range(n_envs)]
        if seed is not None:
            self.seed(seed)
        self._actions = np.zeros((n_envs, self.config.n_pursuers))
        self._episode_return = np.zeros(n_envs)
        self._episode_length = np.zeros(n_envs, dtype=np.int64)
        self._start_time = time.time()
        self._trails = [TrailRecorder() for _ in range(n_envs)]
        self._circle = np.zeros((n_envs, 3))

    def _reset_arenas(self, indices: Sequence[int]) -> None:
        rngs = []
        for i in indices:
            if self._seeds[i] is not None:
                self._rngs[i] = seeding.np_random(self._seeds[i])[0]
            rngs.append(self._rngs[i])
        options = [self._options[i] or None for i in indices]
        self.simulator.reset_arenas(indices, rngs, options)
        for i in indices:
            self._episode_return[i] = 0.0
            self._episode_length[i] = 0
            if self.render_mode is not None:
                self._trails[i].reset()
                self._trails[i].add(self.simulator.pursuers[i], self.simulator.evader[i])

    def reset(self) -> VecEnvObs:
        self._reset_arenas(list(range(self.num_envs)))
        self._reset_seeds()
        self._reset_options()
        circle = self.simulator.circle()
        self._circle = np.concatenate([circle[0], circle[1][:, None]], axis=1)
        self.reset_infos = [
            {
                "pursuer_poses": self.simulator.pursuers[i].copy(),
                "evader_pose": self.simulator.evader[i].copy(),
                "control_circle": self._circle[i].copy(),
            }
            for i in range(self.num_envs)
        ]
        return self.simulator.observe(circle)

    def step_async(self, actions: np.ndarray) -> None:
        actions = np.asarray(actions, dtype=np.float64)
        expected = (self.num_envs, self.config.n_pursuers)
        if actions.size != self.num_envs * self.config.n_pursuers:
            raise ValueError(f"actions must have shape {expected} (or [n_envs * N]), got {actions.shape}")
        self._actions = actions.reshape(expected)

    def step_wait(self) -> VecEnvStepReturn:
        result = self.simulator.step(self._actions)
        team_reward = result.rewards.mean(axis=1)
        dones = result.terminated | result.truncated
        observations = result.observations
        self._episode_return += team_reward
        self._episode_length += 1
        self._circle = result.control_circle.copy()
        # Views, not copies: the simulator replaces its pose arrays every step, and only a done arena's row is
        # then overwritten in place by its reset, so only those rows are copied.
        pursuers, evader, circles = self.simulator.pursuers, self.simulator.evader, result.control_circle
        rewards, captured = result.rewards, self.simulator.captured.tolist()
        infos: list[dict[str, Any]] = [
            {
                "agent_rewards": rewards[i],
                "is_success": captured[i],
                "pursuer_poses": pursuers[i],
                "evader_pose": evader[i],
                "control_circle": circles[i],
            }
            for i in range(self.num_envs)
        ]
        if self.render_mode is not None:
            for i in range(self.num_envs):
                self._trails[i].add(pursuers[i], evader[i])
        for i in np.nonzero(dones)[0]:
            info = infos[i]
            info["pursuer_poses"], info["evader_pose"] = pursuers[i].copy(), evader[i].copy()
            info["control_circle"] = circles[i].copy()
            info["TimeLimit.truncated"] = bool(result.truncated[i] and not result.terminated[i])
            info[EPISODE_SECONDS_KEY] = self.simulator.elapsed_seconds(i)
            info["terminal_observation"] = observations[i].copy()
            info["episode"] = {
                "r": float(self._episode_return[i]),
                "l": int(self._episode_length[i]),
                "t": round(time.time() - self._start_time, 6),
            }
        done_indices = np.nonzero(dones)[0].tolist()
        if done_indices:
            self._reset_arenas(done_indices)
            circle = self.simulator.circle()
            fresh = self.simulator.observe(circle)
            observations[done_indices] = fresh[done_indices]
            for i in done_indices:
                self._circle[i] = [circle[0][i, 0], circle[0][i, 1], circle[1][i]]
        return observations, team_reward.astype(np.float32), dones, infos

    def close(self) -> None:
        return None

    def get_images(self) -> Sequence[np.ndarray | None]:
        if self.render_mode != "rgb_array":
            gym.logger.warn("get_images needs render_mode='rgb_array'")
            return [None] * self.num_envs
        from pursuit_evasion.rendering import render_rgb

        images = []
        for i in range(self.num_envs):
            trails, evader_trail = self._trails[i].arrays()
            images.append(
                render_rgb(
                    self.config,
                    self.simulator.pursuers[i],
                    self.simulator.evader[i],
                    circle=self._circle[i],
                    pursuer_trails=trails,
                    evader_trail=evader_trail,
                )
            )
        return images

    def _indices(self, indices: VecEnvIndices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """Attributes of the (shared) scenario: every arena has the same ``config``, spaces and
        ``render_mode`` (with a mixture of conditions ``config`` is the first condition's; each arena's evader
        speed and turn rate are in ``simulator.evader_ctx``); values stored with :meth:`set_attr` are per arena."""
        result = []
        for i in self._indices(indices):
            if attr_name in self._attributes:
                result.append(self._attributes[attr_name][i])
            elif attr_name in (
                "config",
                "render_mode",
                "observation_space",
                "action_space",
                "simulator",
                "pursuit_evasion_scenario",
            ):
                result.append(getattr(self, attr_name))
            else:
                raise AttributeError(f"PursuitEvasionVecEnv arenas have no attribute {attr_name!r}")
        return result

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        store = self._attributes.setdefault(attr_name, [None] * self.num_envs)
        for i in self._indices(indices):
            store[i] = value

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any
    ) -> list[Any]:
        if method_name == "render":
            return list(self.get_images())
        if method_name == "set_evader_training_scale":
            # One simulator holds every arena and the setter sets them all (per-condition scales are given at
            # construction), so indices must be all of them.
            if self._indices(indices) != list(range(self.num_envs)):
                raise ValueError(f"set_evader_training_scale applies to every arena at once, got indices={indices!r}")
            self.set_evader_training_scale(*method_args, **method_kwargs)
            return [None] * self.num_envs
        raise AttributeError(f"PursuitEvasionVecEnv arenas have no method {method_name!r}")

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def seed(self, seed: int | None = None) -> Sequence[None | int]:
        """Seed arena i with ``seed + i`` at the next reset (as SB3's VecEnvs do)."""
        if seed is None:
            seed = int(np.random.default_rng().integers(0, np.iinfo(np.uint32).max))
        self._seeds = [seed + idx for idx in range(self.num_envs)]
        return self._seeds

    def episode_starts(self) -> Iterable[bool]:
        """Whether each arena is at the first step of its episode."""
        return self.simulator.steps == 0
