"""Training speed: SB3 TD3 (one central agent) vs MADDPG (3 agents) on PursuitEvasion-v0, in one run.

All use the same layer sizes (actor 64-64, critic 256-128), batch 256, 1 gradient update per env step, one
torch thread. "1 env": one ``gym.make`` env (SB3 wraps it in a DummyVecEnv); "8 arenas": the batched
``PursuitEvasionVecEnv`` with 8 arenas and ``gradient_steps=8`` (still 1 update per env step: the rollout
work is shared by 8 steps). Timed after ``learning_starts`` (so every timed step trains). Rounds are
interleaved (TD3, MADDPG, ...) so that load from other processes on a shared machine hits all of them alike;
the best round of each is reported (the least disturbed one), with the median beside it.

    python benchmarks/bench_train.py                 # defaults: 1600 timed steps, 3 rounds
    python benchmarks/bench_train.py --steps 3200 --rounds 5 --markdown
    python benchmarks/bench_train.py --against a284b8c --only "3 agents|@"  # this code vs an older commit
    python benchmarks/bench_train.py --quick          # CI-sized: every row, a few dozen steps (figures meaningless)

Also prints the update cost alone (``model.train`` on a filled buffer, no env), which separates the
algorithm from the simulator, and the floor of MADDPG's update (its matmuls, Adam steps and one sample with
nothing else, :func:`update_floor_seconds`) with the env-steps/s it would allow at most.
"""

from __future__ import annotations

import argparse
import copy
import importlib
import io
import platform
import re
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import torch as th
from stable_baselines3 import TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.logger import configure

import pursuit_evasion  # (registers PursuitEvasion-v0)
from sb3_maddpg import MADDPG

ENV_KWARGS = {"condition": 1, "reward": "encircle", "evader_training_scale": 0.5}
NET_ARCH = {"pi": [64, 64], "qf": [256, 128]}


N_ARENAS = 8
BASELINE = "SB3 TD3 (1 agent), 1 env"


def make_env() -> gym.Env:
    return gym.make("PursuitEvasion-v0", **ENV_KWARGS)


def make_arenas() -> pursuit_evasion.PursuitEvasionVecEnv:
    return pursuit_evasion.PursuitEvasionVecEnv(N_ARENAS, seed=0, **ENV_KWARGS)


def maddpg_at(revision: str) -> type[BaseAlgorithm]:
    """``MADDPG`` as of git ``revision``, imported beside this one: ``git archive`` of its ``sb3_maddpg/`` into a
    temporary folder, renamed ``sb3_maddpg_<revision>`` (imports rewritten), so both run in one process."""
    repo = Path(__file__).resolve().parents[1]
    name = "sb3_maddpg_" + re.sub(r"\W", "_", revision)
    archive = subprocess.run(["git", "archive", revision, "sb3_maddpg"], cwd=repo, capture_output=True, check=True)
    root = Path(tempfile.mkdtemp())
    with tarfile.open(fileobj=io.BytesIO(archive.stdout)) as tar:
        tar.extractall(root, filter="data")
    (root / "sb3_maddpg").rename(root / name)
    for path in (root / name).rglob("*.py"):
        path.write_text(re.sub(r"\bsb3_maddpg\b", name, path.read_text()))
    sys.path.insert(0, str(root))
    return importlib.import_module(name).MADDPG


def builders(warmup: int, against: str | None = None) -> dict[str, Callable[[], BaseAlgorithm]]:
    common: dict = {"batch_size": 256, "train_freq": 1, "learning_starts": warmup, "seed": 0, "buffer_size": 200_000}
    common["policy_kwargs"] = {"net_arch": NET_ARCH}
    one = {**common, "gradient_steps": 1}
    arenas = {**common, "gradient_steps": N_ARENAS}
    fast = {"matmul_precision": "bf16"}
    old: dict[str, Callable[[], BaseAlgorithm]] = {}
    if against is not None:
        old_maddpg = maddpg_at(against)
        old = {
            f"MADDPG @{against}, 1 env": lambda: old_maddpg("MlpPolicy", make_env(), **one),
            f"MADDPG @{against}, {N_ARENAS} arenas": lambda: old_maddpg("MlpPolicy", make_arenas(), **arenas),
        }
    return {
        **old,
        BASELINE: lambda: TD3("MlpPolicy", make_env(), **one),
        "MADDPG (3 agents), 1 env": lambda: MADDPG("MlpPolicy", make_env(), **one),
        "MADDPG, bf16, 1 env": lambda: MADDPG("MlpPolicy", make_env(), **fast, **one),
        f"SB3 TD3 (1 agent), {N_ARENAS} arenas": lambda: TD3("MlpPolicy", make_arenas(), **arenas),
        f"MADDPG (3 agents), {N_ARENAS} arenas": lambda: MADDPG("MlpPolicy", make_arenas(), **arenas),
        f"MADDPG, bf16, {N_ARENAS} arenas": lambda: MADDPG("MlpPolicy", make_arenas(), **fast, **arenas),
    }


