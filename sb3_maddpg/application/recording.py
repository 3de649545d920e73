"""Pictures of episodes: GIF/MP4 animations and a trajectory PNG like the paper's Fig. 3 (green pursuers, red
evader, their trails, the blue control circle, the evader's Voronoi cell).

Everything draws from episode logs (:mod:`pursuit_evasion.episode_log`), so a simulated episode and a replayed
``.npz`` (``record --from-log``, also the deploy runner's logs) go through the same code. matplotlib draws on an
Agg canvas (no display needed); imageio writes the files (MP4 needs ``imageio-ffmpeg``, the ``[video]`` extra).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pursuit_evasion.episode_log import episode_log_config
from pursuit_evasion.rendering import draw_arena, figure_to_rgb

__all__ = [
    "VIDEO_FORMATS",
    "frame_indices",
    "render_frames",
    "save_trajectory_png",
    "snapshot_indices",
    "trajectory_figure",
    "write_episode_media",
    "write_video",
]

VIDEO_FORMATS: tuple[str, ...] = ("gif", "mp4")


def _finite_frames(log: Mapping[str, np.ndarray]) -> np.ndarray:
    """Indices of frames whose poses are all finite (deploy logs may hold NaN rows of missed detections)."""
    pursuers = np.asarray(log["pursuer_poses"])
    evader = np.asarray(log["evader_pose"])
    ok = np.all(np.isfinite(pursuers), axis=(1, 2)) & np.all(np.isfinite(evader), axis=1)
    return np.flatnonzero(ok)


def frame_indices(log: Mapping[str, np.ndarray], stride: int = 1) -> np.ndarray:
    """Frames of an animation: every ``stride``-th finite frame, always ending with the last one."""
    if not isinstance(stride, int) or stride < 1:
        raise ValueError(f"stride must be an int >= 1, got {stride!r}")
    finite = _finite_frames(log)
    if finite.size == 0:
        raise ValueError("the episode log has no frame with finite poses")
    chosen = finite[::stride]
    return chosen if chosen[-1] == finite[-1] else np.append(chosen, finite[-1])


def snapshot_indices(log: Mapping[str, np.ndarray], n_snapshots: int) -> np.ndarray:
    """``n_snapshots`` finite frames evenly spaced in time, from the start to the last frame."""
    if not isinstance(n_snapshots, int) or n_snapshots < 1:
        raise ValueError(f"n_snapshots must be an int >= 1, got {n_snapshots!r}")
    finite = _finite_frames(log)
    if finite.size == 0:
        raise ValueError("the episode log has no frame with finite poses")
    positions = np.linspace(0, finite.size - 1, n_snapshots).round().astype(int)
    return finite[np.unique(positions)]


def _draw_frame(
    ax: Any,
    log: Mapping[str, np.ndarray],
    config: Any,
    t: int,
    trail_length: int | None,
    title: str,
) -> None:
    pursuers = np.asarray(log["pursuer_poses"])
    evader = np.asarray(log["evader_pose"])
    circle = np.asarray(log["control_circle"])[t]
    first = 0 if trail_length is None else max(0, t + 1 - trail_length)
    draw_arena(
        ax,
        config,
        pursuers[t],
        evader[t],
        circle=circle if np.all(np.isfinite(circle)) else None,
        pursuer_trails=pursuers[first : t + 1, :, :2],
        evader_trail=evader[first : t + 1, :2],
        title=title,
    )


def _title(log: Mapping[str, np.ndarray], t: int, label: str) -> str:
    text = f"{label}  t = {t * float(log['dt']):.1f} s" if label else f"t = {t * float(log['dt']):.1f} s"
    last = t == np.asarray(log["pursuer_poses"]).shape[0] - 1
    if last:
        text += "  captured" if bool(log["captured"]) else "  timeout"
    return text


def render_frames(
    log: Mapping[str, np.ndarray],
    stride: int = 2,
    size: int = 480,
    trail_length: int | None = 200,
    label: str = "",
) -> Iterator[np.ndarray]:
    """``[size, size, 3]`` uint8 images of an episode, one per :func:`frame_indices` frame.

    :param log: an episode log.
    :param stride: draw every ``stride``-th frame.
    :param size: image side in pixels (a multiple of 16 suits MP4 encoders).
    :param trail_length: frames of trail behind every agent (``None``: from the start).
    :param label: text in front of the time in the title.
    """
    from matplotlib.figure import Figure

    config = episode_log_config(log)
    fig = Figure(figsize=(size / 100, size / 100), dpi=100)
    ax = fig.add_axes((0.02, 0.02, 0.96, 0.9))
    for t in frame_indices(log, stride):
        ax.cla()
        _draw_frame(ax, log, config, int(t), trail_length, _title(log, int(t), label))
        yield figure_to_rgb(fig)


def write_video(frames: Sequence[np.ndarray] | Iterator[np.ndarray], path: str | Path, fps: float = 20.0) -> Path:
    """Write frames as a GIF (looping) or MP4, chosen by the suffix of ``path``.

    :raises ValueError: unknown suffix (lists the accepted ones).
    :raises ImportError: MP4 without ``imageio-ffmpeg`` (names the extra to install).
    """
    path = Path(path)
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in VIDEO_FORMATS:
        raise ValueError(
            f"unknown video format {path.suffix!r} of {str(path)!r}; expected one of {list(VIDEO_FORMATS)}"
        )
    if not (isinstance(fps, int | float) and fps > 0):
        raise ValueError(f"fps must be a number > 0, got {fps!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    images = list(frames)
    if not images:
        raise ValueError("no frames to write")
    if suffix == "gif":
        import imageio.v3 as iio

        iio.imwrite(path, np.stack(images), extension=".gif", duration=1000.0 / fps, loop=0)
        return path
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError as exc:
        raise ImportError("MP4 needs imageio-ffmpeg: pip install 'sb3-maddpg[video]' (or write a .gif)") from exc
    import imageio.v2 as imageio

    with imageio.get_writer(path, fps=fps, macro_block_size=16, format="FFMPEG") as writer:
        for image in images:
            writer.append_data(image)
    return path


def trajectory_figure(
    logs: Sequence[Mapping[str, np.ndarray]],
    labels: Sequence[str] | None = None,
    n_snapshots: int = 4,
    panel_size: float = 3.0,
) -> Any:
    """A Fig. 3-like figure: one row per episode, ``n_snapshots`` snapshots from start to end, each with the
    trails since the start.

    :param logs: episode logs (one row each).
    :param labels: row labels (e.g. ``"condition 3, episode 0"``).
    :param n_snapshots: columns.
    :param panel_size: inches per panel.
    :return: the matplotlib ``Figure`` (Agg canvas).
    """
    from matplotlib.figure import Figure

    if not logs:
        raise ValueError("no episode logs to draw")
    labels = list(labels) if labels is not None else [f"episode {k}" for k in range(len(logs))]
    if len(labels) != len(logs):
        raise ValueError(f"{len(labels)} labels for {len(logs)} episode logs")
    fig = Figure(figsize=(panel_size * n_snapshots, panel_size * len(logs) + 0.2), dpi=100)
    axes = fig.subplots(len(logs), n_snapshots, squeeze=False)
    for row, (log, label) in enumerate(zip(logs, labels, strict=True)):
        config = episode_log_config(log)
        chosen = snapshot_indices(log, n_snapshots)
        for col in range(n_snapshots):
            ax = axes[row][col]
            if col >= len(chosen):
                ax.set_axis_off()
                continue
            t = int(chosen[col])
            _draw_frame(ax, log, config, t, None, _title(log, t, label if col == 0 else ""))
            ax.title.set_fontsize(8)
    fig.tight_layout()
    return fig


def save_trajectory_png(
    logs: Sequence[Mapping[str, np.ndarray]],
    path: str | Path,
    labels: Sequence[str] | None = None,
    n_snapshots: int = 4,
) -> Path:
    """Write :func:`trajectory_figure` as a PNG."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig = trajectory_figure(logs, labels, n_snapshots)
    FigureCanvasAgg(fig).print_png(str(path))
    return path


