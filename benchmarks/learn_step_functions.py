"""Which Python functions one ``learn`` step runs: MADDPG on PursuitEvasion-v0 vs SB3's TD3 on Pendulum-v1.

A warm model (buffer filled, past ``learning_starts``) runs ``model.learn(1)`` under ``sys.setprofile``; every
distinct Python function called is counted, grouped by where its code lives (this repository's
``sb3_maddpg/``, its ``envs/``, stable-baselines3 (``td3/`` apart), gymnasium). C functions are not counted.

    python benchmarks/learn_step_functions.py            # counts
    python benchmarks/learn_step_functions.py --list     # and the project functions by name
    python benchmarks/learn_step_functions.py --quick    # CI-sized warm-up (the counts may differ a little)
"""

from __future__ import annotations

import argparse
import pathlib
import sys
from collections import defaultdict
from types import FrameType
from typing import Any

import gymnasium as gym
from stable_baselines3 import TD3

import pursuit_evasion  # noqa: F401  (registers PursuitEvasion-v0)
from sb3_maddpg import MADDPG

ROOT = pathlib.Path(__file__).resolve().parents[1]


def group(filename: str) -> str | None:
    path = pathlib.Path(filename)
    if not path.is_absolute():  # <frozen ...>, <string>
        return None
    if "stable_baselines3" in path.parts:
        return "sb3 td3/" if "td3" in path.parts else "sb3"
    if "gymnasium" in path.parts:
        return "gymnasium"
    if ".venv" in path.parts or "site-packages" in path.parts:
        return None
    try:
        rel = path.resolve().relative_to(ROOT)
    except ValueError:
        return None
    return "project " + rel.parts[0]


def functions_of_one_learn_step(model: Any) -> dict[str, set[tuple[str, str]]]:
    seen: dict[str, set[tuple[str, str]]] = defaultdict(set)

    def profile(frame: FrameType, event: str, arg: Any) -> None:
        if event == "call":
            code = frame.f_code
            name = group(code.co_filename)
            if name is not None:
                seen[name].add((code.co_filename, code.co_qualname))

    sys.setprofile(profile)
    try:
        model.learn(1, reset_num_timesteps=False)
    finally:
        sys.setprofile(None)
    return seen


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--list", action="store_true", help="print the project functions")
    parser.add_argument("--quick", action="store_true", help="CI-sized: 20 warm-up steps past learning_starts")
    args = parser.parse_args()
    learning_starts, warm = (40, 60) if args.quick else (100, 200)
    kwargs = {
        "learning_starts": learning_starts,
        "batch_size": 32 if args.quick else 64,
        "buffer_size": 1000,
        "seed": 0,
    }
    models = {
        "MADDPG, PursuitEvasion-v0": MADDPG("MlpPolicy", gym.make("PursuitEvasion-v0"), **kwargs),
        "TD3, Pendulum-v1": TD3("MlpPolicy", gym.make("Pendulum-v1"), **kwargs),
    }
    for label, model in models.items():
        model.learn(warm)  # warm: buffer filled, past learning_starts, every path run once
        seen = functions_of_one_learn_step(model)
        parts = []
        for name in sorted(seen):
            files = {f for f, _ in seen[name]}
            parts.append(f"{name}: {len(seen[name])} functions in {len(files)} files")
        project = set().union(*(v for k, v in seen.items() if k.startswith("project")))
        files = {f for f, _ in project}
        print(f"{label}: project {len(project)} functions in {len(files)} files; " + "; ".join(parts))
        if args.list:
            for name in sorted(seen):
                if name.startswith("project"):
                    for filename, qualname in sorted(seen[name]):
                        print(f"    {pathlib.Path(filename).relative_to(ROOT)}: {qualname}")


if __name__ == "__main__":
    main()
