"""Scripted pursuer policies: pure functions of the poses, ``policy(pursuer_poses [B, N, 3], evader_pose [B, 3],
config) -> turn [B, N]`` in [-1, 1]. Baselines for every result table, and the stand-in for a learned policy
in hardware tests."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from pursuit_evasion.config import ArenaConfig
from pursuit_evasion.geometry import wrap_angle

__all__ = [
    "SCRIPTED_POLICIES",
    "RING_TURNING_RADII",
    "PINNED_WALL_DISTANCE",
    "SOFT_FULL_TURN_ERROR",
    "THREE_PURSUER_GAP",
    "WIDE_FULL_TURN_ERROR",
    "WIDE_RING_TURNING_RADII",
    "PursuerPolicyFn",
    "add_residual",
    "closed_arc",
    "check_base_policy",
    "encircle",
    "encircle_soft",
    "encircle_wall",
    "encircle_wall_pinned",
    "encircle_wall_wide",
    "make_scripted_policy",
    "open_arc_slots",
    "open_arc_unevenness",
    "pure_pursuit",
    "residual_turns",
    "steer",
    "wide_ring_radius",
    "with_base_turns",
]

PursuerPolicyFn = Callable[[np.ndarray, np.ndarray, ArenaConfig], np.ndarray]


#: Heading error (rad) at which :func:`encircle_soft` turns fully: 108 degrees, six times the 18 degrees one step's
#: full turn removes in every Table 3 condition (pi rad/s for 0.1 s). Chosen on the paper's protocol among 18-288
#: degrees (docs/experiments.md, session 16: 100% in conditions 1-3 on two sets of starts, where 90 degrees misses
#: condition-1 episodes, and 87% against `flee` where 126 degrees gets 69%).
SOFT_FULL_TURN_ERROR = 0.6 * np.pi

#: :func:`encircle`'s wide ring radius in evader turning radii (three turning diameters, 19.1 m in every Table 3
#: condition).
RING_TURNING_RADII = 6.0

#: :func:`encircle_wall_wide`'s constants: a full turn at 126 degrees of heading error, and a ring of eight evader
#: turning radii (four turning diameters, 25.5 m in every Table 3 condition) while the spread is uneven, against
#: :func:`encircle`'s six. Chosen on 200 of the protocol's starts among 4 / 6 / 8 radii and 90 / 108 / 126 degrees
#: (docs/experiments.md, session 18), then measured on its 500 starts and on 500 fresh ones.
WIDE_FULL_TURN_ERROR = 0.7 * np.pi
WIDE_RING_TURNING_RADII = 8.0

#: :func:`encircle_wall_wide`'s reference gap: the even gap of three pursuers (120 degrees). Its ring is wide once
#: the largest angular gap exceeds the even one by this much, for any number of pursuers, so a gap the evader can
#: escape through counts by its size rather than by its ratio to ``2 pi / N``; with three pursuers it is the even
#: gap, so the 3-pursuer ring (and every policy trained on it) is unchanged (docs/experiments.md, session 19).
THREE_PURSUER_GAP = 2.0 * np.pi / 3

#: :func:`encircle_wall_pinned`'s threshold: an evader within 0.5 m of the wall (a fifth of a body radius) is pinned
#: against it, where the arena projects an evader that runs into the wall (docs/experiments.md, session 19).
PINNED_WALL_DISTANCE = 0.5


def wide_ring_radius(config: ArenaConfig, turning_radii: float = RING_TURNING_RADII) -> float:
    """An encircler's wide ring radius (m): ``turning_radii`` times the evader's turning radius ``V_e / omega_e``
    (3.18 m in every Table 3 condition); :data:`RING_TURNING_RADII` for :func:`encircle`,
    :data:`WIDE_RING_TURNING_RADII` for :func:`encircle_wall_wide`."""
    return turning_radii * config.evader_speed / max(config.evader_max_turn_rate, 1e-9)


def steer(
    poses: np.ndarray, target_xy: np.ndarray, max_turn_rate: float, dt: float, full_turn_error: float | None = None
) -> np.ndarray:
    """Turn command towards a target point: ``clip(heading_error / full_turn_error, -1, 1)``.

    :param full_turn_error: heading error (rad) at which the command is a full turn. Default ``max_turn_rate * dt``,
        the error one step's full turn removes: the heading is put on the target in one step where it can be
        (deadbeat), and the command is bang-bang beyond 18 degrees in the paper's conditions.
    """
    delta = target_xy - poses[..., :2]
    error = wrap_angle(np.arctan2(delta[..., 1], delta[..., 0]) - poses[..., 2])
    if full_turn_error is None:
        full_turn_error = max_turn_rate * dt
    return np.clip(error / full_turn_error, -1.0, 1.0)


def pure_pursuit(pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig) -> np.ndarray:
    """Every pursuer turns straight toward the evader's current position."""
    target = np.broadcast_to(evader_pose[:, None, :2], pursuer_poses[..., :2].shape)
    return steer(pursuer_poses, target, config.pursuer_max_turn_rate, config.dt)


