"""Sim-to-real bench: does a scripted pursuer policy still capture on the simulated fleet under realistic
tracking noise, latency, dropped frames and tread slip, and how does the capture rate fall as latency grows?

Every point runs the same seeded starts (common random numbers) through the real deploy loop
(:class:`~sb3_maddpg.deploy.runner.DeployRunner` on a :class:`~sb3_maddpg.deploy.simulated.SimulatedFleet`,
2 m arena, condition 1, the scripted Voronoi evader driven as a robot). The swept latency is the camera's
capture-to-delivery delay; command latency (30 ms), jitter (20 ms) and the other imperfections stay at the
``realistic`` preset. ``safety.max_pose_age`` is raised with the latency so that the stale-pose stop does
not end the episodes (the point is to measure the controller, not the safety layer). The reference row
``simulator`` is the same policy in the simulator itself (``pursuit_evasion``), no deploy layer.

Writes ``docs/images/deploy_latency.png`` and the table between the ``deploy-latency`` markers of
``docs/hardware.md``::

    python benchmarks/bench_deploy_latency.py --episodes 40
    python benchmarks/bench_deploy_latency.py --quick      # CI-sized: 2 episodes, 2 latencies, writes nothing
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import re
import time
from pathlib import Path

import numpy as np

from pursuit_evasion import ArenaConfig
from pursuit_evasion.core import sample_start
from pursuit_evasion.dynamics import step_unicycle
from pursuit_evasion.evaders import evader_context, make_evader
from pursuit_evasion.scripted import make_scripted_policy
from sb3_maddpg.application.policies import ScriptedPursuerPolicy
from sb3_maddpg.deploy.fleet_config import default_fleet_config
from sb3_maddpg.deploy.runner import run_simulated_episodes

ROOT = Path(__file__).resolve().parents[1]
LATENCIES = (0.0, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0, 1.5)
POLICIES = ("encircle", "pure_pursuit")


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95% Wilson score interval of a proportion k/n."""
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def simulator_reference(policy: str, episodes: int, seed: int, condition: int) -> dict:
    """The scripted policy in the simulator itself (poses exact, no latency), same start distribution."""
    config = ArenaConfig.from_condition(condition)
    pursue, evade, ctx = make_scripted_policy(policy), make_evader("voronoi"), evader_context(config)
    rng = np.random.default_rng(seed)
    times = []
    for _ in range(episodes):
        p, e = sample_start(rng, config)
        p, e = p[None], e[None]
        for step in range(1, config.max_steps + 1):
            turn_p, turn_e = pursue(p, e, config), evade(e, p, ctx)
            p = step_unicycle(
                p, turn_p, config.pursuer_speed, config.pursuer_max_turn_rate, config.dt, config.arena_radius
            )
            e = step_unicycle(e, turn_e, config.evader_speed, config.evader_turn_rate, config.dt, config.arena_radius)
            if np.any(np.hypot(*(p[0, :, :2] - e[0, :2]).T) <= config.capture_distance):
                times.append(step * config.dt)
                break
    return {"captures": len(times), "episodes": episodes, "time_sim": times, "saturation": 0.0, "stops": 0}


def deploy_point(policy: str, latency: float | None, episodes: int, seed: int, condition: int) -> dict:
    """``latency=None``: the ideal fleet (no noise, no latency); else the realistic one with that latency."""
    base = default_fleet_config(condition=condition, preset="ideal" if latency is None else "realistic")
    if latency is None:
        config = base
    else:
        config = base.with_changes(
            simulation=_replace(base.simulation, tracking_latency=latency),
            safety=_replace(base.safety, max_pose_age=latency + 0.05 + 0.25),
        )
    results = run_simulated_episodes(config, ScriptedPursuerPolicy(policy), episodes, seed=seed, handle_signals=False)
    ticks = sum(r.steps for r in results)
    return {
        "captures": sum(r.captured for r in results),
        "episodes": episodes,
        "time_sim": [r.time_to_capture_sim for r in results if r.captured],
        "saturation": sum(r.saturation_events for r in results) / max(ticks * len(config.driven_robots), 1),
        "stops": sum(r.aborted for r in results),
        "period": config.control_period,
    }


def _replace(obj: object, **changes: float) -> object:
    """A copy of a fleet-config section (a pydantic model) or a dataclass with some fields changed, validated."""
    if hasattr(obj, "model_validate"):
        return type(obj).model_validate({**obj.model_dump(), **changes})
    return dataclasses.replace(obj, **changes)


