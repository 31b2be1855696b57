"""Holding SIGINT and SIGTERM back while something must not be cut in half.

:func:`signals_held` swaps the handlers of SIGINT and SIGTERM for one that only notes the signal,
and hands the noted signals to the previous handlers when the block ends. Python runs signal
handlers in the main thread whichever thread the signal hit (numpy's BLAS threads, for one), so
this holds them where masking the main thread (``pthread_sigmask``) would not.

Used where an interrupt in the middle would leave something behind: creating and removing the
hidden folders of a run (:mod:`pmp_pin.run_folder`), swapping a run folder into place, creating
a temporary page, forking and ending the adaptation's worker processes.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable, Iterator

HELD = (signal.SIGINT, signal.SIGTERM)
"""The signals :func:`signals_held` holds back."""


@contextlib.contextmanager
def signals_held() -> Iterator[Callable[[], bool]]:
    """Hold SIGINT and SIGTERM back; yields a function telling whether one arrived meanwhile.

    The handlers are swapped for one that only notes the signal (Python runs signal handlers in
    the main thread whichever thread the signal hit, so this holds them where masking the main
    thread would not); the noted signals go to the previous handlers when the block ends. Outside
    the main thread nothing is held: signals interrupt only the main thread.
    """
    held: list[int] = []
    previous = {}
    if threading.current_thread() is threading.main_thread():
        for s in HELD:
            if signal.getsignal(s) is not None:  # None: a handler installed outside Python
                previous[s] = signal.signal(s, lambda signum, frame: held.append(signum))
    try:
        yield lambda: bool(held)
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        for signum in held:  # delivered in order; the first handler that raises ends it
            handler = previous[signal.Signals(signum)]
            if callable(handler):
                handler(signum, None)
            elif handler == signal.SIG_DFL:
                signal.raise_signal(signum)
