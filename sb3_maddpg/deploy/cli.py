"""``sb3-maddpg deploy MODEL --fleet fleet.yaml [--simulated]``: run a policy on robots (or the simulated fleet).

The main CLI (``sb3_maddpg.cli``) calls :func:`add_deploy_subparser` and :func:`run_deploy`;
``python -m sb3_maddpg.deploy`` runs the same command on its own.

Exit status: 0 every episode ran to capture or time-out, 1 a safety stop ended an episode, 2 bad
arguments or configuration, 130 interrupted (Ctrl-C, Space or Esc), 143 terminated (SIGTERM).
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pursuit_evasion.observations import OBSERVATION_KINDS

EXIT_OK, EXIT_SAFETY, EXIT_USAGE, EXIT_INTERRUPTED, EXIT_TERMINATED = 0, 1, 2, 130, 143

#: ``deploy --help``'s last words: how to stop, and what the robots do afterwards.
HELP_EPILOG = """\
stopping:
  Ctrl-C, Space or Esc stops every robot at once (Space/Esc when the terminal is this program's
  standard input); SIGTERM does the same. On the robots, every episode waits for Enter first
  (--yes: no prompts). Every exit path sends a stop to every robot, and the program names any
  robot whose stop was not confirmed: a Vector keeps its last wheel speeds until told otherwise,
  so stop such a robot by hand. What a Vector does after the program ends: docs/hardware.md."""


def add_deploy_subparser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``deploy`` command to an ``argparse`` sub-parsers object; returns its parser."""
    parser = subparsers.add_parser(
        "deploy",
        help="run a trained (or scripted) pursuer policy on robots or on the simulated fleet",
        description=__doc__.split("\n\n")[0],
        epilog=HELP_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    configure_parser(parser)
    return parser


def configure_parser(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the deploy arguments to ``parser``."""
    from sb3_maddpg.deploy.policies import SCRIPTED_POLICY_NAMES

    parser.add_argument("model", nargs="?", help="SB3 zip of a trained MADDPG model (or use --policy)")
    parser.add_argument("--fleet", required=True, help="fleet YAML (see deploy/fleet.example.yaml)")
    parser.add_argument(
        "--simulated", action="store_true", help="use the simulated fleet of the YAML's `simulation` section"
    )
    parser.add_argument("--policy", choices=SCRIPTED_POLICY_NAMES, help="a scripted pursuer policy instead of MODEL")
    parser.add_argument("--episodes", type=int, default=1, help="number of episodes (default 1)")
    parser.add_argument("--log", help="episode log: a .npz file (one episode) or a directory")
    parser.add_argument("--seed", type=int, help="seed of the simulated fleet and starts (default: YAML)")
    parser.add_argument(
        "--observation",
        choices=OBSERVATION_KINDS,
        help="the model's observation (default: its run's config.yml, else told from its size)",
    )
    parser.add_argument(
        "--trust-model",
        action="store_true",
        help="read the model by full unpickling, which runs any code the file carries (only for files you trust; "
        "by default models are read without unpickling, see docs/security.md)",
    )
    parser.add_argument("--max-steps", type=int, help="tick limit per episode (default: the scenario's)")
    parser.add_argument("--realtime", action="store_true", help="--simulated at wall-clock speed")
    parser.add_argument("--yes", action="store_true", help="do not wait for Enter before each episode on the robots")
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    parser.add_argument(
        "--track-only",
        action="store_true",
        help="tracking check: connect the robots without driving them, print every tag's position and size, "
        "the detection time and the frame rate, and say whether the arena can be tracked (no MODEL needed)",
    )
    parser.add_argument("--duration", type=float, default=10.0, help="seconds of --track-only (default 10)")
    parser.set_defaults(func=run_deploy)
    return parser


def _log_path(log: str | None, episode: int, n_episodes: int) -> Path | None:
    if log is None:
        return None
    path = Path(log)
    if path.suffix == ".npz" and n_episodes == 1:
        return path
    return path / f"episode_{episode:03d}.npz"


def _summary(result: Any, episode: int) -> dict[str, Any]:
    return {
        "episode": episode,
        "status": result.status,
        "steps": result.steps,
        "time_to_capture_s": result.time_to_capture,
        "time_to_capture_sim_s": result.time_to_capture_sim,
        "saturation_events": result.saturation_events,
        "safety_events": [f"{e.kind}{'@' + e.robot if e.robot else ''}" for e in result.events],
        "log": None if result.log_path is None else str(result.log_path),
    }


def _fmt(x: float | None) -> str:
    return "-" if x is None else f"{x:.2f}"


def _print_table(rows: list[dict[str, Any]], out: Callable[[str], None]) -> None:
    out("| episode | status | ticks | capture (s) | capture (sim s) | saturations | safety events |")
    out("|---|---|---|---|---|---|---|")
    for r in rows:
        events = ", ".join(r["safety_events"]) or "-"
        out(
            f"| {r['episode']} | {r['status']} | {r['steps']} | {_fmt(r['time_to_capture_s'])} | "
            f"{_fmt(r['time_to_capture_sim_s'])} | {r['saturation_events']} | {events} |"
        )
    captured = [r for r in rows if r["status"] == "captured"]
    out(f"capture rate: {len(captured)}/{len(rows)}")


def _report_stop(runner: Any, err: Any) -> None:
    """Say whether every robot confirmed the stop sent when the runner exited, naming those that did not."""
    if runner is None:
        return
    unreached = runner.unreached_on_exit
    if not unreached:
        print("deploy: every robot confirmed its stop", file=err)
        return
    for name, why in unreached.items():
        message = f"robot {name} did NOT confirm its stop ({why}); it may still be moving: stop it by hand"
        print(f"deploy: {message}", file=err)


def _run_track_only(args: argparse.Namespace) -> int:
    """``--track-only``: 0 when the arena can be tracked, 1 when it cannot, 2 on a configuration error."""
    from sb3_maddpg.deploy.clock import MonotonicClock, VirtualClock
    from sb3_maddpg.deploy.fleet_config import (
        FleetConfigError,
        build_backend,
        build_pose_source,
        build_simulated_fleet,
        load_fleet_config,
    )
    from sb3_maddpg.deploy.runner import random_placement
    from sb3_maddpg.deploy.track_check import run_track_check

    if not (args.duration > 0):
        print(f"deploy: --duration must be > 0 seconds, got {args.duration}", file=sys.stderr)
        return EXIT_USAGE
    try:
        config = load_fleet_config(args.fleet)
        if args.simulated:
            clock = MonotonicClock() if args.realtime else VirtualClock()
            fleet = build_simulated_fleet(config, clock=clock)
            fleet.reset(random_placement(config, np.random.default_rng(config.seed)))
            source, backend = fleet, fleet
        else:
            clock = MonotonicClock()
            source, backend = build_pose_source(config), build_backend(config)
    except (FleetConfigError, RuntimeError) as exc:
        print(f"deploy: {exc}", file=sys.stderr)
        return EXIT_USAGE
    report = run_track_check(config, source, backend, args.duration, clock)
    return EXIT_OK if report.trackable else EXIT_SAFETY


def run_deploy(args: argparse.Namespace) -> int:
    """Run the deploy command; returns the exit status (see the module docstring)."""
    from sb3_maddpg.deploy.clock import MonotonicClock, VirtualClock
    from sb3_maddpg.deploy.fleet_config import (
        FleetConfigError,
        build_backend,
        build_pose_source,
        build_simulated_fleet,
        load_fleet_config,
    )
    from sb3_maddpg.deploy.policies import make_policy
    from sb3_maddpg.deploy.runner import DeployInterrupted, DeployRunner, random_placement
    from sb3_maddpg.deploy.stop_keys import STOP_HELP, StopKeys

    err = sys.stderr
    if args.track_only:
        return _run_track_only(args)
    if (args.model is None) == (args.policy is None):
        print("deploy: give exactly one of MODEL or --policy {pure_pursuit,encircle}", file=err)
        return EXIT_USAGE
    if args.episodes < 1:
        print(f"deploy: --episodes must be >= 1, got {args.episodes}", file=err)
        return EXIT_USAGE
    if args.max_steps is not None and args.max_steps < 1:
        print(f"deploy: --max-steps must be >= 1, got {args.max_steps}", file=err)
        return EXIT_USAGE
    try:
        config = load_fleet_config(args.fleet)
        if args.seed is not None:
            config = config.with_changes(seed=args.seed)
        if args.model is not None and not Path(args.model).is_file():
            raise FileNotFoundError(f"model {args.model!r} does not exist")
        policy = make_policy(args.model, args.policy, args.observation, trust_model=args.trust_model)
    except (FleetConfigError, FileNotFoundError, ValueError) as exc:
        print(f"deploy: {exc}", file=err)
        return EXIT_USAGE

    rows: list[dict[str, Any]] = []
    status = EXIT_OK
    runner: DeployRunner | None = None
    try:
        if args.simulated:
            clock = MonotonicClock() if args.realtime else VirtualClock()
            fleet = build_simulated_fleet(config, clock=clock)
            source, backend = fleet, fleet
        else:
            clock = MonotonicClock()
            source, backend = build_pose_source(config), build_backend(config)
        rng = np.random.default_rng(config.seed)
        with DeployRunner(config, policy, source, backend, clock=clock) as runner:
            print(
                f"deploy: {len(config.pursuers)} pursuers, control period {runner.period:.3f} s, "
                f"pursuer speed {runner.scale.pursuer_speed * 1000:.0f} mm/s, "
                f"{'simulated fleet' if args.simulated else 'robots'}; {STOP_HELP}",
                file=err,
            )
            for episode in range(args.episodes):
                if args.simulated:
                    fleet.reset(random_placement(config, rng))
                elif not args.yes:
                    place = "place the robots, then " if episode > 0 else ""
                    input(f"episode {episode}: {place}press Enter to start ({STOP_HELP}) ")
                print(f"deploy: episode {episode} running; {STOP_HELP}", file=err)
                with StopKeys():
                    result = runner.run_episode(args.max_steps, _log_path(args.log, episode, args.episodes))
                rows.append(_summary(result, episode))
                if result.aborted:
                    status = EXIT_SAFETY
                    if not args.simulated:
                        print(f"deploy: stopped after a safety event: {result.events[-1].message}", file=err)
                        break
    except (FleetConfigError, RuntimeError) as exc:
        print(f"deploy: {exc}", file=err)
        _report_stop(runner, err)
        return EXIT_USAGE if isinstance(exc, FleetConfigError) else EXIT_SAFETY
    except KeyboardInterrupt as exc:
        terminated = isinstance(exc, DeployInterrupted) and exc.signum == signal.SIGTERM
        print(f"deploy: {'terminated' if terminated else 'interrupted'}; stop sent to every robot", file=err)
        status = EXIT_TERMINATED if terminated else EXIT_INTERRUPTED
    except Exception as exc:  # connection failures and the like, after the robots were stopped
        print(f"deploy: {type(exc).__name__}: {exc}", file=err)
        _report_stop(runner, err)
        return EXIT_SAFETY
    _report_stop(runner, err)
    if args.json:
        print(json.dumps({"episodes": rows, "exit_status": status}, indent=2))
    else:
        _print_table(rows, print)
    return status


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m sb3_maddpg.deploy``."""
    parser = argparse.ArgumentParser(
        prog="python -m sb3_maddpg.deploy",
        description=__doc__.split("\n\n")[0],
        epilog=HELP_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    configure_parser(parser)
    return run_deploy(parser.parse_args(argv))
