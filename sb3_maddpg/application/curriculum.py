"""An evader-strength curriculum: the training evader's turn rate rises with the env steps.

The paper (section 3.3) trains against an evader at half its turn rate and evaluates against the full one. The
study (docs/experiments.md) found that the strength of the training evader trades condition 3 for condition 1:
at 50% the pursuers learn to encircle but lose tail chases against the full-strength evader, at 100% they win
the chases but learn condition 3 less reliably. :class:`EvaderCurriculumCallback` starts weak and ends strong.

In a run's YAML (the zoo's ``callback`` key)::

    callback:
      - sb3_maddpg.application.curriculum.EvaderCurriculumCallback:
          start_scale: 0.5
          end_scale: 1.0
          start_step: 100000
          end_step: 250000
"""

from __future__ import annotations

import warnings
from typing import Annotated, Self

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from stable_baselines3.common.callbacks import BaseCallback

from sb3_maddpg.common.validation import describe_validation_error

__all__ = ["EvaderCurriculumCallback", "EvaderScaleSchedule"]

#: The evader's turn-rate factor: ``ArenaConfig.evader_training_scale`` accepts (0, 1].
Scale = Annotated[float, Field(gt=0.0, le=1.0, strict=True)]
Step = Annotated[int, Field(ge=0, strict=True)]


class EvaderScaleSchedule(BaseModel):
    """The factor on the training evader's max turn rate as a function of the env steps: ``start_scale`` until
    ``start_step``, linear to ``end_scale`` at ``end_step``, ``end_scale`` after.

    :param start_scale: factor at the start, in (0, 1] (the paper's curriculum: 0.5).
    :param end_scale: factor at and after ``end_step``, in (0, 1] (1.0: the evaluation evader).
    :param start_step: env steps at which the factor starts to move.
    :param end_step: env steps at which it reaches ``end_scale``; greater than ``start_step``.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    start_scale: Scale
    end_scale: Scale
    start_step: Step
    end_step: Step

    @model_validator(mode="after")
    def _steps_in_order(self) -> Self:
        if self.end_step <= self.start_step:
            raise ValueError(f"end_step ({self.end_step}) must be greater than start_step ({self.start_step})")
        return self

    def __call__(self, num_timesteps: int) -> float:
        """The factor after ``num_timesteps`` env steps."""
        progress = min(max((num_timesteps - self.start_step) / (self.end_step - self.start_step), 0.0), 1.0)
        return self.start_scale + progress * (self.end_scale - self.start_scale)


class EvaderCurriculumCallback(BaseCallback):
    """Set the training env's evader turn-rate factor from an :class:`EvaderScaleSchedule` of the env steps
    (``env_method("set_evader_training_scale", s)`` on every pursuit-evasion front), and log it as
    ``train/evader_training_scale``. The factor depends on ``num_timesteps`` only, so a resumed run carries on
    where it stopped; evaluation envs are not touched (the protocol's evader is full strength).

    :param start_step: env steps at which the factor starts to move.
    :param end_step: env steps at which it reaches ``end_scale``.
    :param start_scale: factor until ``start_step``, in (0, 1] (the paper's curriculum: 0.5); a run's
        ``env_kwargs.evader_training_scale`` should be the same (a warning says when it is not, and when the env
        trains each condition at its own scale, which the curriculum replaces; the YAML validation refuses that).
    :param end_scale: factor from ``end_step`` on, in (0, 1] (the evaluation evader: 1.0).
    :param verbose: SB3's verbosity.
    :raises ValueError: one line naming the bad value.
    """

    def __init__(
        self,
        start_step: int,
        end_step: int,
        start_scale: float = 0.5,
        end_scale: float = 1.0,
        verbose: int = 0,
    ) -> None:
        super().__init__(verbose)
        try:
            self.schedule = EvaderScaleSchedule(
                start_scale=start_scale, end_scale=end_scale, start_step=start_step, end_step=end_step
            )
        except ValidationError as exc:
            error = exc.errors()[0]
            where = ".".join(str(part) for part in error["loc"])
            raise ValueError(f"EvaderCurriculumCallback {describe_validation_error(error, where)}") from None
        self.scale: float | None = None

    def _apply(self) -> None:
        scale = self.schedule(self.num_timesteps)
        if scale != self.scale:
            self.training_env.env_method("set_evader_training_scale", scale)
            self.scale = scale
        self.logger.record("train/evader_training_scale", scale)

    def _on_training_start(self) -> None:
        simulator = getattr(self.training_env.unwrapped, "simulator", None)
        if getattr(simulator, "training_scales", None) is not None:
            warnings.warn(
                f"the env trains each condition at its own scale {list(simulator.training_scales)}; the curriculum "
                "sets one scale in every arena",
                stacklevel=2,
            )
        if self.num_timesteps == 0:
            (config,) = self.training_env.get_attr("config", indices=[0])
            if config.evader_training_scale != self.schedule.start_scale:
                warnings.warn(
                    f"the env's evader_training_scale {config.evader_training_scale} is not the curriculum's "
                    f"start_scale {self.schedule.start_scale}; the curriculum's applies",
                    stacklevel=2,
                )
        self.scale = None  # a new env (model.set_env) may hold any scale: set it again
        self._apply()

    def _on_step(self) -> bool:
        self._apply()
        return True
