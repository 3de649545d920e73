"""The simulator core: pure batched step functions and the one stateful engine that all fronts wrap.

The Gymnasium env, the PettingZoo env and the SB3 VecEnv each hold a :class:`PursuitEvasionSimulator` (of 1 or
B arenas) and only translate its arrays to their API; no physics, reward or observation logic lives outside
this module and the pure-function modules it calls.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from pursuit_evasion.config import (
    CONDITIONS,
    REWARD_KINDS,
    ArenaConfig,
    make_config,
    parse_conditions,
    parse_training_scales,
)
from pursuit_evasion.dynamics import step_unicycle
from pursuit_evasion.evaders import EvaderContext, EvaderFn, evader_context, make_evader
from pursuit_evasion.geometry import control_circle, wrap_angle
from pursuit_evasion.observations import check_observation, observation_bounds, observe
from pursuit_evasion.rewards import reward as compute_reward
from pursuit_evasion.scripted import check_base_policy, make_scripted_policy, residual_turns, with_base_turns

#: ``info`` key set at the last step of an episode: its simulated duration in seconds (steps times ``dt``).
EPISODE_SECONDS_KEY = "episode_seconds"

__all__ = [
    "EPISODE_SECONDS_KEY",
    "PursuitEvasionSimulator",
    "SimulatorFront",
    "make_simulator",
    "StepResult",
    "captured_mask",
    "check_mixtures",
    "sample_start",
    "simulate_step",
    "validate_start",
]


def captured_mask(pursuer_xy: np.ndarray, evader_xy: np.ndarray, capture_distance: float) -> np.ndarray:
    """``[B]`` whether any pursuer disc touches the evader disc (centre distance <= capture distance)."""
    delta = pursuer_xy - evader_xy[:, None, :]
    return np.any(delta[..., 0] ** 2 + delta[..., 1] ** 2 <= capture_distance**2, axis=1)


def simulate_step(
    config: ArenaConfig,
    pursuer_poses: np.ndarray,
    evader_pose: np.ndarray,
    pursuer_turn: np.ndarray,
    evader_turn: np.ndarray,
    evader_speed: float | np.ndarray | None = None,
    evader_turn_rate: float | np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Advance B arenas by one step: every agent moves with the command it chose from the same pre-step poses,
    then capture is checked on the new positions.

    :param pursuer_turn: ``[B, N]`` in [-1, 1] (times the pursuers' max turn rate).
    :param evader_turn: ``[B]`` in [-1, 1] (times the evader's max turn rate in effect).
    :param evader_speed: the evader's speed, a number or ``[B]`` (a mixture of conditions); ``None``: ``config``'s.
    :param evader_turn_rate: the evader's max turn rate in effect, likewise; ``None``: ``config``'s.
    :return: new pursuer poses ``[B, N, 3]``, evader pose ``[B, 3]``, captured ``[B]``.
    """
    radius = config.arena_radius
    pursuers = step_unicycle(
        pursuer_poses, pursuer_turn, config.pursuer_speed, config.pursuer_max_turn_rate, config.dt, radius
    )
    speed = config.evader_speed if evader_speed is None else evader_speed
    turn_rate = config.evader_turn_rate if evader_turn_rate is None else evader_turn_rate
    evader = step_unicycle(evader_pose, evader_turn, speed, turn_rate, config.dt, radius)
    return pursuers, evader, captured_mask(pursuers[..., :2], evader[:, :2], config.capture_distance)


def _uniform_in_disc(rng: np.random.Generator, radius: float, size: int) -> np.ndarray:
    r = radius * np.sqrt(rng.random(size))
    theta = rng.uniform(-np.pi, np.pi, size)
    return np.stack([r * np.cos(theta), r * np.sin(theta)], axis=-1)


def sample_start(rng: np.random.Generator, config: ArenaConfig) -> tuple[np.ndarray, np.ndarray]:
    """Random start of one arena: every agent uniform over the disc (its own disc inside the arena), headings
    uniform; pursuers that would start within capture distance of the evader are drawn again.

    :return: pursuer poses ``[N, 3]``, evader pose ``[3]``.
    """
    inner = config.arena_radius - config.agent_radius
    evader = np.concatenate([_uniform_in_disc(rng, inner, 1)[0], [rng.uniform(-np.pi, np.pi)]])
    pursuers = np.empty((config.n_pursuers, 3))
    for i in range(config.n_pursuers):
        while True:
            xy = _uniform_in_disc(rng, inner, 1)[0]
            if np.hypot(*(xy - evader[:2])) > config.capture_distance:
                break
        pursuers[i] = [xy[0], xy[1], rng.uniform(-np.pi, np.pi)]
    return pursuers, evader


