"""Across impulses at a jump: the dual of the flow impulses of ``Model.consistent_jump``.

A jump passes flow impulses (charge, momentum) through across stores and sources. Its dual is
the across impulse (flux linkage, a displacement jump) that changes a flow store's value: a
coil whose current the network forces to change, a spring whose force it forces. A flow store
takes Lambda = C (x+ - x-) across itself; elements with a finite across (across stores,
dampers and resistors, across sources, closed switches) take none; transformers scale it; flow
sources and open switches take whatever the loops leave them. With node flux potentials phi,
phi_a - phi_b = Lambda over every branch these laws fix. Two coils in series with different
currents (a cut-set of flow stores) so end at (L1 i1 + L2 i2) / (L1 + L2): the flux linkage
around their loop is kept and the energy of the currents' difference is lost, as the charge
that two capacitors in parallel share is kept.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..core.elements import Branch
from ..core.laws import incidence
from ..symbolic.stamps import coupled_ports, flux_stamp, transformer_stamp
from .numeric_mode import equilibrated_pinv


def across_row(a: str, b: str, node_index: dict[str, int]) -> np.ndarray:
    """Row over the nodes of the across (or flux) difference from node a to node b."""
    r = np.zeros(len(node_index))
    for n, v in incidence(a, b).items():
        r[node_index[n]] += v
    return r


def flux_laws(system, node_index: dict[str, int], coef: Callable
              ) -> tuple[np.ndarray, list[Branch], np.ndarray]:
    """(rows over the node flux potentials, the flow stores, their laws' coefficients): first
    no across impulse over each branch of `system` whose across stays bounded and the
    transformer ratios (right-hand side 0), then each flow store's across impulse
    (``flux_stamp``: across Lambda + rate (y - x-) = 0), in the order returned, each row times
    its `across` coefficient; the third item is each store's `rate`. coef(expression) is its
    number."""
    laws = {b.name: flux_stamp(b) for b in system.branches if b.kind is not None}
    bounded = [b for b in system.branches if laws.get(b.name) and laws[b.name].form == "none"]
    rows = [across_row(b.a, b.b, node_index) for b in bounded]
    for p1, p2, ratio in coupled_ports(system.couplings, system.by_name):
        across, _ = transformer_stamp(p1, p2, coef(ratio))
        r = np.zeros(len(node_index))
        for (_, n), v in across.items():
            r[node_index[n]] += v
        rows.append(r)
    stores = [b for b in system.branches if laws.get(b.name) and laws[b.name].form == "store"]
    rows += [coef(laws[b.name].across) * across_row(b.a, b.b, node_index) for b in stores]
    rates = np.array([coef(laws[b.name].rate) for b in stores], dtype=float)
    return np.array(rows).reshape(len(rows), len(node_index)), stores, rates


@dataclass
class FluxBalance:
    """A mode's across-impulse balance, A [phi, y] = rhs, y the flow stores after the jump:
    the laws of ``flux_laws`` with Lambda = C (y - x-) moved to the left, then one row per
    flow store that the mode makes dependent, y_d = sum_j D[d, j] y_j + (its row over the
    other states and the inputs). Its equilibrated pseudo-inverse gives the potentials."""
    solve: np.ndarray            # pseudo-inverse of A
    A: np.ndarray
    stores: list[Branch]         # the flow stores, the order of y
    rates: np.ndarray            # each store's rate coefficient in its law (-C)
    n_laws: int                  # rows before the dependency rows (right-hand side 0 or -C x-)
    rest: np.ndarray             # (dependent, dim): each dependency's row over z without the flow states

    def after(self, before: np.ndarray, z_rest: np.ndarray) -> np.ndarray | None:
        """y from the flow stores' values `before` and the state z_rest (the across stores after
        their own jump, the inputs; the flow states 0); None where no y obeys every law."""
        rhs = np.zeros(self.A.shape[0])
        n_stores = len(self.stores)
        rhs[self.n_laws - n_stores:self.n_laws] = self.rates * before
        rhs[self.n_laws:] = self.rest @ z_rest
        u = self.solve @ rhs
        if np.linalg.norm(self.A @ u - rhs) > 1e-9 * max(np.linalg.norm(rhs), 1e-300):
            return None
        return u[self.A.shape[1] - n_stores:]


def flux_balance(system, node_index: dict[str, int], coef: Callable, dependent: list[tuple[int, np.ndarray, np.ndarray]]
                 ) -> FluxBalance:
    """The balance of a mode: `dependent` lists (index of the flow store in ``flux_laws``' order,
    its coefficients over every flow store (F,), its row over z without them)."""
    laws, stores, rates = flux_laws(system, node_index, coef)
    N, F = len(node_index), len(stores)
    A = np.zeros((laws.shape[0] + len(dependent), N + F))
    A[:laws.shape[0], :N] = laws
    first = laws.shape[0] - F
    A[first + np.arange(F), N + np.arange(F)] = rates
    for k, (d, over_stores, _) in enumerate(dependent):
        A[laws.shape[0] + k, N:] = -over_stores
        A[laws.shape[0] + k, N + d] += 1.0
    rest = np.array([r for _, _, r in dependent]).reshape(len(dependent), -1)
    solve = equilibrated_pinv(A)
    return FluxBalance(solve, A, stores, rates, laws.shape[0], rest)
