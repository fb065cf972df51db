"""The exact Jacobian of the period map: the monodromy of a switched run.

Between events a mode's states move by dx/dt = A x + (inputs), so a perturbation of the stores
at the start moves by the transition matrix Phi = e^(A h) of each segment (the inputs do not
depend on it). At an event the guard g = G z that fired crosses zero: a perturbation dz moves
the instant by dt = -G dz / (G z'), and the next mode's states are the stores carried over,
x+ = C R z (R the old mode's store rows, C the selection of the new mode's states). To first
order at the nominal instant,

    dx+ = C R dz + (C R z'- - x'+) dt = [C R - (C R z'- - x'+) G / (G z'-)] dz,

the saltation matrix of the event. The monodromy is the product of the segments' transition
matrices and the events' saltation matrices, read off as the stores at the end over the stores
at the start. It is exact where the run's events are transversal crossings of one guard each;
elsewhere (a grazing or simultaneous crossing, a table breakpoint) it is not defined here and
the caller differentiates numerically. A store that the first mode makes dependent (a
generator locked to the input) is a kink of the period map: raised, the generator overruns;
lowered, the clutch takes an impulse. The start is differentiated on the locked side.
"""
from __future__ import annotations

import numpy as np

from .mode_selection import _carry
from .model import Model
from .switching import switching_logic
from .trajectory import Trajectory

TRANSVERSAL = 1e-9      # a guard's rate below this fraction of its terms |G| |z'| is a grazing touch


def monodromy(model: Model, traj: Trajectory, names: list[str]) -> np.ndarray | None:
    """d s(T) / d s(0) of the run `traj` over the stores `names` (T its end), or None where
    the run is not a chain of transversal single-guard crossings."""
    if model.exo.breakpoints(0.0, traj.t_end):
        return None
    index = {n: i for i, n in enumerate(model.store_names)}
    picks = [index[n] for n in names]
    logic = switching_logic(model)
    D = _start(model, traj.segments[0].key, names)           # d x(0+) / d s(0)
    for k, seg in enumerate(traj.segments):
        aug = model.augmented(seg.key)
        xs = aug.xs
        h = seg.t1 - seg.t0
        D = (aug.phi(h)[xs, xs] if h > 0 else np.eye(aug.n)) @ D
        if k == len(traj.segments) - 1:
            break
        nxt = traj.segments[k + 1]
        z = aug.propagate(h, seg.z0) if h > 0 else seg.z0
        rate = aug.M @ z
        G = logic.guards(seg.key).G
        row = _fired(G, z, rate, max(h, 1e-300))
        if row is None:
            return None
        new = model.augmented(nxt.key)
        CR = aug.model_store_rows[_carry(model, nxt.key).source]         # x+ over z-
        jump = CR @ rate - (new.M @ nxt.z0)[new.xs]
        D = CR[:, xs] @ D - np.outer(jump, (G[row, xs] @ D) / (G[row] @ rate))
    last = model.augmented(traj.segments[-1].key)
    return last.model_store_rows[picks][:, last.xs] @ D


def _start(model: Model, key, names: list[str]) -> np.ndarray:
    """d x(0+) / d s of the start in mode `key`: the consistent state is linear in the stores
    (``Model.consistent_state``), so its columns are the states from unit stores, inputs at
    zero. A store that the mode makes dependent enters through the jump that would restore
    the dependency (the side of the kink where the switch stays closed)."""
    zero = np.zeros(model.exo.size)
    out = np.zeros((model.augmented(key).n, len(names)))
    for j, n in enumerate(names):
        out[:, j] = model.consistent_state(key, {n: 1.0}, zero)
    return out


def _fired(G: np.ndarray, z: np.ndarray, rate: np.ndarray, h: float) -> int | None:
    """The one guard row that crosses zero at z going down, transversally; None if none or
    several do (a simultaneous or grazing switch)."""
    if G.shape[0] == 0:
        return None
    g, slope = G @ z, G @ rate
    rate_terms = np.abs(G) @ np.abs(rate) + 1e-300
    near = np.abs(g) <= 1e-9 * (np.abs(G) @ np.abs(z) + h * rate_terms)
    crossing = near & (slope < -TRANSVERSAL * rate_terms)
    rows = np.flatnonzero(crossing)
    if rows.size != 1 or np.count_nonzero(near) != 1:
        return None
    return int(rows[0])