def validate_start(options: Mapping[str, Any], config: ArenaConfig) -> tuple[np.ndarray, np.ndarray] | None:
    """Exact start poses from ``reset(options={"pursuers": [N, 3], "evader": [3]})``; ``None`` if not given."""
    unknown = set(options) - {"pursuers", "evader"}
    if unknown:
        # Other libraries' test suites pass arbitrary options, so these only warn; a typo still shows.
        warnings.warn(f"ignoring unknown reset options {sorted(unknown)}; known: 'pursuers', 'evader'", stacklevel=3)
        options = {k: v for k, v in options.items() if k not in unknown}
    if not options:
        return None
    if set(options) != {"pursuers", "evader"}:
        raise ValueError("reset options must give both 'pursuers' (array [N, 3]) and 'evader' (array [3])")
    pursuers = np.asarray(options["pursuers"], dtype=np.float64)
    evader = np.asarray(options["evader"], dtype=np.float64)
    if pursuers.shape != (config.n_pursuers, 3):
        raise ValueError(f"options['pursuers'] must have shape ({config.n_pursuers}, 3), got {pursuers.shape}")
    if evader.shape != (3,):
        raise ValueError(f"options['evader'] must have shape (3,), got {evader.shape}")
    for name, poses in (("pursuers", pursuers), ("evader", evader[None])):
        if not np.all(np.isfinite(poses)):
            raise ValueError(f"options[{name!r}] must be finite, got {poses.tolist()}")
        radius = np.hypot(poses[:, 0], poses[:, 1])
        if np.any(radius > config.arena_radius):
            raise ValueError(
                f"options[{name!r}] has a position outside the arena (radius {radius.max():.3f} m > "
                f"{config.arena_radius} m)"
            )
    gaps = np.hypot(*(pursuers[:, :2] - evader[:2]).T)
    if np.any(gaps <= config.capture_distance):
        # It would count as a capture before the first step; random starts (sample_start) refuse it the same way.
        raise ValueError(
            f"options['pursuers'][{int(np.argmin(gaps))}] starts {gaps.min():.3f} m from the evader, within the "
            f"capture distance {config.capture_distance} m; expected every pursuer farther than that"
        )
    pursuers[:, 2] = wrap_angle(pursuers[:, 2])
    evader[2] = wrap_angle(evader[2])
    return pursuers, evader


@dataclass(frozen=True)
class StepResult:
    """What one batched step returns.

    :param observations: float32 ``[B, N, obs_dim]`` after the step.
    :param rewards: float32 ``[B, N]`` per-pursuer rewards.
    :param terminated: ``[B]`` captured.
    :param truncated: ``[B]`` time limit reached without capture.
    :param control_circle: ``[B, 3]`` centre x, y and radius after the step.
    """

    observations: np.ndarray
    rewards: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    control_circle: np.ndarray


