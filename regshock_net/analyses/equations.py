"""State equations of a network's mode, as the user asks for them (default: the mode a run
starts in)."""
from __future__ import annotations

from typing import Mapping

from ..core.network import Network
from ..sim.model import Model
from ..sim.switching import switching_logic
from ..sim.trajectory import initial_stores
from ..symbolic.state_equations import StateEquations, mode_state_equations


def state_equations(network: Network | Model, mode: Mapping[str, str] | None = None) -> StateEquations:
    """Symbolic state equations of a mode; by default the mode a run starts in (switches not
    named in `mode` take their first state)."""
    model = network if isinstance(network, Model) else Model(network)
    if mode is None and model.switches:
        key = switching_logic(model).initial_mode(initial_stores(model), model.exo.state_at(0.0))
    else:
        key = model.mode_key(mode)
    domains = {e.name: e.domains[0] for e in model.elements}
    return mode_state_equations(model.system(key), model.network.symbolic_values(model.env), domains)
