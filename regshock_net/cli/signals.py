"""Signals of a running command: SIGTERM ends it as Ctrl-C does.

``stop_on_signals()`` makes SIGINT raise KeyboardInterrupt and SIGTERM raise ``Terminated`` (a
KeyboardInterrupt) in the main thread, so both unwind the same way: a sweep stops its workers,
closes its results file and says how to resume. The first signal is acted on; further ones
are ignored while it unwinds, so the clean-up is not cut short (SIGKILL still ends it). The
exit code is 128 + the signal's number: 130 for SIGINT, 143 for SIGTERM.
"""
from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from typing import Iterator

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Terminated(KeyboardInterrupt):
    """The command received SIGTERM."""

    def __init__(self, signum: int = signal.SIGTERM):
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)


def signal_of(exc: BaseException) -> int:
    """The signal an interrupt stands for: SIGTERM for Terminated, else SIGINT."""
    return int(getattr(exc, "signum", signal.SIGINT))


def exit_code(exc: BaseException) -> int:
    """128 + the signal's number (130 for Ctrl-C, 143 for SIGTERM)."""
    return 128 + signal_of(exc)


def signal_name(exc: BaseException) -> str:
    return signal.Signals(signal_of(exc)).name


@contextmanager
def stop_on_signals() -> Iterator[None]:
    """Within: SIGINT -> KeyboardInterrupt, SIGTERM -> Terminated, once (the main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.getsignal(s) for s in SIGNALS}

    def handler(signum, frame):
        for s in SIGNALS:               # the first one wins: let the clean-up finish
            signal.signal(s, signal.SIG_IGN)
        if signum == signal.SIGINT:
            raise KeyboardInterrupt
        raise Terminated(signum)

    for s in SIGNALS:
        signal.signal(s, handler)
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)