class PursuitEvasionSimulator:
    """B pursuit-evasion arenas stepped together (the state; the physics is in pure functions).

    :param config: the scenario.
    :param reward: ``"encircle"`` (eqs. 9-13) or ``"standard"`` (the baseline's reward and observation).
    :param evader: a registered evader name or a callable (see :mod:`pursuit_evasion.evaders`).
    :param n_arenas: number of arenas B.
    :param observation: ``"paper"`` (eq. 13), ``"standard"``, or one of the N-independent body-frame kinds
        ``"body"``, ``"pooled"``, ``"relative"``, ``"nearest"``, ``"angular"``, ``"neighbours"``, ``"neighbours_speed"``
        (:data:`~.observations.OBSERVATION_KINDS`);
        ``None``: the reward's own (eq. 13 with the incircle reward).
    :param conditions: a mixture of Table 3 conditions (:func:`~pursuit_evasion.config.parse_conditions`): arena
        ``b`` runs the evader speed and turn rate (times ``config``'s training scale) of ``conditions[b mod k]``,
        everything else from ``config``; ``None``: every arena runs ``config``'s evader.
    :param training_scales: with ``conditions``, one training scale per entry of the mixture
        (:func:`~pursuit_evasion.config.parse_training_scales`): arena ``b``'s evader turns at
        ``training_scales[b mod k]`` of its condition's rate; ``None``: ``config``'s scale in every arena.
    """

    def __init__(
        self,
        config: ArenaConfig,
        reward: str = "encircle",
        evader: str | EvaderFn = "voronoi",
        n_arenas: int = 1,
        observation: str | None = None,
        conditions: Sequence[int] | None = None,
        training_scales: Sequence[float] | None = None,
        base_policy: str | None = None,
        observe_base: bool = False,
    ) -> None:
        check_base_policy(base_policy, observe_base)
        self.base_policy = base_policy
        self.observe_base = observe_base
        if reward not in REWARD_KINDS:
            raise ValueError(f"unknown reward {reward!r}; expected one of {list(REWARD_KINDS)}")
        if not isinstance(n_arenas, int | np.integer) or n_arenas < 1:
            raise ValueError(f"n_arenas must be an int >= 1, got {n_arenas!r}")
        self.config = config
        self.reward_kind = reward
        self.observation_kind = check_observation(observation, reward)
        self.evader_fn = make_evader(evader)
        self.n_arenas = int(n_arenas)
        self.conditions = None if conditions is None else parse_conditions(list(conditions))
        if self.conditions is not None:
            first = CONDITIONS[self.conditions[0]]
            if (config.evader_speed, config.evader_max_turn_rate) != first:
                raise ValueError(
                    f"config's evader ({config.evader_speed} m/s, {config.evader_max_turn_rate:.4f} rad/s) is not "
                    f"condition {self.conditions[0]}'s {first}, the first of the mixture {list(self.conditions)}"
                )
        self.training_scales = None
        if training_scales is not None:
            self.training_scales = parse_training_scales(list(training_scales), self.conditions)
            if self.training_scales[0] != config.evader_training_scale:
                raise ValueError(
                    f"config's evader_training_scale {config.evader_training_scale} is not "
                    f"{self.training_scales[0]}, the first of the training scales {list(self.training_scales)}"
                )
        self.evader_ctx = self._evader_context()
        self.obs_low, self.obs_high = observation_bounds(self.observation_kind, config.n_pursuers)
        if observe_base:  # the base turn, in [-1, 1]
            self.obs_low = with_base_turns(self.obs_low[None], -np.ones((1, config.n_pursuers)))[0]
            self.obs_high = with_base_turns(self.obs_high[None], np.ones((1, config.n_pursuers)))[0]
        n = config.n_pursuers
        self.pursuers = np.zeros((self.n_arenas, n, 3))
        self.evader = np.zeros((self.n_arenas, 3))
        self.evader[:, 0] = 0.5 * config.arena_radius  # valid poses before the first reset
        self.pursuers[:, :, 0] = -0.5 * config.arena_radius
        self.pursuers[:, :, 1] = np.linspace(-10.0, 10.0, n)
        self.steps = np.zeros(self.n_arenas, dtype=np.int64)
        self.captured = np.zeros(self.n_arenas, dtype=bool)

    def _evader_context(self) -> EvaderContext:
        """The evader's limits from ``config`` (per arena with a mixture of conditions: arena b runs condition
        ``b mod k``), the training scale (arena b's own with ``training_scales``) applied to the turn rate."""
        ctx = evader_context(self.config)
        if self.conditions is None:
            return ctx
        entry = np.arange(self.n_arenas) % len(self.conditions)
        speed, turn = np.array([CONDITIONS[self.conditions[k]] for k in entry]).T
        scale = self.config.evader_training_scale
        if self.training_scales is not None:
            scale = np.array(self.training_scales)[entry]
        return replace(ctx, speed=speed, max_turn_rate=turn * scale)

    def set_evader_training_scale(self, scale: float) -> None:
        """Change the factor on the evader's max turn rate from the next step on (an evader-strength curriculum
        during training), in every arena: it replaces a mixture of training scales. ``ArenaConfig`` refuses a
        value outside (0, 1]."""
        self.config = replace(self.config, evader_training_scale=scale)
        self.training_scales = None
        self.evader_ctx = self._evader_context()

    @property
    def obs_dim(self) -> int:
        """Per-pursuer observation size."""
        return self.obs_low.shape[1]

    def reset_arenas(
        self,
        indices: Sequence[int] | np.ndarray,
        rngs: Sequence[np.random.Generator],
        options: Sequence[Mapping[str, Any] | None] | None = None,
    ) -> None:
        """Start new episodes in some arenas, each from its own generator (or exact poses in ``options``)."""
        for k, index in enumerate(indices):
            start = validate_start(options[k] or {}, self.config) if options is not None else None
            pursuers, evader = sample_start(rngs[k], self.config) if start is None else start
            self.pursuers[index] = pursuers
            self.evader[index] = evader
            self.steps[index] = 0
            self.captured[index] = False

    def circle(self) -> tuple[np.ndarray, np.ndarray]:
        """Control circle of every arena: centre ``[B, 2]``, radius ``[B]``."""
        return control_circle(self.pursuers[..., :2])

    def observe(self, circle: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """Observations ``[B, N, obs_dim]`` of the current state (with each pursuer's base turn last, with
        ``observe_base``)."""
        obs = observe(self.observation_kind, self.pursuers, self.evader, self.config, circle, self.evader_ctx.speed)
        if not self.observe_base:
            return obs
        return with_base_turns(obs, make_scripted_policy(self.base_policy)(self.pursuers, self.evader, self.config))

    def evader_turn(self) -> np.ndarray:
        """The evader's turn command ``[B]`` from the current poses."""
        turn = np.asarray(self.evader_fn(self.evader, self.pursuers, self.evader_ctx), dtype=np.float64)
        if turn.shape != (self.n_arenas,):
            raise ValueError(f"the evader returned shape {turn.shape}; expected ({self.n_arenas},) turn commands")
        return np.clip(np.nan_to_num(turn), -1.0, 1.0)

    def step(self, pursuer_turn: np.ndarray) -> StepResult:
        """Step every arena with pursuer turn commands ``[B, N]`` (clipped to [-1, 1])."""
        pursuer_turn = np.asarray(pursuer_turn, dtype=np.float64)
        expected = (self.n_arenas, self.config.n_pursuers)
        if pursuer_turn.shape != expected:
            raise ValueError(f"pursuer turn commands must have shape {expected}, got {pursuer_turn.shape}")
        if not np.all(np.isfinite(pursuer_turn)):
            raise ValueError(f"pursuer turn commands must be finite, got {pursuer_turn.tolist()}")
        evader_turn = self.evader_turn()
        if self.base_policy is not None:
            pursuer_turn = residual_turns(self.base_policy, pursuer_turn, self.pursuers, self.evader, self.config)
        self.pursuers, self.evader, self.captured = simulate_step(
            self.config,
            self.pursuers,
            self.evader,
            pursuer_turn,
            evader_turn,
            self.evader_ctx.speed,
            self.evader_ctx.max_turn_rate,
        )
        self.steps += 1
        circle = self.circle()
        rewards = compute_reward(
            self.reward_kind, self.pursuers[..., :2], self.evader[:, :2], circle, self.captured, self.config
        )
        truncated = (self.steps >= self.config.max_steps) & ~self.captured
        return StepResult(
            observations=self.observe(circle),
            rewards=rewards.astype(np.float32),
            terminated=self.captured.copy(),
            truncated=truncated,
            control_circle=np.concatenate([circle[0], circle[1][:, None]], axis=1),
        )

    def elapsed_seconds(self, index: int) -> float:
        """Simulated time since arena ``index`` was last reset, seconds (steps times ``dt``)."""
        return float(self.steps[index] * self.config.dt)

    def info(self, index: int, rewards: np.ndarray, circle: np.ndarray) -> dict[str, Any]:
        """The Gymnasium ``info`` of one arena after a step."""
        return {
            "agent_rewards": rewards[index].astype(np.float32),
            "is_success": bool(self.captured[index]),
            "pursuer_poses": self.pursuers[index].copy(),
            "evader_pose": self.evader[index].copy(),
            "control_circle": circle[index].copy(),
        }


def check_mixtures(
    conditions: Sequence[int],
    evader: str | EvaderFn,
    overrides: Mapping[str, Any],
    training_scales: Sequence[float] | None = None,
) -> None:
    """Refuse what a mixture of conditions (arena ``b`` runs condition ``b mod k``) cannot honour: an override of
    the evader speed or turn rate (each arena's comes from its condition), or an evader mixture whose size shares a
    factor with it (both give arena ``b`` their member ``b mod k``, so with sizes 2 and 2 some evader would never
    meet some condition, or some condition's training scale with ``training_scales``, one per entry). The one check
    behind :func:`make_simulator` and the YAML validation."""
    if len(conditions) < 2:
        return
    mixture = "+".join(map(str, conditions))
    fixed = sorted({"evader_speed", "evader_max_turn_rate"} & set(overrides))
    if fixed:
        raise ValueError(f"the mixture of conditions '{mixture}' sets the evader's speed and turn rate; drop {fixed}")
    evaders = evader.split("+") if isinstance(evader, str) else [evader]
    n_evaders, k = len(evaders), len(conditions)
    scaled = training_scales is not None and len(training_scales) == k
    # what an arena of entry j trains in: its condition, and its scale when the entries have their own
    kinds = [(conditions[j], training_scales[j] if scaled else None) for j in range(k)]
    # arena b runs evader b mod n_evaders and entry b mod k: the pairs that occur in one full cycle
    met = {(b % n_evaders, kinds[b % k]) for b in range(math.lcm(n_evaders, k))}
    never = [(evaders[e], kind) for e in range(n_evaders) for kind in dict.fromkeys(kinds) if (e, kind) not in met]
    if never:
        pairs = ", ".join(
            f"{name} with condition {c}" + ("" if scale is None else f" at scale {scale:g}")
            for name, (c, scale) in never
        )
        raise ValueError(
            f"evader {evader!r} ({n_evaders} evaders) and condition '{mixture}' ({k} entries) never run {pairs}: "
            f"arena b runs evader b mod {n_evaders} and condition entry b mod {k}; use sizes without a common factor"
        )


class SimulatorFront:
    """What every front (Gymnasium, PettingZoo, VecEnv) passes through to its :class:`PursuitEvasionSimulator`
    ``self.simulator``: the scenario and the evader-strength curriculum's setter (SB3 callbacks reach the VecEnv's
    through ``env_method``)."""

    simulator: PursuitEvasionSimulator

    @property
    def config(self) -> ArenaConfig:
        """The scenario (the simulator's: it follows :meth:`set_evader_training_scale`)."""
        return self.simulator.config

    def set_evader_training_scale(self, scale: float) -> None:
        """Change the factor on the evader's max turn rate in every arena from the next step on (a training
        curriculum); it replaces a mixture of training scales."""
        self.simulator.set_evader_training_scale(scale)

    @property
    def pursuit_evasion_scenario(self) -> dict[str, Any]:
        """What a policy trained here reads and adds to: ``{"observation", "reward", "base_policy",
        "observe_base"}``, the simulator's kinds. A trainer records them on its model (rl_zoo3's through
        ``sb3_maddpg.zoo``, which reaches them by this distinctive name with ``VecEnv.get_attr``)."""
        return {
            "observation": self.simulator.observation_kind,
            "reward": self.simulator.reward_kind,
            "base_policy": self.simulator.base_policy,
            "observe_base": self.simulator.observe_base,
        }


def make_simulator(
    condition: int | str | Sequence[int] | None = 1,
    reward: str = "encircle",
    n_pursuers: int = 3,
    n_boundary_points: int = 64,
    evader: str | EvaderFn = "voronoi",
    evader_training_scale: float | str | Sequence[float] = 1.0,
    n_arenas: int = 1,
    observation: str | None = None,
    base_policy: str | None = None,
    observe_base: bool = False,
    **config_overrides: Any,
) -> PursuitEvasionSimulator:
    """The simulator behind every front, from the fronts' keyword arguments (documented on
    :class:`~pursuit_evasion.env.PursuitEvasionEnv`); ``config_overrides`` are other ArenaConfig fields.
    ``condition`` may be a mixture (``"3+1+2"``, see :func:`~pursuit_evasion.config.parse_conditions`), and with
    one ``evader_training_scale`` may give a scale per entry (``"0.5+1+1"``,
    :func:`~pursuit_evasion.config.parse_training_scales`)."""
    conditions = None if condition is None else parse_conditions(condition)
    mixed = conditions is not None and len(conditions) > 1
    scales = parse_training_scales(evader_training_scale, conditions)
    if conditions is not None:
        check_mixtures(conditions, evader, config_overrides, scales)
    config = make_config(
        None if conditions is None else conditions[0],
        n_pursuers=n_pursuers,
        n_boundary_points=n_boundary_points,
        evader_training_scale=scales[0],
        **config_overrides,
    )
    return PursuitEvasionSimulator(
        config,
        reward=reward,
        evader=evader,
        n_arenas=n_arenas,
        observation=observation,
        conditions=conditions if mixed else None,
        training_scales=scales if len(scales) > 1 else None,
        base_policy=base_policy,
        observe_base=observe_base,
    )


def check_render_mode(render_mode: str | None, accepted: Sequence[str]) -> None:
    """Raise a ``ValueError`` naming an unknown render mode and the accepted ones."""
    if render_mode is not None and render_mode not in accepted:
        raise ValueError(f"unknown render_mode {render_mode!r}; expected None or one of {list(accepted)}")
