"""File helpers. Atomic output files: written beside the target under a temporary name, then renamed, so a
failure, Ctrl-C or SIGTERM never leaves a partial file (nor the temporary one). A new file gets
the usual permissions (0666 less umask); a replaced file keeps its own. And the one test of
whether a text cell of a CSV file is a number."""
from __future__ import annotations

import contextlib
import os
import signal
import stat
import tempfile
from typing import Iterator

from ..core.errors import RegshockError

_pending: set[str] = set()          # temporary files being written, removed on SIGTERM


def _on_sigterm(signum, frame):     # pragma: no cover - exercised in a subprocess test
    for tmp in list(_pending):
        with contextlib.suppress(OSError):
            os.unlink(tmp)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    os.kill(os.getpid(), signal.SIGTERM)


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike, suffix: str = "") -> Iterator[str]:
    """Yield a temporary path to write; on success it replaces `path`."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix=suffix)
    except OSError as exc:
        raise RegshockError(f"cannot write '{path}': {exc.strerror}") from None
    os.close(fd)
    _pending.add(tmp)
    previous = None
    with contextlib.suppress(ValueError):           # not in the main thread: no handler
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        yield tmp
        try:
            mode = stat.S_IMODE(os.stat(path).st_mode)      # replacing: keep the file's permissions
        except OSError:
            umask = os.umask(0)
            os.umask(umask)
            mode = 0o666 & ~umask
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except OSError as exc:
        raise RegshockError(f"cannot write '{path}': {exc.strerror}") from None
    finally:
        _pending.discard(tmp)
        if previous is not None:
            with contextlib.suppress(ValueError):
                signal.signal(signal.SIGTERM, previous)
        if os.path.exists(tmp):
            os.unlink(tmp)


def is_number(text: str) -> bool:
    """True if the cell `text` reads as a float (a header row tells itself apart from data)."""
    try:
        float(text)
        return True
    except ValueError:
        return False
