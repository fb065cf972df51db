"""The window energies of chosen elements only: the integrals of ``Trajectory.window`` over the
branches of those elements alone, for a study that asks for one element's mean power and not
for every element's energy and the energy balance.

Per piece of a segment the energy of a branch is int f u dt = f^T P u, P the moment of the
states the rows depend on (``trajectory._moment_terms``); taking the rows of fewer branches
only leaves out other rows and shrinks those states to the ones these rows need (an invariant
subsystem, exact), so each element's energy is the window's to rounding. ``PendingWindow`` is
a window's report that computes the whole window only when one of its fields is read, and
the energies of the elements asked for (``energies``) alone before that.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from .model import AugmentedMode
from .propagator import state_support
from .threads import small_matrices
from .trajectory import Trajectory, WindowReport, _lifted, _moment_terms, _power_rows


class PendingWindow(WindowReport):
    """The report of ``Trajectory.window`` over [t0, t1] [s], computed when one of its fields
    other than t0 and t1 is first read; ``energies`` of chosen elements alone before that."""

    def __init__(self, traj: Trajectory, t0: float, t1: float):
        self.t0, self.t1 = t0, t1
        self._traj, self._report, self._energies = traj, None, {}

    def __getattr__(self, name: str):          # a field not yet read: the whole window, once
        if name.startswith("_"):
            raise AttributeError(name)
        if self._report is None:
            self._report = self._traj.window(self.t0, self.t1)
        return getattr(self._report, name)

    def energies(self, elements: Sequence[str]) -> dict[str, float]:
        """{primitive element: absorbed energy [J]}: from the whole window where it was
        computed, else from these elements' rows alone (``element_energies``); an energy once
        given is given again."""
        known = self._energies
        missing = [n for n in elements if n not in known]
        if missing:
            known.update({n: self._report.energy[n] for n in missing} if self._report is not None
                         else element_energies(self._traj, missing, self.t0, self.t1))
        return {n: known[n] for n in elements}


@small_matrices
def element_energies(traj: Trajectory, elements: Sequence[str], t0: float, t1: float) -> dict[str, float]:
    """{element: absorbed energy [J] over [t0, t1]} of the primitive `elements`, with the
    impulsive energies of the impacts in (t0, t1], as ``Trajectory.window`` gives them."""
    energy = {name: 0.0 for name in elements}
    wanted = tuple(energy)

    def plan(aug: AugmentedMode):
        return _element_rows(aug, wanted)
    for owners, (flow, across), pairs in _moment_terms(traj, t0, t1, plan):
        if owners:
            for name, v in zip(owners, pairs(flow, across).tolist()):
                energy[name] += v
    for te, name, taken, _ in traj.impact_energies:       # impulsive: in no segment's integral
        if t0 < te <= t1 and name in energy:
            energy[name] += taken
    return energy


def _element_rows(aug: AugmentedMode, elements: tuple[str, ...]):
    """(owning element per branch, the states the rows need, (flow rows, across rows) over
    them) of the branches of `elements` in mode `aug`, kept with the mode's window rows; a mode
    without such branches takes the window's own states and no rows."""
    cache = aug.window_rows
    key = ("elements", elements)
    if key not in cache:
        wanted = set(elements)
        brs = [b for b in aug.system.branches if b.element in wanted]
        if not brs:
            keep = _power_rows(aug).support
            cache[key] = [], keep, (np.zeros((0, keep.size)), np.zeros((0, keep.size)))
            return cache[key]
        num, width = aug.num, len(aug.system.known_labels)
        flows = np.array([num.quantity_row(f"{b.name}.flow") for b in brs]).reshape(len(brs), width)
        acrosses = np.array([num.quantity_row(f"{b.name}.across") for b in brs]).reshape(len(brs), width)
        F, U = _lifted(aug, flows, 0.0), _lifted(aug, acrosses, 0.0)     # floating: no power
        keep = state_support(aug.M, np.vstack([F, U]))
        cache[key] = [b.element for b in brs], keep, (F[:, keep], U[:, keep])
    return cache[key]
