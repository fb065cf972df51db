"""Across impulses at a start: the dual of the flow impulses of ``Model.consistent_jump``.

A start-up jump passes flow impulses (charge, momentum) through across stores and sources. Its
dual is the across impulse (flux linkage, a displacement jump) that changes a flow store's
value: a coil whose current a mode cuts, a spring whose force it drops, takes
Lambda = C (x+ - x-) across itself. Elements with a finite across (across stores, dampers and
resistors, across sources, closed switches) take none. Transformers scale it, and flow sources
and open switches take whatever the loops leave them. The node "flux potentials" phi obey
phi_a - phi_b = Lambda for every branch. An open one-way switch whose terminals then see a
forward impulse would conduct during the jump, so that candidate is not the start.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from ..core.elements import GROUND, Kind
from .model import Model, ModeKey

ZERO_ACROSS = (Kind.ACROSS_STORE, Kind.CONDUCTANCE, Kind.ACROSS_SOURCE)


def flow_store_jumps(model: Model, key: ModeKey, before: Mapping[str, float], after: Mapping[str, float],
                     rel: float) -> dict[str, float]:
    """{flow-store branch: C (x+ - x-)} of the stores of mode `key` that jump by more than `rel`
    of the flow stores' size, judged in energy, C (x+ - x-)^2 > rel^2 sum C (x-^2 + x+^2), so
    that rounding left in a store the cut-set fixes at zero (1e-17 beside currents of 1 A)
    does not read as a jump, whatever the stores' units."""
    stores = [(b, model.coef(b.coef), before.get(b.name, 0.0), after.get(b.name, 0.0))
              for b in model.system(key).branches if b.kind is Kind.FLOW_STORE]
    energy = sum(abs(c) * (x0 * x0 + x1 * x1) for _, c, x0, x1 in stores)
    return {b.name: c * (x1 - x0) for b, c, x0, x1 in stores
            if abs(c) * (x1 - x0) ** 2 > rel * rel * energy}


def switch_flux(model: Model, key: ModeKey, jumps: Mapping[str, float], switches: list[str]) -> dict[str, float]:
    """Across impulse [across x s] from the first terminal to the second of each of `switches`
    (open ones) in mode `key` when the flow stores jump by `jumps`: the minimum-norm node flux
    potentials (a group of nodes that no law ties to the rest floats; its offset is taken as
    small as the laws allow). {} where the jumps are inconsistent with the laws."""
    system = model.system(key)
    index = model.node_index

    def across(a: str, b: str) -> np.ndarray:
        r = np.zeros(len(index))
        if a != GROUND:
            r[index[a]] += 1.0
        if b != GROUND:
            r[index[b]] -= 1.0
        return r
    rows, rhs = [], []
    for b in system.branches:
        if b.kind in ZERO_ACROSS or b.kind is Kind.FLOW_STORE:
            rows.append(across(b.a, b.b))
            rhs.append(jumps.get(b.name, 0.0) if b.kind is Kind.FLOW_STORE else 0.0)
    for c in system.couplings:
        p1, p2 = system.by_name[c.port1], system.by_name[c.port2]
        rows.append(across(p2.a, p2.b) - model.coef(c.ratio) * across(p1.a, p1.b))
        rhs.append(0.0)
    if not rows:
        return {}
    A, c = np.array(rows), np.array(rhs)
    phi = np.linalg.lstsq(A, c, rcond=None)[0]
    if np.linalg.norm(A @ phi - c) > 1e-9 * max(np.linalg.norm(c), 1e-300):
        return {}
    return {name: float(across(*model.element_of[name].nodes[:2]) @ phi) for name in switches}
