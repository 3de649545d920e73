"""Aggregate results over seeds: the interquartile mean (IQM) with a percentile bootstrap interval, as rliable does.

rliable (Agarwal et al., 2021, "Deep RL at the edge of the statistical precipice") reports the IQM, the mean of the
middle 50% of runs (``scipy.stats.trim_mean(scores, 0.25)``), with a stratified bootstrap confidence interval. For
one task (one condition) the stratified bootstrap is the plain bootstrap over runs: resample the seeds with
replacement, take each resample's IQM, and read the 2.5% and 97.5% percentiles. This module computes exactly that
with numpy (rliable itself pulls in pandas, statsmodels and arch for this one formula). With fewer than 4 seeds
nothing is trimmed (``int(0.25 * n) == 0``) and the IQM is the mean; the interval is then wide, as it should be.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.stats import trim_mean

__all__ = ["SeedAggregate", "aggregate_markdown", "aggregate_seeds", "bootstrap_iqm_interval", "interquartile_mean"]

#: rliable's default number of bootstrap resamples.
BOOTSTRAP_REPS = 50_000


def interquartile_mean(scores: Sequence[float]) -> float:
    """The mean of the middle 50% of ``scores`` (25% trimmed from each end, rliable's ``aggregate_iqm``).

    :param scores: one score per run (seed), at least one.
    """
    values = np.asarray(scores, dtype=float)
    if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)):
        raise ValueError(f"scores must be a non-empty list of finite numbers, got {list(scores)!r}")
    return float(trim_mean(values, 0.25))


def bootstrap_iqm_interval(
    scores: Sequence[float], confidence: float = 0.95, reps: int = BOOTSTRAP_REPS, seed: int = 0
) -> tuple[float, float]:
    """Percentile bootstrap interval of the IQM: resample the runs with replacement ``reps`` times.

    :param scores: one score per run (seed), at least one.
    :param confidence: the interval's coverage, in (0, 1).
    :param reps: number of bootstrap resamples (>= 1).
    :param seed: seed of the resampling (the interval is reproducible).
    :return: ``(low, high)``.
    """
    interquartile_mean(scores)  # validates the scores
    if not 0 < confidence < 1:
        raise ValueError(f"confidence must be in (0, 1), got {confidence!r}")
    if reps < 1:
        raise ValueError(f"reps must be >= 1, got {reps!r}")
    values = np.asarray(scores, dtype=float)
    resamples = values[np.random.default_rng(seed).integers(0, values.size, size=(reps, values.size))]
    iqms = trim_mean(resamples, 0.25, axis=1)
    tail = 100 * (1 - confidence) / 2
    low, high = np.percentile(iqms, [tail, 100 - tail])
    return float(low), float(high)


@dataclass(frozen=True)
class SeedAggregate:
    """One condition's capture rates over seeds.

    :param condition: the Table 3 condition (``None`` for a custom scenario).
    :param policies: the runs' labels, one per seed.
    :param capture_rates: each run's capture rate.
    :param iqm: their interquartile mean.
    :param iqm_ci95: the 95% percentile bootstrap interval of the IQM.
    """

    condition: int | None
    policies: tuple[str, ...]
    capture_rates: tuple[float, ...]
    iqm: float
    iqm_ci95: tuple[float, float]


def aggregate_seeds(rows: Sequence, seed: int = 0) -> list[SeedAggregate]:
    """Group evaluation rows (:class:`~sb3_maddpg.application.evaluation.ConditionResult`, one per run and condition) by
    condition and aggregate each group's capture rates over the runs.

    :param rows: the rows of :func:`~sb3_maddpg.application.evaluation.evaluate_conditions` of several runs.
    :param seed: seed of the bootstrap resampling.
    """
    groups: dict[int | None, list] = {}
    for row in rows:
        groups.setdefault(row.condition, []).append(row)
    result = []
    for condition, group in groups.items():
        rates = tuple(float(row.capture_rate) for row in group)
        result.append(
            SeedAggregate(
                condition=condition,
                policies=tuple(row.policy for row in group),
                capture_rates=rates,
                iqm=interquartile_mean(rates),
                iqm_ci95=bootstrap_iqm_interval(rates, seed=seed),
            )
        )
    return result


def aggregate_markdown(aggregates: Sequence[SeedAggregate]) -> str:
    """The aggregates as a markdown table: condition, number of seeds, per-seed capture rates, IQM and interval.

    :param aggregates: :func:`aggregate_seeds` output.
    """
    header = ["C#", "seeds", "per-seed C_r (%)", "IQM C_r (%)", "95% bootstrap CI (%)"]
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for item in aggregates:
        low, high = item.iqm_ci95
        cells = [
            "-" if item.condition is None else str(item.condition),
            str(len(item.capture_rates)),
            " ".join(f"{100 * rate:.1f}" for rate in item.capture_rates),
            f"{100 * item.iqm:.1f}",
            f"{100 * low:.1f}-{100 * high:.1f}",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