def steps_per_second(model: BaseAlgorithm, steps: int) -> float:
    done_before = model.num_timesteps
    start = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    return (model.num_timesteps - done_before) / (time.perf_counter() - start)


def updates_per_second(model: BaseAlgorithm, updates: int) -> float:
    start = time.perf_counter()
    model.train(gradient_steps=updates, batch_size=256)  # type: ignore[attr-defined]
    return updates / (time.perf_counter() - start)


def update_floor_seconds(model: MADDPG, repeats: int = 200) -> dict[str, float]:
    """Lower bound of one default MADDPG update in eager PyTorch: only its matmuls (same shapes and order, on
    a copy of the model's weights), its two fused Adam steps and one replay-buffer sample, each timed in its
    own loop (best of 3 loops of ``repeats``); no elementwise op, no Python between them.

    :return: seconds per update of each part.
    """
    policy = copy.deepcopy(model.policy)
    critic, actor, batch = policy.critic, policy.actor, 256
    n = model.n_agents
    c1, c2, c3 = critic.layers  # obs -> 256, (256 + joint action) -> 128, 128 -> 1
    assert c2.extra_weight is not None
    a_layers = list(actor.layers)
    gen = th.Generator().manual_seed(0)

    def rand(*shape: int) -> th.Tensor:
        return th.randn(*shape, generator=gen)

    joint_obs, joint_act = rand(batch, c1.in_features), rand(batch, c2.extra_features)
    a_inputs = [rand(n, batch, layer.in_features) for layer in a_layers]
    a_grads = [rand(n, batch, layer.out_features) for layer in a_layers]
    h1, g2 = rand(n, batch, c1.out_features), rand(n, batch, c2.out_features)
    per_agent_joint_act = rand(n, batch, c2.extra_features)  # row i: mu_i(o_i) in the buffer's joint action

    def matmuls() -> None:
        for _ in range(2):  # target actors; the actors in the actor update
            for layer, x in zip(a_layers, a_inputs, strict=True):
                th.bmm(x, layer.weight)
        for k in range(3):  # target critics; critics; critics again with updated weights (actor update)
            th.matmul(joint_obs, c1.weight)
            th.bmm(h1, c2.weight)
            th.bmm(per_agent_joint_act, c2.extra_weight) if k == 2 else th.matmul(joint_act, c2.extra_weight)
            th.bmm(g2, c3.weight)
        # critic backward: weight gradients of the layers and the action block, input gradient of layer 2
        th.bmm(g2.transpose(1, 2), g2[:, :, :1])
        th.bmm(h1.transpose(1, 2), g2)
        th.matmul(joint_act.T, g2)
        th.bmm(g2, c2.weight.transpose(1, 2))
        th.matmul(joint_obs.T, h1)
        # actor update: the gradient with respect to the joint action, then the actors' backward
        th.bmm(g2, c2.extra_weight.transpose(1, 2))
        for k in range(len(a_layers) - 1, -1, -1):
            th.bmm(a_inputs[k].transpose(1, 2), a_grads[k])
            if k > 0:
                th.bmm(a_grads[k], a_layers[k].weight.transpose(1, 2))

    with th.no_grad():
        for param in [*critic.parameters(), *actor.parameters()]:
            # gradient-sized values: zero gradients would decay Adam's moments into denormals (slow arithmetic)
            param.grad = 1e-3 * th.randn(param.shape, generator=gen)

    def adam_steps() -> None:
        critic.optimizer.step()
        actor.optimizer.step()

    def sample() -> None:
        model.replay_buffer.sample(batch)

    parts = {}
    with th.no_grad():
        for name, work in (("matmuls", matmuls), ("Adam steps", adam_steps), ("sample", sample)):
            best = float("inf")
            for _ in range(3):
                start = time.perf_counter()
                for _ in range(repeats):
                    work()
                best = min(best, (time.perf_counter() - start) / repeats)
            parts[name] = best
    return parts