def encircle(
    pursuer_poses: np.ndarray,
    evader_pose: np.ndarray,
    config: ArenaConfig,
    wide_radius: float | None = None,
    full_turn_error: float | None = None,
    open_arc: bool = False,
    reference_gap: float | None = None,
    pinned_within: float | None = None,
) -> np.ndarray:
    """Geometric encircling: pursuers hold evenly spaced slots on a circle around the evader that shrinks as
    their spread around it becomes even, then close in.

    Slots follow the pursuers' angular order around the evader (no crossings); the slot ring is rotated to the
    circular mean of the pursuers' angular offsets from evenly spaced slots. The ring radius goes from
    ``wide_radius`` (default: :func:`wide_ring_radius`, six evader turning radii) when the largest angular gap
    exceeds the even one ``2 pi / N`` by ``reference_gap`` (default: the even gap, so at twice the even gap), down
    to half the capture distance when the spread is even.

    :param wide_radius: radius of the ring while the spread is uneven (m).
    :param full_turn_error: heading error (rad) at which a pursuer turns fully toward its slot (:func:`steer`);
        default: one step's full turn (deadbeat steering).
    :param open_arc: where the ring crosses the wall, spread the slots over the arc of the ring inside the arena
        instead of the whole ring (:func:`open_arc_slots`). Without it, a slot beyond the wall is a point no
        pursuer reaches, so near the wall the spread never becomes even and the ring never tightens: against an
        evader that runs to the wall (``flee``) or with four pursuers, the episodes that time out are pursuers
        trailing the evader along the wall, bunched on its inner side.
    :param reference_gap: the largest gap's excess over the even one (rad) at which the ring is at
        ``wide_radius``. The default, the even gap, makes the threshold shrink with ``N``: with eight pursuers
        near the wall the arc the ring leaves closed plus one spacing (about 120 degrees) is more than twice the
        even 45, so there the ring never tightens (:func:`encircle_wall_wide` sets :data:`THREE_PURSUER_GAP`).
    :param pinned_within: where the evader is within this distance (m) of the wall, measure the spread on the open
        arc instead (:func:`open_arc_unevenness`), so that the ring closes on an evader pressed against the wall;
        default: nowhere. Over the whole circle the closed arc is a gap no pursuer can fill, and an evader that
        stays at the wall (``static``, which runs straight into it) is never captured.
    """
    n_pursuers = pursuer_poses.shape[1]
    rel = pursuer_poses[..., :2] - evader_pose[:, None, :2]
    angle = np.arctan2(rel[..., 1], rel[..., 0])
    order = np.argsort(angle, axis=1)
    rank = np.argsort(order, axis=1)
    even = 2.0 * np.pi / n_pursuers
    offset = angle - rank * even
    base = np.arctan2(np.sin(offset).mean(axis=1), np.cos(offset).mean(axis=1))
    slot = base[:, None] + rank * even
    sorted_angle = np.take_along_axis(angle, order, axis=1)
    gaps = np.diff(np.concatenate([sorted_angle, sorted_angle[:, :1] + 2.0 * np.pi], axis=1), axis=1)
    unit = even if reference_gap is None else reference_gap
    unevenness = np.clip((gaps.max(axis=1) - even) / unit, 0.0, 1.0)
    if wide_radius is None:
        wide_radius = wide_ring_radius(config)
    if pinned_within is not None:
        pinned = np.linalg.norm(evader_pose[:, :2], axis=1) > config.arena_radius - pinned_within
        if pinned.any():  # rare: the base runs every simulator step
            reach = config.arena_radius - config.agent_radius
            on_arc = open_arc_unevenness(angle, evader_pose, wide_radius, reach, unit)
            unevenness = np.where(pinned, on_arc, unevenness)
    tight = 0.5 * config.capture_distance
    radius = tight + (wide_radius - tight) * unevenness
    if open_arc:
        slot = open_arc_slots(angle, slot, evader_pose, radius, config.arena_radius - config.agent_radius)
    target = evader_pose[:, None, :2] + radius[:, None, None] * np.stack([np.cos(slot), np.sin(slot)], axis=-1)
    return steer(pursuer_poses, target, config.pursuer_max_turn_rate, config.dt, full_turn_error)


