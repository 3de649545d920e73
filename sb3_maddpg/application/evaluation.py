"""The paper's evaluation protocol (section 4.1), batched over arenas.

Per condition: ``n_episodes`` episodes (paper: 500) against the full-strength evader (no training curriculum),
deterministic actions (no exploration noise), each episode ending at capture or at the time limit
(``max_steps``, Table 1: 2500 steps = 250 s). Reported: capture rate with a 95% Wilson score interval (timeouts
count as failures), mean and median time to capture over the captured episodes only (timeouts are excluded from
the time statistics, as the paper's "average time to capture"). Output: a markdown table shaped like Tables 3
and 4, and JSON.

All episodes of a condition run at once in one :class:`~pursuit_evasion.PursuitEvasionSimulator` (finished
arenas are dropped from the batch). Episode ``k`` draws its start from ``numpy.random.default_rng([seed, k])``,
so every policy and every condition sees the same starts (paired comparisons).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pursuit_evasion.config import CONDITIONS, REWARD_KINDS, ArenaConfig, make_config
from pursuit_evasion.core import PursuitEvasionSimulator
from pursuit_evasion.episode_log import make_episode_log, save_episode_log
from pursuit_evasion.evaders import EVADERS
from sb3_maddpg.application.policies import PursuerPolicy

__all__ = [
    "NEAR_WALL_M",
    "WILSON_Z95",
    "ConditionResult",
    "EpisodeOutcomes",
    "episode_rng",
    "evaluate_conditions",
    "evaluate_policy_on_condition",
    "format_turn_rate",
    "results_json",
    "results_markdown",
    "run_episodes",
    "summarize",
    "wilson_interval",
]

#: Two-sided 95% normal quantile.
WILSON_Z95 = 1.959963984540054


def wilson_interval(successes: int, trials: int, z: float = WILSON_Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (the 95% interval for the default ``z``).

    :param successes: number of successes (captures).
    :param trials: number of trials (episodes), > 0.
    :return: ``(low, high)`` in [0, 1].
    """
    if trials <= 0:
        raise ValueError(f"trials must be > 0, got {trials}")
    if not 0 <= successes <= trials:
        raise ValueError(f"successes must be in [0, trials={trials}], got {successes}")
    p = successes / trials
    denominator = 1.0 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denominator
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denominator
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == trials else min(1.0, centre + half)
    return low, high


def episode_rng(seed: int, episode: int) -> np.random.Generator:
    """The generator episode ``episode`` draws its start from (independent of policy and condition)."""
    return np.random.default_rng([int(seed), int(episode)])


@dataclass
class EpisodeOutcomes:
    """Per-episode outcomes of one batch of episodes.

    :param captured: ``[E]`` bool, ended with a capture.
    :param steps: ``[E]`` steps run (the capture step, or ``max_steps`` for a timeout).
    :param returns: ``[E]`` episode return of the team reward (per-step mean over pursuers, summed).
    :param dt: seconds per step.
    :param logs: per-episode logs (``pursuit_evasion.episode_log`` keys) when recorded, else ``None``.
    :param wall_distance: ``[E]`` the evader's distance to the wall (m) at the episode's last step.
    """

    captured: np.ndarray
    steps: np.ndarray
    returns: np.ndarray
    dt: float
    logs: list[dict[str, np.ndarray]] | None = None
    wall_distance: np.ndarray | None = None


#: A capture this close to the wall (m) counts as "near the wall" (issue: the paper's captures in open space).
NEAR_WALL_M = 10.0