def print_update_floor(
    models: dict[str, BaseAlgorithm],
    env_rates: dict[str, list[float]],
    update_rates: dict[str, list[float]],
    best_base: float,
    repeats: int = 200,
) -> None:
    """The arithmetic floor of MADDPG's update, and what it allows at most with the rollout cost measured."""
    maddpg_name = "MADDPG (3 agents), 1 env"
    parts = update_floor_seconds(models[maddpg_name], repeats)  # type: ignore[arg-type]
    floor = sum(parts.values())
    rollout = 1.0 / max(env_rates[maddpg_name]) - 1.0 / max(update_rates[maddpg_name])
    arenas_name = f"MADDPG (3 agents), {N_ARENAS} arenas"
    rollout_arenas = max(0.0, 1.0 / max(env_rates[arenas_name]) - 1.0 / max(update_rates[arenas_name]))
    detail = ", ".join(f"{name} {seconds * 1e6:.0f}" for name, seconds in parts.items())
    print(f"MADDPG update floor (its matmuls, 2 fused Adam steps, 1 sample; nothing else): {floor * 1e6:.0f} us")
    print(f"  ({detail} us); the full update measured above: {1e6 / max(update_rates[maddpg_name]):.0f} us")
    for label, cost in (("1 env", rollout), (f"{N_ARENAS} arenas", rollout_arenas)):
        bound = 1.0 / (floor + cost)
        print(
            f"  with the measured rollout cost per env step ({label}: {cost * 1e6:.0f} us): at most {bound:.0f} "
            f"env-steps/s = {bound / best_base:.2f}x TD3"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=1600, help="timed env steps per round (each with 1 update)")
    parser.add_argument("--warmup", type=int, default=600, help="untimed steps first (= learning_starts)")
    parser.add_argument("--rounds", type=int, default=3, help="interleaved timing rounds")
    parser.add_argument("--updates", type=int, default=300, help="updates per round of the update-only timing")
    parser.add_argument("--threads", type=int, default=1, help="torch intra-op threads")
    parser.add_argument("--markdown", action="store_true", help="also print a markdown table")
    parser.add_argument("--against", help="also time MADDPG as of this git revision (same process, interleaved)")
    parser.add_argument("--only", help="time only the rows matching this regex (and the TD3 1-env baseline)")
    parser.add_argument("--quick", action="store_true", help="CI-sized: 40 timed steps, 100 warm-up, 1 round")
    args = parser.parse_args()
    floor_repeats = 200
    if args.quick:  # checks that every row still builds and trains; the figures mean nothing at this size
        args.steps, args.warmup, args.rounds, args.updates, floor_repeats = 40, 100, 1, 5, 3

    th.set_num_threads(args.threads)
    models = {}
    for name, build in builders(args.warmup, args.against).items():
        if args.only and name != BASELINE and not re.search(args.only, name):
            continue
        model = build()
        if isinstance(model, MADDPG):
            model.torch_threads = args.threads
        th.set_num_threads(args.threads)
        model.learn(args.warmup + 64)  # fill the buffer, then 64 steps that train (allocations, caches)
        model.set_logger(configure(None, []))
        models[name] = model

    env_rates: dict[str, list[float]] = {name: [] for name in models}
    update_rates: dict[str, list[float]] = {name: [] for name in models}
    for _ in range(args.rounds):
        for name, model in models.items():
            env_rates[name].append(steps_per_second(model, args.steps))
            update_rates[name].append(updates_per_second(model, args.updates))

    baseline = BASELINE
    best_base, best_base_updates = max(env_rates[baseline]), max(update_rates[baseline])
    print(f"torch {th.__version__}, {args.threads} thread(s), {platform.processor() or platform.machine()}")
    print(f"PursuitEvasion-v0 {ENV_KWARGS}, batch 256, actor 64-64, critic 256-128, 1 update/step")
    print(f"{'algorithm':44s} {'env-steps/s best (median)':>26s} {'vs TD3':>7s}", end="")
    print(f" {'updates/s best (median)':>24s} {'vs TD3':>7s}")
    rows = []
    for name in models:
        best, median = max(env_rates[name]), statistics.median(env_rates[name])
        ubest, umedian = max(update_rates[name]), statistics.median(update_rates[name])
        rows.append((name, best, median, best / best_base, ubest, umedian, ubest / best_base_updates))
        print(f"{name:44s} {best:14.0f} ({median:6.0f})     {best / best_base:6.2f}x", end="")
        print(f" {ubest:12.0f} ({umedian:6.0f})    {ubest / best_base_updates:6.2f}x")
    maddpg_name, arenas_name = "MADDPG (3 agents), 1 env", f"MADDPG (3 agents), {N_ARENAS} arenas"
    if maddpg_name in models and arenas_name in models:
        print_update_floor(models, env_rates, update_rates, best_base, floor_repeats)
    if args.markdown:
        print()
        print("| algorithm | env-steps/s (best of rounds) | median | vs TD3 | updates/s alone | vs TD3 |")
        print("|---|---|---|---|---|---|")
        for name, best, median, ratio, ubest, _, uratio in rows:
            print(f"| {name} | {best:.0f} | {median:.0f} | {ratio:.2f}x | {ubest:.0f} | {uratio:.2f}x |")


if __name__ == "__main__":
    main()
