"""Atomic output files: written beside the target under a temporary name, then renamed, so a
failure never leaves a partial file; the result gets the usual permissions (0666 less umask)."""
from __future__ import annotations

import contextlib
import os
import tempfile
from typing import Iterator

from ..core.errors import RegshockError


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
    try:
        yield tmp
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except OSError as exc:
        raise RegshockError(f"cannot write '{path}': {exc.strerror}") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
