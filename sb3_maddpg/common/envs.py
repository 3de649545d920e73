"""Tiny multi-agent test environments that follow the sb3_maddpg convention (SB3 ``common/envs.py`` style).

Convention: observation ``Box(N, obs_dim)``, flat action ``Box(N * act_dim,)``, scalar team reward (the mean of
the agents' rewards), ``info["agent_rewards"]`` float32 ``[N]`` and ``info["is_success"]`` at episode end.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class CommitmentGameEnv(gym.Env):
    """Two-step cooperative game with a known optimum that independent learners miss and a central critic finds.

    Agent 0 is the *leader*, agents ``1..N-1`` are *followers*; every agent gets the same (team) reward.

    * Step 1: the leader commits to a risk level ``u = (a_0 + 1) / 2`` in ``[0, 1]``; the followers' actions
      do nothing and nothing is paid.
    * Step 2: every follower tries to hit ``target``; the team is paid
      ``safe_reward * (1 - u) + risky_reward * u * prod_j exp(-(a_j - target)^2 / (2 * width^2))`` and the
      episode terminates. The leader's action does nothing.

    Every agent observes ``[is_step_1, is_step_2, u]``. The optimum is ``a_0 = 1`` (full commitment) and
    ``a_j = target``: return ``risky_reward`` (1.0 by default); committing nothing (``u = 0``) gives
    ``safe_reward`` (0.5).

    Why independent learners fail: a critic that sees only its own agent's action can only value the
    commitment by the rewards that followed it, which were earned by followers that were exploring. With the
    paper's OU noise (std about 0.26 at the second step) and ``width = 0.1``, a follower that aims perfectly
    still collects on average only ``width / sqrt(width^2 + 0.26^2) ~ 0.36`` of the risky reward, less than the
    safe 0.5, so an independent leader learns to commit nothing. A central critic sees the followers' actions:
    it learns the payoff as a function of them, and its bootstrapped target evaluates the followers' target
    policies without noise, so the leader learns to commit fully. (In a one-step version MADDPG would fail too:
    its actor gradient uses the replay buffer's, noisy, follower actions.) ``is_success`` is ``True`` when the
    episode return exceeds the midpoint between the safe and the optimal return.

    :param n_agents: number of agents (one leader and ``n_agents - 1`` followers), >= 2.
    :param safe_reward: payoff for committing nothing.
    :param risky_reward: payoff for full commitment when every follower hits the target exactly.
    :param target: the followers' target action, in ``[-1, 1]``.
    :param width: how precisely the followers must hit the target (Gaussian width), > 0.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        n_agents: int = 2,
        safe_reward: float = 0.5,
        risky_reward: float = 1.0,
        target: float = 0.0,
        width: float = 0.1,
    ) -> None:
        super().__init__()
        if not isinstance(n_agents, int) or n_agents < 2:
            raise ValueError(f"n_agents must be an int >= 2 (a leader and followers), got {n_agents!r}")
        if not 0 <= safe_reward < risky_reward:
            raise ValueError(f"need 0 <= safe_reward < risky_reward, got {safe_reward!r} and {risky_reward!r}")
        if not -1.0 <= target <= 1.0:
            raise ValueError(f"target must be in [-1, 1], got {target!r}")
        if not width > 0:
            raise ValueError(f"width must be > 0, got {width!r}")
        self.n_agents = n_agents
        self.safe_reward = float(safe_reward)
        self.risky_reward = float(risky_reward)
        self.target = float(target)
        self.width = float(width)
        self.observation_space = spaces.Box(0.0, 1.0, shape=(n_agents, 3), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n_agents,), dtype=np.float32)
        self._step = 0
        self._commitment = 0.0
        self._return = 0.0

    @property
    def optimal_return(self) -> float:
        """Undiscounted return of the optimal joint policy."""
        return self.risky_reward

    @property
    def success_threshold(self) -> float:
        """Return above which an episode counts as a success (midpoint of safe and optimal)."""
        return 0.5 * (self.safe_reward + self.risky_reward)

    def _obs(self) -> np.ndarray:
        row = np.array([self._step == 0, self._step == 1, self._commitment], dtype=np.float32)
        return np.repeat(row[None, :], self.n_agents, axis=0)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self._step = 0
        self._commitment = 0.0
        self._return = 0.0
        return self._obs(), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        action = np.clip(np.asarray(action, dtype=np.float64).reshape(self.n_agents), -1.0, 1.0)
        if self._step == 0:
            self._commitment = float(0.5 * (action[0] + 1.0))
            reward = 0.0
            self._step = 1
            terminated = False
        else:
            hit = np.exp(-np.sum((action[1:] - self.target) ** 2) / (2.0 * self.width**2))
            u = self._commitment
            reward = float(self.safe_reward * (1.0 - u) + self.risky_reward * u * hit)
            self._step = 2
            terminated = True
        self._return += reward
        info: dict[str, Any] = {"agent_rewards": np.full(self.n_agents, reward, dtype=np.float32)}
        if terminated:
            info["is_success"] = bool(self._return > self.success_threshold)
        return self._obs(), float(reward), terminated, False, info


