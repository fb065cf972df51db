"""Plots (matplotlib, the optional `plot` extra). Files are written atomically."""
from __future__ import annotations

from typing import Sequence

from .errors import AnalysisError
from .fileio import atomic_output


def _pyplot():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise AnalysisError("plotting needs matplotlib: pip install 'regshock_net[plot]'") from None
    return plt


def save_figure(fig, path: str) -> None:
    """Write a PNG atomically (no half-written file is ever left)."""
    with atomic_output(path, ".png") as tmp:
        fig.savefig(tmp, dpi=120, format="png")


def plot_series(result, path: str, names: Sequence[str] | None = None) -> None:
    """Across variables of every node (or the given quantities) and element powers over time."""
    plt = _pyplot()
    model = result.model
    across = list(names) if names else list(model.nodes)
    powers = [f"{e.name}.power" for e in model.elements if not names]
    data = result.series(across + powers)
    fig, axes = plt.subplots(2 if powers else 1, 1, figsize=(9, 6 if powers else 3.5), sharex=True, squeeze=False)
    for n in across:
        axes[0, 0].plot(data["t"], data[n], label=n)
    axes[0, 0].set_ylabel("across (m/s, rad/s, V)" if not names else "value")
    axes[0, 0].legend(fontsize=8, ncol=3)
    if powers:
        for n in powers:
            axes[1, 0].plot(data["t"], data[n], label=n[:-6])
        axes[1, 0].set_ylabel("absorbed power [W]")
        axes[1, 0].legend(fontsize=8, ncol=3)
    axes[-1, 0].set_xlabel("t [s]")
    for e in result.events:
        for ax in axes[:, 0]:
            ax.axvline(e.t, color="0.85", lw=0.5, zorder=0)
    fig.suptitle(f"{model.network.name} ({result.analysis})")
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
