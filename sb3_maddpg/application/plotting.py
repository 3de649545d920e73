"""Training curves like the paper's Fig. 1, from a run's tensorboard event files (tensorboard's
``EventAccumulator``): episode reward of the training episodes (with noise, blue) as a rolling mean over 10
episodes and of the periodic evaluations (no noise, orange) as the mean of each evaluation's episodes, and the
capture rate of both.

It reads the scalars ``sb3-maddpg train`` writes (per training episode ``episode/reward``, ``episode/captured``;
per evaluation ``eval/mean_reward``, ``eval/capture_rate`` and its interval); for other runs (the zoo's) it falls
back to SB3's window means ``rollout/ep_rew_mean``, ``rollout/capture_rate`` and the zoo's ``eval/success_rate``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "Series",
    "find_event_dirs",
    "load_scalars",
    "plot_training_curves",
    "rolling_mean",
    "training_curves_figure",
]

Series = tuple[np.ndarray, np.ndarray]
"""``(steps, values)`` of one scalar tag, ordered by step (stable for equal steps)."""


def find_event_dirs(run_dir: str | Path) -> list[Path]:
    """Folders under ``run_dir`` (itself included) that hold tensorboard event files."""
    root = Path(run_dir)
    if not root.exists():
        raise FileNotFoundError(f"run directory {str(root)!r} does not exist")
    folders = sorted({path.parent for path in root.rglob("events.out.tfevents.*")})
    if not folders:
        raise FileNotFoundError(f"no tensorboard event files under {str(root)!r}")
    return folders


def load_scalars(run_dir: str | Path) -> dict[str, Series]:
    """Every scalar tag of every event file under ``run_dir``, all points kept (no reservoir sampling)."""
    from tensorboard.backend.event_processing.event_accumulator import SCALARS, EventAccumulator

    collected: dict[str, list[tuple[int, float]]] = {}
    for folder in find_event_dirs(run_dir):
        accumulator = EventAccumulator(str(folder), size_guidance={SCALARS: 0})
        accumulator.Reload()
        for tag in accumulator.Tags()[SCALARS]:
            collected.setdefault(tag, []).extend((e.step, e.value) for e in accumulator.Scalars(tag))
    series = {}
    for tag, points in collected.items():
        steps = np.array([p[0] for p in points], dtype=np.int64)
        values = np.array([p[1] for p in points], dtype=np.float64)
        order = np.argsort(steps, kind="stable")
        series[tag] = (steps[order], values[order])
    return series


def rolling_mean(values: np.ndarray, window: int) -> np.ndarray:
    """Mean of the last ``window`` values at each point (fewer at the start)."""
    if not isinstance(window, int) or window < 1:
        raise ValueError(f"window must be an int >= 1, got {window!r}")
    values = np.asarray(values, dtype=np.float64)
    cumulative = np.concatenate([[0.0], np.cumsum(values)])
    index = np.arange(1, values.size + 1)
    start = np.maximum(0, index - window)
    return (cumulative[index] - cumulative[start]) / (index - start)


def _pick(scalars: Mapping[str, Series], *tags: str) -> tuple[str, Series] | None:
    for tag in tags:
        if tag in scalars and scalars[tag][0].size:
            return tag, scalars[tag]
    return None


def _episodes_per_evaluation(scalars: Mapping[str, Series]) -> int | None:
    episodes, means = scalars.get("eval/episode_reward"), scalars.get("eval/mean_reward")
    if episodes is None or means is None or not means[0].size:
        return None
    return int(round(episodes[0].size / means[0].size))


def training_curves_figure(scalars: Mapping[str, Series], window: int = 10, capture_window: int = 100) -> Any:
    """The Fig. 1-like figure: reward (left) and capture rate (right) against env steps.

    :param scalars: :func:`load_scalars` output.
    :param window: episodes in the reward rolling mean (paper: 10).
    :param capture_window: training episodes in the capture-rate rolling mean.
    :raises ValueError: when the scalars hold no episode reward at all.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4), dpi=100)
    ax_reward, ax_capture = fig.subplots(1, 2)
    train = _pick(scalars, "episode/reward", "rollout/ep_rew_mean")
    evaluation = _pick(scalars, "eval/mean_reward")
    if train is None and evaluation is None:
        raise ValueError(f"no episode reward among the tags {sorted(scalars)}; is this a training run?")
    for found, color, what in ((train, "tab:blue", "training (noise)"), (evaluation, "tab:orange", "evaluation")):
        if found is None:
            continue
        tag, (steps, values) = found
        if tag == "episode/reward":
            ax_reward.plot(
                steps,
                rolling_mean(values, window),
                color=color,
                lw=1.2,
                label=f"{what}, rolling mean of {window} episodes",
            )
        elif tag == "eval/mean_reward":
            n_eval = _episodes_per_evaluation(scalars)
            label = f"{what}, mean of {n_eval} episodes" if n_eval else what
            ax_reward.plot(steps, values, color=color, marker="o", ms=3, lw=1.2, label=label)
        else:
            ax_reward.plot(steps, values, color=color, lw=1.2, label=f"{what} ({tag})")
    ax_reward.set_xlabel("environment steps")
    ax_reward.set_ylabel("episode reward")
    ax_reward.set_title("Reward")
    ax_reward.legend(loc="lower right", fontsize=8)
    captured = _pick(scalars, "episode/captured", "rollout/capture_rate", "rollout/success_rate")
    if captured is not None:
        tag, (steps, values) = captured
        curve = rolling_mean(values, capture_window) if tag == "episode/captured" else values
        label = f"training, last {capture_window} episodes" if tag == "episode/captured" else f"training ({tag})"
        ax_capture.plot(steps, 100 * curve, color="tab:blue", lw=1.2, label=label)
    eval_capture = _pick(scalars, "eval/capture_rate", "eval/success_rate")
    if eval_capture is not None:
        tag, (steps, values) = eval_capture
        ax_capture.plot(steps, 100 * values, color="tab:orange", marker="o", ms=3, lw=1.2, label="evaluation")
        low, high = scalars.get("eval/capture_rate_ci95_low"), scalars.get("eval/capture_rate_ci95_high")
        if tag == "eval/capture_rate" and low is not None and high is not None and low[0].size == steps.size:
            ax_capture.fill_between(steps, 100 * low[1], 100 * high[1], color="tab:orange", alpha=0.2, lw=0)
    ax_capture.set_ylim(-2, 102)
    ax_capture.set_xlabel("environment steps")
    ax_capture.set_ylabel("capture rate (%)")
    ax_capture.set_title("Capture rate")
    if captured is not None or eval_capture is not None:
        ax_capture.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    return fig


def plot_training_curves(
    run_dir: str | Path, out: str | Path | None = None, window: int = 10, capture_window: int = 100
) -> Path:
    """Read a run's tensorboard events and write the training curves PNG (default
    ``<run_dir>/training_curves.png``); returns its path."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    figure = training_curves_figure(load_scalars(run_dir), window, capture_window)
    path = Path(out) if out is not None else Path(run_dir) / "training_curves.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    FigureCanvasAgg(figure).print_png(str(path))
    return path
