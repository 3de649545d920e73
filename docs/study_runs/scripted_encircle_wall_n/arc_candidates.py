"""Session 19's candidates: ``encircle_wall_wide`` with the ring's unevenness measured on the open arc.

Near the wall, ``open_arc_slots`` spreads the slots over the arc of the ring inside the arena, but the ring radius
still follows the unevenness of the pursuers' spread over the *whole* circle, whose largest gap then always holds
the closed arc (2 beta) as well as one spacing. With 3 pursuers that keeps the ring partly open; with 8 (even gap
45 degrees) the closed arc alone exceeds it, so the ring stays at its wide radius until the evader leaves the wall.

``mode``:
- ``"circle"``: the library's ``encircle_wall_wide`` (unevenness over the whole circle).
- ``"arc"``: where the wide ring crosses the wall (beta at the wide radius > 0), every gap is compared with what
  the open-arc slots would give: ``open / N`` between neighbours along the arc, and ``2 beta + open / N`` for the
  gap across the wall; unevenness is the largest excess over its expected gap, in units of ``open / N``.
"""

import numpy as np

from pursuit_evasion.scripted import WIDE_FULL_TURN_ERROR, WIDE_RING_TURNING_RADII, open_arc_slots, steer


def encircle_wall_arc(
    pursuers,
    evader,
    config,
    mode="arc",
    factor=WIDE_RING_TURNING_RADII,
    turn=WIDE_FULL_TURN_ERROR,
    reference=None,
    near=None,
):
    n = pursuers.shape[1]
    rel = pursuers[..., :2] - evader[:, None, :2]
    angle = np.arctan2(rel[..., 1], rel[..., 0])
    order = np.argsort(angle, axis=1)
    rank = np.argsort(order, axis=1)
    even = 2.0 * np.pi / n
    offset = angle - rank * even
    base = np.arctan2(np.sin(offset).mean(axis=1), np.cos(offset).mean(axis=1))
    slot = base[:, None] + rank * even
    sorted_angle = np.take_along_axis(angle, order, axis=1)
    gaps = np.diff(np.concatenate([sorted_angle, sorted_angle[:, :1] + 2.0 * np.pi], axis=1), axis=1)
    unevenness = np.clip((gaps.max(axis=1) - even) / (even if reference is None else reference), 0.0, 1.0)
    wide = factor * config.evader_speed / max(config.evader_max_turn_rate, 1e-9)
    tight = 0.5 * config.capture_distance
    reach = config.arena_radius - config.agent_radius
    if mode == "arc":
        distance = np.linalg.norm(evader[:, :2], axis=1)
        outward = np.arctan2(evader[:, 1], evader[:, 0])
        cos_beta = (reach**2 - distance**2 - wide**2) / np.maximum(2.0 * distance * wide, 1e-9)
        beta = np.arccos(np.clip(cos_beta, -1.0, 1.0))
        spacing = (2.0 * np.pi - 2.0 * beta) / n
        from_wall = np.sort(np.mod(angle - outward[:, None], 2.0 * np.pi), axis=1)
        along = np.diff(from_wall, axis=1)
        across = 2.0 * np.pi - (from_wall[:, -1] - from_wall[:, 0])
        unit = spacing if reference is None else reference
        excess = np.maximum((along.max(axis=1, initial=0.0) - spacing) / unit, (across - 2.0 * beta - spacing) / unit)
        at_wall = beta > 0.0 if near is None else distance > config.arena_radius - near
        unevenness = np.where(at_wall, np.clip(excess, 0.0, 1.0), unevenness)
    radius = tight + (wide - tight) * unevenness
    slot = open_arc_slots(angle, slot, evader, radius, reach)
    target = evader[:, None, :2] + radius[:, None, None] * np.stack([np.cos(slot), np.sin(slot)], axis=-1)
    return steer(pursuers, target, config.pursuer_max_turn_rate, config.dt, turn)
