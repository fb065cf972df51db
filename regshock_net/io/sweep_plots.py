"""Plots of a sweep, one panel per metric: a line over one swept parameter (with the 95 %
interval as a band on a sweep of road runs), a heat map over a
full two-parameter grid, a scatter coloured by the metric over two parameters otherwise (random
or listed points), a scatter matrix over more; and harvested power against weighted
acceleration with its Pareto front. Axes read ``quantity [unit]`` (io.quantity_units)."""
from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from ..core.errors import AnalysisError
from ..core.quantities import split_metric_name
from .plotting import _pyplot, axis_label, save_figure

MAX_TICKS = 8           # tick labels on a heat map's axis, at most
MAX_MATRIX = 5          # swept parameters a scatter matrix shows, at most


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


def plot_kind(rows: Sequence[Mapping], names: Sequence[str]) -> str:
    """'line' (one parameter), 'heat map' (two, every combination of their values once),
    'scatter' (two otherwise) or 'scatter matrix' (more)."""
    if len(names) == 1:
        return "line"
    if len(names) == 2:
        pairs = {(r[names[0]], r[names[1]]) for r in rows}
        xs, ys = {p[0] for p in pairs}, {p[1] for p in pairs}
        full = len(pairs) == len(rows) == len(xs) * len(ys) and len(xs) > 1 and len(ys) > 1
        return "heat map" if full else "scatter"
    if len(names) > MAX_MATRIX:
        raise AnalysisError(f"a sweep over {len(names)} parameters has no plot (at most {MAX_MATRIX}, as a "
                            f"scatter matrix); read its table, or plot a study over fewer parameters")
    return "scatter matrix"


