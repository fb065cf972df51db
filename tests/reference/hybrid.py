"""Independent event-located integrator for hand-written switched equations (tests only;
shares no code with regshock_net).

A model is a dict of modes. Each mode gives dy/dt = rhs(t, y), the integrands whose window
means are wanted, and its exits: (g(t, y), direction, next) — when g crosses zero in the
given direction (-1 falling, +1 rising) the run continues in mode next(t, y) with the state
mapped by an optional reset. Integration is scipy's DOP853 at rtol 1e-12, events located by
its root finder; the window means are integrals carried as extra states.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from scipy.integrate import solve_ivp


@dataclass
class Mode:
    rhs: Callable[[float, np.ndarray], Sequence[float]]
    integrands: Callable[[float, np.ndarray], Sequence[float]]
    exits: list = field(default_factory=list)     # (g, direction, next(t, y) -> mode name)


@dataclass
class Run:
    means: np.ndarray                 # window means of the integrands
    events: list                      # (t, from mode, to mode)
    y_end: np.ndarray


def simulate(modes: dict[str, Mode], mode: str, y0: Sequence[float], t_end: float, window_from: float,
             n_integrands: int, rtol: float = 1e-12, atol: float = 1e-15, max_events: int = 100000,
             max_step: float = 2e-4, method: str = "DOP853") -> Run:
    """Run from t = 0 in `mode`; means of the integrands over [window_from, t_end]. Steps are
    at most `max_step` [s] so that no exit crossing twice within a step is missed. `method`:
    scipy's solve_ivp method (LSODA for stiff modes, where DOP853's steps are held by stability)."""
    y = np.concatenate([np.asarray(y0, dtype=float), np.zeros(n_integrands)])
    n = len(y0)
    t, events, acc_at_window = 0.0, [], None
    stops = sorted({window_from, t_end})
    while t < t_end:
        stop = next(s for s in stops if s > t)
        m = modes[mode]

        def f(tt, yy, m=m):
            return np.concatenate([np.asarray(m.rhs(tt, yy[:n]), dtype=float),
                                   np.asarray(m.integrands(tt, yy[:n]), dtype=float)])
        evs = []
        for g, direction, _ in m.exits:
            def ev(tt, yy, g=g):
                return g(tt, yy[:n])
            ev.terminal, ev.direction = True, direction
            evs.append(ev)
        sol = solve_ivp(f, (t, stop), y, method=method, rtol=rtol, atol=atol, events=evs or None,
                        max_step=max_step)
        if sol.status < 0:
            raise RuntimeError(sol.message)
        y, t = sol.y[:, -1].copy(), float(sol.t[-1])
        if sol.status == 1:                          # an exit fired
            k = next(i for i, te in enumerate(sol.t_events) if len(te))
            t = float(sol.t_events[k][0])
            y = sol.y_events[k][0].copy()
            new = m.exits[k][2](t, y[:n])
            events.append((t, mode, new))
            mode = new
            if len(events) > max_events:
                raise RuntimeError("too many events")
        if abs(t - window_from) <= 1e-15 * max(1.0, t) and acc_at_window is None:
            acc_at_window = y[n:].copy()
    if acc_at_window is None:
        acc_at_window = np.zeros(n_integrands)
    return Run((y[n:] - acc_at_window) / (t_end - window_from), events, y[:n])