class MultiAgentNavigationEnv(gym.Env):
    """``N`` point robots on the plane, each driving to its own goal (a simple convention-following task).

    Agent ``i`` observes ``[x_i, y_i, gx_i, gy_i]`` and commands a velocity ``(vx, vy)``, clipped to its slice
    of the action bounds and multiplied by ``speed`` per step; positions stay in ``[-1, 1]^2``. Agent ``i``'s
    reward is ``-||p_i - g_i||``; the team reward is their mean. The episode terminates with
    ``is_success=True`` once every agent is within ``goal_radius`` of its goal, and is truncated (a timeout,
    ``is_success=False``) after ``max_steps``. Used to test the SB3 machinery (wrappers, VecEnvs, callbacks,
    save/load) on a cheap, seeded task with optionally asymmetric per-agent action bounds.

    :param n_agents: number of agents, >= 1.
    :param max_steps: steps before truncation, >= 1.
    :param goal_radius: distance at which an agent has reached its goal.
    :param speed: distance moved per step per unit of action.
    :param action_low: lower action bound, a scalar or an array of shape ``[n_agents * 2]``.
    :param action_high: upper action bound, a scalar or an array of shape ``[n_agents * 2]``.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        n_agents: int = 3,
        max_steps: int = 25,
        goal_radius: float = 0.15,
        speed: float = 0.1,
        action_low: float | np.ndarray = -1.0,
        action_high: float | np.ndarray = 1.0,
    ) -> None:
        super().__init__()
        if not isinstance(n_agents, int) or n_agents < 1:
            raise ValueError(f"n_agents must be an int >= 1, got {n_agents!r}")
        if not isinstance(max_steps, int) or max_steps < 1:
            raise ValueError(f"max_steps must be an int >= 1, got {max_steps!r}")
        if not (goal_radius > 0 and speed > 0):
            raise ValueError(f"goal_radius and speed must be > 0, got {goal_radius!r} and {speed!r}")
        low = np.broadcast_to(np.asarray(action_low, dtype=np.float32), (n_agents * 2,)).copy()
        high = np.broadcast_to(np.asarray(action_high, dtype=np.float32), (n_agents * 2,)).copy()
        if not np.all(low < high):
            raise ValueError(f"need action_low < action_high everywhere, got {low} and {high}")
        self.n_agents = n_agents
        self.max_steps = max_steps
        self.goal_radius = float(goal_radius)
        self.speed = float(speed)
        self.observation_space = spaces.Box(-1.0, 1.0, shape=(n_agents, 4), dtype=np.float32)
        self.action_space = spaces.Box(low, high, dtype=np.float32)
        self._positions = np.zeros((n_agents, 2))
        self._goals = np.zeros((n_agents, 2))
        self._steps = 0

    def _obs(self) -> np.ndarray:
        return np.concatenate([self._positions, self._goals], axis=1).astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self._positions = self.np_random.uniform(-1.0, 1.0, size=(self.n_agents, 2))
        self._goals = self.np_random.uniform(-1.0, 1.0, size=(self.n_agents, 2))
        self._steps = 0
        return self._obs(), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        action = np.clip(np.asarray(action, dtype=np.float64), self.action_space.low, self.action_space.high)
        self._positions = np.clip(self._positions + self.speed * action.reshape(self.n_agents, 2), -1.0, 1.0)
        self._steps += 1
        distances = np.linalg.norm(self._positions - self._goals, axis=1)
        agent_rewards = (-distances).astype(np.float32)
        terminated = bool(np.all(distances < self.goal_radius))
        truncated = (not terminated) and self._steps >= self.max_steps
        info: dict[str, Any] = {"agent_rewards": agent_rewards}
        if terminated or truncated:
            info["is_success"] = terminated
        return self._obs(), float(agent_rewards.mean()), terminated, truncated, info
