"""``DeployCallback``: during ``model.learn``, run the current policy on a fleet and log how it does.

Every ``eval_freq`` calls (or every time it is triggered as EvalCallback's ``callback_on_new_best``) it
runs ``n_episodes`` episodes with the current actors, each on its own robot's observation, through
:class:`~sb3_maddpg.deploy.runner.DeployRunner`: on the simulated fleet (noise, latency, slip) by
default, or on real robots when ``simulated=False``. It records to the SB3 logger (tensorboard):

* ``deploy/capture``: fraction of the episodes that ended in a capture;
* ``deploy/time_to_capture``: mean real seconds to capture over the captured episodes (absent if none);
* ``deploy/time_to_capture_sim``: the same in simulated seconds (comparable with ``eval/`` figures);
* ``deploy/safety_stops``: episodes ended by a safety stop; ``deploy/saturation_rate``: tread
  saturation events per robot-tick.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, EventCallback

from sb3_maddpg.application.policies import ModelPursuerPolicy, ObservationNormalizer, training_env_base
from sb3_maddpg.deploy.clock import MonotonicClock
from sb3_maddpg.deploy.fleet_config import (
    FleetConfig,
    build_backend,
    build_pose_source,
    default_fleet_config,
    load_fleet_config,
)
from sb3_maddpg.deploy.runner import DeployRunner, EpisodeResult, run_simulated_episodes


class DeployCallback(BaseCallback):
    """Run the policy being trained on a (simulated) robot fleet and log ``deploy/*`` figures.

    :param fleet: a :class:`~sb3_maddpg.deploy.fleet_config.FleetConfig`, the path of a fleet YAML, or
        ``None`` for :func:`~sb3_maddpg.deploy.fleet_config.default_fleet_config` sized to the model
        (its number of agents, ``condition``, the inferred observation).
    :param eval_freq: run every ``eval_freq`` calls (SB3 counts one call per ``env.step`` of the VecEnv);
        as ``callback_on_new_best`` of an ``EvalCallback`` it runs on every trigger instead.
    :param n_episodes: episodes per run.
    :param condition: scenario condition of the default fleet (ignored when ``fleet`` is given).
    :param observation: the model's observation kind (one of
        :data:`~pursuit_evasion.observations.OBSERVATION_KINDS`); ``None``: inferred from its size.
    :param simulated: run on the simulated fleet of the config (``True``) or on the real robots and
        camera it names (``False``; they start wherever they are).
    :param seed: seed of the simulated starts and noise; run ``k`` uses ``seed + k``.
    :param max_steps: tick limit per episode (default: the scenario's time limit).
    :param log_dir: write every episode's log there (``deploy_<timesteps>_<episode>.npz``).
    :param verbose: 1 prints a line per run.
    """

    def __init__(
        self,
        fleet: FleetConfig | str | Path | None = None,
        eval_freq: int = 10_000,
        n_episodes: int = 1,
        condition: int = 1,
        observation: str | None = None,
        simulated: bool = True,
        seed: int = 0,
        max_steps: int | None = None,
        log_dir: str | Path | None = None,
        verbose: int = 0,
    ) -> None:
        super().__init__(verbose)
        if isinstance(eval_freq, bool) or not isinstance(eval_freq, int) or eval_freq < 1:
            raise ValueError(f"eval_freq must be an int >= 1, got {eval_freq!r}")
        if isinstance(n_episodes, bool) or not isinstance(n_episodes, int) or n_episodes < 1:
            raise ValueError(f"n_episodes must be an int >= 1, got {n_episodes!r}")
        self.fleet = load_fleet_config(fleet) if isinstance(fleet, str | Path) else fleet
        self.eval_freq = eval_freq
        self.n_episodes = n_episodes
        self.condition = condition
        self.observation = observation
        self.simulated = simulated
        self.seed = seed
        self.max_steps = max_steps
        self.log_dir = None if log_dir is None else Path(log_dir)
        self.n_runs = 0
        #: ``(num_timesteps, [EpisodeResult, ...])`` of every run.
        self.history: list[tuple[int, list[EpisodeResult]]] = []

    def _pursuer_policy(self, name: str = "model") -> ModelPursuerPolicy:
        """The model being trained as a pursuer policy, reading ``observation`` when one is given (refused unless
        it has the model's observation size, so that an override cannot feed the actors another input), with the
        training env's base policy when the model is a residual policy (its actions added to a scripted policy's
        turns, as in training), and the training env's observation statistics when it normalises them
        (``VecNormalize``), as the periodic evaluation reads them."""
        base_policy, observe_base = training_env_base(self.model)
        return ModelPursuerPolicy(
            self.model.policy,
            name=name,
            normalizer=ObservationNormalizer.of(self.model.get_vec_normalize_env()),
            observation=self.observation,
            base_policy=base_policy,
            observe_base=observe_base,
        )

    def _fleet_config(self) -> FleetConfig:
        pursuer_policy = self._pursuer_policy()
        observation = pursuer_policy.observation
        if self.fleet is not None:
            pursuer_policy.check_pursuer_count(len(self.fleet.pursuers))
            return self.fleet.with_changes(observation=observation)
        return default_fleet_config(pursuer_policy.n_pursuers, self.condition, observation, seed=self.seed)

    def _on_step(self) -> bool:
        triggered_by_parent = isinstance(self.parent, EventCallback)
        if triggered_by_parent or self.n_calls % self.eval_freq == 0:
            self.run_deploy()
        return True

    def run_deploy(self) -> list[EpisodeResult]:
        """Run the episodes now with the current policy, record the figures, and return the results."""
        config = self._fleet_config()
        policy = self._pursuer_policy("training model")
        log_dir = None if self.log_dir is None else self.log_dir / f"deploy_{self.num_timesteps}"
        seed = self.seed + self.n_runs
        if self.simulated:
            results = run_simulated_episodes(
                config,
                policy,
                self.n_episodes,
                seed=seed,
                log_dir=log_dir,
                max_steps=self.max_steps,
                handle_signals=False,
            )
        else:
            results = self._run_real(config, policy, log_dir)
        self.n_runs += 1
        self.history.append((self.num_timesteps, results))
        self._record(results)
        return results

    def _run_real(self, config: FleetConfig, policy: ModelPursuerPolicy, log_dir: Path | None) -> list[EpisodeResult]:
        source, backend = build_pose_source(config), build_backend(config)
        results = []
        with DeployRunner(config, policy, source, backend, clock=MonotonicClock()) as runner:
            for episode in range(self.n_episodes):
                path = None if log_dir is None else log_dir / f"episode_{episode:03d}.npz"
                results.append(runner.run_episode(self.max_steps, path))
                if results[-1].aborted:
                    break
        return results

    def _record(self, results: list[EpisodeResult]) -> None:
        captured = [r for r in results if r.captured]
        ticks = sum(r.steps for r in results)
        n_driven = len(self._fleet_config().driven_robots)
        figures: dict[str, Any] = {
            "deploy/capture": len(captured) / len(results),
            "deploy/safety_stops": sum(r.aborted for r in results),
            "deploy/saturation_rate": sum(r.saturation_events for r in results) / max(ticks * n_driven, 1),
        }
        if captured:
            figures["deploy/time_to_capture"] = float(np.mean([r.time_to_capture for r in captured]))
            figures["deploy/time_to_capture_sim"] = float(np.mean([r.time_to_capture_sim for r in captured]))
        for key, value in figures.items():
            self.logger.record(key, value)
        self.logger.dump(self.num_timesteps)
        if self.verbose >= 1:
            text = ", ".join(f"{k.split('/')[1]}={v:.3g}" for k, v in figures.items())
            print(f"Deploy at {self.num_timesteps} steps: {text}")
