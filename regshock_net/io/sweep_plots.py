"""Plots of a sweep: metrics over one swept parameter (lines), the first metric over two (a
heat map), and harvested power against weighted acceleration with its Pareto front."""
from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from ..core.errors import AnalysisError
from ..core.quantities import split_metric_name
from .plotting import _pyplot, save_figure


def pareto_front(power: np.ndarray, discomfort: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated points (more power and less discomfort is better), by
    increasing discomfort."""
    ok = np.isfinite(power) & np.isfinite(discomfort)
    idx = np.nonzero(ok)[0]
    order = idx[np.lexsort((-power[idx], discomfort[idx]))]
    front, best = [], -np.inf
    for i in order:
        if power[i] > best:
            front.append(i)
            best = power[i]
    return np.array(front, dtype=int)


def _comfort_pair(metrics: Sequence[str]) -> tuple[str, str] | None:
    power = [m for m in metrics if split_metric_name(m, ("mean_power",))]
    comfort = [m for m in metrics if split_metric_name(m, ("wk_rms", "wd_rms", "accel_rms", "vdv"))]
    return (power[0], comfort[0]) if power and comfort else None


def plot_sweep(rows: Sequence[Mapping], names: Sequence[str], metrics: Sequence[str], path: str) -> None:
    """One PNG: lines over one parameter, a heat map of the first metric over two, plus the
    power-comfort scatter when the metrics have a mean power and a weighted acceleration."""
    plt = _pyplot()
    ok = [r for r in rows if r.get("status") == "ok"]
    if not ok:
        raise AnalysisError("nothing to plot: no point of the sweep succeeded")
    pair = _comfort_pair(metrics)
    panels = 1 + (pair is not None)
    fig, axes = plt.subplots(1, panels, figsize=(6.4 * panels, 4.8), squeeze=False)
    ax = axes[0, 0]
    if len(names) == 1:
        _lines(ax, ok, names[0], metrics)
    elif len(names) == 2:
        _heat_map(fig, ax, ok, names, metrics[0])
    else:
        ax.set_visible(False)
    if pair:
        _pareto(axes[0, -1], ok, *pair)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def _lines(ax, rows, name: str, metrics: Sequence[str]) -> None:
    x = np.array([r[name] for r in rows])
    order = np.argsort(x)
    for m in metrics:
        ax.plot(x[order], np.array([r[m] for r in rows])[order], marker="o", ms=3, label=m)
    ax.set_xlabel(name)
    if x.min() > 0 and x.max() / x.min() > 30:
        ax.set_xscale("log")
    ax.legend(fontsize="small")
    ax.grid(alpha=0.3)


def _heat_map(fig, ax, rows, names: Sequence[str], metric: str) -> None:
    xs = np.unique([r[names[0]] for r in rows])
    ys = np.unique([r[names[1]] for r in rows])
    Z = np.full((ys.size, xs.size), np.nan)
    for r in rows:
        Z[np.searchsorted(ys, r[names[1]]), np.searchsorted(xs, r[names[0]])] = r[metric]
    mesh = ax.pcolormesh(np.arange(xs.size), np.arange(ys.size), Z, shading="nearest")   # one cell per point
    fig.colorbar(mesh, ax=ax, label=metric)
    ax.set_xticks(np.arange(xs.size), [f"{v:.4g}" for v in xs])
    ax.set_yticks(np.arange(ys.size), [f"{v:.4g}" for v in ys])
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1])
    ax.set_title(metric)


def _pareto(ax, rows, power_metric: str, comfort_metric: str) -> None:
    harvested = np.array([r[power_metric] for r in rows])       # the load's absorbed power
    discomfort = np.array([r[comfort_metric] for r in rows])
    front = pareto_front(harvested, discomfort)
    ax.scatter(discomfort, harvested, s=12, alpha=0.6, label="points")
    ax.plot(discomfort[front], harvested[front], "r-o", ms=4, label="Pareto front")
    ax.set_xlabel(f"{comfort_metric} [m/s^2]")
    ax.set_ylabel(f"{power_metric} [W]")
    ax.legend(fontsize="small")
    ax.grid(alpha=0.3)
