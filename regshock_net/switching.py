"""Mode logic of switching elements (one-way clutches, diodes, Coulomb friction).

A network without switches has one mode and no events; this module is where the guards, the
event location on the exact solution and the complementarity choice of the next mode live.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from .model import Model, ModeKey


class SwitchingLogic:
    """Initial mode, next event and transition for a model."""

    def __init__(self, model: Model):
        self.model = model

    def initial_mode(self, stores: Mapping[str, float], xi: np.ndarray) -> ModeKey:
        return self.model.mode_key(None)

    def next_event(self, key: ModeKey, z: np.ndarray, t0: float, t1: float):
        """(t_event, z_event) of the first guard crossing in (t0, t1], or None."""
        return None

    def transition(self, key: ModeKey, z: np.ndarray, t: float):
        raise NotImplementedError

    def budget(self, events, t: float) -> None:
        return None
