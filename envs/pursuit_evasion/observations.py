"""Per-pursuer observations, a choice of their own beside the reward (:data:`OBSERVATION_KINDS`):

- ``"paper"``: eq. (13) exactly, for the encircling solution (the default with the incircle reward);
- ``"standard"``: the standard solution's relative poses of every other agent (the default with its reward);
- ``"body"``: designed here for encircling: the own body frame, continuous angles (cos/sin), eq. 13's incircle
  quantities and the two angular neighbours around the evader instead of every teammate, so its size does not
  depend on N and one shared actor trained with 3 pursuers can drive 4..8;
- ``"relative"``: ``"pooled"`` without what is not relative to the pursuer: no world-frame evader position, no
  control circle (eq. 13's quantities); the own position stays (the wall).
- ``"nearest"``: ``"standard"``'s relative poses, N-independent: the two nearest teammates (nearest first) and
  the evader, each in the own frame with its heading as cos/sin.
- ``"angular"``: ``"nearest"`` with the teammates picked as ``"body"`` picks them, the two angular neighbours
  around the evader (counter-clockwise first), plus the angle to each: slots that keep their teammate while the
  pursuers hold their order around the evader, where ``"nearest"``'s swap at every equidistant pair.
- ``"neighbours"``: ``"standard"`` with only the two angular neighbours around the evader as teammates, in index
  order: with N = 3 it *is* ``"standard"`` (both other pursuers, in index order), so a shared actor trained on
  ``"standard"`` with 3 pursuers drives any N through it.
- ``"neighbours_speed"``: ``"neighbours"`` plus the evader's top speed against the pursuers' (a constant of the
  episode, which differs between the conditions), so one shared actor trained on a mixture of conditions can tell
  a condition-1 evader (as fast as the pursuers) from a condition-3 one (25% faster) and act on it.
- ``"pooled"``: ``"body"`` with the teammates pooled instead of picked: sums of angular harmonics around the
  evader, their mean distance to it, their centroid and the nearest one's distance. Continuous in the poses
  (picked neighbours swap when two teammates cross in angle) and the same for any ordering of the teammates.

Normalisation (documented in docs/environment.md): positions are divided by the arena radius R (so they lie
in [-1, 1]), headings by pi ([-1, 1)), distances by R, body-frame offsets by 2R. All outputs are float32
``[B, N, obs_dim]``.
"""

from __future__ import annotations

import numpy as np

from pursuit_evasion.config import ArenaConfig
from pursuit_evasion.geometry import control_circle, wrap_angle

__all__ = [
    "BODY_OBS_DIM",
    "ENCIRCLE_OBS_DIM",
    "ANGULAR_OBS_DIM",
    "NEIGHBOURS_OBS_DIM",
    "NEAREST_OBS_DIM",
    "NEAREST_TEAMMATES",
    "NEIGHBOURS_SPEED_OBS_DIM",
    "N_INDEPENDENT_OBSERVATIONS",
    "OBSERVATION_KINDS",
    "POOLED_OBS_DIM",
    "RELATIVE_OBS_DIM",
    "angular_observation",
    "body_observation",
    "default_observation",
    "evader_speed_feature",
    "encircle_observation",
    "encircle_observation_bounds",
    "observation_bounds",
    "observation_dim",
    "nearest_observation",
    "neighbours_observation",
    "neighbours_speed_observation",
    "observe",
    "same_observation",
    "pooled_observation",
    "relative_observation",
    "standard_observation",
    "standard_observation_bounds",
]

#: Eq. (13): x, y, yaw of self; x, y, yaw of the evader; x, y of the incircle centre; Delta_avg,
#: Delta(p_i -> ic), Delta(in -> e).
ENCIRCLE_OBS_DIM = 11

#: See :func:`body_observation`.
BODY_OBS_DIM = 25

#: See :func:`pooled_observation`.
POOLED_OBS_DIM = 23

#: See :func:`relative_observation`.
RELATIVE_OBS_DIM = 16

#: See :func:`nearest_observation`.
NEAREST_OBS_DIM = 17

#: How many teammates :func:`nearest_observation` reads.
NEAREST_TEAMMATES = 2

#: See :func:`angular_observation`.
ANGULAR_OBS_DIM = 19

#: See :func:`neighbours_observation`: ``"standard"``'s size with 3 pursuers.
NEIGHBOURS_OBS_DIM = 12

#: See :func:`neighbours_speed_observation`: ``"neighbours"`` and one value (a size ``"standard"``'s 3 + 3N never has).
NEIGHBOURS_SPEED_OBS_DIM = 13

