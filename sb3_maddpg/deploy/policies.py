"""What the deploy runner drives robots with: a trained MADDPG policy or a scripted controller.

Both sit behind :class:`DeployPolicy`. A trained policy is decentralised: actor ``i`` sees only robot
``i``'s observation (paper 3.6). A scripted controller (``pursuit_evasion.scripted``) reads the poses.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from pursuit_evasion import ArenaConfig
from pursuit_evasion.observations import OBSERVATION_KINDS

SCRIPTED_POLICIES: tuple[str, ...] = ("pure_pursuit", "encircle")


@runtime_checkable
class DeployPolicy(Protocol):
    """Turn commands for every pursuer from one tick's observations and poses (simulation units).

    ``observation`` names the observation function the policy reads (``"paper"`` | ``"standard"`` | ``"body"`` |
    ``"pooled"``), or is ``None`` when the policy does not read observations.
    """

    observation: str | None

    def actions(
        self,
        observations: np.ndarray,
        pursuer_poses: np.ndarray,
        evader_pose: np.ndarray,
        config: ArenaConfig,
    ) -> np.ndarray:
        """``[N]`` turns in [-1, 1] from ``[N, obs_dim]`` observations, ``[N, 3]`` and ``[3]`` poses."""
        ...


class AgentActor(Protocol):
    """The part of ``MADDPGPolicy`` the deploy layer uses."""

    def agent_action(self, agent_index: int, observation: np.ndarray) -> np.ndarray:
        """Actor ``agent_index``'s deterministic action for that agent's own observation."""
        ...


class ModelPolicy:
    """A trained policy: each actor runs alone on its own robot's observation.

    :param policy: an object with ``agent_action(agent_index, observation) -> action`` (``MADDPGPolicy``).
    :param observation: the observation the model was trained on (``"paper"``, ``"standard"``, ``"body"`` or
        ``"pooled"``).
    """

    def __init__(self, policy: AgentActor, observation: str = "paper") -> None:
        if observation not in OBSERVATION_KINDS:
            raise ValueError(f"unknown observation {observation!r}; expected one of {list(OBSERVATION_KINDS)}")
        if not callable(getattr(policy, "agent_action", None)):
            raise TypeError(f"policy {type(policy).__name__} has no agent_action(agent_index, observation) method")
        self.policy = policy
        self.observation: str | None = observation

    @classmethod
    def load(
        cls, path: str | Path, observation: str | None = None, device: str = "cpu", trust_model: bool = False
    ) -> ModelPolicy:
        """Load only the policy from an SB3 zip (no replay buffer); infer the observation if ``None``.

        By default the zip is read without unpickling (:mod:`sb3_maddpg.common.safe_loading`): a file that needs
        it is refused before any of its code runs. ``trust_model=True`` unpickles (only for files you trust).
        """
        from sb3_maddpg.common.safe_loading import load_policy_without_unpickling
        from sb3_maddpg.maddpg import load_policy

        policy = load_policy(path, device=device) if trust_model else load_policy_without_unpickling(path, device)
        return cls(policy, observation if observation is not None else infer_observation(policy))

    def actions(
        self,
        observations: np.ndarray,
        pursuer_poses: np.ndarray,
        evader_pose: np.ndarray,
        config: ArenaConfig,
    ) -> np.ndarray:
        """Actor ``i`` on ``observations[i]`` for every ``i`` (one scalar turn each)."""
        out = np.empty(len(observations), dtype=np.float64)
        for i, obs in enumerate(observations):
            action = np.asarray(self.policy.agent_action(i, np.asarray(obs, dtype=np.float32)), dtype=np.float64)
            if action.size != 1:
                raise ValueError(f"actor {i} returned {action.size} values, expected one turn command")
            out[i] = action.reshape(-1)[0]
        return out


class ScriptedPolicy:
    """A scripted pursuer controller of ``pursuit_evasion.scripted`` (centralised: reads all poses).

    :param name: ``"pure_pursuit"`` or ``"encircle"``.
    """

    observation: str | None = None

    def __init__(self, name: str) -> None:
        if name not in SCRIPTED_POLICIES:
            raise ValueError(f"unknown scripted policy {name!r}; expected one of {list(SCRIPTED_POLICIES)}")
        from pursuit_evasion import scripted

        self.name = name
        self._fn = getattr(scripted, name)

    def actions(
        self,
        observations: np.ndarray,
        pursuer_poses: np.ndarray,
        evader_pose: np.ndarray,
        config: ArenaConfig,
    ) -> np.ndarray:
        """The controller's turns for this one arena."""
        turns = self._fn(pursuer_poses[None], evader_pose[None], config)
        return np.asarray(turns, dtype=np.float64)[0]


def infer_observation(policy: Any, n_pursuers: int | None = None) -> str:
    """Which observation kind (``"paper"`` | ``"standard"`` | ``"body"`` | ``"pooled"``) matches the policy's
    observation space."""
    from sb3_maddpg.common.policies import infer_observation_kind

    space = getattr(policy, "observation_space", None)
    shape = getattr(space, "shape", None)
    if not shape:
        raise ValueError("cannot infer the observation: the policy has no observation_space; pass observation=")
    n = int(shape[0]) if len(shape) == 2 else n_pursuers
    if n is None:
        raise ValueError(f"cannot infer the number of pursuers from shape {tuple(shape)}; pass n_pursuers=")
    return infer_observation_kind(int(shape[-1]), n)


def make_policy(
    model: str | Path | None, scripted: str | None, observation: str | None = None, trust_model: bool = False
) -> DeployPolicy:
    """A :class:`ModelPolicy` from a zip (read without unpickling unless ``trust_model``) or a
    :class:`ScriptedPolicy` by name (exactly one of them)."""
    if (model is None) == (scripted is None):
        raise ValueError(f"give exactly one of a model zip or a scripted policy ({list(SCRIPTED_POLICIES)})")
    if scripted is not None:
        return ScriptedPolicy(scripted)
    return ModelPolicy.load(model, observation=observation, trust_model=trust_model)
