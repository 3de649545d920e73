"""``python -m sb3_maddpg.zoo train|enjoy [rl-zoo arguments]``: rl-baselines3-zoo with ``maddpg`` added.

The zoo fixes its ``--algo`` choices before ``--gym-packages`` are imported, so a plugin algorithm needs a wrapper
script (the zoo's documented way): this module adds ``MADDPG`` to ``rl_zoo3.ALGOS`` (and to the copies the zoo's
modules hold), registers the scenario env ids (``import pursuit_evasion``) and hands over to the zoo's own
``train()`` / ``enjoy()`` with the remaining arguments. Conveniences: ``--algo maddpg`` is the default, and for
``train`` the repository's ``zoo_configs/maddpg.yml`` is the default ``-conf``; a config entry is validated
before the zoo starts (a bad key fails with the accepted values). The registered class is :class:`ZooMADDPG`, which
records its env's scenario on the model as ``sb3-maddpg train`` does. Needs the ``[zoo]`` extra (``rl_zoo3``).

``train --optimize`` runs an Optuna study of MADDPG's hyper-parameters (:mod:`sb3_maddpg.sweeps`): the objective is
the capture rate of the periodic evaluation; the study lives in ``--storage`` (default: the SQLite file
``<log folder>/maddpg/<study name>.db``) under ``--study-name`` (default ``maddpg-<env id>``), so every worker
started with the same command joins it. Two arguments are added to the zoo's: ``--search-space FILE`` (YAML ranges
replacing :data:`sb3_maddpg.sweeps.DEFAULT_SEARCH_SPACE`'s) and ``--heartbeat-interval SECONDS`` (default 60; a
dead worker's trial is marked failed after twice that). See docs/sweeps.md.

Example::

    python -m sb3_maddpg.zoo train --env PursuitEvasion-Encircle-C1-v0 -conf zoo_configs/maddpg.yml -n 20000
    python -m sb3_maddpg.zoo enjoy --env PursuitEvasion-Encircle-C1-v0 -f logs --no-render -n 2500
    python -m sb3_maddpg.zoo train --env PursuitEvasion-Encircle-C1-v0 -f logs --optimize --n-trials 20 -n 200000
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from sb3_maddpg.application.policies import record_env_scenario
from sb3_maddpg.maddpg import MADDPG

__all__ = [
    "COMMANDS",
    "DEFAULT_CONFIG",
    "ZooMADDPG",
    "main",
    "prepare_sweep",
    "register_maddpg",
    "validate_zoo_arguments",
]

COMMANDS: tuple[str, ...] = ("train", "enjoy")
#: The repository's zoo config (present in a source checkout / editable install).
DEFAULT_CONFIG = Path(__file__).resolve().parents[1] / "zoo_configs" / "maddpg.yml"
USAGE = "usage: python -m sb3_maddpg.zoo {train,enjoy} [rl-zoo arguments, see --help of each]"


class ZooMADDPG(MADDPG):
    """:class:`~sb3_maddpg.maddpg.MADDPG` as the zoo builds it. On a pursuit-evasion env it records the env's
    scenario on the model (observation, reward, residual base:
    :func:`~sb3_maddpg.application.policies.record_scenario`), as ``sb3-maddpg train`` does: the zoo writes its
    run's ``config.yml`` as a Python object, which ``sb3-maddpg evaluate`` does not read, so without the record a
    zoo-trained residual policy would be evaluated without its base. Saved zips are plain MADDPG zips
    (``MADDPG.load`` reads them)."""

    def _setup_model(self) -> None:
        super()._setup_model()
        record_env_scenario(self)


def register_maddpg() -> None:
    """Add ``maddpg`` (:class:`ZooMADDPG`) to ``rl_zoo3.ALGOS`` and to the module-level copies in the zoo's
    train/enjoy/experiment modules; register the scenario env ids."""
    import rl_zoo3
    import rl_zoo3.enjoy
    import rl_zoo3.exp_manager
    import rl_zoo3.train
    import rl_zoo3.utils

    import pursuit_evasion  # noqa: F401  (registers PursuitEvasion-v0 and the six scenario ids)
    from sb3_maddpg.sweeps import register_maddpg_sampler

    rl_zoo3.ALGOS["maddpg"] = ZooMADDPG
    for module in (rl_zoo3.utils, rl_zoo3.train, rl_zoo3.enjoy, rl_zoo3.exp_manager):
        module.ALGOS = rl_zoo3.ALGOS
    register_maddpg_sampler()


def _with_defaults(command: str, args: list[str]) -> list[str]:
    args = list(args)
    if "--help" in args or "-h" in args:
        return args
    if "--algo" not in args:
        args += ["--algo", "maddpg"]
    if command == "train" and not {"-conf", "--conf-file"} & set(args) and DEFAULT_CONFIG.is_file():
        args += ["-conf", str(DEFAULT_CONFIG)]
    return args


def validate_zoo_arguments(args: Sequence[str]) -> None:
    """For ``train --algo maddpg -conf FILE --env ID``: validate that entry as the zoo will read it (zoo wrapper
    keys allowed); raises :class:`~sb3_maddpg.application.run_config.ConfigError`."""
    from sb3_maddpg.application.run_config import load_yaml, select_entry, validate_entry

    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("--algo", default="ppo")
    parser.add_argument("--env", default="CartPole-v1")
    parser.add_argument("-conf", "--conf-file", default=None)
    known, _ = parser.parse_known_args(list(args))
    if known.algo != "maddpg" or known.conf_file is None or not known.conf_file.endswith((".yml", ".yaml")):
        return
    data = load_yaml(known.conf_file)
    env_id, entry = select_entry(data, known.env, known.conf_file)
    validate_entry(env_id, entry, for_zoo=True, source=known.conf_file)


def prepare_sweep(args: Sequence[str]) -> list[str]:
    """For ``train --algo maddpg --optimize``: take out this wrapper's sweep arguments (``--search-space``,
    ``--heartbeat-interval``), fill in the default ``--study-name`` and ``--storage``, validate all of them and
    configure :mod:`sb3_maddpg.sweeps`; other commands pass through. Creates no study.

    :param args: the zoo's ``train`` arguments (with ``--algo``).
    :return: the arguments for the zoo.
    :raises sb3_maddpg.sweeps.SweepError: a bad search space, an unreachable storage, a study of that name
        minimising, or started with another search space.
    """
    from sb3_maddpg.sweeps import (
        SweepOptions,
        check_study_storage,
        configure_sweep,
        default_storage_url,
        load_search_space,
    )

    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("--search-space", default=None)
    parser.add_argument("--heartbeat-interval", type=int, default=60)
    ours, rest = parser.parse_known_args(list(args))
    zoo = argparse.ArgumentParser(add_help=False)
    zoo.add_argument("--algo", default="ppo")
    zoo.add_argument("--env", default="CartPole-v1")
    zoo.add_argument("-f", "--log-folder", default="logs")
    zoo.add_argument("-optimize", "--optimize-hyperparameters", action="store_true")
    zoo.add_argument("--storage", default=None)
    zoo.add_argument("--study-name", default=None)
    known, _ = zoo.parse_known_args(rest)
    options = SweepOptions(load_search_space(ours.search_space), ours.heartbeat_interval)
    configure_sweep(options)  # the search space also converts a study's trial for the zoo's --trial-id
    if known.algo != "maddpg" or not known.optimize_hyperparameters:
        return rest
    study_name = known.study_name or f"maddpg-{known.env}"
    storage_url = known.storage or default_storage_url(known.log_folder, study_name)
    rest += [] if known.study_name else ["--study-name", study_name]
    rest += [] if known.storage else ["--storage", storage_url]
    check_study_storage(storage_url, study_name, options.heartbeat_interval, options.search_space)
    print(f"study {study_name!r} in {storage_url}; more workers join with the same command", flush=True)
    return rest


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``train`` or ``enjoy`` of rl_zoo3 with MADDPG registered; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in COMMANDS:
        print(USAGE, file=sys.stderr)
        return 2
    command, args = argv[0], _with_defaults(argv[0], argv[1:])
    try:
        import rl_zoo3  # noqa: F401
    except ImportError:
        print("sb3_maddpg.zoo needs rl_zoo3: pip install 'sb3-maddpg[zoo]'", file=sys.stderr)
        return 2
    from sb3_maddpg.application.run_config import ConfigError
    from sb3_maddpg.sweeps import SweepError

    register_maddpg()
    if command == "train":
        try:
            validate_zoo_arguments(args)
            args = prepare_sweep(args)
        except (ConfigError, SweepError) as exc:
            print(f"sb3_maddpg.zoo train: error: {exc}", file=sys.stderr)
            return 2
    import rl_zoo3.enjoy
    import rl_zoo3.train

    saved_argv = sys.argv
    sys.argv = [f"python -m sb3_maddpg.zoo {command}", *args]
    try:
        (rl_zoo3.train.train if command == "train" else rl_zoo3.enjoy.enjoy)()
    except SystemExit as exc:  # argparse errors and --help
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    finally:
        sys.argv = saved_argv
    return 0


if __name__ == "__main__":
    sys.exit(main())
