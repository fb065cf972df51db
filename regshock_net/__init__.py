"""regshock_net: acausal multi-domain networks for regenerative shock absorbers.

Compose a ``Network`` of elements from ``regshock_net.components`` (or load a YAML netlist),
then ``simulate`` it exactly, find its periodic ``steady_state``, print its state equations or
derive impedance / mobility / transfer functions.

The engine is in layers, each a subpackage importing only those below it:
``core`` <- ``symbolic`` <- ``sim`` <- ``analyses`` <- ``io`` <- ``design`` <- ``cli``.
Importing this package loads none of them: each public name below is resolved on first use.
"""
from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

_PUBLIC = {
    "Network": "core.network", "Macro": "core.network",
    "Sine": "core.waveforms", "Cosine": "core.waveforms", "Multisine": "core.waveforms",
    "Constant": "core.waveforms", "Ramp": "core.waveforms", "Table": "core.waveforms",
    "iso8608": "core.waveforms",
    "RegshockError": "core.errors", "NetlistError": "core.errors", "ParameterError": "core.errors",
    "TopologyError": "core.errors", "SimulationError": "core.errors", "AnalysisError": "core.errors",
    "StateEquations": "symbolic.state_equations",
    "Model": "sim.model",
    "Result": "analyses.results", "simulate": "analyses.results", "steady_state": "analyses.results",
    "state_equations": "analyses.equations",
    "FrequencyAnalysis": "analyses.frequency", "FrequencyResponse": "analyses.frequency",
    "mobility": "analyses.frequency", "impedance": "analyses.frequency",
    "transfer": "analyses.frequency", "source_equivalent": "analyses.frequency",
    "SourceIsolatorReceiver": "analyses.sir",
    "load_netlist": "io.netlist", "loads_netlist": "io.netlist", "write_csv": "io.tables",
    "sweep": "io.sweep_study",
    "random_response": "analyses.random_response", "white_road_response": "analyses.random_response",
    "road_for": "analyses.random_response", "road_convergence": "analyses.random_response",
    "RandomResponse": "analyses.random_response", "RoadProfile": "core.waveforms",
    "comfort_report": "analyses.comfort", "ComfortReport": "analyses.comfort",
    "fit": "analyses.identification", "FitResult": "analyses.identification",
    "fourier_fit": "analyses.identification_records", "FourierFit": "analyses.identification_records",
    "Record": "analyses.identification_records", "RecordError": "analyses.identification_records",
    "read_record": "io.records", "write_record": "io.records",
}
__all__ = sorted(set(_PUBLIC) | {"design"})


def __getattr__(name: str) -> Any:
    """Resolve a public name (or the `components` / `models` packages) on first use."""
    if name in ("components", "models", "design"):      # design: a callable package
        return importlib.import_module(f".{name}", __name__)
    if name not in _PUBLIC:
        raise AttributeError(f"module 'regshock_net' has no attribute '{name}'")
    importlib.import_module(".components", __name__)      # fills the element registry
    value = getattr(importlib.import_module(f".{_PUBLIC[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_PUBLIC) | {"components", "models", "design"})


if TYPE_CHECKING:       # for type checkers and editors; nothing is imported at run time
    from .analyses.comfort import ComfortReport, comfort_report
    from .analyses.equations import state_equations
    from .analyses.identification import FitResult, fit
    from .analyses.identification_records import FourierFit, Record, RecordError, fourier_fit
    from .analyses.frequency import (FrequencyAnalysis, FrequencyResponse, impedance, mobility,
                                     source_equivalent, transfer)
    from .analyses.random_response import (RandomResponse, random_response, road_convergence, road_for,
                                           white_road_response)
    from .analyses.sir import SourceIsolatorReceiver
    from .analyses.results import Result, simulate, steady_state
    from .core.errors import (AnalysisError, NetlistError, ParameterError, RegshockError,
                              SimulationError, TopologyError)
    from .core.network import Macro, Network
    from .core.waveforms import Constant, Cosine, Multisine, Ramp, RoadProfile, Sine, Table, iso8608
    from .io.netlist import load_netlist, loads_netlist
    from .io.records import read_record, write_record
    from .io.sweep_study import sweep
    from . import design
    from .io.tables import write_csv
    from .sim.model import Model
    from .symbolic.state_equations import StateEquations
