"""Gymnasium front: ``PursuitEvasion-v0``, one arena, all pursuers in one flat action (the SB3 multi-agent
convention of this project: observation ``Box(N, obs_dim)``, action ``Box(N,)``, scalar team reward, per-agent
rewards in ``info["agent_rewards"]``)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from pursuit_evasion.core import (
    EPISODE_SECONDS_KEY,
    PursuitEvasionSimulator,
    SimulatorFront,
    check_render_mode,
    make_simulator,
)
from pursuit_evasion.evaders import EvaderFn

__all__ = ["PursuitEvasionEnv", "TrailRecorder", "make_spaces"]


def make_spaces(simulator: PursuitEvasionSimulator) -> tuple[spaces.Box, spaces.Box]:
    """Observation ``Box(N, obs_dim)`` and flat action ``Box(N,)`` in [-1, 1] of a simulator."""
    observation_space = spaces.Box(simulator.obs_low, simulator.obs_high, dtype=np.float32)
    n = simulator.config.n_pursuers
    return observation_space, spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float32)


class TrailRecorder:
    """Past positions of one arena's agents since its last reset, for drawing trails.

    :param max_length: number of positions kept.
    """

    def __init__(self, max_length: int = 400) -> None:
        self.max_length = max_length
        self.pursuers: list[np.ndarray] = []
        self.evader: list[np.ndarray] = []

    def reset(self) -> None:
        self.pursuers.clear()
        self.evader.clear()

    def add(self, pursuer_poses: np.ndarray, evader_pose: np.ndarray) -> None:
        self.pursuers.append(pursuer_poses[:, :2].copy())
        self.evader.append(evader_pose[:2].copy())
        del self.pursuers[: -self.max_length], self.evader[: -self.max_length]

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return np.array(self.pursuers), np.array(self.evader)


class PursuitEvasionEnv(SimulatorFront, gym.Env):
    """Pursuit-evasion in a circular arena (paper 3.3-3.6) for N pursuers against a scripted evader.

    :param condition: Table 3 condition 1, 2 or 3 (evader speed and turn rate), or a mixture such as ``"3+1+2"``
        (arena ``b`` runs the ``b mod k``-th; a single arena the first).
    :param reward: ``"encircle"`` (the paper's incircle reward and eq. 13 observation) or ``"standard"``
        (the baseline's distance reward and relative-pose observation).
    :param n_pursuers: number of pursuers N >= 3.
    :param n_boundary_points: virtual Voronoi sites on the arena circle for the evader.
    :param evader: registered evader name (``"voronoi"``, ``"area_gradient"``, ``"flee"``, ``"static"``) or a
        callable ``(evader_pose [B,3], pursuer_poses [B,N,3], ctx) -> turn [B]``.
    :param evader_training_scale: factor on the evader's max turn rate (0.5 = the paper's training curriculum);
        with a mixture of conditions, one factor per entry (``"0.5+1+1"`` beside ``"3+1+1"``).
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
    :param config_overrides: any other :class:`~pursuit_evasion.config.ArenaConfig` field (explicit speeds,
        ``max_steps``, reward constants ...).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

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
        self.observation_space, self.action_space = make_spaces(self.simulator)
        self.render_mode = render_mode
        self.trails = TrailRecorder()
        self._circle = np.zeros(3)
        self._figure: Any = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self.simulator.reset_arenas([0], [self.np_random], [options])
        circle = self.simulator.circle()
        self._circle = np.array([circle[0][0, 0], circle[0][0, 1], circle[1][0]])
        self.trails.reset()
        self.trails.add(self.simulator.pursuers[0], self.simulator.evader[0])
        info = {
            "pursuer_poses": self.simulator.pursuers[0].copy(),
            "evader_pose": self.simulator.evader[0].copy(),
            "control_circle": self._circle.copy(),
        }
        if self.render_mode == "human":
            self.render()
        return self.simulator.observe(circle)[0], info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        action = np.asarray(action, dtype=np.float64).reshape(-1)
        if action.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {action.shape}")
        result = self.simulator.step(action[None, :])
        self._circle = result.control_circle[0]
        self.trails.add(self.simulator.pursuers[0], self.simulator.evader[0])
        info = self.simulator.info(0, result.rewards, result.control_circle)
        if result.terminated[0] or result.truncated[0]:
            info[EPISODE_SECONDS_KEY] = self.simulator.elapsed_seconds(0)
        if self.render_mode == "human":
            self.render()
        return (
            result.observations[0],
            float(result.rewards[0].mean()),
            bool(result.terminated[0]),
            bool(result.truncated[0]),
            info,
        )

    def render(self) -> np.ndarray | None:
        from pursuit_evasion.rendering import draw_arena, figure_to_rgb

        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        pursuer_trails, evader_trail = self.trails.arrays()
        kwargs = {
            "circle": self._circle,
            "pursuer_trails": pursuer_trails,
            "evader_trail": evader_trail,
            "title": f"t = {self.simulator.steps[0] * self.config.dt:.1f} s",
        }
        if self.render_mode == "rgb_array":
            from matplotlib.figure import Figure

            fig = Figure(figsize=(4.8, 4.8), dpi=100)
            ax = fig.add_axes((0.02, 0.02, 0.96, 0.92))
            draw_arena(ax, self.config, self.simulator.pursuers[0], self.simulator.evader[0], **kwargs)
            return figure_to_rgb(fig)
        import matplotlib.pyplot as plt

        if self._figure is None:
            self._figure = plt.figure(figsize=(6, 6))
        self._figure.clf()
        ax = self._figure.add_subplot(1, 1, 1)
        draw_arena(ax, self.config, self.simulator.pursuers[0], self.simulator.evader[0], **kwargs)
        plt.pause(1.0 / self.metadata["render_fps"])
        return None

    def close(self) -> None:
        if self._figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self._figure)
            self._figure = None