def open_arc_slots(
    angle: np.ndarray, slot: np.ndarray, evader_pose: np.ndarray, radius: np.ndarray, reach: float
) -> np.ndarray:
    """Slot angles ``[B, N]`` on the part of the ring that lies inside the arena.

    The ring (centre the evader, ``radius`` ``[B]``) leaves the disc of radius ``reach`` (the arena radius less a
    body radius: slots where a pursuer's body stays inside the wall) over the directions within ``beta`` of the
    evader's outward direction ``phi``, where ``cos(beta) = (reach^2 - |e|^2 - radius^2) / (2 |e| radius)``. Where
    ``beta > 0`` the ``N`` slots are spread evenly over the open arc ``[phi + beta, phi + 2 pi - beta]``, half a
    spacing from each end, in the pursuers' angular order counted from the wall (so no pursuer is sent across the
    wall's side); elsewhere ``slot`` is kept.

    :param angle: ``[B, N]`` the pursuers' bearings from the evader.
    :param slot: ``[B, N]`` the slots of the whole ring.
    """
    n_pursuers = angle.shape[1]
    outward, beta = closed_arc(evader_pose, radius, reach)
    from_wall = np.mod(angle - outward[:, None], 2.0 * np.pi)
    rank = np.argsort(np.argsort(from_wall, axis=1), axis=1)
    open_arc = 2.0 * np.pi - 2.0 * beta
    on_arc = outward[:, None] + beta[:, None] + open_arc[:, None] * (rank + 0.5) / n_pursuers
    return np.where((beta > 0.0)[:, None], on_arc, slot)


def closed_arc(evader_pose: np.ndarray, radius: np.ndarray | float, reach: float) -> tuple[np.ndarray, np.ndarray]:
    """The evader's outward direction ``phi`` ``[B]`` and the half-angle ``beta`` ``[B]`` of the arc of its ring
    (radius ``radius``) that lies beyond the disc of radius ``reach``: ``cos(beta) = (reach^2 - |e|^2 - radius^2) /
    (2 |e| radius)``, 0 where the ring is inside (:func:`open_arc_slots`)."""
    distance = np.linalg.norm(evader_pose[:, :2], axis=1)
    outward = np.arctan2(evader_pose[:, 1], evader_pose[:, 0])
    cos_beta = (reach**2 - distance**2 - radius**2) / np.maximum(2.0 * distance * radius, 1e-9)
    return outward, np.arccos(np.clip(cos_beta, -1.0, 1.0))


