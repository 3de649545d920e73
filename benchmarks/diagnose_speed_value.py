"""Does a ``"neighbours_speed"`` actor read the speed value? Evaluate a model with value 12 of every observation
(the evader's top speed, 0 in condition 1, 1 in condition 3; docs/environment.md) as it is, and forced to each
condition's value, in conditions 1 and 3 (the paper's protocol otherwise: full-strength evader, deterministic
actions, the same starts for every row). An actor that holds a behaviour per condition captures differently when
told the wrong condition; one that ignores the value captures the same.

Run: python benchmarks/diagnose_speed_value.py runs/study/standard_obs_matd3_cond311_shared_short_pink_speed-s0
     python benchmarks/diagnose_speed_value.py MODEL_OR_RUN_DIR --episodes 200
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from pursuit_evasion.config import ArenaConfig
from sb3_maddpg.application.evaluation import evaluate_policy_on_condition
from sb3_maddpg.application.policies import ModelPursuerPolicy, load_pursuer_policy, resolve_model_path

#: The speed values of conditions 1 and 3 (``observations.evader_speed_feature``).
FORCED_VALUES = (0.0, 1.0)


class ForcedSpeedPolicy:
    """A model whose observations' speed value (index 12) is replaced by ``value`` before it acts."""

    def __init__(self, model: ModelPursuerPolicy, value: float) -> None:
        self.model, self.value = model, value
        self.observation = model.observation
        self.name = f"{model.name} (speed value {value:g})"

    def act(
        self, observations: np.ndarray, pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig
    ) -> np.ndarray:
        forced = np.array(observations, dtype=np.float32, copy=True)
        forced[..., 12] = self.value
        return self.model.act(forced, pursuer_poses, evader_pose, config)

    def __getattr__(self, name: str) -> Any:  # check_pursuer_count and the rest: the model's
        return getattr(self.model, name)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("models", nargs="+", help="model zips or run directories of 'neighbours_speed' models")
    parser.add_argument("--episodes", type=int, default=200, help="episodes per row (default 200)")
    parser.add_argument("--max-steps", type=int, default=None, help="episode limit (default: the scenario's)")
    args = parser.parse_args(argv)
    overrides = {} if args.max_steps is None else {"max_steps": args.max_steps}
    print("| model | C# | speed value | C_r (%) | t_a (s) |\n|---|---|---|---|---|")
    for path in args.models:
        model = load_pursuer_policy(resolve_model_path(path))
        if model.observation != "neighbours_speed":
            raise SystemExit(f"{path}: the model reads {model.observation!r}, not 'neighbours_speed'")
        for condition in (1, 3):
            for value in (None, *FORCED_VALUES):
                policy = model if value is None else ForcedSpeedPolicy(model, value)
                row = evaluate_policy_on_condition(policy, condition, n_episodes=args.episodes, **overrides)
                label = "its own" if value is None else f"{value:g}"
                time = f"{row.mean_time_to_capture_s:.1f}" if row.capture_rate > 0 else "-"
                print(f"| {path} | {condition} | {label} | {100 * row.capture_rate:.1f} | {time} |", flush=True)


if __name__ == "__main__":
    main()