def _subset(simulator: PursuitEvasionSimulator, keep: np.ndarray) -> PursuitEvasionSimulator:
    """A simulator holding only the arenas ``keep`` (a bool mask) of ``simulator``, states copied. A mixture of
    conditions is refused: arena b runs condition b mod k, so a subset would hand the arenas other conditions."""
    if simulator.conditions is not None:
        raise ValueError(f"cannot take a subset of a simulator with a mixture of conditions {simulator.conditions}")
    sub = PursuitEvasionSimulator(
        simulator.config,
        simulator.reward_kind,
        simulator.evader_fn,
        n_arenas=int(np.count_nonzero(keep)),
        observation=simulator.observation_kind,
        base_policy=simulator.base_policy,
        observe_base=simulator.observe_base,
    )
    sub.pursuers = simulator.pursuers[keep].copy()
    sub.evader = simulator.evader[keep].copy()
    sub.steps = simulator.steps[keep].copy()
    sub.captured = simulator.captured[keep].copy()
    return sub


def _run_batch(
    policy: PursuerPolicy,
    config: ArenaConfig,
    reward: str,
    evader: Any,
    episodes: np.ndarray,
    seed: int,
    record: bool,
) -> EpisodeOutcomes:
    n = len(episodes)
    simulator = PursuitEvasionSimulator(
        config, reward=reward, evader=evader, n_arenas=n, observation=policy.observation
    )
    simulator.reset_arenas(range(n), [episode_rng(seed, k) for k in episodes])
    captured = np.zeros(n, dtype=bool)
    steps = np.zeros(n, dtype=np.int64)
    returns = np.zeros(n)
    wall_distance = np.zeros(n)
    active = np.arange(n)
    frames: dict[str, np.ndarray] = {}
    if record:
        t_max = config.max_steps + 1
        frames = {
            "pursuer_poses": np.full((n, t_max, config.n_pursuers, 3), np.nan, dtype=np.float32),
            "evader_pose": np.full((n, t_max, 3), np.nan, dtype=np.float32),
            "control_circle": np.full((n, t_max, 3), np.nan, dtype=np.float32),
        }
        centre, radius = simulator.circle()
        frames["pursuer_poses"][:, 0] = simulator.pursuers
        frames["evader_pose"][:, 0] = simulator.evader
        frames["control_circle"][:, 0] = np.concatenate([centre, radius[:, None]], axis=1)
    observations = simulator.observe()
    while active.size:
        turns = np.asarray(policy.act(observations, simulator.pursuers, simulator.evader, config), dtype=np.float64)
        result = simulator.step(np.clip(turns, -1.0, 1.0))
        returns[active] += result.rewards.mean(axis=1)
        if record:
            t = int(simulator.steps[0])
            frames["pursuer_poses"][active, t] = simulator.pursuers
            frames["evader_pose"][active, t] = simulator.evader
            frames["control_circle"][active, t] = result.control_circle
        done = result.terminated | result.truncated
        if np.any(done):
            finished = active[done]
            captured[finished] = result.terminated[done]
            steps[finished] = simulator.steps[done]
            wall_distance[finished] = config.arena_radius - np.hypot(*simulator.evader[done, :2].T)
            keep = ~done
            active = active[keep]
            if active.size:
                simulator = _subset(simulator, keep)
                observations = result.observations[keep]
        else:
            observations = result.observations
    logs = None
    if record:
        logs = [
            make_episode_log(
                frames["pursuer_poses"][j, : steps[j] + 1].astype(np.float64),
                frames["evader_pose"][j, : steps[j] + 1].astype(np.float64),
                config,
                bool(captured[j]),
                control_circle=frames["control_circle"][j, : steps[j] + 1].astype(np.float64),
                episode=np.array(int(episodes[j])),
                seed=np.array(int(seed)),
                reward=np.array(reward),
                policy=np.array(getattr(policy, "name", type(policy).__name__)),
                episode_return=np.array(returns[j]),
            )
            for j in range(n)
        ]
    return EpisodeOutcomes(
        captured=captured, steps=steps, returns=returns, dt=config.dt, logs=logs, wall_distance=wall_distance
    )


