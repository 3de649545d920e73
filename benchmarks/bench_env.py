"""Simulator throughput: env-steps/s of PursuitEvasionVecEnv (exact Voronoi evader) at B = 1, 64, 1024, and in
the same run mpe2's simple_tag_v4 (3 adversaries, 1 good agent, continuous actions) as the baseline.

Run: python benchmarks/bench_env.py [--seconds 3] [--sizes 1 64 1024]   (--quick: CI-sized, tested)
Each figure is the best of ``--repeats`` timed windows (the machine is shared and noisy).
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from pursuit_evasion import PursuitEvasionVecEnv


def time_steps(step, batch: int, seconds: float, repeats: int) -> float:
    """Best env-steps/s over ``repeats`` windows of ``seconds`` each."""
    best = 0.0
    for _ in range(repeats):
        count, start = 0, time.perf_counter()
        while time.perf_counter() - start < seconds:
            step()
            count += 1
        best = max(best, count * batch / (time.perf_counter() - start))
    return best


def bench_pursuit_evasion(batch: int, seconds: float, repeats: int, evader: str) -> float:
    env = PursuitEvasionVecEnv(batch, seed=0, evader=evader)
    env.reset()
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (64, batch, 3)).astype(np.float32)
    counter = iter(range(10**12))

    def step() -> None:
        env.step(actions[next(counter) % 64])

    for _ in range(20):
        step()
    return time_steps(step, batch, seconds, repeats)


def bench_mpe2(seconds: float, repeats: int) -> float:
    from mpe2 import simple_tag_v4

    env = simple_tag_v4.parallel_env(num_good=1, num_adversaries=3, continuous_actions=True, max_cycles=2500)
    env.reset(seed=0)
    spaces = {agent: env.action_space(agent) for agent in env.possible_agents}
    for space in spaces.values():
        space.seed(0)

    def step() -> None:
        if not env.agents:
            env.reset()
        env.step({agent: spaces[agent].sample() for agent in env.agents})

    return time_steps(step, 1, seconds, repeats)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024])
    parser.add_argument("--evader", default="voronoi")
    parser.add_argument("--quick", action="store_true", help="CI-sized: 0.05 s windows, B = 1 and 8")
    args = parser.parse_args()
    if args.quick:
        args.seconds, args.repeats, args.sizes = 0.05, 1, [1, 8]
    print(f"machine: {platform.machine()} {platform.processor() or ''}, python {platform.python_version()}")
    baseline = bench_mpe2(args.seconds, args.repeats)
    print(f"mpe2 simple_tag_v4 (1 env): {baseline:,.0f} env-steps/s")
    for batch in args.sizes:
        rate = bench_pursuit_evasion(batch, args.seconds, args.repeats, args.evader)
        ratio = rate / baseline
        print(f"PursuitEvasionVecEnv B={batch:5d} ({args.evader}): {rate:,.0f} env-steps/s = {ratio:.1f}x mpe2")


if __name__ == "__main__":
    main()
