"""Throughput of the batched evaluation protocol: wall time of ``--episodes`` episodes per condition.

    python benchmarks/bench_eval.py                  # scripted policies, 3 x 500 episodes each
    python benchmarks/bench_eval.py --model run_dir  # a trained model as well
    python benchmarks/bench_eval.py --quick          # CI-sized (tests/test_benchmarks_run.py)

An untrained model rarely captures, so its episodes run to the 2500-step limit: the worst case.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from sb3_maddpg.application.evaluation import evaluate_policy_on_condition
from sb3_maddpg.application.policies import ScriptedPursuerPolicy, load_pursuer_policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=500)
    parser.add_argument("--conditions", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--model", help="a MADDPG zip or run directory to time too")
    parser.add_argument("--max-steps", type=int, default=2500, help="time limit in steps (the protocol's 2500)")
    parser.add_argument("--quick", action="store_true", help="CI-sized: 4 episodes of condition 1, 100 steps")
    args = parser.parse_args()
    if args.quick:
        args.episodes, args.conditions, args.max_steps = 4, [1], 100
    torch.set_num_threads(1)
    policies = [ScriptedPursuerPolicy("pure_pursuit"), ScriptedPursuerPolicy("encircle")]
    if args.model:
        policies.append(load_pursuer_policy(args.model))
    print("| policy | condition | episodes | env steps | wall (s) | env steps/s |")
    print("|---|---|---|---|---|---|")
    for policy in policies:
        total = 0.0
        for condition in args.conditions:
            start = time.perf_counter()
            row = evaluate_policy_on_condition(policy, condition, n_episodes=args.episodes, max_steps=args.max_steps)
            wall = time.perf_counter() - start
            total += wall
            steps = int(np.sum(np.asarray(row.episodes["time_s"]) / row.dt).round())
            print(f"| {policy.name} | {condition} | {row.n_episodes} | {steps} | {wall:.2f} | {steps / wall:,.0f} |")
        print(f"| {policy.name} | all | {args.episodes * len(args.conditions)} | | {total:.2f} | |")


if __name__ == "__main__":
    main()
