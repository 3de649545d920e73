"""The scripted candidates session 18 tried beside ``encircle_wall`` (docs/experiments.md): the open arc with a
margin, the unevenness measured over the open arc (``encircle_wall2``), and leads on the evader's straight-line
motion. ``encircle_wall`` with ``margin=0`` is the library's ``scripted.encircle(..., open_arc=True)``."""

import numpy as np

from pursuit_evasion.scripted import SOFT_FULL_TURN_ERROR, steer


def encircle_wall(
    P,
    E,
    config,
    wide_radius=None,
    full_turn_error=SOFT_FULL_TURN_ERROR,
    margin=0.0,
    always_wall=False,
    wall_uneven=False,
):
    """The open-arc ring with a ``margin`` inside the wall; ``always_wall``: the slots oriented from the wall even
    where the ring is inside the arena; ``wall_uneven``: the unevenness measured over the open arc as well (the
    wall as a side of the ring)."""
    n = P.shape[1]
    rel = P[..., :2] - E[:, None, :2]
    angle = np.arctan2(rel[..., 1], rel[..., 0])
    even = 2 * np.pi / n
    if wide_radius is None:
        wide_radius = 6.0 * config.evader_speed / max(config.evader_max_turn_rate, 1e-9)
    tight = 0.5 * config.capture_distance
    # the whole ring, as scripted.encircle
    order = np.argsort(angle, axis=1)
    rank = np.argsort(order, axis=1)
    offset = angle - rank * even
    base = np.arctan2(np.sin(offset).mean(1), np.cos(offset).mean(1))
    slot_free = base[:, None] + rank * even
    sa = np.take_along_axis(angle, order, axis=1)
    gaps = np.diff(np.concatenate([sa, sa[:, :1] + 2 * np.pi], 1), axis=1)
    unevenness = np.clip((gaps.max(1) - even) / even, 0, 1)
    radius = tight + (wide_radius - tight) * unevenness
    # the wall: directions in which the ring leaves the arena
    rho = np.linalg.norm(E[:, :2], axis=1)
    phi_w = np.arctan2(E[:, 1], E[:, 0])
    R = config.arena_radius - config.agent_radius - margin

    def blocked(r):
        return np.arccos(np.clip((R**2 - rho**2 - r**2) / np.maximum(2 * rho * r, 1e-9), -1, 1))  # 0: ring inside

    beta = blocked(radius)
    psi = np.mod(angle - phi_w[:, None], 2 * np.pi)
    order_w = np.argsort(psi, axis=1)
    rank_w = np.argsort(order_w, axis=1)
    A = 2 * np.pi - 2 * beta
    if wall_uneven:
        ps = np.take_along_axis(psi, order_w, axis=1)
        inner = np.diff(ps, axis=1)
        ends = np.stack([ps[:, 0] - beta, (2 * np.pi - beta) - ps[:, -1]], 1) * 2.0
        eff = np.concatenate([inner, ends], 1)
        un_w = np.clip((eff.max(1) - A / n) / np.maximum(A / n, 1e-9), 0, 1)
        radius_w = tight + (wide_radius - tight) * un_w
        radius = np.where(beta > 0, radius_w, radius)
        beta = np.where(beta > 0, blocked(radius), 0.0)  # a tighter ring may leave the wall
        A = 2 * np.pi - 2 * beta
    slot_wall = phi_w[:, None] + beta[:, None] + A[:, None] * (rank_w + 0.5) / n
    use_wall = np.ones_like(beta, bool) if always_wall else beta > 0
    slot = np.where(use_wall[:, None], slot_wall, slot_free)
    target = E[:, None, :2] + radius[:, None, None] * np.stack([np.cos(slot), np.sin(slot)], -1)
    return steer(P, target, config.pursuer_max_turn_rate, config.dt, full_turn_error)


def encircle_wall2(P, E, config, wide_factor=6.0, full_turn_error=SOFT_FULL_TURN_ERROR, margin=0.0):
    """Wall as a side of the ring: spread over the open arc, unevenness over the open arc's gaps."""
    wide_radius = wide_factor * config.evader_speed / max(config.evader_max_turn_rate, 1e-9)
    return encircle_wall(P, E, config, wide_radius, full_turn_error, margin, wall_uneven=True)


def _with_lead(P, E, config, tau, **kw):
    """:func:`encircle_wall` for each pursuer with the evader moved ``tau`` ``[B, N]`` seconds ahead along its
    heading (clipped into the arena)."""
    head = np.stack([np.cos(E[:, 2]), np.sin(E[:, 2])], -1)
    pred = E[:, None, :2] + tau[..., None] * config.evader_speed * head[:, None, :]
    r = np.linalg.norm(pred, axis=-1, keepdims=True)
    R = config.arena_radius - config.agent_radius
    pred = pred * np.minimum(1.0, R / np.maximum(r, 1e-9))
    out = np.empty(P.shape[:2])
    for i in range(P.shape[1]):
        Ei = np.concatenate([pred[:, i], E[:, 2:3]], -1)
        out[:, i] = encircle_wall(P, Ei, config, **kw)[:, i]
    return out


def encircle_wall_lead(P, E, config, tau_max=2.0, **kw):
    """Ring centred on the evader's straight-line position after the pursuer's travel time (capped)."""
    d = np.linalg.norm(P[..., :2] - E[:, None, :2], axis=-1)
    return _with_lead(P, E, config, np.minimum(d / config.pursuer_speed, tau_max), **kw)


def encircle_wall_farlead(P, E, config, tau_max=2.0, **kw):
    """Each pursuer aims at its slot of the ring around the evader's straight-line position after the
    pursuer's travel time to the wide ring (no lead once within it), clipped into the arena."""
    wide = 6.0 * config.evader_speed / config.evader_max_turn_rate
    d = np.linalg.norm(P[..., :2] - E[:, None, :2], axis=-1)
    return _with_lead(P, E, config, np.clip((d - wide) / config.pursuer_speed, 0.0, tau_max), **kw)