def write_episode_media(
    logs: Sequence[Mapping[str, np.ndarray]],
    out_dir: str | Path,
    names: Sequence[str],
    labels: Sequence[str] | None = None,
    video_format: str = "gif",
    fps: float = 20.0,
    stride: int = 2,
    n_snapshots: int = 4,
    trail_length: int | None = 200,
) -> list[Path]:
    """One animation per episode (``<name>.<format>``) and ``trajectories.png`` for all of them.

    :param logs: episode logs.
    :param out_dir: output folder (created).
    :param names: file stem per episode.
    :param labels: title label per episode (default: the names).
    :param video_format: ``"gif"`` or ``"mp4"``.
    :param fps: frames per second of the animation (the simulation runs at ``1 / dt`` = 10 steps/s).
    :param stride: simulation steps per animation frame.
    :param n_snapshots: columns of the trajectory PNG.
    :param trail_length: trail length in frames in the animations.
    :return: the files written, the PNG last.
    """
    if video_format not in VIDEO_FORMATS:
        raise ValueError(f"unknown video format {video_format!r}; expected one of {list(VIDEO_FORMATS)}")
    if len(names) != len(logs):
        raise ValueError(f"{len(names)} names for {len(logs)} episode logs")
    labels = list(labels) if labels is not None else list(names)
    out = Path(out_dir)
    written = []
    for log, name, label in zip(logs, names, labels, strict=True):
        frames = render_frames(log, stride=stride, trail_length=trail_length, label=label)
        written.append(write_video(frames, out / f"{name}.{video_format}", fps))
    written.append(save_trajectory_png(logs, out / "trajectories.png", labels, n_snapshots))
    return written
