"""Clocks for the control loop: the wall clock for robots, a virtual one for fast simulated runs.

The runner and :class:`~sb3_maddpg.deploy.simulated.SimulatedFleet` share one clock object. With the
:class:`VirtualClock`, sleeping advances time instantly, so an episode of several real minutes on the
simulated fleet runs in a second or two with exactly the same code path and timing logic.
"""

from __future__ import annotations

import time
from typing import Protocol, runtime_checkable


@runtime_checkable
class Clock(Protocol):
    """A monotonic time source that can wait."""

    def now(self) -> float:
        """Seconds on a monotonic scale (``time.monotonic()`` for the wall clock)."""
        ...

    def sleep(self, seconds: float) -> None:
        """Wait ``seconds`` (no-op if <= 0)."""
        ...


class MonotonicClock:
    """The wall clock: ``time.monotonic`` and ``time.sleep``. Use it with real robots."""

    def now(self) -> float:
        """``time.monotonic()``."""
        return time.monotonic()

    def sleep(self, seconds: float) -> None:
        """``time.sleep(seconds)`` for positive ``seconds``."""
        if seconds > 0:
            time.sleep(seconds)


class VirtualClock:
    """A clock that only moves when something sleeps on it (simulation faster than real time).

    :param start: initial time, seconds.
    """

    def __init__(self, start: float = 0.0) -> None:
        self._t = float(start)

    def now(self) -> float:
        """Current virtual time."""
        return self._t

    def sleep(self, seconds: float) -> None:
        """Advance the virtual time by ``seconds`` (if positive)."""
        if seconds > 0:
            self._t += float(seconds)

    def advance(self, seconds: float) -> None:
        """Same as :meth:`sleep`; reads better in tests that model slow computation."""
        self.sleep(seconds)
