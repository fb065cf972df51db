"""regshock_net: acausal multi-domain networks for regenerative shock absorbers.

Compose a ``Network`` of elements from ``regshock_net.components`` (or load a YAML netlist),
then ``simulate`` it exactly, find its periodic ``steady_state``, print its state equations or
derive impedance / mobility / transfer functions.
"""
from . import components  # noqa: F401  (registers the element library)
from .analysis import Result, simulate, steady_state
from .equations import StateEquations, state_equations
from .errors import (AnalysisError, NetlistError, ParameterError, RegshockError, SimulationError,
                     TopologyError)
from .model import Model
from .netlist import load_netlist, loads_netlist
from .network import Macro, Network
from .waveforms import Constant, Cosine, Multisine, Ramp, Sine, Table, iso8608

__version__ = "0.1.0"
__all__ = ["Network", "Macro", "Model", "simulate", "steady_state", "Result", "load_netlist",
           "loads_netlist", "Sine", "Cosine", "Multisine", "Constant", "Ramp", "Table", "iso8608",
           "RegshockError", "NetlistError", "ParameterError", "TopologyError", "SimulationError",
           "AnalysisError", "state_equations", "StateEquations"]
