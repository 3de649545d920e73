"""Time to result: train from scratch and report when a periodic 100-episode condition-3 evaluation against the
full-strength evader first reaches the paper's 93.2% (Table 3, condition 3).

For each seed the script trains ``CONFIG`` with ``sb3-maddpg train``'s own machinery (``--eval-freq`` env steps
between condition-3 evaluations, 100 episodes each), stops the run at the first evaluation that reaches the target
(``--stop-at-capture``; nothing after it is timed) and reads the run's summary.csv: the first evaluation at or above the
target gives the wall minutes (training and the evaluations before it, as a user waits for them), the env steps
and the gradient steps. ``--from-runs`` reads existing run directories instead of training (the study's runs).
It prints one line per seed and the median.

Run: python benchmarks/bench_time_to_result.py zoo_configs/encircle_study/body.yml --seeds 0 1 2
     python benchmarks/bench_time_to_result.py --from-runs runs/study/body-s0 runs/study/body-s1
"""

from __future__ import annotations

import argparse
import csv
import json
import statistics
from pathlib import Path

import yaml

TARGET = 0.932


def time_to_result(run_dir: Path, target: float) -> dict:
    """The first evaluation of ``run_dir`` at or above ``target``: wall minutes, env steps, gradient steps."""
    entry = next(iter(yaml.safe_load((run_dir / "config.yml").read_text()).values()))
    updates_per_env_step = entry.get("gradient_steps", 1) / (entry.get("n_envs", 1) * entry.get("train_freq", 1))
    warmup = entry.get("learning_starts", 0)  # random steps before the first update
    rows = list(csv.DictReader((run_dir / "summary.csv").open()))
    run_record = run_dir / "run.json"
    sessions = json.loads(run_record.read_text()).get("sessions", []) if run_record.exists() else []
    wall_s = run_wall_seconds(rows, [int(session.get("from_steps", 0)) for session in sessions] or None)
    # condition 3's column: a run evaluated in several conditions (train --eval-condition) has one per condition;
    # an older run's eval_capture_rate is its first training condition's, condition 3 in the study's configs
    column = "eval_c3_capture_rate" if rows and "eval_c3_capture_rate" in rows[0] else "eval_capture_rate"
    for row, seconds in zip(rows, wall_s, strict=True):
        if row[column] and float(row[column]) >= target:
            steps = int(row["timesteps"])
            return {
                "run": str(run_dir),
                "reached": True,
                "capture_rate": float(row[column]),
                "wall_min": seconds / 60,
                "env_steps": steps,
                "gradient_steps": int(max(steps - warmup, 0) * updates_per_env_step),
            }
    last = rows[-1] if rows else {}
    return {
        "run": str(run_dir),
        "reached": False,
        "best_capture_rate": max((float(r[column]) for r in rows if r[column]), default=0),
        "wall_min": (wall_s[-1] if wall_s else 0.0) / 60,
        "env_steps": int(last.get("timesteps", 0)),
    }


def run_wall_seconds(rows: list[dict], session_starts: list[int] | None = None) -> list[float]:
    """Training wall seconds since the run's start at each summary row, summed over its sessions (a resumed run's
    ``session_time_s`` starts again from zero; the time between a session's last row and its stop, and between
    sessions, is left out). ``session_starts``: the env steps each session started from (``run.json``'s
    ``from_steps``); without them a drop in ``session_time_s`` marks a new session. A row without a time (a run
    cut off while writing it) repeats the previous figure."""
    total, offset, previous, session = [], 0.0, 0.0, 0
    starts = sorted(session_starts or [])
    for row in rows:
        text = (row.get("session_time_s") or "").strip()
        seconds = float(text) if text else previous
        steps = int(row["timesteps"])
        new_session = seconds < previous
        if starts:
            index = sum(1 for start in starts if start < steps) - 1
            new_session, session = index > session, max(index, session)
        if new_session:  # a resumed session: the earlier ones' time comes first
            offset += previous
        previous = seconds
        total.append(offset + seconds)
    return total


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("config", nargs="?", help="zoo-format YAML to train (its only entry)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--eval-freq", type=int, default=37_500, help="env steps between evaluations")
    parser.add_argument("--target", type=float, default=TARGET)
    parser.add_argument("--runs-root", default="runs/time_to_result")
    parser.add_argument("--from-runs", nargs="+", type=Path, help="read these run directories instead of training")
    args = parser.parse_args()
    if args.from_runs:
        run_dirs = args.from_runs
    else:
        if args.config is None:
            parser.error("give a CONFIG to train, or --from-runs RUN_DIR ...")
        from sb3_maddpg.application.training import TrainOptions, start_training

        run_dirs = []
        for seed in args.seeds:
            run_dir = Path(args.runs_root) / f"{Path(args.config).stem}-s{seed}"
            options = TrainOptions(
                config=args.config,
                seed=seed,
                run_dir=str(run_dir),
                eval_freq=args.eval_freq,
                eval_episodes=100,
                eval_conditions=[3],
                stop_at_capture_rate=args.target,  # what follows the target is not timed
            )
            start_training(options)
            run_dirs.append(run_dir)
    results = [time_to_result(Path(d), args.target) for d in run_dirs]
    for result in results:
        print(json.dumps(result))
    reached = [r for r in results if r["reached"]]
    print(
        f"target {100 * args.target:.1f}% reached in {len(reached)} of {len(results)} runs; median wall minutes "
        f"over all runs (unreached: their whole run, a lower bound): "
        f"{statistics.median(r['wall_min'] for r in results):.1f}"
    )


if __name__ == "__main__":
    main()
