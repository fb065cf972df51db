"""The persistent on-disk cache: results of the reduction that a later process of the same engine
may read back instead of recomputing them (symbolic.mode_store writes the reduced modes).

Where: ``$REGSHOCK_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/regshock_net``, else
``~/.cache/regshock_net``. ``REGSHOCK_NO_CACHE=1`` (or ``regshock --no-cache``, which calls
``disable``) turns it off: nothing is read or written. ``clear`` empties it.

An entry is one JSON file, ``<kind>/<sha256 of its key>.json``, holding a header (format, the
engine's fingerprint, the kind and the key's digest) and a body of plain data (numbers, strings,
lists). It is written to a temporary file in the same folder and moved into place with
``os.replace``, so a reader sees a whole file or none, and concurrent writers of one entry leave
one of their (equal) files. It is read with ``json.loads`` only, never pickled or executed; a
file that does not parse, or whose header is not this engine's and this key's, reads as absent
(and the caller's fresh result overwrites it). What a body means is checked by its reader.

The engine's fingerprint is the package version and a digest of the source of core/ and
symbolic/, so an edited engine never reads what an older one wrote.
"""
from __future__ import annotations

import hashlib
import json
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

FORMAT = 1
ENV_DIR, ENV_OFF = "REGSHOCK_CACHE_DIR", "REGSHOCK_NO_CACHE"
_PACKAGE = Path(__file__).resolve().parent.parent
_FINGERPRINTED = ("core", "symbolic")     # the folders whose source decides what an entry holds
_state: dict[str, Any] = {"disabled": False, "fingerprint": None}


def disable() -> None:
    """Turn the disk cache off for the rest of this process (``regshock --no-cache``)."""
    _state["disabled"] = True


def cache_dir() -> Path | None:
    """The cache folder, or None when the cache is off (``disable``, ``REGSHOCK_NO_CACHE``)."""
    if _state["disabled"] or os.environ.get(ENV_OFF, "").strip() not in ("", "0"):
        return None
    if os.environ.get(ENV_DIR):
        return Path(os.environ[ENV_DIR]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "regshock_net"


def engine_fingerprint() -> str:
    """The package version and a digest of the source files of core/ and symbolic/ (hex)."""
    if _state["fingerprint"] is None:
        # the package is imported before any of its modules; its version, without importing upwards
        __version__ = str(getattr(sys.modules.get(__name__.partition(".")[0]), "__version__", "unknown"))
        digest = hashlib.sha256(__version__.encode())
        for folder in _FINGERPRINTED:
            for path in sorted((_PACKAGE / folder).glob("*.py")):
                digest.update(path.name.encode() + b"\0" + path.read_bytes())
        _state["fingerprint"] = f"{__version__}+{digest.hexdigest()[:16]}"
    return _state["fingerprint"]


def _entry(kind: str, key: str) -> tuple[Path, str] | None:
    folder = cache_dir()
    if folder is None:
        return None
    digest = hashlib.sha256(key.encode()).hexdigest()
    return folder / kind / f"{digest}.json", digest


def read(kind: str, key: str) -> Any | None:
    """The body stored under (`kind`, `key`) by this engine, or None: absent, off, unreadable,
    not JSON, or a header that is not this format, engine, kind and key."""
    where = _entry(kind, key)
    if where is None:
        return None
    path, digest = where
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):   # absent, unreadable, truncated, not JSON or UTF-8, too deep
        return None
    header = {"format": FORMAT, "engine": engine_fingerprint(), "kind": kind, "key": digest}
    if not isinstance(doc, dict) or doc.get("header") != header or "body" not in doc:
        return None
    return doc["body"]


def write(kind: str, key: str, body: Any) -> bool:
    """Store `body` (plain JSON data) under (`kind`, `key`), atomically; False where the cache is
    off or the folder is not writable (never an error: the cache only saves time)."""
    where = _entry(kind, key)
    if where is None:
        return False
    path, digest = where
    doc = {"header": {"format": FORMAT, "engine": engine_fingerprint(), "kind": kind, "key": digest}, "body": body}
    try:
        text = json.dumps(doc, separators=(",", ":"), allow_nan=False)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{digest[:12]}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(text)
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise
    except (OSError, ValueError, TypeError):
        return False
    return True


def clear() -> int:
    """Remove every entry (and stray temporary file) of the cache folder; the number removed."""
    folder = cache_dir()
    removed = 0
    if folder is None or not folder.is_dir():
        return 0
    for path in folder.glob("*/*"):
        if path.is_file() and (path.suffix in (".json", ".tmp")):
            try:
                path.unlink()
                removed += 1
            except OSError:
                pass
    return removed