#: The observation kinds; ``None`` in a front's ``observation=`` means the reward's own (:func:`default_observation`).
OBSERVATION_KINDS: tuple[str, ...] = (
    "paper",
    "standard",
    "body",
    "pooled",
    "relative",
    "nearest",
    "angular",
    "neighbours",
    "neighbours_speed",
)

#: The kinds whose size does not depend on N: one shared actor trained with one N can drive another.
N_INDEPENDENT_OBSERVATIONS: tuple[str, ...] = tuple(
    kind for kind in OBSERVATION_KINDS if kind not in ("paper", "standard")
)


def same_observation(first: str, second: str, n_pursuers: int) -> bool:
    """Whether two observation kinds give the same values with ``n_pursuers`` pursuers: equal kinds, or
    ``"standard"`` and ``"neighbours"`` with 3 (see :func:`neighbours_observation`)."""
    return first == second or ({first, second} == {"standard", "neighbours"} and n_pursuers == 3)


def default_observation(reward_kind: str) -> str:
    """The observation a reward comes with in the paper: eq. 13 (``"paper"``) for the incircle reward
    (``"encircle"``), the relative poses (``"standard"``) for the standard solution's."""
    if reward_kind == "encircle":
        return "paper"
    if reward_kind == "standard":
        return "standard"
    raise ValueError(f"unknown reward {reward_kind!r}; expected 'encircle' or 'standard'")


def check_observation(observation: str | None, reward_kind: str) -> str:
    """The observation kind in effect: ``observation`` if given (checked), else the reward's default."""
    if observation is None:
        return default_observation(reward_kind)
    if observation not in OBSERVATION_KINDS:
        raise ValueError(f"unknown observation {observation!r}; expected None or one of {list(OBSERVATION_KINDS)}")
    return observation