def run_episodes(
    policy: PursuerPolicy,
    config: ArenaConfig,
    reward: str = "encircle",
    evader: Any = "voronoi",
    n_episodes: int = 500,
    seed: int = 0,
    record: bool = False,
    max_batch: int = 1000,
) -> EpisodeOutcomes:
    """Run ``n_episodes`` episodes of ``policy`` in ``config``, at most ``max_batch`` arenas at a time.

    :param policy: the pursuers' policy (see :mod:`sb3_maddpg.application.policies`).
    :param config: the scenario (its ``evader_training_scale`` is used as given).
    :param reward: ``"encircle"`` or ``"standard"``: the reward of the returns, and the observation the policy
        gets unless the policy names its own (``policy.observation``, e.g. a model's: its run's ``config.yml``,
        else told from its size).
    :param evader: evader name or callable.
    :param n_episodes: number of episodes (> 0).
    :param seed: base seed (>= 0); episode ``k`` starts from :func:`episode_rng` ``(seed, k)``.
    :param record: keep every episode's frames (``logs`` of the result).
    :param max_batch: largest number of arenas stepped together.
    """
    if not isinstance(n_episodes, int | np.integer) or isinstance(n_episodes, bool) or n_episodes < 1:
        raise ValueError(f"n_episodes must be an int >= 1, got {n_episodes!r}")
    if not isinstance(seed, int | np.integer) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f"seed must be an int >= 0, got {seed!r}")
    if reward not in REWARD_KINDS:
        raise ValueError(f"unknown reward {reward!r}; expected one of {list(REWARD_KINDS)}")
    parts = [
        _run_batch(policy, config, reward, evader, np.arange(start, min(start + max_batch, n_episodes)), seed, record)
        for start in range(0, n_episodes, max_batch)
    ]
    return EpisodeOutcomes(
        captured=np.concatenate([p.captured for p in parts]),
        steps=np.concatenate([p.steps for p in parts]),
        returns=np.concatenate([p.returns for p in parts]),
        dt=config.dt,
        logs=[log for p in parts for log in p.logs] if record else None,
        wall_distance=np.concatenate([p.wall_distance for p in parts]),
    )


@dataclass
class ConditionResult:
    """Statistics of one policy on one scenario (a row of the Table 3 layout).

    :param policy: policy label.
    :param condition: Table 3 condition (``None`` for a custom scenario).
    :param reward: observation/reward kind the policy ran with.
    :param evader: evader name.
    :param n_episodes: episodes run.
    :param n_captured: episodes ending in capture.
    :param n_timeouts: episodes reaching the time limit (failures).
    :param capture_rate: ``n_captured / n_episodes``.
    :param capture_rate_ci95: Wilson 95% interval ``[low, high]`` of the capture rate.
    :param mean_time_to_capture_s: mean time to capture over captured episodes (``None`` if none).
    :param median_time_to_capture_s: median of the same.
    :param mean_return: mean episode return (team reward).
    :param pursuer_speed: V_p (m/s); ``pursuer_max_turn_rate``: omega_p (rad/s).
    :param pursuer_max_turn_rate: the pursuers' max turn rate.
    :param evader_speed: V_e (m/s).
    :param evader_max_turn_rate: omega_e in effect (rad/s).
    :param max_steps: time limit in steps; ``dt``: step length (s).
    :param dt: step length (s).
    :param seed: base seed of the starts.
    :param wall_time_s: seconds the evaluation took.
    :param near_wall_capture_share: share of the captures made with the evader within
        :data:`NEAR_WALL_M` of the wall (``None`` without captures); the paper's "all captures we observed
        occurred in open space" is a share near 0, evader positions uniform over the disc would give 26%.
    :param episodes: per-episode ``captured``, ``time_s`` and ``wall_distance_m`` lists.
    """

    policy: str
    condition: int | None
    reward: str
    evader: str
    n_episodes: int
    n_captured: int
    n_timeouts: int
    capture_rate: float
    capture_rate_ci95: list[float]
    mean_time_to_capture_s: float | None
    median_time_to_capture_s: float | None
    mean_return: float
    pursuer_speed: float
    pursuer_max_turn_rate: float
    evader_speed: float
    evader_max_turn_rate: float
    max_steps: int
    dt: float
    seed: int
    wall_time_s: float
    near_wall_capture_share: float | None
    episodes: dict[str, list[Any]] = field(default_factory=dict)


