"""Ctrl-C during a sweep's streaming loop: remembered at once, acted on where the loop can act.

Python raises ``KeyboardInterrupt`` wherever the main thread is when SIGINT arrives.  Inside a
weakref callback or a finaliser -- h5py runs some while the driver packs a shard -- the
exception is printed as "Exception ignored in ..." and lost, and the sweep went on: 1 in about
6 Ctrl-Cs of a 10^6-point sweep on a loaded machine, measured, then ran until killed.  While
the loop runs, the first SIGINT only sets a flag, which the loop checks between its waits (at
most :data:`~elastocap.sweep.engine.POLL` seconds apart) and turns into ``KeyboardInterrupt``
there; a second SIGINT raises at once, in case the loop is stuck in a call that never returns.
"""

from __future__ import annotations

import contextlib
import signal
import threading

__all__ = ["InterruptFlag", "deferred_sigint"]


class InterruptFlag:
    """Whether Ctrl-C was pressed; :meth:`check` raises ``KeyboardInterrupt`` if it was."""

    def __init__(self) -> None:
        self.pressed = False

    def check(self) -> None:
        if self.pressed:
            raise KeyboardInterrupt


@contextlib.contextmanager
def deferred_sigint():
    """Within this block the first SIGINT sets the flag yielded, a second one raises at once.

    Only in the main thread and only over Python's default handler: a caller that installed its
    own SIGINT handler, or runs the sweep in another thread, keeps what it has (the flag then
    never changes).
    """
    flag = InterruptFlag()
    if threading.current_thread() is not threading.main_thread():
        yield flag
        return
    if signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        yield flag
        return

    def remember(signum, frame):
        if flag.pressed:
            raise KeyboardInterrupt
        flag.pressed = True

    old = signal.signal(signal.SIGINT, remember)
    try:
        yield flag
    finally:
        signal.signal(signal.SIGINT, old)
