"""The numeric front end: a netlist seen before, rebuilt from the disk cache without the netlist
reader, sympy or pint.

After a command has read a netlist and run it, ``keep`` stores (core.disk_cache, kind
``netlist-snapshot``) what the run needed: the model's numeric snapshot (sim.frozen_model) and
what the file asks to run (analyses, outputs, the other files it read, with their digests).
The key is the engine's source (every module of the package and of components/), the netlist's
path as given and resolved, its bytes, the --set pairs and --allow-outside; a file it includes
or reads a table from is checked by its digest when the entry is read (a linear network on a
road keeps none: its road intervals need the symbolic transfer functions). ``cached`` gives the
netlist and model of an entry, or None (absent, off, foreign, corrupt, an included file
changed): the caller then reads the netlist (cli.common.load) and keeps a new entry.
"""
from __future__ import annotations

import dataclasses
import hashlib
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import regshock_net.components  # noqa: F401  (the element classes a snapshot names)

from ..core import disk_cache
from .analysis_entry import FIELDS as ANALYSIS_FIELDS, Analysis
from ..sim.frozen_model import FrozenModel, Unfreezable, freeze, thaw

KIND = "netlist-snapshot"
FORMAT = 1
_state: dict[str, Any] = {"source": None}


@dataclass
class CachedNetlist:
    """The parts of io.netlist.Netlist that the commands read, with the snapshot's network."""
    network: Any
    analyses: list[Analysis]
    outputs: list[str]
    path: str
    files: tuple[str, ...] = ()
    model: FrozenModel | None = field(default=None, repr=False)


def _source_digest() -> str:
    """sha256 of the source of every module of the package and of components/ (which decide what
    a snapshot holds); the CLI's own modules excluded (they only print)."""
    if _state["source"] is None:
        import regshock_net
        components = regshock_net.components
        package = Path(regshock_net.__file__).resolve().parent
        folders = [package] + sorted(p for p in package.iterdir() if p.is_dir() and p.name not in ("cli", "__pycache__"))
        folders.append(Path(components.__file__).resolve().parent)
        digest = hashlib.sha256()
        for folder in folders:
            for path in sorted(folder.glob("*.py")):
                digest.update(str(path.relative_to(folder.parent)).encode() + b"\0" + path.read_bytes())
        _state["source"] = digest.hexdigest()
    return _state["source"]


def _file_digest(path: str) -> str | None:
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def snapshot_key(path: str, overrides: Mapping[str, str], allow_outside: bool) -> str | None:
    """The cache key of a netlist file read with `overrides` (None: the file cannot be read)."""
    digest = _file_digest(path)
    if digest is None:
        return None
    return "\n".join([f"format {FORMAT}", f"source {_source_digest()}", f"path {path!r}",
                      f"real {os.path.realpath(path)!r}", f"bytes {digest}",
                      f"set {sorted(overrides.items())!r}", f"outside {bool(allow_outside)}"])


def cached(path: str, overrides: Mapping[str, str], allow_outside: bool = False) -> CachedNetlist | None:
    """The netlist and model kept for this file and these overrides, or None."""
    key = snapshot_key(path, overrides, allow_outside)
    body = None if key is None else disk_cache.read(KIND, key)
    if body is None:
        return None
    try:
        files = tuple(str(f) for f, _ in body["files"])
        if any(_file_digest(f) != d for f, d in body["files"]):
            return None                      # an included file or table changed
        model = thaw(body["model"])
        if body.get("half_road") is not None:
            model.half_road_model = thaw(body["half_road"])
        analyses = [Analysis(**{k: a[k] for k in ANALYSIS_FIELDS}) for a in body["analyses"]]
        return CachedNetlist(model.network, analyses, [str(o) for o in body["outputs"]], str(body["path"]), files,
                             model)
    except (ValueError, TypeError, KeyError, IndexError, AttributeError, RecursionError):
        return None


def _needs_symbolic(model: Any) -> bool:
    """True for a linear network on a road: its intervals come from the symbolic transfer
    functions (analyses.road_statistics, random phases), so sympy is imported whatever."""
    from ..core.waveforms import RoadProfile
    return not model.switches and any(isinstance(getattr(el, "waveform", None), RoadProfile)
                                      for el in model.elements)


def keep(path: str, overrides: Mapping[str, str], allow_outside: bool, netlist: Any, model: Any) -> bool:
    """Store the snapshot of `netlist` (io.netlist.Netlist) and `model` after a successful run;
    False where the cache is off or the model has no numeric snapshot (``Unfreezable``)."""
    if disk_cache.cache_dir() is None or _needs_symbolic(model):
        return False
    key = snapshot_key(path, overrides, allow_outside)
    if key is None:
        return False
    try:
        analyses = [dataclasses.asdict(a) for a in netlist.analyses]
        if any(set(a) != set(ANALYSIS_FIELDS) for a in analyses):
            return False
        half = getattr(model, "half_road_model", None)
        body = {"model": freeze(model), "half_road": None if half is None else freeze(half),
                "analyses": analyses, "outputs": list(netlist.outputs), "path": str(netlist.path),
                "files": [[f, _file_digest(f)] for f in netlist.files]}
    except Unfreezable:
        return False
    if any(d is None for _, d in body["files"]):
        return False
    return disk_cache.write(KIND, key, body)
