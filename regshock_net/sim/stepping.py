"""A run advanced step by step, as a co-simulation master drives it (the FMU export, issue 24).

``Stepper`` is ``trajectory.run`` cut at the caller's communication points: within a step the
solution is the same exact one (matrix exponentials, events located on it), so a run of steps
equals one run to the end up to rounding. Between steps a held input (a source whose value the
master sets, e.g. an FMU input) may change its level; the network then jumps as it does at a
table breakpoint, into the mode consistent with its stores.
"""
from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from ..core.errors import SimulationError
from ..core.limits import MAX_T_END
from ..core.waveforms import Table
from .exosystem import Exosystem
from .impacts import ImpactLog
from .model import Model
from .switching import switching_logic
from .trajectory import Event, Segment, Trajectory, initial_stores


def hold_inputs(model: Model, levels: Mapping[str, float]) -> None:
    """Make the source channels in `levels` held inputs, starting at those levels [SI]: their
    waveforms are replaced by a constant the stepper sets. Call before any mode is built."""
    unknown = sorted(set(levels) - set(model.exo.channels))
    if unknown:
        raise SimulationError(f"no source channel {', '.join(unknown)} to hold")
    channels = dict(model.exo.channels)
    for name, level in levels.items():
        channels[name] = Table(times=[0.0, MAX_T_END], values=[float(level), float(level)])
    model.exo = Exosystem(channels)


class Stepper:
    """The exact run of `model` from its consistent start, advanced to increasing times."""

    def __init__(self, model: Model, held: Sequence[str] = (), stores: Mapping[str, float] | None = None):
        self.model, self.held = model, list(held)
        self.logic = switching_logic(model)
        before = initial_stores(model) if stores is None else dict(stores)
        self.key, self.z = self.logic.start(before, model.exo.state_at(0.0))
        self.t = 0.0
        self.events: list[Event] = []
        self._impacts = ImpactLog()
        self._levels = {c: float(model.exo.state_at(0.0)[self._slot(c)]) for c in self.held}

    def _slot(self, channel: str) -> int:
        return self.model.exo._table_block[channel]

    def set_level(self, channel: str, level: float) -> None:
        """Set a held input's level [SI] from now on; the network jumps if it must."""
        if channel not in self._levels:
            raise SimulationError(f"'{channel}' is not a held input")
        if float(level) == self._levels[channel]:
            return
        self._levels[channel] = float(level)
        self._rejump()

    def _held_xi(self, xi: np.ndarray) -> np.ndarray:
        for c, level in self._levels.items():
            i = self._slot(c)
            xi[i], xi[i + 1] = level, 0.0
        return xi

    def _rejump(self) -> None:
        """Restart from the stores and node positions into the consistent mode (the inputs' levels or
        slopes changed at self.t)."""
        aug = self.model.augmented(self.key)
        stores = self.model.store_values(self.key, self.z)
        xi = self._held_xi(self.model.exo.reset(self.z[aug.xis].copy(), self.t))
        key, z = self.logic.start(stores, xi, continuing=self.key, q=self.z[aug.qs].copy(), t=self.t)
        old = dict(self.key)
        self.events += [Event(self.t, n, self.model.element_of[n].event_label(s)) for n, s in key if old.get(n) != s]
        self.key, self.z = key, z

    def advance(self, t1: float) -> None:
        """Run on to t1 [s] (at least the current time)."""
        if not (self.t <= t1 <= MAX_T_END):
            raise SimulationError(f"a step must end at or after t = {self.t:g} s and by {MAX_T_END:g} s, got {t1}")
        breakpoints = self.model.exo.breakpoints(self.t, t1) + [t1]
        while self.t < t1:
            t_stop = next(b for b in breakpoints if b > self.t)
            hit = self.logic.next_event(self.key, self.z, self.t, t_stop)
            if hit is None:
                self.z = self.model.augmented(self.key).propagate(t_stop - self.t, self.z)
                self.t = t_stop
                self._check_finite(self.z)
                if self.t < t1:
                    self._rejump()
                continue
            t_e, z_e = hit
            self._check_finite(z_e)
            self.key, self.z, changed = self.logic.transition(self.key, z_e, t_e, self._impacts)
            self.events += [Event(t_e, name, state) for name, state in changed]
            self.logic.budget(self.events, t_e)
            self.t = t_e

    def _check_finite(self, z: np.ndarray) -> None:
        if not np.all(np.isfinite(z)):
            raise SimulationError(f"the state is no longer finite at t = {self.t:.6g} s (inputs or initial values "
                                  f"too large, or a network that grows without bound)")

    def values(self, names: Sequence[str]) -> dict[str, float]:
        """The quantities `names` (``Trajectory.quantity_names``) now, exactly."""
        now = Trajectory(self.model, [Segment(self.t, self.t, self.key, self.z)], [], {}, 0.0, self.t)
        return {n: float(v[0]) for n, v in now.series(names, np.array([self.t])).items()}
