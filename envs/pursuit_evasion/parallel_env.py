"""PettingZoo front: one arena, each pursuer an agent ``pursuer_i`` with its own observation and reward."""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from pursuit_evasion.core import SimulatorFront, check_render_mode, make_simulator
from pursuit_evasion.env import TrailRecorder
from pursuit_evasion.evaders import EvaderFn

__all__ = ["PursuitEvasionParallelEnv"]


class PursuitEvasionParallelEnv(SimulatorFront, ParallelEnv):
    """PettingZoo ParallelEnv over the same simulator core as ``PursuitEvasion-v0``.

    Agents ``pursuer_0 .. pursuer_{N-1}``; each observes its own row of the observation (``Box(obs_dim,)``),
    acts with one turn command (``Box(1,)`` in [-1, 1]) and receives its own reward. ``state()`` is the global
    state: every agent's pose, x / R, y / R, yaw / pi, pursuers first then the evader.

    :param condition: Table 3 condition 1, 2 or 3 (evader speed and turn rate), or a mixture such as ``"3+1+2"``
        (arena ``b`` runs the ``b mod k``-th; a single arena the first).
    :param reward: ``"encircle"`` or ``"standard"``.
    :param n_pursuers: number of pursuers.
    :param n_boundary_points: virtual Voronoi sites on the arena circle.
    :param evader: evader name or callable.
    :param evader_training_scale: factor on the evader's max turn rate; with a mixture of conditions, one
        factor per entry (``"0.5+1+1"`` beside ``"3+1+1"``).
    :param render_mode: ``None``, ``"rgb_array"`` or ``"human"``.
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

    metadata = {
        "name": "pursuit_evasion_v0",
        "render_modes": ["human", "rgb_array"],
        "render_fps": 10,
        "is_parallelizable": True,
    }

    def __init__(
        self,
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
        check_render_mode(render_mode, self.metadata["render_modes"])
        self.simulator = make_simulator(
            condition,
            reward,
            n_pursuers,
            n_boundary_points,
            evader,
            evader_training_scale,
            1,
            observation,
            base_policy=base_policy,
            observe_base=observe_base,
            **config_overrides,
        )
        self.possible_agents = [f"pursuer_{i}" for i in range(self.config.n_pursuers)]
        self.agents: list[str] = []
        self.render_mode = render_mode
        self.state_space = spaces.Box(-1.0, 1.0, shape=(3 * (self.config.n_pursuers + 1),), dtype=np.float32)
        self._rng, _ = seeding.np_random(None)
        self._trails = TrailRecorder()
        self._circle = np.zeros(3)
        self._figure: Any = None

    @functools.cache  # noqa: B019 - PettingZoo's API test wants the same object every call
    def observation_space(self, agent: str) -> spaces.Box:
        index = self._index(agent)
        return spaces.Box(self.simulator.obs_low[index], self.simulator.obs_high[index], dtype=np.float32)

    @functools.cache  # noqa: B019
    def action_space(self, agent: str) -> spaces.Box:
        self._index(agent)
        return spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)

    def _index(self, agent: str) -> int:
        if agent not in self.possible_agents:
            raise ValueError(f"unknown agent {agent!r}; expected one of {self.possible_agents}")
        return self.possible_agents.index(agent)

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict, dict]:
        if seed is not None:
            self._rng, _ = seeding.np_random(seed)
        self.simulator.reset_arenas([0], [self._rng], [options])
        self.agents = list(self.possible_agents)
        circle = self.simulator.circle()
        self._circle = np.array([circle[0][0, 0], circle[0][0, 1], circle[1][0]])
        self._trails.reset()
        self._trails.add(self.simulator.pursuers[0], self.simulator.evader[0])
        obs = self.simulator.observe(circle)[0]
        return {a: obs[i] for i, a in enumerate(self.agents)}, {a: {} for a in self.agents}

    def step(self, actions: dict[str, np.ndarray]) -> tuple[dict, dict, dict, dict, dict]:
        if not self.agents:
            raise RuntimeError("step() called after the episode ended; call reset() first")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"actions missing for agents {missing}")
        turn = np.array([[float(np.asarray(actions[a]).reshape(-1)[0]) for a in self.possible_agents]])
        result = self.simulator.step(turn)
        self._circle = result.control_circle[0]
        self._trails.add(self.simulator.pursuers[0], self.simulator.evader[0])
        agents = self.agents
        obs = {a: result.observations[0, i] for i, a in enumerate(agents)}
        rewards = {a: float(result.rewards[0, i]) for i, a in enumerate(agents)}
        terminated = bool(result.terminated[0])
        truncated = bool(result.truncated[0])
        info = {"is_success": terminated, "control_circle": result.control_circle[0].copy()}
        infos = {a: dict(info) for a in agents}
        terminations = {a: terminated for a in agents}
        truncations = {a: truncated for a in agents}
        if terminated or truncated:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return obs, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        poses = np.concatenate([self.simulator.pursuers[0], self.simulator.evader[0][None]], axis=0)
        scale = np.array([self.config.arena_radius, self.config.arena_radius, np.pi])
        return (poses / scale).reshape(-1).astype(np.float32)

    def render(self) -> np.ndarray | None:
        from pursuit_evasion.rendering import draw_arena, render_rgb

        if self.render_mode is None:
            return None
        trails, evader_trail = self._trails.arrays()
        kwargs = {"circle": self._circle, "pursuer_trails": trails, "evader_trail": evader_trail}
        if self.render_mode == "rgb_array":
            return render_rgb(self.config, self.simulator.pursuers[0], self.simulator.evader[0], **kwargs)
        import matplotlib.pyplot as plt

        if self._figure is None:
            self._figure = plt.figure(figsize=(6, 6))
        self._figure.clf()
        draw_arena(
            self._figure.add_subplot(1, 1, 1),
            self.config,
            self.simulator.pursuers[0],
            self.simulator.evader[0],
            **kwargs,
        )
        plt.pause(1.0 / self.metadata["render_fps"])
        return None

    def close(self) -> None:
        if self._figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self._figure)
            self._figure = None