def open_arc_unevenness(
    angle: np.ndarray, evader_pose: np.ndarray, wide_radius: float, reach: float, unit: float
) -> np.ndarray:
    """``[B]`` how far the pursuers' spread is from the open-arc slots of a ring of ``wide_radius``: in the
    pursuers' order counted from the wall, each gap between neighbours against the arc's spacing
    ``s = (2 pi - 2 beta) / N`` and the gap across the wall against the closed arc plus one, ``2 beta + s``; the
    largest excess in units of ``unit``, clipped to [0, 1] (:func:`encircle`'s ``pinned_within``).

    :param angle: ``[B, N]`` the pursuers' bearings from the evader.
    """
    n_pursuers = angle.shape[1]
    outward, beta = closed_arc(evader_pose, wide_radius, reach)
    spacing = (2.0 * np.pi - 2.0 * beta) / n_pursuers
    from_wall = np.sort(np.mod(angle - outward[:, None], 2.0 * np.pi), axis=1)
    along = np.diff(from_wall, axis=1).max(axis=1, initial=0.0)
    across = 2.0 * np.pi - (from_wall[:, -1] - from_wall[:, 0])
    excess = np.maximum(along - spacing, across - 2.0 * beta - spacing) / unit
    return np.clip(excess, 0.0, 1.0)


def encircle_soft(pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig) -> np.ndarray:
    """:func:`encircle` with proportional steering: the turn grows with the heading error to a full turn at
    :data:`SOFT_FULL_TURN_ERROR` (108 degrees) instead of 18, the one constant in which the two differ. On the
    paper's protocol it captures 100% in conditions 1-3 where :func:`encircle` captures 52% in condition 3
    (docs/experiments.md, session 16)."""
    return encircle(pursuer_poses, evader_pose, config, full_turn_error=SOFT_FULL_TURN_ERROR)


def encircle_wall(pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig) -> np.ndarray:
    """:func:`encircle_soft` with the slots on the ring's open arc where the ring crosses the wall
    (``open_arc=True``): against ``flee`` and with four pursuers, where :func:`encircle_soft`'s slots beyond the
    wall leave its pursuers trailing the evader along the wall, it keeps capturing (docs/experiments.md,
    session 18)."""
    return encircle(pursuer_poses, evader_pose, config, full_turn_error=SOFT_FULL_TURN_ERROR, open_arc=True)


def encircle_wall_wide(pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig) -> np.ndarray:
    """:func:`encircle_wall` with a wider ring while the spread is uneven (:data:`WIDE_RING_TURNING_RADII` evader
    turning radii instead of six) and softer steering (:data:`WIDE_FULL_TURN_ERROR`). The wider ring keeps the
    bunched pursuers of a chase farther apart around the evader: on the protocol it captures 100% in conditions 1-3
    and 92% against ``flee`` (docs/experiments.md, session 18).

    Its ring tightens by the largest gap's excess over the even one in units of :data:`THREE_PURSUER_GAP` (session
    19) rather than of the even gap: the same ring as before with three pursuers, and with more a ring that
    tightens near the wall (with eight, the even gap's units kept it wide there, and a residual policy trained on it
    lost an episode of 500 to a stalemate by the wall). With 4-8 pursuers it captures 99.6-100% in condition 3, in
    10.2-17.6 s where the even gap's units took 20.7-33.3 s."""
    return encircle(pursuer_poses, evader_pose, config, **_wide_ring(config))


def _wide_ring(config: ArenaConfig) -> dict[str, Any]:
    """:func:`encircle`'s arguments for :func:`encircle_wall_wide` (and :func:`encircle_wall_pinned`)."""
    return {
        "wide_radius": wide_ring_radius(config, WIDE_RING_TURNING_RADII),
        "full_turn_error": WIDE_FULL_TURN_ERROR,
        "open_arc": True,
        "reference_gap": THREE_PURSUER_GAP,
    }


def encircle_wall_pinned(pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig) -> np.ndarray:
    """:func:`encircle_wall_wide` that also closes in on an evader pinned against the wall (within
    :data:`PINNED_WALL_DISTANCE`): there its spread is measured on the ring's open arc (``pinned_within``), the
    closed arc no longer counting as a gap. Elsewhere it is :func:`encircle_wall_wide` exactly. Against the
    ``static`` evader (straight on into the wall, where it stays) it captures 100% where
    :func:`encircle_wall_wide` captures 17% (docs/experiments.md, session 19)."""
    return encircle(pursuer_poses, evader_pose, config, **_wide_ring(config), pinned_within=PINNED_WALL_DISTANCE)


