"""File helpers. Atomic output files: written beside the target under a temporary name, then renamed, so a
failure, Ctrl-C or SIGTERM never leaves a partial file (nor the temporary one). A new file gets
the usual permissions (0666 less umask); a replaced file keeps its own. An OSError at any
step (a full disk, the file-size limit, no permission, a read-only file system) is a
RegshockError of one line naming the file and what to do (``write_error``). And the one test of
whether a text cell of a CSV file is a number."""
from __future__ import annotations

import contextlib
import errno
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


_ADVICE = {
    errno.ENOSPC: "no space left on the device; free some space or write elsewhere",
    errno.EDQUOT: "the disk quota is exceeded; free some space or write elsewhere",
    errno.EFBIG: "the file is larger than the file-size limit (ulimit -f) or the file system allows; "
                 "raise the limit or write elsewhere",
    errno.EACCES: "permission denied; choose a folder you may write to",
    errno.EPERM: "operation not permitted; choose a folder you may write to",
    errno.EROFS: "the file system is read-only; write elsewhere",
    errno.ENOENT: "its folder does not exist; create it first (regshock: --mkdir)",
    errno.ENOTDIR: "a part of its path is not a folder; check the path",
}


def write_error(path: str | os.PathLike, exc: OSError) -> RegshockError:
    """The one-line error of an OSError while writing `path`: what happened and what to do."""
    code = exc.errno
    if code is None:        # pyarrow's OSError carries the errno in its text alone
        code = next((c for c in _ADVICE if os.strerror(c) in str(exc)), None)
    advice = _ADVICE.get(code) or f"{(exc.strerror or str(exc)).lower()}; check the path and the folder"
    return RegshockError(f"cannot write '{os.fspath(path)}': {advice}")


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike, suffix: str = "") -> Iterator[str]:
    """Yield a temporary path to write; on success it replaces `path`. An OSError, in the
    block or while replacing, is a RegshockError (``write_error``) and leaves `path` as it was."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix=suffix)
    except OSError as exc:
        raise write_error(path, exc) from None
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
        raise write_error(path, exc) from None
    finally:
        _pending.discard(tmp)
        if previous is not None:
            with contextlib.suppress(ValueError):
                signal.signal(signal.SIGTERM, previous)
        with contextlib.suppress(OSError):          # never hide the first error behind this one
            if os.path.lexists(tmp):
                os.unlink(tmp)


def is_number(text: str) -> bool:
    """True if the cell `text` reads as a float (a header row tells itself apart from data)."""
    try:
        float(text)
        return True
    except ValueError:
        return False
