"""What a study's file holds, and who may write it (issue 20 item 1).

Provenance: a JSON-able dict saying what produced a results file (the netlist's content hash
and the hashes of the files it read, the parameter values after ``--set``, the analysis and
its times, the metrics, the engine version). ``difference`` compares two of them and gives one
line saying what differs, or None when a file may be resumed.

Where it is kept: in a Parquet file's schema metadata (key ``regshock_study``); in a JSON
file's document (key ``provenance``); beside a CSV in
a sidecar ``FILE.meta.json``, written atomically before the table's first row (and, for
``--overwrite``, the old sidecar removed before the table is replaced and the new one renamed
in after it), so a table never sits beside the sidecar of another study: at worst it has none,
and a table without its sidecar is refused, never resumed.

The lock: ``study_lock(path)`` holds ``fcntl.flock`` (exclusive, non-blocking) on
``FILE.lock`` while a command writes `path`; a second writer is refused with one line. The
kernel releases a flock when its process dies, so a killed run never blocks the next one; the
lock file is removed on release.
"""
from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import math
import os
from typing import Any, Iterator, Mapping

from ..core.errors import RegshockError

FORMAT = 1                      # the provenance's own format
PARQUET_KEY = b"regshock_study"
SIDECAR = ".meta.json"
LOCK = ".lock"
ADVICE = "use --overwrite to replace it, or another --out"


def engine_version() -> str:
    from .. import __version__
    return __version__


def text_sha256(text: str | bytes) -> str:
    return hashlib.sha256(text.encode("utf-8") if isinstance(text, str) else text).hexdigest()


def file_sha256(path: str | os.PathLike) -> str:
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for chunk in iter(lambda: fh.read(1 << 20), b""):
                h.update(chunk)
    except OSError as exc:
        raise RegshockError(f"cannot read '{os.fspath(path)}' to record the study's provenance: "
                            f"{exc.strerror}") from None
    return h.hexdigest()


def netlist_record(path: str, text: str | None, files: tuple[str, ...] = ()) -> dict:
    """The netlist part of a provenance: its path (for people), the sha256 of its text and of
    every include and table file it read (named relative to the netlist's folder where inside)."""
    folder = os.path.dirname(os.path.abspath(path))
    read = {}
    for f in files:
        rel = os.path.relpath(f, folder)
        read[rel if not rel.startswith("..") else f] = file_sha256(f)
    return {"path": path, "sha256": text_sha256(text) if text is not None else None, "files": read}


# --- comparing ------------------------------------------------------------------------------------

def _number(x: Any) -> str:
    return f"{x:.12g}" if isinstance(x, float) else str(x)


def describe_analysis(a: Mapping | None, other: Mapping | None = None) -> str:
    """'steady_state', 'transient t_end 5 s average_from 4 s' (+ periods/points where they differ)."""
    if not a:
        return "an unknown analysis"
    text = str(a.get("type"))
    if a.get("type") == "transient":
        text += f" t_end {_number(a.get('t_end'))} s"
        if a.get("average_from") is not None:
            text += f" average_from {_number(a.get('average_from'))} s"
    for key in ("periods", "points"):
        if other is not None and a.get(key) != other.get(key) and a.get(key) is not None:
            text += f" {key} {a.get(key)}"
    return text


def _list(items) -> str:
    return ", ".join(str(i) for i in items) or "none"


def difference(path: str, old: Mapping | None, new: Mapping, where: str | None = None) -> str | None:
    """One line saying how the study in `path` (provenance `old`) differs from `new`, ending
    with what to do; None when they are the same study. `where`: where its record would be
    (default: the sidecar of a CSV, the metadata of a Parquet file)."""
    def say(what: str) -> str:
        return f"{path} {what}; {ADVICE}"
    if not isinstance(old, Mapping) or old.get("format") != FORMAT:
        where = where or ("in its metadata" if _is_parquet(path) else 'in its "provenance"'
                          if path.lower().endswith(".json") else f"{sidecar_path(path)} is missing")
        return say(f"has no provenance record of a regshock {new.get('kind') or 'study'} ({where}): it may hold "
                   f"another study")
    if old.get("kind") != new.get("kind"):
        return say(f"holds the output of `regshock {old.get('kind')}`, not of `regshock {new.get('kind')}`")
    if list(old.get("swept") or []) != list(new.get("swept") or []):
        return say(f"holds a study over {_list(old.get('swept') or [])}, not {_list(new.get('swept') or [])}")
    if list(old.get("metrics") or []) != list(new.get("metrics") or []):
        return say(f"holds the metrics {_list(old.get('metrics') or [])}, not {_list(new.get('metrics') or [])}")
    oa, na = old.get("analysis"), new.get("analysis")
    if oa != na:
        return say(f"holds a study of another analysis: {describe_analysis(oa, na)}, not {describe_analysis(na, oa)}")
    on, nn = old.get("netlist") or {}, new.get("netlist") or {}
    for key, what in (("sha256", "netlist"), ("network", "network"), ("factory", "model factory")):
        if on.get(key) != nn.get(key):
            name = nn.get("path") or nn.get("network") or nn.get("factory") or "?"
            return say(f"holds a study of another version of the {what} {name} (sha256 "
                       f"{str(on.get(key))[:12]}, now {str(nn.get(key))[:12]})" if key == "sha256" else
                       f"holds a study of the {what} {on.get(key)}, not {nn.get(key)}")
    of, nf = on.get("files") or {}, nn.get("files") or {}
    for name in sorted(set(of) | set(nf)):
        if of.get(name) != nf.get(name):
            state = "another version of" if name in of and name in nf else \
                "a netlist without" if name in nf else "a netlist with"
            return say(f"holds a study of {state} the file {name} it reads")
    for key, what in (("spec", "spec"), ("catalogue", "catalogue"), ("record", "record")):
        o, n = (old.get(key) or {}).get("sha256"), (new.get(key) or {}).get("sha256")
        if o != n:
            return say(f"holds the output of another {what} (not that of {(new.get(key) or {}).get('path')} as it "
                       f"is now)")
    op, np_ = old.get("parameters") or {}, new.get("parameters") or {}
    for name in list(np_) + [n for n in op if n not in np_]:
        if op.get(name) != np_.get(name) and not _same_number(op.get(name), np_.get(name)):
            typed = (new.get("overrides") or {}).get(name)
            return say(f"holds a study with {name} = {_number(op.get(name))}, not {_number(np_.get(name))}"
                       + (f" (--set {name}={typed})" if typed is not None else ""))
    for key in sorted((set(old) | set(new)) - {"format", "kind", "swept", "metrics", "analysis", "netlist", "spec",
                                                "catalogue", "record", "parameters", "overrides", "engine"}):
        if old.get(key) != new.get(key):
            return say(f"holds a {new.get('kind') or 'study'} with {key} {old.get(key)!r:.60}, not "
                       f"{new.get(key)!r:.60}")
    if old.get("engine") != new.get("engine"):
        return say(f"was computed by regshock_net {old.get('engine')}, not by this {new.get('engine')}")
    return None


