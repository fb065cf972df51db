"""cli.signals: SIGTERM unwinds as Ctrl-C does, once, with exit codes 143 and 130."""
from __future__ import annotations

import os
import signal

import pytest

from regshock_net.cli.signals import Terminated, exit_code, signal_name, stop_on_signals


@pytest.mark.parametrize("signum, kind, code", [(signal.SIGTERM, Terminated, 143),
                                                (signal.SIGINT, KeyboardInterrupt, 130)])
def test_a_signal_raises_once_and_the_handlers_come_back(signum, kind, code):
    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    with pytest.raises(kind) as caught:
        with stop_on_signals():
            try:
                os.kill(os.getpid(), signum)          # the handler runs as os.kill returns
            finally:
                os.kill(os.getpid(), signum)          # a second one while unwinding: ignored
    assert isinstance(caught.value, KeyboardInterrupt)
    assert exit_code(caught.value) == code and signal_name(caught.value) == signal.Signals(signum).name
    assert {s: signal.getsignal(s) for s in before} == before
