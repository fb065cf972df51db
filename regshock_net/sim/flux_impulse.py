"""Across impulses through the switches at a start (the laws: ``flux_balance``).

A candidate start mode that makes a flow store jump (a coil whose current it cuts, a spring
whose force it drops) puts Lambda = C (x+ - x-) across that store; an open one-way switch whose
terminals then see a forward impulse would conduct during the jump, so that candidate is not
the start.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from ..core.laws import energy_coefficient, stored
from .flux_balance import across_row, flux_laws
from .model import Model, ModeKey


def flow_store_jumps(model: Model, key: ModeKey, before: Mapping[str, float], after: Mapping[str, float],
                     rel: float) -> dict[str, float]:
    """{flow-store branch: C (x+ - x-)} of the stores of mode `key` that jump by more than `rel`
    of the flow stores' size, judged in energy, C (x+ - x-)^2 > rel^2 sum C (x-^2 + x+^2), so
    that rounding left in a store the cut-set fixes at zero (1e-17 beside currents of 1 A)
    does not read as a jump, whatever the stores' units."""
    stores = [(b, model.coef(energy_coefficient(b)), before.get(b.name, 0.0), after.get(b.name, 0.0))
              for b in model.system(key).branches if stored(b) == "flow"]
    energy = sum(abs(c) * (x0 * x0 + x1 * x1) for _, c, x0, x1 in stores)
    return {b.name: c * (x1 - x0) for b, c, x0, x1 in stores
            if abs(c) * (x1 - x0) ** 2 > rel * rel * energy}


def switch_flux(model: Model, key: ModeKey, jumps: Mapping[str, float], switches: list[str]) -> dict[str, float]:
    """Across impulse [across x s] from the first terminal to the second of each of `switches`
    (open ones) in mode `key` when the flow stores jump by `jumps`: the minimum-norm node flux
    potentials (a group of nodes that no law ties to the rest floats; its offset is taken as
    small as the laws allow). {} where the jumps are inconsistent with the laws."""
    A, stores, _ = flux_laws(model.system(key), model.node_index, model.coef)
    if not A.shape[0]:
        return {}
    c = np.zeros(A.shape[0])
    c[A.shape[0] - len(stores):] = [jumps.get(b.name, 0.0) for b in stores]
    phi = np.linalg.lstsq(A, c, rcond=None)[0]
    if np.linalg.norm(A @ phi - c) > 1e-9 * max(np.linalg.norm(c), 1e-300):
        return {}
    return {name: float(across_row(*model.element_of[name].nodes[:2], model.node_index) @ phi) for name in switches}
