"""A node's acceleration ``NODE.a`` (also ``NODE.acceleration``), the derivative of its across,
as an ordinary quantity of a Result (issue 23): exact at any time from the mode's augmented
system (a = c M z, z the exosystem-augmented state, as analyses.comfort uses), its window RMS
exact (Van Loan), its window mean the change of the across over the window divided by its
length (exact where the across does not jump inside the window: no rigid impact)."""
from __future__ import annotations

import math
from typing import Collection, Sequence

import numpy as np

from ..core.quantities import ACCELERATION_WHATS, canonical_quantity, split_quantity_name


def acceleration_node(name: str, nodes: Collection[str]) -> str | None:
    """The node whose acceleration `name` is (``NODE.a``, ``NODE.acceleration``), else None
    (a name that is itself a node is that node's across)."""
    subject, what = split_quantity_name(name, ACCELERATION_WHATS, nodes)
    return subject if what is not None and subject in nodes else None


def acceleration_series(result, node: str, times: np.ndarray) -> np.ndarray:
    """The node's acceleration at `times` [SI: m/s^2, rad/s^2, V/s]; at an event time the value
    just after it (NaN where the node floats). `result` is a Result or a Trajectory."""
    traj = getattr(result, "trajectory", result)
    times = np.asarray(times, dtype=float)
    out = np.full(times.shape, np.nan)
    model = traj.model
    segments = traj.segments
    starts = np.array([seg.t0 for seg in segments])
    which = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, len(segments) - 1)
    for k in np.unique(which):
        seg = segments[k]
        aug = model.augmented(seg.key)
        row = aug.output(node) @ aug.M
        for i in np.nonzero(which == k)[0]:
            tau = times[i] - seg.t0
            z = aug.propagate(tau, seg.z0) if tau > 0 else seg.z0
            out[i] = float(row @ z)
    return out


def trajectory_series(traj, names: Sequence[str], times: np.ndarray) -> dict[str, np.ndarray]:
    """{name: values at `times`} of quantities of a Trajectory, read in every spelling:
    ``NODE.a`` (``NODE.acceleration``) and ``NODE.v`` (the node's across) beside what
    ``Trajectory.series`` reads."""
    nodes = traj.model.node_index
    canon = {n: canonical_quantity(n, nodes) for n in names}
    rest, accel = split_accelerations(list(dict.fromkeys(canon.values())), nodes)
    values = traj.series(rest, times) if rest else {}
    values.update({n: acceleration_series(traj, node, times) for n, node in accel.items()})
    return {n: values[canon[n]] for n in names}


def state_value(traj, aug, name: str, Z: np.ndarray) -> np.ndarray:
    """A quantity (any spelling, ``NODE.a`` included) at the states Z (columns) of one mode
    ``aug``: the exact value on that mode's side of an event."""
    nodes = traj.model.node_index
    name = canonical_quantity(name, nodes)
    node = acceleration_node(name, nodes)
    if node is not None:
        return (aug.output(node) @ aug.M) @ Z
    return traj._evaluate(aug, name, Z)


def acceleration_moments(result, node: str) -> tuple[float, float]:
    """(mean, mean square) of the node's acceleration over the result's window, exact: the mean
    square from each segment's exact second moment int z z^T dt (Van Loan, as analyses.comfort
    does; this module imports neither it nor results, which import it)."""
    w = result.window
    model = result.model
    total = 0.0
    for seg in result.trajectory.segments:
        a, b = max(seg.t0, w.t0), min(seg.t1, w.t1)
        if b <= a:
            continue
        aug = model.augmented(seg.key)
        row = aug.output(node) @ aug.M
        if np.any(np.isnan(row)):
            return math.nan, math.nan
        z = aug.propagate(a - seg.t0, seg.z0) if a > seg.t0 else seg.z0
        P = aug.propagator.second_moment(z, b - a)[0]
        total += float(row @ P @ row)
    v = result.series([node], np.array([w.t0, w.t1]))[node]
    return float((v[1] - v[0]) / (w.t1 - w.t0)), total / (w.t1 - w.t0)


def split_accelerations(names: Sequence[str], nodes: Collection[str]) -> tuple[list[str], dict[str, str]]:
    """(the names that are not accelerations, {acceleration name: its node})."""
    accel = {n: node for n in names for node in [acceleration_node(n, nodes)] if node is not None}
    return [n for n in names if n not in accel], accel
