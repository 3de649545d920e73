"""What the deploy runner drives robots with: the same pursuer policies the evaluation runs
(:mod:`sb3_maddpg.application.policies`), a trained MADDPG model or a scripted controller.

A trained policy is decentralised: actor ``i`` sees only robot ``i``'s observation (paper 3.6), computed from the
tracked poses by the simulator's own function; the model's ``VecNormalize`` statistics, if they lie beside the
zip, normalise it as in evaluation. A scripted controller (``pursuit_evasion.scripted``) reads the poses.
"""

from __future__ import annotations

from pathlib import Path

from pursuit_evasion.observations import same_observation
from sb3_maddpg.application.policies import (
    SCRIPTED_POLICY_NAMES,
    ModelPursuerPolicy,
    PursuerPolicy,
    ScriptedPursuerPolicy,
)

__all__ = ["SCRIPTED_POLICY_NAMES", "make_policy"]


def make_policy(
    model: str | Path | None, scripted: str | None, observation: str | None = None, trust_model: bool = False
) -> PursuerPolicy:
    """The policy of a model zip or a scripted controller by name (exactly one of them).

    :param model: the MADDPG zip, read without unpickling unless ``trust_model`` (see docs/security.md).
    :param scripted: a name of :data:`~pursuit_evasion.scripted.SCRIPTED_POLICIES` (``"pure_pursuit"``,
        ``"encircle"``, ``"encircle_soft"``, ``"encircle_wall"``, ``"encircle_wall_wide"``).
    :param observation: the observation the model must read, if the caller names one (``--observation``): a
        model that reads another is refused; ``None``: the model's own (its run's ``config.yml``, else told from
        its size).
    :param trust_model: read the zip by full unpickling (only for files you trust).
    """
    if (model is None) == (scripted is None):
        raise ValueError(f"give exactly one of a model zip or a scripted policy ({list(SCRIPTED_POLICY_NAMES)})")
    if scripted is not None:
        if scripted not in SCRIPTED_POLICY_NAMES:
            raise ValueError(f"unknown scripted policy {scripted!r}; expected one of {list(SCRIPTED_POLICY_NAMES)}")
        return ScriptedPursuerPolicy(scripted)
    policy = ModelPursuerPolicy.load(Path(model), trust_model=trust_model)
    if observation is not None and not same_observation(observation, policy.observation, policy.n_pursuers):
        raise ValueError(f"the model reads the {policy.observation!r} observation, not {observation!r}")
    return policy