def table(rows: list[dict]) -> str:
    lines = [
        "| policy | setting | camera latency (s) | latency / control period | capture rate | 95% CI "
        "| mean time to capture (sim s) | saturations per robot-tick | safety stops |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lo, hi = wilson(r["captures"], r["episodes"])
        t = f"{np.mean(r['time_sim']):.1f}" if r["time_sim"] else "-"
        lat = "-" if r["latency"] is None else f"{r['latency']:.2f}"
        ratio = "-" if r["latency"] is None or "period" not in r else f"{r['latency'] / r['period']:.1f}"
        lines.append(
            f"| {r['policy']} | {r['setting']} | {lat} | {ratio} | {r['captures']}/{r['episodes']} "
            f"({100 * r['captures'] / r['episodes']:.0f}%) | {100 * lo:.0f}-{100 * hi:.0f}% | {t} "
            f"| {r['saturation']:.3f} | {r['stops']} |"
        )
    return "\n".join(lines)


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    colours = {"encircle": "tab:green", "pure_pursuit": "tab:blue"}
    for policy in POLICIES:
        pts = [r for r in rows if r["policy"] == policy and r["setting"] == "realistic"]
        if not pts:
            continue
        x = np.array([r["latency"] for r in pts])
        rate = np.array([r["captures"] / r["episodes"] for r in pts])
        ci = np.array([wilson(r["captures"], r["episodes"]) for r in pts])
        ax1.plot(x, 100 * rate, "o-", color=colours[policy], label=f"{policy} (realistic fleet)")
        ax1.fill_between(x, 100 * ci[:, 0], 100 * ci[:, 1], color=colours[policy], alpha=0.15)
        times = [np.mean(r["time_sim"]) if r["time_sim"] else np.nan for r in pts]
        ax2.plot(x, times, "o-", color=colours[policy], label=policy)
        for setting, marker in (("simulator", "*"), ("ideal fleet", "s")):
            ref = [r for r in rows if r["policy"] == policy and r["setting"] == setting]
            if ref:
                ax1.plot(
                    [0.0],
                    [100 * ref[0]["captures"] / ref[0]["episodes"]],
                    marker,
                    color=colours[policy],
                    markersize=10 if marker == "*" else 6,
                    linestyle="none",
                    label=f"{policy}: {setting}",
                )
    period = next(r["period"] for r in rows if "period" in r)
    for ax in (ax1, ax2):
        ax.set_xlabel("camera latency (s)")
        ax.axvline(period, color="grey", linestyle=":", linewidth=1)
        ax.grid(alpha=0.3)
    ax1.set_ylabel("capture rate (%)")
    ax1.set_ylim(-5, 105)
    ax1.set_title("Capture rate vs latency (2 m arena, condition 1)")
    ax1.legend(fontsize=7, loc="lower left")
    ax2.set_ylabel("mean time to capture (simulated s)")
    ax2.set_title(f"Time to capture (dotted: control period {period:.2f} s)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def update_doc(doc: Path, text: str) -> bool:
    """Replace the block between the deploy-latency markers of ``doc``; False if there are no markers."""
    if not doc.is_file():
        return False
    content = doc.read_text()
    pattern = re.compile(r"(<!-- deploy-latency:start -->\n).*?(<!-- deploy-latency:end -->)", re.S)
    if not pattern.search(content):
        return False
    doc.write_text(pattern.sub(lambda m: m.group(1) + text + "\n" + m.group(2), content))
    return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=30, help="episodes per point (default 30)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--condition", type=int, default=1)
    parser.add_argument("--latencies", type=float, nargs="+", default=list(LATENCIES))
    parser.add_argument("--policies", nargs="+", default=list(POLICIES), choices=POLICIES)
    parser.add_argument("--plot", type=Path, default=ROOT / "docs" / "images" / "deploy_latency.png")
    parser.add_argument("--doc", type=Path, default=ROOT / "docs" / "hardware.md")
    parser.add_argument("--quick", action="store_true", help="CI-sized: 2 episodes at 2 latencies; no plot, no doc")
    args = parser.parse_args()
    if args.quick:
        args.episodes, args.latencies = 2, [0.0, 0.2]
    rows = []
    start = time.perf_counter()
    for policy in args.policies:
        ref = simulator_reference(policy, args.episodes, args.seed, args.condition)
        rows.append(ref | {"policy": policy, "setting": "simulator", "latency": None})
        ideal = deploy_point(policy, None, args.episodes, args.seed, args.condition)
        rows.append(ideal | {"policy": policy, "setting": "ideal fleet", "latency": None})
        for latency in args.latencies:
            point = deploy_point(policy, latency, args.episodes, args.seed, args.condition)
            rows.append(point | {"policy": policy, "setting": "realistic", "latency": latency})
            print(
                f"{policy:12s} latency {latency:.2f} s: {point['captures']}/{point['episodes']} captured "
                f"({time.perf_counter() - start:.0f} s)",
                flush=True,
            )
    text = table(rows)
    elapsed = time.perf_counter() - start
    note = (
        f"\n\n{args.episodes} episodes per row, seed {args.seed}, condition {args.condition}; "
        f"`python benchmarks/bench_deploy_latency.py --episodes {args.episodes}` ({elapsed:.0f} s on this machine)."
    )
    print(text + note)
    if args.quick:  # a CI-sized table must not replace the real one in the docs
        return
    plot(rows, args.plot)
    print(f"wrote {args.plot}")
    if update_doc(args.doc, text + note):
        print(f"updated the table in {args.doc}")


if __name__ == "__main__":
    main()