def summarize(
    outcomes: EpisodeOutcomes,
    config: ArenaConfig,
    policy: str,
    condition: int | None,
    reward: str,
    evader: str,
    seed: int,
    wall_time_s: float = 0.0,
) -> ConditionResult:
    """Capture statistics of episode outcomes (timeouts are failures and are left out of the times)."""
    n = int(outcomes.captured.size)
    n_captured = int(np.count_nonzero(outcomes.captured))
    times = np.round(outcomes.steps[outcomes.captured] * outcomes.dt, 6)
    low, high = wilson_interval(n_captured, n)
    known = outcomes.wall_distance is not None and n_captured > 0
    near_wall_share = float(np.mean(outcomes.wall_distance[outcomes.captured] < NEAR_WALL_M)) if known else None
    episodes = {
        "captured": outcomes.captured.astype(bool).tolist(),
        "time_s": np.round(outcomes.steps * outcomes.dt, 6).tolist(),
    }
    if outcomes.wall_distance is not None:
        episodes["wall_distance_m"] = np.round(outcomes.wall_distance, 3).tolist()
    return ConditionResult(
        policy=policy,
        condition=condition,
        reward=reward,
        evader=evader,
        n_episodes=n,
        n_captured=n_captured,
        n_timeouts=n - n_captured,
        capture_rate=n_captured / n,
        capture_rate_ci95=[low, high],
        mean_time_to_capture_s=float(times.mean()) if n_captured else None,
        median_time_to_capture_s=float(np.median(times)) if n_captured else None,
        mean_return=float(outcomes.returns.mean()),
        pursuer_speed=config.pursuer_speed,
        pursuer_max_turn_rate=config.pursuer_max_turn_rate,
        evader_speed=config.evader_speed,
        evader_max_turn_rate=config.evader_turn_rate,
        max_steps=config.max_steps,
        dt=config.dt,
        seed=seed,
        wall_time_s=wall_time_s,
        near_wall_capture_share=near_wall_share,
        episodes=episodes,
    )


def default_reward(policy: PursuerPolicy) -> str:
    """The reward a policy's returns are scored with by default: the one it was trained with (``policy.reward``, a
    model's from its run's ``config.yml``); without one, the one its observation comes with: ``"standard"`` for the
    standard solution's observation, the incircle reward (``"encircle"``) for every other (and for scripted
    policies)."""
    trained = getattr(policy, "reward", None)
    if trained is not None:
        return trained
    return "standard" if policy.observation == "standard" else "encircle"


