"""Space or Esc in the terminal stops the robots, as Ctrl-C does.

While a :class:`StopKeys` block is active and standard input is a terminal, a background thread reads
single key presses (the terminal in cbreak mode: no Enter needed, no echo); Space or Esc interrupts the
main thread with ``SIGINT``, which the control loop turns into a stop of every robot
(:class:`~sb3_maddpg.deploy.runner.DeployRunner`). Ctrl-C works everywhere, terminal or not.
"""

from __future__ import annotations

import _thread
import os
import select
import signal
import sys
import threading
from collections.abc import Callable
from typing import IO, Any

#: The keys that stop the robots: Space and Esc.
STOP_KEYS = (b" ", b"\x1b")
#: What to tell the operator, before and during a run.
STOP_HELP = "Ctrl-C, Space or Esc stops every robot"


def _interrupt_main() -> None:
    _thread.interrupt_main(signal.SIGINT)


class StopKeys:
    """Watch the terminal for Space or Esc while the block runs.

    :param stream: the terminal to read (standard input by default); when it is not a terminal (a pipe, a
        test runner) or the platform has no ``termios``, the block does nothing and Ctrl-C is the stop key.
    :param on_stop: what a stop key does; the default interrupts the main thread with ``SIGINT``.
    """

    def __init__(self, stream: IO[Any] | None = None, on_stop: Callable[[], None] = _interrupt_main) -> None:
        self.stream = sys.stdin if stream is None else stream
        self.on_stop = on_stop
        self.active = False
        self._saved: Any = None
        self._fd = -1
        self._halt = threading.Event()
        self._thread: threading.Thread | None = None

    def __enter__(self) -> StopKeys:
        try:
            import termios
            import tty

            self._fd = self.stream.fileno()
            if not os.isatty(self._fd):
                return self
            self._saved = termios.tcgetattr(self._fd)
            tty.setcbreak(self._fd)
        except (ImportError, OSError, ValueError, AttributeError):  # no terminal: Ctrl-C only
            return self
        self.active = True
        self._halt.clear()
        self._thread = threading.Thread(target=self._watch, name="StopKeys", daemon=True)
        self._thread.start()
        return self

    def _watch(self) -> None:
        while not self._halt.is_set():
            ready, _, _ = select.select([self._fd], [], [], 0.05)
            if not ready:
                continue
            try:
                key = os.read(self._fd, 1)
            except OSError:
                return
            if key in STOP_KEYS:
                self.on_stop()
            elif not key:  # end of file: the terminal went away
                return

    def __exit__(self, *exc_info: object) -> None:
        self._halt.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
            self._thread = None
        if self._saved is not None:
            import termios

            termios.tcsetattr(self._fd, termios.TCSADRAIN, self._saved)
            self._saved = None
        self.active = False
