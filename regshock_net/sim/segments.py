"""A run's pieces: the segments it is made of (a mode from a state, over [t0, t1]) and its
switching events (``trajectory.run``, the compiled replay ``replay``)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import ModeKey


@dataclass
class Segment:
    """Mode `key` from state z0 at t0 [s] to t1 [s]."""
    t0: float
    t1: float
    key: ModeKey
    z0: np.ndarray


@dataclass
class Event:
    """Switch `element` changed to `state` at t [s]."""
    t: float
    element: str
    state: str
