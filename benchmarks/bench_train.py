"""Training speed: SB3 TD3 (one central agent) vs MADDPG (3 agents) on PursuitEvasion-v0, in one run.

Both use the same layer sizes (actor 64-64, critic 256-128), batch 256, 1 gradient update per env step, one
torch thread, one env. Timed after ``learning_starts`` (so every timed step trains). Rounds are interleaved
(TD3, MADDPG, ...) so that load from other processes on a shared machine hits all of them alike; the best
round of each is reported (the least disturbed one), with the median beside it.

    python benchmarks/bench_train.py                 # defaults: 1500 timed steps, 3 rounds
    python benchmarks/bench_train.py --steps 3000 --rounds 5 --markdown

Also prints the update cost alone (``model.train`` on a filled buffer, no env), which separates the
algorithm from the simulator.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time
from collections.abc import Callable

import gymnasium as gym
import torch as th
from stable_baselines3 import TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.logger import configure

import pursuit_evasion  # noqa: F401  (registers PursuitEvasion-v0)
from sb3_maddpg import MADDPG

ENV_KWARGS = {"condition": 1, "reward": "encircle", "evader_training_scale": 0.5}
NET_ARCH = {"pi": [64, 64], "qf": [256, 128]}


def make_env() -> gym.Env:
    return gym.make("PursuitEvasion-v0", **ENV_KWARGS)


def builders(warmup: int) -> dict[str, Callable[[], BaseAlgorithm]]:
    common = {"batch_size": 256, "train_freq": 1, "gradient_steps": 1, "learning_starts": warmup, "seed": 0}
    common["buffer_size"] = 200_000
    return {
        "SB3 TD3 (1 agent)": lambda: TD3("MlpPolicy", make_env(), policy_kwargs={"net_arch": NET_ARCH}, **common),
        "MADDPG (3 agents)": lambda: MADDPG("MlpPolicy", make_env(), policy_kwargs={"net_arch": NET_ARCH}, **common),
        "MADDPG, actor_update=with_critic": lambda: MADDPG(
            "MlpPolicy", make_env(), policy_kwargs={"net_arch": NET_ARCH}, actor_update="with_critic", **common
        ),
    }


def steps_per_second(model: BaseAlgorithm, steps: int) -> float:
    start = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    return steps / (time.perf_counter() - start)


def updates_per_second(model: BaseAlgorithm, updates: int) -> float:
    start = time.perf_counter()
    model.train(gradient_steps=updates, batch_size=256)  # type: ignore[attr-defined]
    return updates / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=1500, help="timed env steps per round (each with 1 update)")
    parser.add_argument("--warmup", type=int, default=600, help="untimed steps first (= learning_starts)")
    parser.add_argument("--rounds", type=int, default=3, help="interleaved timing rounds")
    parser.add_argument("--updates", type=int, default=300, help="updates per round of the update-only timing")
    parser.add_argument("--threads", type=int, default=1, help="torch intra-op threads")
    parser.add_argument("--markdown", action="store_true", help="also print a markdown table")
    args = parser.parse_args()

    th.set_num_threads(args.threads)
    models = {}
    for name, build in builders(args.warmup).items():
        model = build()
        if isinstance(model, MADDPG):
            model.torch_threads = args.threads
        th.set_num_threads(args.threads)
        model.learn(args.warmup + 50)  # fill the buffer, then 50 steps that train (allocations, caches)
        model.set_logger(configure(None, []))
        models[name] = model

    env_rates: dict[str, list[float]] = {name: [] for name in models}
    update_rates: dict[str, list[float]] = {name: [] for name in models}
    for _ in range(args.rounds):
        for name, model in models.items():
            env_rates[name].append(steps_per_second(model, args.steps))
            update_rates[name].append(updates_per_second(model, args.updates))

    baseline = "SB3 TD3 (1 agent)"
    best_base, best_base_updates = max(env_rates[baseline]), max(update_rates[baseline])
    print(f"torch {th.__version__}, {args.threads} thread(s), {platform.processor() or platform.machine()}")
    print(f"PursuitEvasion-v0 {ENV_KWARGS}, batch 256, actor 64-64, critic 256-128, 1 update/step")
    print(f"{'algorithm':34s} {'env-steps/s best (median)':>26s} {'vs TD3':>7s}", end="")
    print(f" {'updates/s best (median)':>24s} {'vs TD3':>7s}")
    rows = []
    for name in models:
        best, median = max(env_rates[name]), statistics.median(env_rates[name])
        ubest, umedian = max(update_rates[name]), statistics.median(update_rates[name])
        rows.append((name, best, median, best / best_base, ubest, umedian, ubest / best_base_updates))
        print(f"{name:34s} {best:14.0f} ({median:6.0f})     {best / best_base:6.2f}x", end="")
        print(f" {ubest:12.0f} ({umedian:6.0f})    {ubest / best_base_updates:6.2f}x")
    if args.markdown:
        print()
        print("| algorithm | env-steps/s (best of rounds) | median | vs TD3 | updates/s alone | vs TD3 |")
        print("|---|---|---|---|---|---|")
        for name, best, median, ratio, ubest, _, uratio in rows:
            print(f"| {name} | {best:.0f} | {median:.0f} | {ratio:.2f}x | {ubest:.0f} | {uratio:.2f}x |")


if __name__ == "__main__":
    main()