#: Scripted pursuer policies selectable by name.
SCRIPTED_POLICIES: dict[str, PursuerPolicyFn] = {
    "pure_pursuit": pure_pursuit,
    "encircle": encircle,
    "encircle_soft": encircle_soft,
    "encircle_wall": encircle_wall,
    "encircle_wall_wide": encircle_wall_wide,
    "encircle_wall_pinned": encircle_wall_pinned,
}


def make_scripted_policy(name: str) -> PursuerPolicyFn:
    """A scripted pursuer policy by name."""
    if name not in SCRIPTED_POLICIES:
        raise ValueError(f"unknown scripted policy {name!r}; expected one of {sorted(SCRIPTED_POLICIES)}")
    return SCRIPTED_POLICIES[name]


def check_base_policy(base_policy: object, observe_base: object = False) -> None:
    """Refuse a ``base_policy`` that is neither ``None`` nor a name of :data:`SCRIPTED_POLICIES`, and an
    ``observe_base`` that is not a bool or is ``True`` without a base policy (``ValueError`` naming the value)."""
    if base_policy is not None and (not isinstance(base_policy, str) or base_policy not in SCRIPTED_POLICIES):
        raise ValueError(f"unknown base_policy {base_policy!r}; expected None or one of {sorted(SCRIPTED_POLICIES)}")
    if not isinstance(observe_base, bool) or (observe_base and base_policy is None):
        raise ValueError(f"observe_base must be a bool, and True only with a base_policy; got {observe_base!r}")


def residual_turns(
    base_policy: str | None,
    residual: np.ndarray,
    pursuer_poses: np.ndarray,
    evader_pose: np.ndarray,
    config: ArenaConfig,
) -> np.ndarray:
    """The turns a residual policy commands: ``clip(base(poses) + residual, -1, 1)``, the base a scripted policy
    of :data:`SCRIPTED_POLICIES` (residual policy learning: Silver et al. 2018, "Residual Policy Learning";
    Johannink et al., ICRA 2019). The learned part starts from the base's behaviour (a zero residual is the
    base) and learns corrections to it. ``base_policy=None``: the residual is the turn, clipped.

    :param base_policy: a name of :data:`SCRIPTED_POLICIES`, or ``None``.
    :param residual: ``[B, N]`` learned actions in [-1, 1].
    :param pursuer_poses: ``[B, N, 3]`` before the step.
    :param evader_pose: ``[B, 3]`` before the step.
    :param config: the scenario the base steers in (its nominal evader: the encircler's ring is scaled by the
        evader's turning radius, the same in every Table 3 condition).
    """
    if base_policy is None:
        return np.clip(np.asarray(residual, dtype=np.float64), -1.0, 1.0)
    return add_residual(make_scripted_policy(base_policy)(pursuer_poses, evader_pose, config), residual)


def add_residual(base_turns: np.ndarray, residual: np.ndarray) -> np.ndarray:
    """``clip(base_turns + residual, -1, 1)``: a residual policy's turns from its base's (:func:`residual_turns`)."""
    return np.clip(np.asarray(base_turns, dtype=np.float64) + np.asarray(residual, dtype=np.float64), -1.0, 1.0)


def with_base_turns(observations: np.ndarray, base_turns: np.ndarray) -> np.ndarray:
    """Observations ``[B, N, d]`` with each pursuer's base turn ``[B, N]`` appended (``[B, N, d + 1]``, float32):
    what a residual policy that sees its base reads (Silver et al. 2018 give the residual the base's action as
    input), so that the critic, which sees every pursuer's row, can tell what an action does to the turn."""
    turns = np.asarray(base_turns, dtype=np.float32)[..., None]
    return np.concatenate([np.asarray(observations, dtype=np.float32), turns], axis=-1)