def _same_number(a, b) -> bool:
    return isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)


# --- where it is kept ----------------------------------------------------------------------------

def _is_parquet(path: str) -> bool:
    return path.lower().endswith(".parquet")


def sidecar_path(path: str | os.PathLike) -> str:
    return os.fspath(path) + SIDECAR


def read_sidecar(path: str | os.PathLike) -> dict | None:
    """The provenance beside a CSV, or None when there is none (or it is not readable JSON)."""
    try:
        with open(sidecar_path(path), encoding="utf-8") as fh:
            doc = json.load(fh)
    except (OSError, ValueError):
        return None
    return doc if isinstance(doc, dict) else None


def write_sidecar(path: str | os.PathLike, provenance: Mapping) -> None:
    """The sidecar written atomically (a temporary name, then renamed)."""
    from .files import atomic_output
    side = sidecar_path(path)
    with atomic_output(side, ".json") as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            json.dump(provenance, fh, indent=1, sort_keys=False)
            fh.write("\n")


def remove_sidecar(path: str | os.PathLike) -> None:
    try:
        os.unlink(sidecar_path(path))
    except FileNotFoundError:
        pass
    except OSError as exc:
        raise RegshockError(f"cannot replace '{os.fspath(path)}': {sidecar_path(path)}: {exc.strerror}") from None


def dumps(provenance: Mapping) -> bytes:
    return json.dumps(provenance, sort_keys=False).encode("utf-8")


def loads(data: bytes | None) -> dict | None:
    if not data:
        return None
    try:
        doc = json.loads(data.decode("utf-8"))
    except ValueError:
        return None
    return doc if isinstance(doc, dict) else None


# --- the lock ------------------------------------------------------------------------------------

def lock_path(path: str | os.PathLike) -> str:
    return os.fspath(path) + LOCK


@contextlib.contextmanager
def study_lock(path: str | os.PathLike, what: str = "sweep") -> Iterator[None]:
    """Hold the advisory lock of `path` (``FILE.lock``, flock exclusive, non-blocking) for the
    block; a RegshockError naming the file when another process holds it."""
    try:
        import fcntl
    except ImportError:             # pragma: no cover - not on POSIX: no advisory lock
        yield
        return
    path = os.fspath(path)
    lock = lock_path(path)
    while True:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise RegshockError(f"cannot write '{path}': cannot create its lock file {lock}: {exc.strerror}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            holder = _holder(fd)
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise RegshockError(f"{path} is being written by another {what}" +
                                    (f" (process {holder})" if holder else "") +
                                    f"; wait for it to finish, or give another --out (lock: {lock})") from None
            raise RegshockError(f"cannot lock '{path}' ({lock}): {exc.strerror}") from None
        try:                        # the file we locked is still the one at that name
            same = os.path.samestat(os.fstat(fd), os.stat(lock))
        except OSError:
            same = False
        if same:
            break
        os.close(fd)                # a releasing writer removed it meanwhile: lock the new one
    try:
        with contextlib.suppress(OSError):
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
        yield
    finally:
        with contextlib.suppress(OSError):
            os.unlink(lock)         # still holding it: no one else can have it
        os.close(fd)


def _holder(fd: int) -> str:
    with contextlib.suppress(OSError, ValueError):
        text = os.pread(fd, 32, 0).decode().strip()
        return str(int(text)) if text else ""
    return ""


# --- result files that are not tables: the design netlist ---------------------------------------

HEADER = "# regshock provenance: "


def header_line(provenance: Mapping) -> str:
    """The first line of a YAML result file (a comment): its provenance as one line of JSON."""
    return HEADER + json.dumps(provenance, sort_keys=False) + "\n"


def read_header(path: str | os.PathLike) -> dict | None:
    """The provenance of a file's first line (``header_line``), or None."""
    try:
        with open(path, "rb") as fh:
            first = fh.readline(1 << 16)
    except OSError:
        return None
    text = first.decode("utf-8", "replace")
    return loads(text[len(HEADER):].encode()) if text.startswith(HEADER) else None


def check_replaceable(path: str | os.PathLike, provenance: Mapping, overwrite: bool) -> None:
    """RegshockError (one line) when `path` exists and holds another result than `provenance`
    (its first line), unless `overwrite`."""
    path = os.fspath(path)
    if overwrite or not os.path.exists(path):
        return
    why = difference(path, read_header(path), provenance, where=f"no '{HEADER.strip()}' first line")
    if why:
        raise RegshockError(why)