def plot_sweep(rows: Sequence[Mapping], names: Sequence[str], metrics: Sequence[str], path: str,
               dpi: float | None = None, units: Mapping[str, str] | None = None) -> None:
    """One figure (PNG, PDF or SVG by the suffix of `path`): a panel per metric (``plot_kind``),
    plus the power-comfort scatter when the metrics have a mean power and a weighted
    acceleration; `units` {column: SI unit} label the axes and colour bars."""
    plt = _pyplot()
    ok = [r for r in rows if r.get("status") == "ok"]
    if not ok:
        raise AnalysisError("nothing to plot: no point of the sweep succeeded")
    units = dict(units or {})
    label = lambda c: axis_label(c, units.get(c, ""))      # noqa: E731
    kind = plot_kind(ok, names)
    if kind == "scatter matrix":
        _scatter_matrix(plt, ok, names, metrics[0], label, path, dpi)
        return
    pair = _comfort_pair(metrics)
    panels = (1 if kind == "line" else len(metrics)) + (pair is not None)
    cols = min(panels, 3)
    fig, axes = plt.subplots(-(-panels // cols), cols, figsize=(5.6 * cols, 4.4 * -(-panels // cols)),
                             squeeze=False)
    flat = list(axes.flat)
    if kind == "line":
        _lines(flat[0], ok, names[0], metrics, label, units)
    else:
        for ax, m in zip(flat, metrics):
            (_heat_map if kind == "heat map" else _scatter)(fig, ax, ok, names, m, label)
    if pair:
        _pareto(flat[panels - 1], ok, *pair, label)
    for ax in flat[panels:]:
        ax.set_visible(False)
    fig.tight_layout()
    save_figure(fig, path, dpi)
    plt.close(fig)


def _lines(ax, rows, name: str, metrics: Sequence[str], label, units: Mapping[str, str]) -> None:
    x = np.array([r[name] for r in rows])
    order = np.argsort(x)
    for m in metrics:
        line, = ax.plot(x[order], np.array([r[m] for r in rows])[order], marker="o", ms=3, label=m)
        if f"{m}_ci95_lo" in rows[0]:          # a sweep of road runs: the 95 % interval as a band
            lo, hi = (np.array([r[f"{m}_ci95_{k}"] for r in rows])[order] for k in ("lo", "hi"))
            ax.fill_between(x[order], lo, hi, color=line.get_color(), alpha=0.2, lw=0, label=f"{m}, 95 % interval")
    ax.set_xlabel(label(name))
    shown = {units.get(m, "") for m in metrics}
    ax.set_ylabel(label(metrics[0]) if len(metrics) == 1 else
                  f"metrics [{shown.pop()}]" if len(shown) == 1 and "" not in shown else "metrics")
    if x.min() > 0 and x.max() / x.min() > 30:
        ax.set_xscale("log")
    ax.legend(fontsize="small", loc="best")
    ax.grid(alpha=0.3)


def _thin(values: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """At most MAX_TICKS evenly spread tick positions (indices) and their labels."""
    step = max(1, -(-values.size // MAX_TICKS))
    idx = np.arange(0, values.size, step)
    return idx, [f"{values[i]:.4g}" for i in idx]


def _heat_map(fig, ax, rows, names: Sequence[str], metric: str, label) -> None:
    xs = np.unique([r[names[0]] for r in rows])
    ys = np.unique([r[names[1]] for r in rows])
    Z = np.full((ys.size, xs.size), np.nan)
    for r in rows:
        Z[np.searchsorted(ys, r[names[1]]), np.searchsorted(xs, r[names[0]])] = r[metric]
    mesh = ax.pcolormesh(np.arange(xs.size), np.arange(ys.size), Z, shading="nearest")   # one cell per point
    fig.colorbar(mesh, ax=ax, label=label(metric))
    ax.set_xticks(*_thin(xs))
    ax.set_yticks(*_thin(ys))
    ax.set_xlabel(label(names[0]))
    ax.set_ylabel(label(names[1]))
    ax.set_title(metric, fontsize="medium")


def _scatter(fig, ax, rows, names: Sequence[str], metric: str, label) -> None:
    x, y = (np.array([r[n] for r in rows]) for n in names[:2])
    dots = ax.scatter(x, y, c=np.array([r[metric] for r in rows]), s=28, cmap="viridis", edgecolors="none")
    fig.colorbar(dots, ax=ax, label=label(metric))
    for axis, v in ((ax.set_xscale, x), (ax.set_yscale, y)):
        if v.min() > 0 and v.max() / v.min() > 30:
            axis("log")
    ax.set_xlabel(label(names[0]))
    ax.set_ylabel(label(names[1]))
    ax.set_title(metric, fontsize="medium")
    ax.grid(alpha=0.3)


def _scatter_matrix(plt, rows, names: Sequence[str], metric: str, label, path: str, dpi) -> None:
    """Every pair of swept parameters (below the diagonal), coloured by the first metric."""
    n = len(names)
    fig, axes = plt.subplots(n - 1, n - 1, figsize=(3.2 * (n - 1) + 1.2, 3.0 * (n - 1)), squeeze=False)
    c = np.array([r[metric] for r in rows])
    dots = None
    for i in range(1, n):
        for j in range(n - 1):
            ax = axes[i - 1, j]
            if j >= i:
                ax.set_visible(False)
                continue
            dots = ax.scatter([r[names[j]] for r in rows], [r[names[i]] for r in rows], c=c, s=14,
                              cmap="viridis", vmin=np.nanmin(c), vmax=np.nanmax(c), edgecolors="none")
            ax.set_xlabel(label(names[j]) if i == n - 1 else "")
            ax.set_ylabel(label(names[i]) if j == 0 else "")
            ax.grid(alpha=0.3)
    fig.colorbar(dots, ax=axes.ravel().tolist(), label=label(metric))
    fig.suptitle(f"{metric} over {', '.join(names)}", fontsize="medium")
    save_figure(fig, path, dpi)
    plt.close(fig)


def _pareto(ax, rows, power_metric: str, comfort_metric: str, label) -> None:
    harvested = np.array([r[power_metric] for r in rows])       # the load's absorbed power
    discomfort = np.array([r[comfort_metric] for r in rows])
    front = pareto_front(harvested, discomfort)
    ax.scatter(discomfort, harvested, s=12, alpha=0.6, label="points")
    ax.plot(discomfort[front], harvested[front], "r-o", ms=4, label="Pareto front")
    ax.set_xlabel(label(comfort_metric))
    ax.set_ylabel(label(power_metric))
    ax.legend(fontsize="small")
    ax.grid(alpha=0.3)