def evaluate_policy_on_condition(
    policy: PursuerPolicy,
    condition: int | None = 1,
    n_episodes: int = 500,
    seed: int = 0,
    evader: str = "voronoi",
    reward: str | None = None,
    log_dir: str | Path | None = None,
    **config_overrides: Any,
) -> ConditionResult:
    """Evaluate one policy on one Table 3 condition with the full-strength evader.

    :param policy: the policy.
    :param condition: 1, 2 or 3 (or ``None``: the scenario is given entirely by ``config_overrides``).
    :param n_episodes: episodes (paper: 500).
    :param seed: base seed of the starts.
    :param evader: evader name (paper: ``"voronoi"``).
    :param reward: the reward of the returns; default the one the policy was trained with, else the one its
        observation comes with (:func:`default_reward`).
    :param log_dir: write every episode's log there as ``c<condition>_ep<k>.npz``.
    :param config_overrides: other scenario fields (``n_pursuers``, ``max_steps`` ...); ``evader_training_scale``
        is refused (the protocol uses the full-strength evader).
    """
    if "evader_training_scale" in config_overrides:
        raise ValueError("the evaluation protocol uses the full-strength evader; do not pass evader_training_scale")
    if evader not in EVADERS:
        raise ValueError(f"unknown evader {evader!r}; expected one of {sorted(EVADERS)}")
    if condition is not None and condition not in CONDITIONS:
        raise ValueError(f"unknown condition {condition!r}; expected one of {sorted(CONDITIONS)}")
    config = make_config(condition, **config_overrides)
    kind = reward or default_reward(policy)
    start = time.perf_counter()
    outcomes = run_episodes(policy, config, kind, evader, n_episodes, seed, record=log_dir is not None)
    wall = time.perf_counter() - start
    if log_dir is not None and outcomes.logs is not None:
        prefix = f"c{condition}" if condition is not None else "custom"
        for k, log in enumerate(outcomes.logs):
            save_episode_log(Path(log_dir) / f"{prefix}_ep{k:04d}.npz", {**log, "condition": np.array(condition or 0)})
    return summarize(outcomes, config, policy.name, condition, kind, evader, seed, wall)


def evaluate_conditions(
    policies: Sequence[PursuerPolicy],
    conditions: Iterable[int] = (1, 2, 3),
    n_episodes: int = 500,
    seed: int = 0,
    evader: str = "voronoi",
    log_dir: str | Path | None = None,
    **config_overrides: Any,
) -> list[ConditionResult]:
    """Every policy on every condition (rows ordered policy by policy, condition by condition)."""
    rows = []
    for policy in policies:
        for condition in conditions:
            subdir = None if log_dir is None else Path(log_dir) / _safe_name(policy.name)
            rows.append(
                evaluate_policy_on_condition(
                    policy, condition, n_episodes, seed, evader, log_dir=subdir, **config_overrides
                )
            )
    return rows


def _safe_name(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)


def format_turn_rate(rate: float) -> str:
    """A turn rate in units of pi as the paper prints it: ``1.0π``, ``1.1π``, ``1.25π``."""
    text = f"{rate / math.pi:.2f}".rstrip("0")
    return (text + "0" if text.endswith(".") else text) + "π"


def _fmt_time(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def results_markdown(rows: Sequence[ConditionResult]) -> str:
    """The rows as a markdown table shaped like the paper's Tables 3/4 (plus interval, median and counts)."""
    header = [
        "policy",
        "C#",
        "V_p (m/s)",
        "ω_p (rad/s)",
        "V_e (m/s)",
        "ω_e (rad/s)",
        "C_r (%)",
        "95% CI (%)",
        "t_a (s)",
    ]
    header += ["median t (s)", "captured / episodes", f"captures < {NEAR_WALL_M:g} m from wall (%)"]
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for row in rows:
        low, high = row.capture_rate_ci95
        cells = [
            row.policy,
            "-" if row.condition is None else str(row.condition),
            f"{row.pursuer_speed:.1f}",
            format_turn_rate(row.pursuer_max_turn_rate),
            f"{row.evader_speed:.1f}",
            format_turn_rate(row.evader_max_turn_rate),
            f"{100 * row.capture_rate:.1f}",
            f"{100 * low:.1f}-{100 * high:.1f}",
            _fmt_time(row.mean_time_to_capture_s),
            _fmt_time(row.median_time_to_capture_s),
            f"{row.n_captured} / {row.n_episodes}",
            "-" if row.near_wall_capture_share is None else f"{100 * row.near_wall_capture_share:.1f}",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def results_json(rows: Sequence[ConditionResult], per_episode: bool = True) -> str:
    """The rows as JSON (a list of objects; ``per_episode=False`` drops the per-episode lists)."""
    data = []
    for row in rows:
        item = asdict(row)
        if not per_episode:
            item.pop("episodes")
        data.append(item)
    return json.dumps(data, indent=2)
