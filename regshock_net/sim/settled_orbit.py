"""The periodic steady state of a network whose guards read displacements (end stops,
backlash, tyre contacts), by letting the run settle.

Shooting (``shooting``) takes the stores at t = 0 as its unknowns and starts every period with
the node displacements at zero: right where no guard reads a displacement, wrong where a gap
does (a stop's gap counts from the start of the run, so the orbit's positions at the period's
start are part of its state). Here the run goes on from rest, period after period, until the
stores and the displacements at the start of two successive periods agree to MAX_RESIDUAL of
their sizes along the orbit (doubling the periods settled, up to MAX_PERIODS); the last
`periods` periods, shifted to start at t = 0, are the steady state. Exact within each run,
the orbit it reaches is the one the network settles on from rest.
"""
from __future__ import annotations

import numpy as np

from ..core.errors import SimulationError
from .model import Model
from .trajectory import Event, Segment, Trajectory, run

MAX_PERIODS = 1024          # periods the run may take to settle
FIRST_PERIODS = 16


def reads_displacements(model: Model) -> bool:
    """True if a switch's guard reads the displacement of its terminals (a gap)."""
    return any(g.gap for sw in model.switches for s in sw.states for g in s.guards)


def settled_orbit(model: Model, T: float, periods: int, max_residual: float) -> tuple[Trajectory, float]:
    """(the last `periods` periods of a run settled from rest, shifted to start at 0; the
    relative change of stores and displacements over its last period)."""
    settled = FIRST_PERIODS
    while True:
        traj = run(model, (settled + periods) * T)
        start = settled * T
        residual = _change(model, traj, start - T, start)
        if residual <= max_residual:
            return shifted(traj, start), residual
        if settled >= MAX_PERIODS:
            raise SimulationError(f"steady_state did not settle: after {settled} periods the state still changes "
                                  f"by {residual:.2e} of its size per period (a lightly damped network with "
                                  f"contacts); use a transient (simulate --t-end ...) and its last periods")
        settled *= 2


def _state(traj: Trajectory, t: float, weights: np.ndarray) -> np.ndarray:
    """Stores (times `weights`) and node displacements at time t."""
    seg = next(s for s in reversed(traj.segments) if s.t0 <= t)
    aug = traj.model.augmented(seg.key)
    z = aug.propagate(t - seg.t0, seg.z0) if t > seg.t0 else seg.z0
    stores = traj.model.store_values(seg.key, z)
    s = np.array([stores.get(n, 0.0) for n in traj.model.store_names]) * weights
    return np.concatenate([s, z[aug.qs]])


def _change(model: Model, traj: Trajectory, t0: float, t1: float) -> float:
    """|state(t1) - state(t0)| relative to the largest state over [t0, t1] (16 samples), stores
    weighted by sqrt(|C|) and displacements apart (each part judged by its own size)."""
    n = len(model.store_names)
    weights = np.array([np.sqrt(abs(model.coef(b.coef))) for bs in model.store_branches.values() for b in bs])
    samples = [_state(traj, t, weights) for t in np.linspace(t0, t1, 17)]
    a, b = samples[0], samples[-1]
    out = 0.0
    for part in (slice(0, n), slice(n, None)):
        size = max(float(np.linalg.norm(s[part])) for s in samples)
        if size > 0:
            out = max(out, float(np.linalg.norm(b[part] - a[part])) / size)
    return out


def shifted(traj: Trajectory, start: float) -> Trajectory:
    """The part of `traj` from `start` on, with times counted from there."""
    model = traj.model
    segments = []
    for seg in traj.segments:
        if seg.t1 <= start:
            continue
        z0 = seg.z0
        if seg.t0 < start:
            z0 = model.augmented(seg.key).propagate(start - seg.t0, seg.z0)
        segments.append(Segment(max(seg.t0, start) - start, seg.t1 - start, seg.key, z0))
    later = lambda rows: [(t - start, *rest) for t, *rest in rows if t > start]   # noqa: E731
    events = [Event(e.t - start, e.element, e.state) for e in traj.events if e.t > start]
    accumulations = [type(a)(a.element, a.t - start, a.t_limit - start, a.skipped)
                     for a in traj.accumulations if a.t > start]
    return Trajectory(model, segments, events, dict(segments[0].key), 0.0, traj.t_end - start,
                      later(traj.breakpoint_jumps), later(traj.event_losses), later(traj.impact_energies),
                      accumulations)
