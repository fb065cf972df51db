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


def test_the_plot_kind_follows_the_points():
    import pytest
    from regshock_net.core.errors import AnalysisError
    from regshock_net.io.sweep_plots import plot_kind
    full = [{"c": c, "k": k} for c in (1.0, 2.0, 3.0) for k in (10.0, 20.0)]
    assert plot_kind(full[:3], ["c"]) == "line"
    assert plot_kind(full, ["c", "k"]) == "heat map"
    assert plot_kind(full[:-1], ["c", "k"]) == "scatter"                  # a grid with a hole
    rng = np.random.default_rng(1)
    random = [{"c": float(x), "k": float(y)} for x, y in rng.uniform(1, 2, (20, 2))]
    assert plot_kind(random, ["c", "k"]) == "scatter"                     # --random / --list points
    assert plot_kind([{**r, "J": 1.0} for r in full], ["c", "k", "J"]) == "scatter matrix"
    with pytest.raises(AnalysisError, match="over 6 parameters has no plot"):
        plot_kind([{n: 1.0 for n in "abcdef"}], list("abcdef"))


def test_every_metric_gets_a_panel_and_three_parameters_a_matrix(tmp_path):
    """One panel (axes) per metric, each with a colour bar; the scatter matrix of three
    parameters has the three pairs below its diagonal. Counted from the SVG's axes groups."""
    import re
    rows = [{"c": c, "k": k, "J": j, "a.mean_power": c * k * j, "b.rms": c + k + j, "status": "ok"}
            for c in (1.0, 2.0, 3.0) for k in (10.0, 20.0) for j in (0.1, 0.2)]
    two = [dict(r) for r in rows if r["J"] == 0.1]
    plot_sweep(two, ["c", "k"], ["a.mean_power", "b.rms"], str(tmp_path / "h.svg"),
               units={"c": "N s/m", "a.mean_power": "W", "b.rms": "m/s"})
    svg = (tmp_path / "h.svg").read_bytes()
    assert len(re.findall(rb'<g id="axes_\d+">', svg)) == 4                # two heat maps and their colour bars
    plot_sweep(rows, ["c", "k", "J"], ["a.mean_power"], str(tmp_path / "m.svg"))
    svg = (tmp_path / "m.svg").read_bytes()
    assert len(re.findall(rb'<g id="axes_\d+">', svg)) == 3 + 1             # (k,c), (J,c), (J,k) and a colour bar


def test_a_sweep_of_road_runs_draws_its_interval_as_a_band(tmp_path):
    """The line of a metric with METRIC_ci95_lo/_hi columns gets a band between them: the SVG
    holds one filled path (a PolyCollection) more, and its vertices span exactly lo to hi."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.collections import PolyCollection
    import matplotlib.pyplot as plt
    rows = [{"c": c, "d.mean_power": c, "d.mean_power_ci95_lo": c - 1.0, "d.mean_power_ci95_hi": c + 2.0,
             "status": "ok"} for c in (1.0, 2.0, 3.0)]
    seen = []
    original = plt.Figure.savefig

    def spy(fig, *args, **kwargs):
        seen.extend(c for ax in fig.axes for c in ax.collections if isinstance(c, PolyCollection))
        return original(fig, *args, **kwargs)
    plt.Figure.savefig = spy
    try:
        plot_sweep(rows, ["c"], ["d.mean_power"], str(tmp_path / "band.svg"))
    finally:
        plt.Figure.savefig = original
    (band,) = seen
    y = band.get_paths()[0].vertices[:, 1]
    assert y.min() == 0.0 and y.max() == 5.0                                # lo of c = 1, hi of c = 3
    plain = [{k: v for k, v in r.items() if "ci95" not in k} for r in rows]
    plot_sweep(plain, ["c"], ["d.mean_power"], str(tmp_path / "line.svg"))
    assert b"95 % interval" in (tmp_path / "band.svg").read_bytes()
    assert b"95 % interval" not in (tmp_path / "line.svg").read_bytes()


def test_a_heat_maps_ticks_are_thinned_to_at_most_eight():
    from regshock_net.io.sweep_plots import MAX_TICKS, _thin
    for n in (1, 8, 9, 20, 400):
        idx, labels = _thin(np.linspace(50.0, 800.0, n))
        assert len(idx) == len(labels) <= MAX_TICKS and idx[0] == 0 and (n <= MAX_TICKS) == (len(idx) == n)
