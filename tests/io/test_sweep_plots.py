"""io/sweep_plots.py: the Pareto front of harvested power against discomfort (more power and less
discomfort is better) and the PNG of a sweep's metrics."""
from __future__ import annotations

import numpy as np

from regshock_net.io.sweep_plots import pareto_front, plot_sweep


def test_pareto_front_keeps_the_non_dominated_points_by_increasing_discomfort():
    power = np.array([1.0, 2.0, 3.0, 2.5, 0.5])
    discomfort = np.array([1.0, 2.0, 1.5, 3.0, 0.2])
    # (2, 2) and (2.5, 3) are beaten by (3, 1.5): more power, less discomfort
    assert pareto_front(power, discomfort).tolist() == [4, 0, 2]
    assert pareto_front(np.array([1.0]), np.array([1.0])).tolist() == [0]


def test_plot_sweep_writes_a_png(tmp_path):
    """A heat map over two parameters with the power-comfort scatter beside it."""
    rows = [{"c": c, "k": k, "load.mean_power": c * k, "body.wk_rms": c + k, "status": "ok"}
            for c in (1.0, 2.0, 3.0) for k in (10.0, 20.0)]
    path = tmp_path / "sweep.png"
    plot_sweep(rows, ["c", "k"], ["load.mean_power", "body.wk_rms"], str(path))
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