def encircle_observation(
    pursuer_poses: np.ndarray,
    evader_pose: np.ndarray,
    config: ArenaConfig,
    circle: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """Eq. (13) for every pursuer, normalised.

    :param pursuer_poses: ``[B, N, 3]``.
    :param evader_pose: ``[B, 3]``.
    :param config: the scenario.
    :param circle: the control circle (centre ``[B, 2]``, radius ``[B]``) if already computed.
    :return: float32 ``[B, N, 11]``.
    """
    n_batch, n_pursuers = pursuer_poses.shape[:2]
    centre, radius = control_circle(pursuer_poses[..., :2]) if circle is None else circle
    to_centre = np.linalg.norm(pursuer_poses[..., :2] - centre[:, None, :], axis=-1)  # Delta(p_i -> ic)
    mean_to_centre = to_centre.mean(axis=1)  # Delta_avg
    evader_to_rim = np.linalg.norm(evader_pose[:, :2] - centre, axis=-1) - radius  # Delta(in -> e), signed
    scale = 1.0 / config.arena_radius
    obs = np.empty((n_batch, n_pursuers, ENCIRCLE_OBS_DIM), dtype=np.float32)
    obs[..., 0:2] = pursuer_poses[..., :2] * scale
    obs[..., 2] = pursuer_poses[..., 2] / np.pi
    obs[..., 3:5] = evader_pose[:, None, :2] * scale
    obs[..., 5] = evader_pose[:, None, 2] / np.pi
    obs[..., 6:8] = centre[:, None, :] * scale
    obs[..., 8] = (mean_to_centre * scale)[:, None]
    obs[..., 9] = to_centre * scale
    obs[..., 10] = (evader_to_rim * scale)[:, None]
    return obs


def encircle_observation_bounds(n_pursuers: int) -> tuple[np.ndarray, np.ndarray]:
    """Bounds ``[N, 11]`` of :func:`encircle_observation`: distances to the control circle are at most 2R."""
    low = np.array([-1, -1, -1, -1, -1, -1, -1, -1, 0, 0, -1], dtype=np.float32)
    high = np.array([1, 1, 1, 1, 1, 1, 1, 1, 2, 2, 2], dtype=np.float32)
    return np.tile(low, (n_pursuers, 1)), np.tile(high, (n_pursuers, 1))


def _in_body_frame(vector: np.ndarray, yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Forward and left components of world-frame ``vector [..., 2]`` in frames of heading ``yaw [...]``."""
    cos, sin = np.cos(yaw), np.sin(yaw)
    return cos * vector[..., 0] + sin * vector[..., 1], -sin * vector[..., 0] + cos * vector[..., 1]


def _own_and_evader(
    pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig, centre: np.ndarray, out: np.ndarray
) -> None:
    """Fill ``out[..., 0:12]``, the part :func:`body_observation` and :func:`pooled_observation` share: own
    position and heading, the evader in the own frame, its world position, the control circle's centre."""
    xy, yaw = pursuer_poses[..., :2], pursuer_poses[..., 2]
    far = 2.0 * config.arena_radius
    out[..., 0:2] = xy / config.arena_radius
    out[..., 2], out[..., 3] = np.cos(yaw), np.sin(yaw)
    forward, left = _in_body_frame(evader_pose[:, None, :2] - xy, yaw)
    out[..., 4], out[..., 5] = forward / far, left / far
    relative = evader_pose[:, None, 2] - yaw
    out[..., 6], out[..., 7] = np.cos(relative), np.sin(relative)
    out[..., 8:10] = evader_pose[:, None, :2] / config.arena_radius
    forward, left = _in_body_frame(centre[:, None, :] - xy, yaw)
    out[..., 10], out[..., 11] = forward / far, left / far


def _incircle_distances(
    pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig, centre: np.ndarray, radius: np.ndarray
) -> np.ndarray:
    """Eq. 13's Delta_avg / R, Delta(p_i -> ic) / R and Delta(in -> e) / R, ``[B, N, 3]``."""
    to_centre = np.linalg.norm(pursuer_poses[..., :2] - centre[:, None, :], axis=-1)
    evader_to_rim = np.linalg.norm(evader_pose[:, :2] - centre, axis=-1) - radius
    n_pursuers = pursuer_poses.shape[1]
    distances = np.stack(
        [
            np.repeat(to_centre.mean(axis=1, keepdims=True), n_pursuers, axis=1),
            to_centre,
            np.repeat(evader_to_rim[:, None], n_pursuers, axis=1),
        ],
        axis=-1,
    )
    return distances / config.arena_radius


def _angular_neighbours(xy: np.ndarray, evader_pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each pursuer's two angular neighbours around the evader: the nearest teammate counter-clockwise and the
    nearest clockwise (an exact tie, e.g. two coincident teammates, picks the lower index).

    :param xy: pursuer positions ``[B, N, 2]``; ``evader_pose``: ``[B, 3]``.
    :return: their indices ``[B, N, 2]`` (counter-clockwise first) and the angles from the pursuer to each around
        the evader ``[B, N, 2]`` in [0, 2 pi), the clockwise one measured clockwise.
    """
    n_batch, n_pursuers = xy.shape[:2]
    around = np.arctan2(xy[..., 1] - evader_pose[:, None, 1], xy[..., 0] - evader_pose[:, None, 0])
    gap = (around[:, None, :] - around[:, :, None]) % (2.0 * np.pi)  # [B, i, j] counter-clockwise from i to j
    others = ~np.eye(n_pursuers, dtype=bool)[None]
    rows, agents = np.arange(n_batch)[:, None], np.arange(n_pursuers)[None, :]
    ccw = np.argmin(np.where(others, gap, np.inf), axis=2)
    cw = np.argmax(np.where(others, gap, -np.inf), axis=2)
    angles = np.stack([gap[rows, agents, ccw], 2.0 * np.pi - gap[rows, agents, cw]], axis=-1)
    return np.stack([ccw, cw], axis=-1), angles


def body_observation(
    pursuer_poses: np.ndarray,
    evader_pose: np.ndarray,
    config: ArenaConfig,
    circle: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """The N-independent body-frame observation for encircling, 25 values per pursuer i (heading psi_i):

    ====== =====================================================================================
    0-1    own position / R
    2-3    cos psi_i, sin psi_i
    4-5    the evader in the own frame (forward, left) / 2R
    6-7    cos, sin of the evader's heading relative to the own
    8-9    the evader's position / R (where the wall is, for the evader)
    10-11  the control circle's centre in the own frame / 2R
    12-16  counter-clockwise angular neighbour around the evader: its position in the own frame / 2R (2),
           cos, sin of its heading relative to the own (2), the angle from me to it around the evader / pi
    17-21  the same for the clockwise neighbour (its angle measured clockwise)
    22-24  eq. 13's Delta_avg / R, Delta(p_i -> ic) / R, Delta(in -> e) / R
    ====== =====================================================================================

    Angles enter as cos/sin (no jump at +-pi); the teammates enter only as the two pursuers on either side of
    me in angle around the evader, the ones an encirclement must space evenly, so the size is the same for any
    N >= 3 (with N = 3 both neighbours are the other two pursuers).

    :param pursuer_poses: ``[B, N, 3]``; ``evader_pose``: ``[B, 3]``; ``circle``: the control circle if known.
    :return: float32 ``[B, N, 25]``.
    """
    n_batch, n_pursuers = pursuer_poses.shape[:2]
    centre, radius = control_circle(pursuer_poses[..., :2]) if circle is None else circle
    xy, yaw = pursuer_poses[..., :2], pursuer_poses[..., 2]
    far = 2.0 * config.arena_radius
    obs = np.empty((n_batch, n_pursuers, BODY_OBS_DIM), dtype=np.float32)
    _own_and_evader(pursuer_poses, evader_pose, config, centre, obs)
    rows = np.arange(n_batch)[:, None]
    neighbours, angles = _angular_neighbours(xy, evader_pose)
    for slot, first in enumerate((12, 17)):
        j = neighbours[..., slot]
        forward, left = _in_body_frame(xy[rows, j] - xy, yaw)
        obs[..., first], obs[..., first + 1] = forward / far, left / far
        relative = yaw[rows, j] - yaw
        obs[..., first + 2], obs[..., first + 3] = np.cos(relative), np.sin(relative)
        obs[..., first + 4] = angles[..., slot] / np.pi
    obs[..., 22:25] = _incircle_distances(pursuer_poses, evader_pose, config, centre, radius)
    return obs


def body_observation_bounds(n_pursuers: int) -> tuple[np.ndarray, np.ndarray]:
    """Bounds ``[N, 25]`` of :func:`body_observation`: angles around the evader in [0, 2], eq. 13's distances
    as in :func:`encircle_observation_bounds`."""
    low = -np.ones(BODY_OBS_DIM, dtype=np.float32)
    high = np.ones(BODY_OBS_DIM, dtype=np.float32)
    low[[16, 21, 22, 23]] = 0.0
    high[[16, 21, 22, 23, 24]] = 2.0
    return np.tile(low, (n_pursuers, 1)), np.tile(high, (n_pursuers, 1))


def pooled_observation(
    pursuer_poses: np.ndarray,
    evader_pose: np.ndarray,
    config: ArenaConfig,
    circle: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """:func:`body_observation` with the teammates pooled instead of picked, 23 values per pursuer i. With
    ``dphi_j`` the angle from me to teammate j around the evader, ``r_j`` its distance to the evader, and sums
    and means over the N - 1 teammates:

    ====== =====================================================================================
    0-11   as :func:`body_observation` (own pose, the evader, the control circle's centre)
    12-13  sum_j cos dphi_j, sum_j sin dphi_j
    14-15  sum_j cos 2 dphi_j, sum_j sin 2 dphi_j
    16     mean_j r_j / 2R
    17-18  the teammates' centroid in the own frame (forward, left) / 2R
    19     the distance to the nearest teammate / 2R
    20-22  eq. 13's Delta_avg / R, Delta(p_i -> ic) / R, Delta(in -> e) / R
    ====== =====================================================================================

    Why sums of harmonics: with every pursuer evenly spaced around the evader, ``sum over all pursuers of
    exp(i k phi) = 0`` for k = 1 .. N - 1, so the teammates' sums (mine excluded) are -1 and 0 for k = 1, 2 and
    any N >= 3: the goal looks the same to the policy whatever N is. Sums are continuous in the poses (the
    neighbours of ``"body"`` swap when two teammates cross in angle) and do not depend on the teammates' order.

    :param pursuer_poses: ``[B, N, 3]``; ``evader_pose``: ``[B, 3]``; ``circle``: the control circle if known.
    :return: float32 ``[B, N, 23]``.
    """
    n_batch, n_pursuers = pursuer_poses.shape[:2]
    centre, radius = control_circle(pursuer_poses[..., :2]) if circle is None else circle
    xy, yaw = pursuer_poses[..., :2], pursuer_poses[..., 2]
    far = 2.0 * config.arena_radius
    obs = np.empty((n_batch, n_pursuers, POOLED_OBS_DIM), dtype=np.float32)
    _own_and_evader(pursuer_poses, evader_pose, config, centre, obs)
    from_evader = xy - evader_pose[:, None, :2]
    around = np.arctan2(from_evader[..., 1], from_evader[..., 0])
    others = ~np.eye(n_pursuers, dtype=bool)[None]  # [1, i, j]: j is a teammate of i
    dphi = around[:, None, :] - around[:, :, None]  # [B, i, j]
    for first, k in ((12, 1.0), (14, 2.0)):
        obs[..., first] = np.where(others, np.cos(k * dphi), 0.0).sum(axis=2)
        obs[..., first + 1] = np.where(others, np.sin(k * dphi), 0.0).sum(axis=2)
    distance = np.linalg.norm(from_evader, axis=-1)  # [B, N]
    obs[..., 16] = (distance.sum(axis=1, keepdims=True) - distance) / (n_pursuers - 1) / far
    centroid = (xy.sum(axis=1, keepdims=True) - xy) / (n_pursuers - 1)
    forward, left = _in_body_frame(centroid - xy, yaw)
    obs[..., 17], obs[..., 18] = forward / far, left / far
    apart = np.linalg.norm(xy[:, :, None, :] - xy[:, None, :, :], axis=-1)
    obs[..., 19] = np.where(others, apart, np.inf).min(axis=2) / far
    obs[..., 20:23] = _incircle_distances(pursuer_poses, evader_pose, config, centre, radius)
    return obs


def pooled_observation_bounds(n_pursuers: int) -> tuple[np.ndarray, np.ndarray]:
    """Bounds ``[N, 23]`` of :func:`pooled_observation`: the harmonic sums in [-(N - 1), N - 1], distances in
    [0, 1] (/ 2R) and eq. 13's as in :func:`encircle_observation_bounds`."""
    low = -np.ones(POOLED_OBS_DIM, dtype=np.float32)
    high = np.ones(POOLED_OBS_DIM, dtype=np.float32)
    low[12:16], high[12:16] = -(n_pursuers - 1), n_pursuers - 1
    low[[16, 19, 20, 21]] = 0.0
    high[[20, 21, 22]] = 2.0
    return np.tile(low, (n_pursuers, 1)), np.tile(high, (n_pursuers, 1))


def relative_observation(
    pursuer_poses: np.ndarray,
    evader_pose: np.ndarray,
    config: ArenaConfig,
    circle: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """:func:`pooled_observation` without its world-frame evader position and its control-circle quantities
    (the centre and eq. 13's three distances), 16 values per pursuer i:

    ====== =====================================================================================
    0-7    as :func:`pooled_observation` (own position / R, cos/sin own heading, the evader in the own frame / 2R,
           cos/sin of its heading relative to the own)
    8-15   as :func:`pooled_observation`'s 12-19 (the teammates' harmonic sums around the evader, their mean
           distance to it, their centroid in the own frame, the nearest one's distance)
    ====== =====================================================================================

    Everything but the own position (where the wall is) is relative to the pursuer: the study's test of whether
    the control circle's quantities, which ``"body"`` and ``"pooled"`` carry and ``"standard"`` does not, are what
    keeps those from learning.

    :return: float32 ``[B, N, 16]``.
    """
    pooled = pooled_observation(pursuer_poses, evader_pose, config, circle)  # the simulator's circle, not a new one
    return np.ascontiguousarray(np.concatenate([pooled[..., 0:8], pooled[..., 12:20]], axis=-1))


def relative_observation_bounds(n_pursuers: int) -> tuple[np.ndarray, np.ndarray]:
    """Bounds ``[N, 16]`` of :func:`relative_observation` (those of :func:`pooled_observation`'s entries)."""
    low, high = pooled_observation_bounds(n_pursuers)
    keep = list(range(8)) + list(range(12, 20))
    return low[:, keep], high[:, keep]


def nearest_observation(pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig) -> np.ndarray:
    """The standard observation made independent of N, 17 values per pursuer i (heading psi_i):

    ====== =====================================================================================
    0-1    own position / R
    2-3    cos psi_i, sin psi_i
    4-7    the nearest teammate j: ``f(p_j - p_i) / 2R, l(p_j - p_i) / 2R, cos(psi_j - psi_i), sin(psi_j - psi_i)``
    8-11   the same for the second-nearest teammate
    12-15  the same for the evader
    16     the distance to the evader / 2R
    ====== =====================================================================================

    Like ``"standard"`` (the relative pose of every other agent) but with only the two nearest teammates,
    nearest first, so that its size does not depend on N; with N = 3 it holds what ``"standard"`` holds, in
    another order (by distance instead of by index) and with headings as cos/sin. Two equidistant teammates
    swap slots (a tie picks the lower index).

    :return: float32 ``[B, N, 17]``.
    """
    n_pursuers = pursuer_poses.shape[1]
    xy = pursuer_poses[..., :2]
    apart = np.linalg.norm(xy[:, None, :, :] - xy[:, :, None, :], axis=-1)  # [B, i, j]
    apart[:, np.arange(n_pursuers), np.arange(n_pursuers)] = np.inf
    order = np.argsort(apart, axis=2, kind="stable")[..., :NEAREST_TEAMMATES]  # [B, i, 2]
    obs = np.empty(pursuer_poses.shape[:2] + (NEAREST_OBS_DIM,), dtype=np.float32)
    _two_teammates_and_evader(pursuer_poses, evader_pose, config, order, obs)
    return obs


def _two_teammates_and_evader(
    pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig, teammates: np.ndarray, out: np.ndarray
) -> None:
    """Fill ``out[..., 0:17]``, the part :func:`nearest_observation` and :func:`angular_observation` share: own
    position and heading, then the relative pose of the two ``teammates [B, N, 2]`` (indices) and of the evader,
    each in the own frame with its heading as cos/sin, and the distance to the evader."""
    n_batch, n_pursuers = pursuer_poses.shape[:2]
    xy, yaw = pursuer_poses[..., :2], pursuer_poses[..., 2]
    far = 2.0 * config.arena_radius
    rows = np.arange(n_batch)[:, None, None]
    others = np.concatenate(
        [pursuer_poses[rows, teammates], np.broadcast_to(evader_pose[:, None, None, :], (n_batch, n_pursuers, 1, 3))],
        axis=2,
    )
    forward, left = _in_body_frame(others[..., :2] - xy[:, :, None, :], yaw[..., None])
    relative = others[..., 2] - yaw[..., None]
    out[..., 0:2] = xy / config.arena_radius
    out[..., 2], out[..., 3] = np.cos(yaw), np.sin(yaw)
    slots = np.stack([forward / far, left / far, np.cos(relative), np.sin(relative)], axis=-1)  # [B, N, 3, 4]
    out[..., 4:16] = slots.reshape(n_batch, n_pursuers, 12)
    out[..., 16] = np.hypot(forward[..., -1], left[..., -1]) / far


def nearest_observation_bounds(n_pursuers: int) -> tuple[np.ndarray, np.ndarray]:
    """Bounds ``[N, 17]`` of :func:`nearest_observation` (all in [-1, 1], the distance in [0, 1])."""
    low = -np.ones(NEAREST_OBS_DIM, dtype=np.float32)
    low[16] = 0.0
    return np.tile(low, (n_pursuers, 1)), np.ones((n_pursuers, NEAREST_OBS_DIM), dtype=np.float32)


def angular_observation(pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig) -> np.ndarray:
    """:func:`nearest_observation` with the teammates picked by angle around the evader, 19 values per pursuer i:

    ====== =====================================================================================
    0-3    as :func:`nearest_observation` (own position / R, cos psi_i, sin psi_i)
    4-7    the counter-clockwise angular neighbour j around the evader: ``f(p_j - p_i) / 2R, l(p_j - p_i) / 2R,
           cos(psi_j - psi_i), sin(psi_j - psi_i)``
    8-11   the same for the clockwise neighbour
    12-16  as :func:`nearest_observation` (the evader's relative pose, its distance / 2R)
    17-18  the angle from me to each neighbour around the evader / pi (the clockwise one measured clockwise)
    ====== =====================================================================================

    Why: an encirclement spaces the pursuers evenly around the evader, where both teammates are equally far and
    :func:`nearest_observation`'s slots swap at every step that breaks the tie; here a slot keeps its teammate
    as long as the pursuers keep their order around the evader, and 17-18 read the spacing itself (2/3 each when
    three pursuers are evenly spaced). The neighbours are :func:`body_observation`'s, so the size is the same for
    any N >= 3 (with N = 3 they are the other two pursuers).

    :return: float32 ``[B, N, 19]``.
    """
    neighbours, angles = _angular_neighbours(pursuer_poses[..., :2], evader_pose)
    obs = np.empty(pursuer_poses.shape[:2] + (ANGULAR_OBS_DIM,), dtype=np.float32)
    _two_teammates_and_evader(pursuer_poses, evader_pose, config, neighbours, obs)
    obs[..., 17:19] = angles / np.pi
    return obs


def angular_observation_bounds(n_pursuers: int) -> tuple[np.ndarray, np.ndarray]:
    """Bounds ``[N, 19]`` of :func:`angular_observation`: those of :func:`nearest_observation`, the angles in
    [0, 2]."""
    low, high = nearest_observation_bounds(n_pursuers)
    return np.concatenate([low, np.zeros((n_pursuers, 2), np.float32)], axis=1), np.concatenate(
        [high, np.full((n_pursuers, 2), 2.0, np.float32)], axis=1
    )


def standard_observation(pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig) -> np.ndarray:
    """The standard solution's observation (a reconstruction of Singh et al. 2020's, see docs): own pose
    (x / R, y / R, yaw / pi), then for every other agent (the other pursuers in index order, then the evader)
    its position in the own body frame divided by 2R and its heading relative to the own, divided by pi.

    :return: float32 ``[B, N, 3 + 3 N]``.
    """
    n_pursuers = pursuer_poses.shape[1]
    teammates = np.array([[j for j in range(n_pursuers) if j != i] for i in range(n_pursuers)])
    return _relative_to_others(
        pursuer_poses, evader_pose, config, np.broadcast_to(teammates, (len(pursuer_poses),) + teammates.shape)
    )


def neighbours_observation(pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig) -> np.ndarray:
    """:func:`standard_observation` with only the two angular neighbours around the evader as teammates (those of
    :func:`body_observation`), the lower index first, 12 values per pursuer for any N >= 3:

    ====== =====================================================================================
    0-2    own ``x / R, y / R, psi_i / pi``
    3-5    the neighbour with the lower index: ``f(p_j - p_i) / 2R, l(p_j - p_i) / 2R, wrap(psi_j - psi_i) / pi``
    6-8    the same for the other neighbour
    9-11   the same for the evader
    ====== =====================================================================================

    With N = 3 the two neighbours are the two other pursuers, so this *is* :func:`standard_observation` (tested
    to the bit): a shared actor trained on ``"standard"`` with three pursuers, which learns reliably where the
    N-independent kinds above did not (docs/experiments.md), drives 4..8 through it, each pursuer seeing the two
    teammates an encirclement spaces it between.

    :return: float32 ``[B, N, 12]``.
    """
    neighbours, _ = _angular_neighbours(pursuer_poses[..., :2], evader_pose)
    return _relative_to_others(pursuer_poses, evader_pose, config, np.sort(neighbours, axis=-1))


def evader_speed_feature(evader_speed: float | np.ndarray, config: ArenaConfig) -> np.ndarray:
    """The evader's top speed as an observation value, ``clip(4 (v_e / v_p - 1), -1, 1)`` with ``v_p`` the
    pursuers' speed: 0, 0.4 and 1 in conditions 1, 2 and 3 (Table 3's evaders run at 1, 1.1 and 1.25 times the
    pursuers' speed, so the factor 4 spreads them over [0, 1]); a stationary target gives -1.

    :param evader_speed: m/s, a number or ``[B]`` (one per arena with a mixture of conditions).
    :return: float64 ``[B]`` or a scalar, as ``evader_speed``.
    """
    return np.clip(4.0 * (np.asarray(evader_speed, dtype=np.float64) / config.pursuer_speed - 1.0), -1.0, 1.0)


def neighbours_speed_observation(
    pursuer_poses: np.ndarray,
    evader_pose: np.ndarray,
    config: ArenaConfig,
    evader_speed: float | np.ndarray | None = None,
) -> np.ndarray:
    """:func:`neighbours_observation` and, as value 12, :func:`evader_speed_feature`: 13 values per pursuer for any
    N >= 3. The evader's speed is constant in an episode and is what tells the conditions apart (its turn rate,
    the other difference, is scaled down in training, paper 3.3, so observing it would show the actor in
    evaluation a value it never trained on); with it one shared actor trained on a mixture of conditions can hold
    a different behaviour for each. The deploy loop reads the speed from its arena's configuration.

    :param evader_speed: the evader's top speed in m/s, a number or ``[B]``; ``None``: ``config``'s.
    :return: float32 ``[B, N, 13]``.
    """
    speed = config.evader_speed if evader_speed is None else evader_speed
    neighbours = neighbours_observation(pursuer_poses, evader_pose, config)
    feature = np.broadcast_to(evader_speed_feature(speed, config), (len(pursuer_poses),))
    column = np.broadcast_to(feature[:, None, None], neighbours.shape[:2] + (1,)).astype(np.float32)
    return np.concatenate([neighbours, column], axis=2)


def _relative_to_others(
    pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig, teammates: np.ndarray
) -> np.ndarray:
    """:func:`standard_observation`'s encoding for the given ``teammates [B, N, K]`` (indices) and the evader:
    float32 ``[B, N, 3 + 3 (K + 1)]``."""
    n_batch, n_pursuers = pursuer_poses.shape[:2]
    rows = np.arange(n_batch)[:, None, None]
    other = np.concatenate(
        [pursuer_poses[rows, teammates], np.broadcast_to(evader_pose[:, None, None, :], (n_batch, n_pursuers, 1, 3))],
        axis=2,
    )  # [B, N, K + 1, 3]
    rel = other[..., :2] - pursuer_poses[:, :, None, :2]
    cos, sin = np.cos(pursuer_poses[..., 2])[..., None], np.sin(pursuer_poses[..., 2])[..., None]
    forward = cos * rel[..., 0] + sin * rel[..., 1]
    left = -sin * rel[..., 0] + cos * rel[..., 1]
    heading = wrap_angle(other[..., 2] - pursuer_poses[:, :, None, 2])
    obs = np.empty((n_batch, n_pursuers, 3 + 3 * other.shape[2]), dtype=np.float32)
    obs[..., 0:2] = pursuer_poses[..., :2] / config.arena_radius
    obs[..., 2] = pursuer_poses[..., 2] / np.pi
    rest = np.stack([forward / config.max_distance, left / config.max_distance, heading / np.pi], axis=-1)
    obs[..., 3:] = rest.reshape(n_batch, n_pursuers, -1)
    return obs


def standard_observation_bounds(n_pursuers: int) -> tuple[np.ndarray, np.ndarray]:
    """Bounds ``[N, 3 + 3N]`` of :func:`standard_observation` (all in [-1, 1])."""
    shape = (n_pursuers, 3 + 3 * n_pursuers)
    return -np.ones(shape, dtype=np.float32), np.ones(shape, dtype=np.float32)


def neighbours_observation_bounds(n_pursuers: int) -> tuple[np.ndarray, np.ndarray]:
    """Bounds ``[N, 12]`` of :func:`neighbours_observation` (all in [-1, 1])."""
    shape = (n_pursuers, NEIGHBOURS_OBS_DIM)
    return -np.ones(shape, dtype=np.float32), np.ones(shape, dtype=np.float32)


def neighbours_speed_observation_bounds(n_pursuers: int) -> tuple[np.ndarray, np.ndarray]:
    """Bounds ``[N, 13]`` of :func:`neighbours_speed_observation` (all in [-1, 1])."""
    shape = (n_pursuers, NEIGHBOURS_SPEED_OBS_DIM)
    return -np.ones(shape, dtype=np.float32), np.ones(shape, dtype=np.float32)


def observation_dim(observation: str, n_pursuers: int) -> int:
    """Per-pursuer observation size of an observation kind (:data:`OBSERVATION_KINDS`)."""
    return observation_bounds(observation, n_pursuers)[0].shape[1]


def observation_bounds(observation: str, n_pursuers: int) -> tuple[np.ndarray, np.ndarray]:
    """Observation bounds ``[N, obs_dim]`` of an observation kind (:data:`OBSERVATION_KINDS`)."""
    if observation == "paper":
        return encircle_observation_bounds(n_pursuers)
    if observation == "standard":
        return standard_observation_bounds(n_pursuers)
    if observation == "body":
        return body_observation_bounds(n_pursuers)
    if observation == "pooled":
        return pooled_observation_bounds(n_pursuers)
    if observation == "relative":
        return relative_observation_bounds(n_pursuers)
    if observation == "nearest":
        return nearest_observation_bounds(n_pursuers)
    if observation == "angular":
        return angular_observation_bounds(n_pursuers)
    if observation == "neighbours":
        return neighbours_observation_bounds(n_pursuers)
    if observation == "neighbours_speed":
        return neighbours_speed_observation_bounds(n_pursuers)
    raise ValueError(f"unknown observation {observation!r}; expected one of {list(OBSERVATION_KINDS)}")


def observe(
    observation: str,
    pursuer_poses: np.ndarray,
    evader_pose: np.ndarray,
    config: ArenaConfig,
    circle: tuple[np.ndarray, np.ndarray] | None = None,
    evader_speed: float | np.ndarray | None = None,
) -> np.ndarray:
    """The observation of kind ``observation`` (:data:`OBSERVATION_KINDS`) of every pursuer ``[B, N, obs_dim]``;
    the simulator, the evaluation and the deploy loop (from tracked poses) all call this one function.

    :param circle: the control circle (centre ``[B, 2]``, radius ``[B]``) when the caller has it already.
    :param evader_speed: the evader's top speed in m/s, a number or ``[B]`` (a mixture of conditions), read by
        ``"neighbours_speed"`` only; ``None``: ``config``'s.
    """
    if observation == "paper":
        return encircle_observation(pursuer_poses, evader_pose, config, circle)
    if observation == "standard":
        return standard_observation(pursuer_poses, evader_pose, config)
    if observation == "body":
        return body_observation(pursuer_poses, evader_pose, config, circle)
    if observation == "pooled":
        return pooled_observation(pursuer_poses, evader_pose, config, circle)
    if observation == "relative":
        return relative_observation(pursuer_poses, evader_pose, config, circle)
    if observation == "nearest":
        return nearest_observation(pursuer_poses, evader_pose, config)
    if observation == "angular":
        return angular_observation(pursuer_poses, evader_pose, config)
    if observation == "neighbours":
        return neighbours_observation(pursuer_poses, evader_pose, config)
    if observation == "neighbours_speed":
        return neighbours_speed_observation(pursuer_poses, evader_pose, config, evader_speed)
    raise ValueError(f"unknown observation {observation!r}; expected one of {list(OBSERVATION_KINDS)}")
