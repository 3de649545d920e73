"""Episode logs, animations, the Fig. 3-like PNG, and the Fig. 1-like training curves."""

from __future__ import annotations

import imageio.v3 as iio
import numpy as np
import pytest

from pursuit_evasion import make_config
from pursuit_evasion.episode_log import (
    EPISODE_LOG_KEYS,
    EpisodeLogError,
    episode_log_config,
    list_episode_logs,
    load_episode_log,
    make_episode_log,
    save_episode_log,
)
from sb3_maddpg.application.evaluation import run_episodes
from sb3_maddpg.application.plotting import load_scalars, plot_training_curves, rolling_mean
from sb3_maddpg.application.policies import ScriptedPursuerPolicy
from sb3_maddpg.application.recording import (
    frame_indices,
    render_frames,
    save_trajectory_png,
    snapshot_indices,
    write_video,
)

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def logs():
    config = make_config(1, max_steps=25)
    return run_episodes(ScriptedPursuerPolicy("encircle"), config, n_episodes=2, seed=0, record=True).logs


def test_episode_log_round_trip(tmp_path, logs):
    log = logs[0]
    assert set(EPISODE_LOG_KEYS) <= set(log)
    path = save_episode_log(tmp_path / "ep", log)
    assert path.name == "ep.npz"
    loaded = load_episode_log(path)
    for key in log:
        assert np.array_equal(loaded[key], np.asarray(log[key])), key
    assert episode_log_config(loaded).arena_radius == 70.0
    assert list_episode_logs(tmp_path) == [path] and list_episode_logs(path) == [path]
    (tmp_path / "empty").mkdir()
    with pytest.raises(FileNotFoundError, match="no episode logs"):
        list_episode_logs(tmp_path / "empty")


def test_episode_log_errors_name_the_key(tmp_path, logs):
    broken = {k: v for k, v in logs[0].items() if k != "dt"}
    with pytest.raises(EpisodeLogError, match=r"missing key\(s\) \['dt'\]"):
        save_episode_log(tmp_path / "a.npz", broken)
    bad_shape = {**logs[0], "evader_pose": np.zeros((3, 3))}
    with pytest.raises(EpisodeLogError, match=r"'evader_pose' must have shape \[T, 3\]"):
        save_episode_log(tmp_path / "b.npz", bad_shape)
    with pytest.raises(EpisodeLogError, match="clash with the episode-log keys"):
        make_episode_log(np.zeros((2, 3, 3)), np.ones((2, 3)), make_config(1), True, dt=0.5)
    with pytest.raises(FileNotFoundError):
        load_episode_log(tmp_path / "missing.npz")


def test_deploy_style_logs_are_completed_on_load(tmp_path, logs):
    """The deploy runner writes capture_distance (not agent_radius) and no control circle; NaN rows are gaps."""
    log = {k: v for k, v in logs[0].items() if k not in ("agent_radius", "control_circle", "n_boundary_points")}
    log["capture_distance"] = np.array(5.0)
    log["pursuer_poses"] = log["pursuer_poses"].copy()
    log["pursuer_poses"][3] = np.nan
    np.savez(tmp_path / "deploy.npz", **log)
    loaded = load_episode_log(tmp_path / "deploy.npz")
    assert float(loaded["agent_radius"]) == 2.5 and int(loaded["n_boundary_points"]) == 64
    assert np.allclose(loaded["control_circle"][0], logs[0]["control_circle"][0])
    assert np.all(np.isnan(loaded["control_circle"][3]))
    frames = frame_indices(loaded, stride=1)
    assert 3 not in frames and frames[-1] == len(log["evader_pose"]) - 1
    assert len(list(render_frames(loaded, stride=10, size=160))) == len(frame_indices(loaded, 10))


def test_animations_and_trajectory_png(tmp_path, logs):
    frames = list(render_frames(logs[0], stride=5, size=160))
    assert len(frames) == len(frame_indices(logs[0], 5)) and frames[0].shape == (160, 160, 3)
    assert frames[0].dtype == np.uint8 and frames[0].std() > 0
    gif = write_video(frames, tmp_path / "ep.gif", fps=10)
    assert iio.imread(gif, index=None).shape[0] == len(frames)
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        pass
    else:
        assert write_video(frames, tmp_path / "ep.mp4", fps=10).stat().st_size > 0
    with pytest.raises(ValueError, match=r"unknown video format '.avi'.*expected one of \['gif', 'mp4'\]"):
        write_video(frames, tmp_path / "ep.avi")
    png = save_trajectory_png(logs, tmp_path / "traj.png", ["a", "b"], n_snapshots=3)
    assert png.read_bytes()[:8] == PNG_MAGIC
    assert iio.imread(png).shape[:2] == (2 * 300 + 20, 3 * 300)
    last = len(logs[0]["evader_pose"]) - 1
    snapshots = snapshot_indices(logs[0], 3).tolist()
    assert len(snapshots) == 3 and snapshots[0] == 0 and snapshots[-1] == last
    with pytest.raises(ValueError, match="stride must be an int >= 1"):
        frame_indices(logs[0], 0)


def test_rolling_mean():
    assert rolling_mean(np.array([1.0, 3.0, 5.0, 7.0]), 2).tolist() == [1.0, 2.0, 4.0, 6.0]
    assert rolling_mean(np.arange(5.0), 10).tolist() == [0.0, 0.5, 1.0, 1.5, 2.0]
    with pytest.raises(ValueError, match="window must be an int >= 1"):
        rolling_mean(np.ones(3), 0)


def _write_events(folder, tags):
    from torch.utils.tensorboard import SummaryWriter

    writer = SummaryWriter(str(folder))
    for tag, points in tags.items():
        for step, value in points:
            writer.add_scalar(tag, value, step)
    writer.close()


def test_training_curves_from_tensorboard_events(tmp_path):
    run = tmp_path / "run"
    many = [(i, float(i % 7)) for i in range(12_000)]  # more than tensorboard's default 10,000 kept points
    _write_events(
        run / "tensorboard" / "MADDPG_1",
        {"episode/reward": many, "episode/captured": [(i, i % 2) for i in range(50)]},
    )
    _write_events(  # a resumed session appends a second event file
        run / "tensorboard" / "MADDPG_1",
        {"eval/mean_reward": [(100, -3.0), (200, -2.0)], "eval/capture_rate": [(100, 0.2), (200, 0.4)]},
    )
    scalars = load_scalars(run)
    assert scalars["episode/reward"][0].size == 12_000
    assert scalars["eval/capture_rate"][1].tolist() == pytest.approx([0.2, 0.4])
    path = plot_training_curves(run)
    assert path == run / "training_curves.png" and path.read_bytes()[:8] == PNG_MAGIC
    zoo = tmp_path / "zoo"  # zoo-style runs only have SB3's window means
    _write_events(zoo, {"rollout/ep_rew_mean": [(10, -5.0), (20, -4.0)], "eval/success_rate": [(20, 0.5)]})
    assert plot_training_curves(zoo, tmp_path / "zoo.png").is_file()
    (tmp_path / "empty").mkdir()
    with pytest.raises(FileNotFoundError, match="no tensorboard event files"):
        plot_training_curves(tmp_path / "empty")
    _write_events(tmp_path / "other", {"train/loss": [(1, 0.5)]})
    with pytest.raises(ValueError, match="no episode reward among the tags"):
        plot_training_curves(tmp_path / "other")
