"""`regshock export FILE --to fmu`: an FMI 2.0 co-simulation FMU of a netlist (issue 24).

Built with pythonfmu (the ``fmu`` extra): the FMU holds the netlist, the files it reads and a
small script whose slave class is ``io.fmu_slave.RegshockSlave``; pythonfmu's own binary
embeds Python, so the importing tool needs a Python 3 with regshock_net installed (see
docs/interop.md). Variables: ``fmu_slave``'s docstring.
"""
from __future__ import annotations

import json
import math
import os
import re
import shutil
import sys
import tempfile
from typing import Mapping

from ..core.errors import NetlistError, RegshockError
from ..sim.model import Model
from .netlist import Netlist

SCRIPT = '''"""FMU slave of the regshock_net netlist {name!r} (written by regshock export --to fmu)."""
from regshock_net.io.fmu_slave import RegshockSlave


class {ident}(RegshockSlave):
    """{name}: each doStep runs regshock_net's exact hybrid engine."""
'''


def fmu_identifier(name: str) -> str:
    """A C identifier from a netlist name (the FMU's modelIdentifier and file stem)."""
    ident = re.sub(r"\W", "_", name)
    return ident if re.match(r"[A-Za-z_]", ident) else f"net_{ident}"


def fmu_spec(nl: Netlist, ident: str, overrides: Mapping[str, float | str] | None = None) -> dict:
    """What the slave registers: parameters [SI], sources with their values at t = 0, outputs;
    and the `overrides` (``--set``) the netlist was loaded with, which the slave loads it with."""
    model = Model(nl.network)
    inputs = {}
    for el in model.elements:
        if el.has_waveform and not el.type_name.startswith("displacement"):
            inputs[el.name] = float(el.waveform.value(0.0))
    outputs = list(nl.outputs) or [*model.nodes, *(f"{el.name}.power" for el in model.elements)]
    params = {n: float(v) for n, v in nl.parameters.items() if isinstance(v, (int, float)) and math.isfinite(v)}
    return {"model_identifier": ident, "netlist": os.path.basename(nl.path), "parameters": params,
            "inputs": inputs, "outputs": outputs, "overrides": dict(overrides or {})}


def write_fmu(nl: Netlist, out: str, overrides: Mapping[str, float | str] | None = None) -> str:
    """Write the FMU of a netlist loaded with `overrides` (``--set``: name -> value or text) to
    `out` (.fmu); returns its model identifier."""
    try:
        from pythonfmu import FmuBuilder
    except ImportError:
        raise RegshockError("the FMU export needs pythonfmu: pip install 'regshock_net[fmu]'") from None
    ident = fmu_identifier(nl.network.name)
    spec = fmu_spec(nl, ident, overrides)
    with tempfile.TemporaryDirectory(prefix="regshock_fmu_") as tmp:
        folder = os.path.join(tmp, "regshock_netlist")
        _copy_netlist(nl, folder)
        with open(os.path.join(tmp, "regshock_fmu.json"), "w", encoding="utf-8") as fh:
            json.dump(spec, fh, indent=1)
        script = os.path.join(tmp, f"{ident}.py")
        with open(script, "w", encoding="utf-8") as fh:
            fh.write(SCRIPT.format(name=nl.network.name, ident=ident))
        path_before = list(sys.path)
        sys.modules.pop(ident, None)         # pythonfmu imports the script by its name: not a stale one
        try:
            # a second instance in one Python process fails to instantiate (pythonfmu 0.7's wrapper
            # finds a stale module there): the FMU says so
            FmuBuilder.build_FMU(script, dest=out, project_files=[folder, os.path.join(tmp, "regshock_fmu.json")],
                                 canBeInstantiatedOnlyOncePerProcess=True)
        finally:
            sys.path[:] = path_before        # pythonfmu leaves the script's (deleted) folder on it
            sys.modules.pop(ident, None)
    return ident


def _copy_netlist(nl: Netlist, folder: str) -> None:
    """The netlist and the files it reads (include:, table file:), at their places relative to it."""
    home = os.path.dirname(os.path.abspath(nl.path))
    os.makedirs(folder)
    for path in [nl.path, *nl.files]:
        rel = os.path.relpath(os.path.abspath(path), home)
        if rel.startswith(os.pardir):
            raise NetlistError(f"{path}: the FMU holds the files a netlist reads inside its folder; "
                               f"this one is outside it (copy it next to the netlist)")
        os.makedirs(os.path.dirname(os.path.join(folder, rel)), exist_ok=True)
        shutil.copy2(path, os.path.join(folder, rel))
