"""Scenario configuration: arena, agent speeds (Table 3 conditions), evader and reward constants.

Every constant of the paper's environment is a field of :class:`ArenaConfig`, so a scenario is one
immutable, hashable value that the pure simulator functions take as an argument (no global state).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass
from typing import Any

#: Table 3: (evader speed m/s, evader max turn rate rad/s) per condition; pursuers are 10 m/s, pi rad/s.
CONDITIONS: dict[int, tuple[float, float]] = {
    1: (10.0, 1.0 * math.pi),
    2: (11.0, 1.1 * math.pi),
    3: (12.5, 1.25 * math.pi),
}

REWARD_KINDS: tuple[str, ...] = ("encircle", "standard")


def parse_conditions(condition: Any) -> tuple[int, ...]:
    """The conditions of a ``condition`` argument: one of :data:`CONDITIONS` (``3``), or a mixture given as
    ``"3+1+2"`` or ``[3, 1, 2]`` in which arena ``b`` of a batch runs the ``b mod k``-th condition (its evader
    speed and turn rate), as an evader mixture does; the first condition is the scenario's own (its
    :class:`ArenaConfig`, the one a run is evaluated in). A repeated condition weights it: ``"3+1+1"`` runs
    condition 1 in two arenas of every three.

    :raises ValueError: naming the value, if it is not a condition or a mixture of at least two different ones.
    """
    if isinstance(condition, str):
        parts: list[Any] = condition.split("+")
        try:
            parts = [int(part) for part in parts]
        except ValueError:
            parts = [condition]
    elif isinstance(condition, list | tuple):
        parts = list(condition)
    else:
        parts = [condition]
    # an integer, not what merely equals one (True, np.True_, 1.0)
    bad = [c for c in parts if not isinstance(c, numbers.Integral) or isinstance(c, bool) or c not in CONDITIONS]
    if bad or (len(parts) > 1 and len(set(parts)) == 1) or not parts:
        raise ValueError(
            f"unknown condition {condition!r}; expected one of {sorted(CONDITIONS)} or a mixture of at least two "
            "different ones such as '3+1+2' (a repeated one weights it: '3+1+1')"
        )
    return tuple(int(c) for c in parts)


def parse_training_scales(scale: Any, conditions: tuple[int, ...] | None) -> tuple[float, ...]:
    """The training scales of an ``evader_training_scale`` argument: one factor in (0, 1] for every arena (``0.5``),
    or, beside a mixture of conditions, one per entry of that mixture, given as ``"0.5+1+1"`` or ``[0.5, 1, 1]``
    (with ``condition: "3+1+1"``: condition 3's arenas train against the 50% evader, condition 1's at full
    strength).

    :param conditions: the parsed ``condition`` argument (:func:`parse_conditions`), or ``None``.
    :raises ValueError: naming the value, if an entry is not a number in (0, 1], or a mixture does not have one
        entry per entry of a mixture of conditions.
    """
    if isinstance(scale, str):
        try:
            parts: list[Any] = [float(part) for part in scale.split("+")]
        except ValueError:
            parts = [scale]
    elif isinstance(scale, list | tuple):
        parts = list(scale)
    elif hasattr(scale, "tolist") and hasattr(scale, "ndim"):  # a numpy array or scalar
        parts = scale.tolist() if scale.ndim else [scale.item()]
    else:
        parts = [scale]
    bad = [
        s
        for s in parts
        if not isinstance(s, numbers.Real) or isinstance(s, bool) or not (math.isfinite(s) and 0.0 < s <= 1.0)
    ]
    if bad or not parts:
        raise ValueError(
            f"evader_training_scale must be in (0, 1], or one such factor per entry of a mixture of conditions "
            f"('0.5+1+1' with condition '3+1+1'), got {scale!r}"
        )
    if len(parts) > 1 and (conditions is None or len(conditions) != len(parts)):
        mixture = None if conditions is None else "+".join(map(str, conditions))
        raise ValueError(
            f"evader_training_scale {scale!r} has {len(parts)} entries; a mixture of scales needs a mixture of "
            f"conditions with as many entries (entry i of each applies to the same arenas), got condition {mixture!r}"
        )
    return tuple(float(s) for s in parts)


@dataclass(frozen=True)
class ArenaConfig:
    """All constants of one pursuit-evasion scenario.

    :param n_pursuers: number of pursuers N (>= 3 for the control circle).
    :param arena_radius: radius of the circular arena centred at (0, 0), metres (paper 3.3: 70).
    :param dt: simulation step, seconds (paper 3.1: 0.1).
    :param max_steps: steps before truncation (Table 1: 2500 = 250 s).
    :param agent_radius: radius of every agent disc, metres (paper 3.3: 2.5); capture distance = 2x.
    :param pursuer_speed: constant linear speed of the pursuers, m/s (Table 3: 10).
    :param pursuer_max_turn_rate: pursuers' max angular velocity, rad/s (Table 3: pi).
    :param evader_speed: constant linear speed of the evader, m/s (0 gives a stationary target).
    :param evader_max_turn_rate: evader's full-strength max angular velocity, rad/s.
    :param evader_training_scale: factor on the evader's max turn rate (paper 3.3 trains with 0.5;
        evaluation uses 1.0).
    :param n_boundary_points: virtual Voronoi sites on the arena circle at angles 2*pi*k/K (paper 3.4).
    :param w_c: weight of the evader-centring term P_r, eq. (9).
    :param alpha: variable-aggression modifier of the closeness term, eq. (12).
    :param c: constant offset of eq. (12); ``None`` means ``alpha * e`` (the largest closeness bonus),
        which keeps the base reward <= 0 as the paper asks.
    :param capture_bonus: reward added to every pursuer on capture (paper 3.5: 100).
    :param w_spread: weight of the spread term S_r this project adds to eq. (12) (0, the default, is the paper's
        reward): ``-w_spread * S_r`` with ``S_r`` the mean resultant length of the pursuers' bearings from the
        evader (0: spread evenly around it, 1: one pack on one side).
    """

    n_pursuers: int = 3
    arena_radius: float = 70.0
    dt: float = 0.1
    max_steps: int = 2500
    agent_radius: float = 2.5
    pursuer_speed: float = 10.0
    pursuer_max_turn_rate: float = math.pi
    evader_speed: float = 10.0
    evader_max_turn_rate: float = math.pi
    evader_training_scale: float = 1.0
    n_boundary_points: int = 64
    w_c: float = 1.0
    alpha: float = 1.0
    c: float | None = None
    capture_bonus: float = 100.0
    w_spread: float = 0.0

    def __post_init__(self) -> None:
        positive = {
            "arena_radius": self.arena_radius,
            "dt": self.dt,
            "agent_radius": self.agent_radius,
            "pursuer_speed": self.pursuer_speed,
            "pursuer_max_turn_rate": self.pursuer_max_turn_rate,
            "evader_max_turn_rate": self.evader_max_turn_rate,
        }
        for name, value in positive.items():
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        if not isinstance(self.n_pursuers, int) or self.n_pursuers < 3:
            raise ValueError(f"n_pursuers must be an int >= 3 (the control circle needs 3), got {self.n_pursuers!r}")
        if not isinstance(self.max_steps, int) or self.max_steps < 1:
            raise ValueError(f"max_steps must be an int >= 1, got {self.max_steps!r}")
        if not isinstance(self.n_boundary_points, int) or self.n_boundary_points < 3:
            raise ValueError(f"n_boundary_points must be an int >= 3, got {self.n_boundary_points!r}")
        if not (0.0 < self.evader_training_scale <= 1.0):
            raise ValueError(f"evader_training_scale must be in (0, 1], got {self.evader_training_scale!r}")
        if self.capture_distance >= self.arena_radius:
            raise ValueError(
                f"capture distance 2*agent_radius={self.capture_distance} must be < arena_radius={self.arena_radius}"
            )
        for name in ("w_c", "alpha", "capture_bonus", "evader_speed", "w_spread"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        if self.c is not None and not (isinstance(self.c, int | float) and math.isfinite(self.c)):
            raise ValueError(f"c must be a finite number or None (= alpha * e), got {self.c!r}")

    @classmethod
    def from_condition(cls, condition: int, **overrides: Any) -> ArenaConfig:
        """The scenario of Table 3's condition 1, 2 or 3; ``overrides`` replace any field."""
        if condition not in CONDITIONS:
            raise ValueError(f"unknown condition {condition!r}; expected one of {sorted(CONDITIONS)}")
        evader_speed, evader_turn = CONDITIONS[condition]
        fields = {"evader_speed": evader_speed, "evader_max_turn_rate": evader_turn}
        fields.update(overrides)
        return cls(**fields)

    def replace(self, **changes: Any) -> ArenaConfig:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    @property
    def capture_distance(self) -> float:
        """Centre distance at which a pursuer disc touches the evader disc."""
        return 2.0 * self.agent_radius

    @property
    def max_distance(self) -> float:
        """Delta_max of Table 2: the largest distance between two points of the arena."""
        return 2.0 * self.arena_radius

    @property
    def max_pursuer_to_incircle(self) -> float:
        """Delta_max(ic -> p_i) of Table 2: pursuers widely spread on the arena edge, incircle centre at the
        middle, gives the arena radius."""
        return self.arena_radius

    @property
    def reward_offset(self) -> float:
        """The constant c of eq. (12)."""
        return self.alpha * math.e if self.c is None else float(self.c)

    @property
    def evader_turn_rate(self) -> float:
        """The evader's max turn rate in effect (after the training curriculum scale)."""
        return self.evader_max_turn_rate * self.evader_training_scale


def make_config(condition: int | None = 1, **overrides: Any) -> ArenaConfig:
    """Scenario of a Table 3 condition (or the defaults with ``condition=None``) with field overrides;
    an unknown field is an error that lists the accepted ones."""
    fields = {f.name for f in dataclasses.fields(ArenaConfig)}
    unknown = sorted(set(overrides) - fields)
    if unknown:
        raise ValueError(f"unknown scenario parameter(s) {unknown}; accepted: {sorted(fields)}")
    overrides = {k: v for k, v in overrides.items() if v is not None or k == "c"}
    if condition is None:
        return ArenaConfig(**overrides)
    return ArenaConfig.from_condition(condition, **overrides)
