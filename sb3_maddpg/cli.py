"""The ``sb3-maddpg`` command (also ``python -m sb3_maddpg``): train, evaluate, record, plot, deploy.

Exit status: 0 done; 1 a failure while running; 2 bad arguments or configuration (the message names the
value and the accepted ones); 130 training interrupted (a checkpoint was written; continue with ``--resume``).
See docs/cli.md for every command with example output.

The commands import their modules (torch, SB3, the application) when they run, not at import time, so that
``sb3-maddpg --help`` and a bad argument answer at once; no import here dodges a cycle.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

EXIT_OK, EXIT_FAILURE, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130

__all__ = ["build_parser", "main"]


def _int_at_least(minimum: int) -> Callable[[str], int]:
    """An argparse ``type`` accepting ints >= ``minimum``, with a message naming the bad value."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an int >= {minimum}, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected an int >= {minimum}, got {value}")
        return value

    return parse


_positive_int = _int_at_least(1)
_non_negative_int = _int_at_least(0)


def _non_negative_float(text: str) -> float:
    """An argparse ``type`` accepting finite numbers >= 0, with a message naming the bad value."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}") from None
    if not (value >= 0 and value != float("inf")):
        raise argparse.ArgumentTypeError(f"expected a finite number >= 0, got {text!r}")
    return value


def _number_or_off(text: str) -> float | str:
    """An argparse ``type`` for ``--stop-at-capture``: a number (its range is checked in one place,
    ``check_stop_at_capture_rate``), or ``off`` (no stopping rate; on ``--resume`` it lifts the run's)."""
    if text.strip().lower() == "off":
        return "off"
    try:
        return float(text) + 0.0  # -0.0 -> 0.0
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a capture rate in [0, 1] or 'off', got {text!r}") from None


def _add_train(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "train",
        help="train MADDPG from a zoo-format YAML entry into a run directory",
        description="Train MADDPG from a zoo-format YAML entry (no rl_zoo3 needed) into runs/<name>-<timestamp>/: "
        "config.yml, run.json, tensorboard/, checkpoints/ (model + replay buffer), best_model.zip, final_model.zip, "
        "summary.csv. Periodic evaluations use the paper's protocol.",
    )
    parser.add_argument("config", nargs="?", help="zoo-format YAML, e.g. zoo_configs/quick.yml (not with --resume)")
    parser.add_argument("--env-id", help="entry (env id) of the YAML; default: the file's only entry")
    parser.add_argument("--seed", type=_non_negative_int, default=0, help="seed of model and arenas (default 0)")
    parser.add_argument("--n-timesteps", type=_positive_int, help="override the entry's n_timesteps")
    parser.add_argument("--n-envs", type=_positive_int, help="override the entry's n_envs (parallel arenas)")
    parser.add_argument("--run-dir", help="run directory (default: <runs-root>/<name>-<timestamp>)")
    parser.add_argument("--runs-root", default="runs", help="parent of the default run directories (default runs)")
    parser.add_argument("--name", help="run name (default: <env id>-seed<seed>)")
    parser.add_argument(
        "--eval-freq", type=_non_negative_int, help="env steps between evaluations (default: see docs; 0: none)"
    )
    parser.add_argument("--eval-episodes", type=_positive_int, default=50, help="episodes per evaluation (50)")
    parser.add_argument(
        "--eval-condition",
        type=int,
        nargs="+",
        choices=(1, 2, 3),
        metavar="C",
        help="conditions of every evaluation (default: the first of the training mixture); the best model has the "
        "highest lowest capture rate among them, then the shortest mean time to capture",
    )
    parser.add_argument(
        "--stop-at-capture",
        type=_number_or_off,
        metavar="RATE",
        help="stop at the first evaluation whose capture rate (first evaluation condition) is at least RATE, in "
        "[0, 1] (e.g. 0.932, Table 3's 93.2%%), or 'off'; default: train the whole budget. With --resume it "
        "replaces the run's rate, and 'off' lifts it (default: keep the run's)",
    )
    parser.add_argument(
        "--save-freq", type=_non_negative_int, help="env steps between checkpoints (default: see docs; 0: only at end)"
    )
    parser.add_argument(
        "--save-interval-s",
        type=_non_negative_float,
        default=600.0,
        help="seconds of training between checkpoints, besides --save-freq (default 600; 0: none by time)",
    )
    parser.add_argument(
        "--progress-bar", action=argparse.BooleanOptionalAction, default=None, help="default: on in a terminal"
    )
    parser.add_argument("--verbose", type=int, choices=(0, 1, 2), default=0, help="SB3 verbosity (default 0)")
    parser.add_argument("--device", default="auto", help="torch device (default auto)")
    parser.add_argument("--resume", metavar="RUN_DIR", help="continue a run from its last checkpoint")
    parser.add_argument("--dry-run", action="store_true", help="validate and print the resolved config, then exit")
    parser.add_argument(
        "--seeds",
        type=_non_negative_int,
        nargs="+",
        metavar="SEED",
        help="train one run per seed, one after the other, into <runs-root>/<name>-seed<SEED>-<timestamp> "
        "(replaces --seed); then compare them with `sb3-maddpg evaluate RUN_DIR ... --aggregate`",
    )
    parser.set_defaults(func=run_train)


def _add_model_arguments(parser: argparse.ArgumentParser, many: bool) -> None:
    from sb3_maddpg.application.policies import SCRIPTED_POLICY_NAMES

    help_model = "MADDPG zip, run directory (its best_model.zip) or a scripted policy name"
    parser.add_argument("model", nargs="*" if many else "?", help=help_model)
    parser.add_argument(
        "--policy",
        action="append",
        choices=SCRIPTED_POLICY_NAMES,
        default=[],
        help="a scripted pursuer policy (repeatable)" if many else "a scripted pursuer policy instead of MODEL",
    )
    parser.add_argument("--device", default="cpu", help="torch device for the model (default cpu)")
    parser.add_argument(
        "--trust-model",
        action="store_true",
        help="read the model by full unpickling, which runs any code the file carries (only for files you trust; "
        "by default models are read without unpickling, see docs/security.md)",
    )


def _add_scenario_arguments(parser: argparse.ArgumentParser, default_conditions: list[int], default_episodes: int):
    from pursuit_evasion import CONDITIONS, EVADERS

    parser.add_argument(
        "--condition",
        type=int,
        nargs="+",
        choices=sorted(CONDITIONS),
        default=default_conditions,
        help=f"Table 3 condition(s) (default {' '.join(map(str, default_conditions))})",
    )
    parser.add_argument(
        "--episodes", type=_positive_int, default=default_episodes, help=f"episodes per condition ({default_episodes})"
    )
    parser.add_argument("--evader", choices=sorted(EVADERS), default="voronoi", help="evader (default voronoi)")
    parser.add_argument("--seed", type=_non_negative_int, default=0, help="seed of the starts (default 0)")
    parser.add_argument("--max-steps", type=_positive_int, help="time limit in steps (default 2500 = 250 s)")
    parser.add_argument("--n-pursuers", type=int, help="number of pursuers (default: the model's, or 3)")


def _add_evaluate(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "evaluate",
        help="the paper's evaluation protocol: a Table 3-like capture-rate table",
        description="Evaluate policies with the paper's protocol (section 4.1): full-strength evader, no noise, "
        "capture rate with a 95% Wilson interval, mean and median time to capture over captured episodes, "
        "timeouts counted as failures. Prints a markdown table shaped like Table 3 (or JSON).",
    )
    _add_model_arguments(parser, many=True)
    _add_scenario_arguments(parser, [1, 2, 3], 500)
    parser.add_argument("--out", help="also write evaluation.md and evaluation.json into this folder")
    parser.add_argument("--json", action="store_true", help="print JSON instead of the markdown table")
    parser.add_argument("--save-episodes", metavar="DIR", help="save every episode's log (.npz) under DIR")
    parser.add_argument(
        "--aggregate",
        action="store_true",
        help="the MODELs are seeds of one configuration: also report, per condition, their capture rates and "
        "the interquartile mean with a 95%% bootstrap interval (as rliable)",
    )
    parser.set_defaults(func=run_evaluate)


def _add_record(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "record",
        help="GIF/MP4 of episodes and a trajectory PNG like Fig. 3",
        description="Simulate episodes (or replay episode logs with --from-log) and write one animation per "
        "episode, its log (.npz) and trajectories.png (snapshots with trails, like Fig. 3).",
    )
    _add_model_arguments(parser, many=False)
    _add_scenario_arguments(parser, [3], 3)
    parser.add_argument("--from-log", nargs="+", metavar="PATH", help="episode log(s) or folders of them to replay")
    parser.add_argument("--out", default="recordings", help="output folder (default recordings)")
    parser.add_argument("--format", choices=("gif", "mp4"), default="gif", help="animation format (default gif)")
    parser.add_argument("--fps", type=float, default=20.0, help="animation frames per second (default 20)")
    parser.add_argument("--stride", type=_positive_int, default=2, help="simulation steps per frame (default 2)")
    parser.add_argument("--snapshots", type=_positive_int, default=4, help="snapshots per row of the PNG (4)")
    parser.add_argument("--no-video", action="store_true", help="only the trajectory PNG (and the logs)")
    parser.set_defaults(func=run_record)


def _add_plot(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "plot",
        help="training curves like Fig. 1 from a run's tensorboard events",
        description="Plot episode reward (rolling mean) and capture rate of training and evaluation episodes "
        "from a run's tensorboard event files, as a PNG (default RUN_DIR/training_curves.png).",
    )
    parser.add_argument("run_dir", help="run directory (or any folder holding tensorboard event files)")
    parser.add_argument("--out", help="PNG path (default RUN_DIR/training_curves.png)")
    parser.add_argument("--window", type=_positive_int, default=10, help="reward rolling-mean window (10 episodes)")
    parser.add_argument("--capture-window", type=_positive_int, default=100, help="capture-rate window (100)")
    parser.set_defaults(func=run_plot)


def _add_sweep(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "sweep",
        help="tune hyper-parameters: an Optuna study through rl-baselines3-zoo (workers join with the same command)",
        description="A front over `python -m sb3_maddpg.zoo train --optimize` (needs the [zoo] extra; PostgreSQL "
        "needs [sweeps]): prints the zoo command it runs, then runs it. The objective is the capture rate of the "
        "periodic evaluation; the study lives in --storage (default: a SQLite file in LOG_FOLDER/maddpg/), so the "
        "same command started again, here or on another machine with a database URL, adds a worker to the study. "
        "Each worker writes LOG_FOLDER/maddpg/<study>_best.yml (train it with `sb3-maddpg train`) and "
        "<study>_trials.csv. See docs/sweeps.md.",
    )
    parser.add_argument("config", help="zoo-format YAML whose entry the trials start from, e.g. zoo_configs/quick.yml")
    parser.add_argument("--env-id", help="entry (env id) of the YAML; default: the file's only entry")
    parser.add_argument("--trials", type=_positive_int, default=10, help="trials this worker runs (default 10)")
    parser.add_argument("--total-trials", type=_positive_int, help="stop once the study holds this many trials")
    parser.add_argument("--storage", help="study database URL (default sqlite:///LOG_FOLDER/maddpg/<study>.db)")
    parser.add_argument("--study-name", help="study name (default maddpg-<env id>)")
    parser.add_argument(
        "--search-space", help="YAML of ranges replacing the default ones (zoo_configs/search_space.yml)"
    )
    parser.add_argument("--n-timesteps", type=_positive_int, help="env steps per trial (default: the entry's)")
    parser.add_argument("--evaluations", type=_positive_int, default=4, help="evaluations per trial, for pruning (4)")
    parser.add_argument("--eval-episodes", type=_positive_int, default=20, help="episodes per evaluation (20)")
    parser.add_argument("--sampler", choices=("tpe", "random"), default="tpe", help="Optuna sampler (default tpe)")
    parser.add_argument("--pruner", choices=("median", "halving", "none"), default="median", help="(default median)")
    parser.add_argument("--log-folder", default="logs", help="the zoo's log folder (default logs)")
    parser.add_argument("--heartbeat-interval", type=_positive_int, default=60, help="seconds (default 60)")
    parser.add_argument("--seed", type=_non_negative_int, default=0, help="seed of the trials (default 0)")
    parser.set_defaults(func=run_sweep)


def _add_deploy(subparsers: Any) -> None:
    try:
        from sb3_maddpg.deploy.cli import add_deploy_subparser
    except ImportError as exc:  # the deploy layer is optional at run time; say why it is missing
        reason = f"the deploy layer cannot be imported: {exc}"
        parser = subparsers.add_parser("deploy", help=f"(unavailable: {exc})")
        parser.set_defaults(func=lambda args: _fail("deploy", reason))
        return
    add_deploy_subparser(subparsers)


def build_parser() -> argparse.ArgumentParser:
    """The ``sb3-maddpg`` argument parser (every subcommand)."""
    from sb3_maddpg import __version__

    parser = argparse.ArgumentParser(
        prog="sb3-maddpg",
        description="MADDPG pursuers that encircle a faster evader: train, evaluate, record, plot, deploy.",
    )
    parser.add_argument("--version", action="version", version=f"sb3-maddpg {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_train(subparsers)
    _add_evaluate(subparsers)
    _add_record(subparsers)
    _add_plot(subparsers)
    _add_sweep(subparsers)
    _add_deploy(subparsers)
    return parser


def _fail(command: str, message: str, status: int = EXIT_USAGE) -> int:
    print(f"sb3-maddpg {command}: error: {message}", file=sys.stderr)
    return status


def _policies(args: argparse.Namespace, config: Any = None) -> list[Any]:
    from sb3_maddpg.application.policies import load_pursuer_policy
    from sb3_maddpg.common.utils import resolve_device

    specs = [*args.model, *args.policy] if isinstance(args.model, list) else [args.model, *args.policy]
    specs = [spec for spec in specs if spec is not None]
    resolve_device(args.device)  # also with scripted policies only: a bad --device is an error, not ignored
    if not specs:
        raise ValueError("give a MODEL (zip, run directory or scripted name) or --policy {encircle,pure_pursuit}")
    policies = [load_pursuer_policy(spec, config, args.device, args.trust_model) for spec in specs]
    if any(policy.observation is not None for policy in policies):  # a learned policy: torch is loaded
        import torch

        torch.set_num_threads(1)  # small MLPs: a second thread does not pay, and it thrashes a shared machine
    return policies


def _scenario_overrides(args: argparse.Namespace, policies: Sequence[Any]) -> dict[str, Any]:
    overrides: dict[str, Any] = {}
    if args.max_steps is not None:
        overrides["max_steps"] = args.max_steps
    model_sizes = {p.n_pursuers for p in policies if hasattr(p, "n_pursuers")}
    if len(model_sizes) > 1:
        raise ValueError(f"the models control different numbers of pursuers {sorted(model_sizes)}; evaluate separately")
    n_pursuers = args.n_pursuers if args.n_pursuers is not None else next(iter(model_sizes), None)
    if n_pursuers is not None:
        overrides["n_pursuers"] = n_pursuers
    return overrides


def run_train(args: argparse.Namespace) -> int:
    """``sb3-maddpg train``."""
    from sb3_maddpg.application.run_config import load_run_config
    from sb3_maddpg.application.training import (
        KEEP_RUN_RATE,
        TrainOptions,
        check_eval_conditions,
        check_stop_at_capture_rate,
        default_eval_freq,
        default_save_freq,
        eval_conditions,
        new_run_dir,
        resume_training,
        start_training,
    )

    if args.seeds is not None:
        return _run_train_seeds(args)
    progress = sys.stderr.isatty() if args.progress_bar is None else args.progress_bar
    argv = list(sys.argv)
    if args.resume is not None:
        if args.config is not None:
            return _fail("train", "give either CONFIG or --resume RUN_DIR (the run's config.yml is used)")
        if args.dry_run:
            return _fail("train", "--dry-run checks a CONFIG before a run starts; it does not take --resume")
        fixed = (
            ("--env-id", args.env_id),
            ("--n-envs", args.n_envs),
            ("--run-dir", args.run_dir),
            ("--name", args.name),
            ("--eval-freq", args.eval_freq),
            ("--eval-condition", args.eval_condition),
            ("--save-freq", args.save_freq),
        )
        ignored = [flag for flag, value in fixed if value is not None]
        if ignored:
            return _fail(
                "train",
                f"{', '.join(ignored)} cannot change when resuming (the replay buffer, the run's best model and "
                "run.json fix them)",
            )
        stop_at = KEEP_RUN_RATE if args.stop_at_capture is None else args.stop_at_capture
        stop_at = None if stop_at == "off" else stop_at
        change = "" if stop_at is KEEP_RUN_RATE else f" (stop-at-capture rate now {stop_at})"
        print(f"resuming {args.resume}{change}", flush=True)
        result = resume_training(
            args.resume, args.n_timesteps, progress, args.verbose, argv, stop_at_capture_rate=stop_at
        )
    else:
        if args.config is None:
            return _fail("train", "give a CONFIG (zoo-format YAML, e.g. zoo_configs/quick.yml) or --resume RUN_DIR")
        stop_at_capture = None if args.stop_at_capture == "off" else args.stop_at_capture
        if args.dry_run:
            check_eval_conditions(args.eval_condition)
            check_stop_at_capture_rate(stop_at_capture)
            overrides = {"n_timesteps": args.n_timesteps, "n_envs": args.n_envs}
            run_config = load_run_config(args.config, args.env_id, overrides)
            name = args.name or f"{run_config.env_id}-seed{args.seed}"
            run_dir = args.run_dir or new_run_dir(args.runs_root, name)
            n = run_config.n_timesteps
            eval_freq = default_eval_freq(n) if args.eval_freq is None else args.eval_freq
            save_freq = default_save_freq(n) if args.save_freq is None else args.save_freq
            print(f"# {args.config} is valid; run directory would be {run_dir}")
            conditions = args.eval_condition or eval_conditions({}, run_config)
            print(
                f"# eval every {eval_freq} steps ({args.eval_episodes} episodes in condition "
                f"{', '.join(map(str, conditions))}), checkpoint every {save_freq} steps and every "
                f"{args.save_interval_s:g} s"
            )
            print(run_config.to_yaml(), end="")
            return EXIT_OK
        options = TrainOptions(
            config=args.config,
            env_id=args.env_id,
            seed=args.seed,
            n_timesteps=args.n_timesteps,
            n_envs=args.n_envs,
            run_dir=args.run_dir,
            runs_root=args.runs_root,
            name=args.name,
            eval_freq=args.eval_freq,
            eval_episodes=args.eval_episodes,
            eval_conditions=args.eval_condition,
            stop_at_capture_rate=stop_at_capture,
            save_freq=args.save_freq,
            save_interval_s=args.save_interval_s,
            progress_bar=progress,
            verbose=args.verbose,
            device=args.device,
            argv=argv,
        )
        result = start_training(options)
    print(f"run directory: {result.run_dir} ({result.num_timesteps} steps)")
    if result.best is not None:
        ttc = result.best.get("mean_time_to_capture_s")
        print(
            f"best evaluation: capture rate {100 * result.best['capture_rate']:.1f}% at step {result.best['timesteps']}"
            + ("" if ttc is None else f", mean time to capture {ttc:.2f} s")
        )
    if result.interrupted:
        print(f"interrupted; checkpoint written. Continue with: sb3-maddpg train --resume {result.run_dir}")
        return EXIT_INTERRUPTED
    print(f"next: sb3-maddpg evaluate {result.run_dir}   |   sb3-maddpg plot {result.run_dir}")
    return EXIT_OK


def _run_train_seeds(args: argparse.Namespace) -> int:
    """``sb3-maddpg train CONFIG --seeds S1 S2 ...``: one ``train`` per seed (the config is validated first), then a
    summary and the command that aggregates them."""
    from sb3_maddpg.application.run_config import load_run_config
    from sb3_maddpg.application.training import new_run_dir

    conflicts = [flag for flag, value in (("--resume", args.resume), ("--run-dir", args.run_dir)) if value]
    if conflicts:
        return _fail("train", f"--seeds trains one new run directory per seed; it cannot take {', '.join(conflicts)}")
    if args.config is None:
        return _fail("train", "give a CONFIG (zoo-format YAML) with --seeds")
    if len(set(args.seeds)) != len(args.seeds):
        return _fail("train", f"--seeds has repeated seeds {args.seeds}")
    run_config = load_run_config(args.config, args.env_id, {"n_timesteps": args.n_timesteps, "n_envs": args.n_envs})
    name = args.name or run_config.env_id
    run_dirs = []
    for seed in args.seeds:
        seed_name = f"{name}-seed{seed}"
        run_dir = str(new_run_dir(args.runs_root, seed_name))
        print(f"# seed {seed}: {run_dir}", flush=True)
        one_seed = argparse.Namespace(**{**vars(args), "seeds": None, "seed": seed, "name": seed_name})
        one_seed.run_dir = run_dir
        status = run_train(one_seed)
        if args.dry_run:
            continue
        if status != EXIT_OK:
            print(f"seed {seed} stopped (exit {status}); runs so far: {' '.join(run_dirs + [run_dir])}")
            return status
        run_dirs.append(run_dir)
    if run_dirs:
        print(f"\n{len(run_dirs)} runs: {' '.join(run_dirs)}")
        print(f"next: sb3-maddpg evaluate {' '.join(run_dirs)} --aggregate")
    return EXIT_OK


def run_evaluate(args: argparse.Namespace) -> int:
    """``sb3-maddpg evaluate``."""
    from sb3_maddpg.application.evaluation import evaluate_conditions, results_json, results_markdown

    policies = _policies(args)
    if args.aggregate and len(policies) < 2:
        return _fail("evaluate", f"--aggregate needs the runs of at least 2 seeds, got {len(policies)} MODEL")
    overrides = _scenario_overrides(args, policies)
    start = time.perf_counter()
    rows = evaluate_conditions(
        policies, args.condition, args.episodes, args.seed, args.evader, log_dir=args.save_episodes, **overrides
    )
    elapsed = time.perf_counter() - start
    table, data = results_markdown(rows), results_json(rows)
    if args.aggregate:
        table, data = _with_aggregate(rows, table)
    if args.json:
        print(data)
    else:
        print(table)
        print(
            f"\n{args.episodes} episodes per row, {args.evader} evader at full strength, deterministic policies, "
            f"seed {args.seed}; {elapsed:.1f} s"
        )
    if args.out is not None:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "evaluation.md").write_text(table + "\n")
        (out / "evaluation.json").write_text(data + "\n")
        print(f"wrote {out / 'evaluation.md'} and {out / 'evaluation.json'}", file=sys.stderr)
    if args.save_episodes is not None:
        print(f"episode logs under {args.save_episodes}", file=sys.stderr)
    return EXIT_OK


def _with_aggregate(rows: Sequence[Any], table: str) -> tuple[str, str]:
    """The evaluation table and JSON with the over-seeds aggregate added (``evaluate --aggregate``)."""
    import json
    from dataclasses import asdict

    from sb3_maddpg.application.aggregate import aggregate_markdown, aggregate_seeds
    from sb3_maddpg.application.evaluation import results_json

    aggregates = aggregate_seeds(rows)
    table += (
        f"\n\nOver the {len(aggregates[0].policies)} runs (seeds): interquartile mean of the capture rates with a "
        "95% percentile bootstrap interval (50,000 resamples of the runs)\n\n" + aggregate_markdown(aggregates)
    )
    data = {"evaluations": json.loads(results_json(rows)), "aggregate": [asdict(item) for item in aggregates]}
    return table, json.dumps(data, indent=2)


def run_sweep(args: argparse.Namespace) -> int:
    """``sb3-maddpg sweep``: the equivalent ``python -m sb3_maddpg.zoo train --optimize`` command, printed and run."""
    import shlex

    from sb3_maddpg import zoo
    from sb3_maddpg.application.run_config import load_yaml, select_entry

    env_id, _ = select_entry(load_yaml(args.config), args.env_id, args.config)
    zoo_args = ["train", "--algo", "maddpg", "--env", env_id, "-conf", args.config, "-f", args.log_folder]
    zoo_args += ["--optimize", "--n-trials", str(args.trials), "--n-evaluations", str(args.evaluations)]
    zoo_args += ["--eval-episodes", str(args.eval_episodes), "--sampler", args.sampler, "--pruner", args.pruner]
    zoo_args += ["--seed", str(args.seed), "--heartbeat-interval", str(args.heartbeat_interval)]
    for flag, value in (("--max-total-trials", args.total_trials), ("--storage", args.storage),
                        ("--study-name", args.study_name), ("--search-space", args.search_space),
                        ("-n", args.n_timesteps)):  # fmt: skip
        if value is not None:
            zoo_args += [flag, str(value)]
    print(f"# python -m sb3_maddpg.zoo {shlex.join(zoo_args)}", flush=True)
    return zoo.main(zoo_args)


def run_record(args: argparse.Namespace) -> int:
    """``sb3-maddpg record``."""
    from pursuit_evasion import make_config
    from pursuit_evasion.episode_log import list_episode_logs, load_episode_log, save_episode_log
    from sb3_maddpg.application.evaluation import default_reward, run_episodes
    from sb3_maddpg.application.recording import save_trajectory_png, write_episode_media

    out = Path(args.out)
    if args.from_log:
        if args.model is not None or args.policy:
            return _fail("record", "--from-log replays logs; do not give a MODEL or --policy with it")
        paths = [path for item in args.from_log for path in list_episode_logs(item)]
        logs = [_load_log(load_episode_log, path) for path in paths]
        names = [path.stem for path in paths]
        labels = names
    else:
        policies = _policies(args)
        if len(policies) != 1:
            return _fail("record", "record one policy at a time (a MODEL or one --policy)")
        policy = policies[0]
        overrides = _scenario_overrides(args, policies)
        logs, names, labels = [], [], []
        for condition in args.condition:
            config = make_config(condition, **overrides)
            reward = default_reward(policy)
            outcome = run_episodes(policy, config, reward, args.evader, args.episodes, args.seed, record=True)
            for k, log in enumerate(outcome.logs or []):
                name = f"c{condition}_ep{k}"
                log = {**log, "condition": condition}
                save_episode_log(out / f"{name}.npz", log)
                logs.append(log)
                names.append(name)
                labels.append(f"{policy.name} C{condition} ep{k}")
    if args.no_video:
        written = [save_trajectory_png(logs, out / "trajectories.png", labels, args.snapshots)]
    else:
        written = write_episode_media(logs, out, names, labels, args.format, args.fps, args.stride, args.snapshots)
    for log, name in zip(logs, names, strict=True):
        status = "captured" if bool(log["captured"]) else "timeout"
        seconds = (len(log["pursuer_poses"]) - 1) * float(log["dt"])
        print(f"{name}: {status} after {seconds:.1f} s")
    for path in written:
        print(f"wrote {path}")
    return EXIT_OK


def _load_log(load: Callable[[Path], dict], path: Path) -> dict:
    """An episode log, with an error that names the file whatever numpy's message says."""
    import zipfile

    try:
        return load(path)
    except (ValueError, OSError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        message = " ".join(str(exc).split())
        if str(path) in message:
            raise
        raise ValueError(f"{path}: not an episode log (an .npz of sb3-maddpg record/evaluate): {message}") from None


def run_plot(args: argparse.Namespace) -> int:
    """``sb3-maddpg plot``."""
    from sb3_maddpg.application.plotting import plot_training_curves

    path = plot_training_curves(args.run_dir, args.out, args.window, args.capture_window)
    print(f"wrote {path}")
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``sb3-maddpg``; returns the exit status."""
    from pursuit_evasion.episode_log import EpisodeLogError
    from sb3_maddpg.application.run_config import ConfigError

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except (ConfigError, EpisodeLogError, FileNotFoundError, ValueError, ImportError) as exc:
        return _fail(args.command, str(exc))
    except KeyboardInterrupt:
        print(f"sb3-maddpg {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # stdout closed early (`| head`): stop quietly, as the Python docs advise
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_FAILURE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
