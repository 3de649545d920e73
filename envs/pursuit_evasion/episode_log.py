"""Episode logs: the frames of one episode as a ``.npz`` file, for replay without re-simulating (as SCRIMMAGE's
playback does). Written by ``sb3-maddpg evaluate --save-episodes`` and by the deploy runner, read by
``sb3-maddpg record --from-log``. No torch, no SB3.

Keys (all numpy arrays; T frames, frame 0 is the start):

- ``pursuer_poses`` ``[T, N, 3]`` x, y (m), yaw (rad) of every pursuer;
- ``evader_pose`` ``[T, 3]``;
- ``control_circle`` ``[T, 3]`` centre x, y and radius of the pursuers' control circle;
- ``captured`` ``()`` bool, the episode ended with a capture;
- ``dt`` ``()`` seconds between frames; ``arena_radius``, ``agent_radius`` ``()`` metres;
- ``n_boundary_points`` ``()`` int, the evader's virtual Voronoi sites (for drawing its cell);
- any other key (free extras, e.g. ``condition``, ``deploy_*``), kept as is.

:func:`load_episode_log` also reads logs that give ``capture_distance`` instead of ``agent_radius`` and no
``control_circle`` or ``n_boundary_points`` (it derives them), so older deploy logs replay too.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from pursuit_evasion.config import ArenaConfig, make_config
from pursuit_evasion.geometry import control_circle

__all__ = [
    "EPISODE_LOG_KEYS",
    "EpisodeLogError",
    "episode_log_config",
    "list_episode_logs",
    "load_episode_log",
    "make_episode_log",
    "save_episode_log",
    "validate_episode_log",
]

#: Keys every episode log has (after :func:`load_episode_log` derived the derivable ones).
EPISODE_LOG_KEYS: tuple[str, ...] = (
    "pursuer_poses",
    "evader_pose",
    "control_circle",
    "captured",
    "dt",
    "arena_radius",
    "agent_radius",
    "n_boundary_points",
)


class EpisodeLogError(ValueError):
    """An episode log is missing a key or has an array of the wrong shape."""


def circles_of(pursuer_poses: np.ndarray) -> np.ndarray:
    """Control circles ``[T, 3]`` (x, y, r) of pursuer poses ``[T, N, 3]`` (non-finite frames give NaN)."""
    poses = np.asarray(pursuer_poses, dtype=np.float64)
    finite = np.all(np.isfinite(poses[..., :2]), axis=(1, 2))
    out = np.full((poses.shape[0], 3), np.nan)
    if np.any(finite):
        centre, radius = control_circle(poses[finite][..., :2])
        out[finite] = np.concatenate([centre, radius[:, None]], axis=1)
    return out


def make_episode_log(
    pursuer_poses: np.ndarray,
    evader_pose: np.ndarray,
    config: ArenaConfig,
    captured: bool,
    control_circle: np.ndarray | None = None,
    **extra: Any,
) -> dict[str, np.ndarray]:
    """Build (and check) an episode log of one episode.

    :param pursuer_poses: ``[T, N, 3]`` poses, frame 0 the start.
    :param evader_pose: ``[T, 3]``.
    :param config: the scenario (gives ``dt``, ``arena_radius``, ``agent_radius``, ``n_boundary_points``).
    :param captured: whether the episode ended with a capture.
    :param control_circle: ``[T, 3]``; computed from the poses when ``None``.
    :param extra: free extra keys (values are stored with ``np.asarray``).
    :return: the log, ready for :func:`save_episode_log`.
    """
    pursuer_poses = np.asarray(pursuer_poses, dtype=np.float64)
    log = {
        "pursuer_poses": pursuer_poses,
        "evader_pose": np.asarray(evader_pose, dtype=np.float64),
        "control_circle": circles_of(pursuer_poses) if control_circle is None else np.asarray(control_circle),
        "captured": np.array(bool(captured)),
        "dt": np.array(float(config.dt)),
        "arena_radius": np.array(float(config.arena_radius)),
        "agent_radius": np.array(float(config.agent_radius)),
        "n_boundary_points": np.array(int(config.n_boundary_points)),
    }
    clash = sorted(set(extra) & set(log))
    if clash:
        raise EpisodeLogError(f"extra keys {clash} clash with the episode-log keys {list(EPISODE_LOG_KEYS)}")
    log.update({key: np.asarray(value) for key, value in extra.items()})
    validate_episode_log(log)
    return log


def validate_episode_log(log: Mapping[str, np.ndarray], source: str = "episode log") -> None:
    """Check keys and shapes; raises :class:`EpisodeLogError` naming the key and what was expected."""
    missing = [key for key in EPISODE_LOG_KEYS if key not in log]
    if missing:
        raise EpisodeLogError(f"{source}: missing key(s) {missing}; an episode log has {list(EPISODE_LOG_KEYS)}")
    pursuers = np.asarray(log["pursuer_poses"])
    if pursuers.ndim != 3 or pursuers.shape[2] != 3 or pursuers.shape[0] < 1:
        raise EpisodeLogError(f"{source}: 'pursuer_poses' must have shape [T >= 1, N, 3], got {pursuers.shape}")
    n_frames = pursuers.shape[0]
    for key in ("evader_pose", "control_circle"):
        shape = np.asarray(log[key]).shape
        if shape != (n_frames, 3):
            raise EpisodeLogError(f"{source}: {key!r} must have shape [T, 3] = ({n_frames}, 3), got {shape}")
    for key in ("captured", "dt", "arena_radius", "agent_radius", "n_boundary_points"):
        if np.asarray(log[key]).shape != ():
            raise EpisodeLogError(f"{source}: {key!r} must be a scalar, got shape {np.asarray(log[key]).shape}")
    for key in ("dt", "arena_radius", "agent_radius"):
        value = float(log[key])
        if not (np.isfinite(value) and value > 0):
            raise EpisodeLogError(f"{source}: {key!r} must be a finite number > 0, got {value!r}")


def save_episode_log(path: str | Path, log: Mapping[str, Any]) -> Path:
    """Check ``log`` and write it as a compressed ``.npz`` (no pickled objects); returns the path written
    (``.npz`` appended when missing)."""
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_name(path.name + ".npz")
    arrays = {key: np.asarray(value) for key, value in log.items()}
    validate_episode_log(arrays, str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **arrays)
    return path


def load_episode_log(path: str | Path) -> dict[str, np.ndarray]:
    """Read an episode log; derives ``agent_radius`` from ``capture_distance``, ``control_circle`` from the
    poses and ``n_boundary_points`` (default 64) when a log lacks them, then checks it."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"episode log {str(path)!r} does not exist")
    with np.load(path, allow_pickle=False) as data:
        log = {key: data[key] for key in data.files}
    if "agent_radius" not in log and "capture_distance" in log:
        log["agent_radius"] = np.array(0.5 * float(log["capture_distance"]))
    if "control_circle" not in log and "pursuer_poses" in log and np.asarray(log["pursuer_poses"]).ndim == 3:
        log["control_circle"] = circles_of(log["pursuer_poses"])
    log.setdefault("n_boundary_points", np.array(ArenaConfig.n_boundary_points))
    validate_episode_log(log, str(path))
    return log


def list_episode_logs(path: str | Path) -> list[Path]:
    """The ``.npz`` logs of a path: the file itself, or a directory's ``*.npz`` files in name order."""
    path = Path(path)
    if path.is_dir():
        files = sorted(path.glob("*.npz"))
        if not files:
            raise FileNotFoundError(f"no episode logs (*.npz) in directory {str(path)!r}")
        return files
    if not path.is_file():
        raise FileNotFoundError(f"episode log {str(path)!r} does not exist")
    return [path]


def episode_log_config(log: Mapping[str, np.ndarray]) -> ArenaConfig:
    """The scenario geometry of a log (arena, agent size, ``dt``, boundary sites; speeds are the defaults), enough
    to draw it."""
    return make_config(
        None,
        n_pursuers=int(np.asarray(log["pursuer_poses"]).shape[1]),
        arena_radius=float(log["arena_radius"]),
        agent_radius=float(log["agent_radius"]),
        dt=float(log["dt"]),
        n_boundary_points=int(log["n_boundary_points"]),
    )
