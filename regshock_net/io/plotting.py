"""Plots (matplotlib, the optional `plot` extra). Files are written atomically."""
from __future__ import annotations

from typing import Sequence

import numpy as np

from ..core.errors import AnalysisError
from .files import atomic_output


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


def plot_bode(resp, path: str, f_range=None, marks: Sequence[float] = ()) -> None:
    """Bode magnitude and phase of a response, written atomically to a PNG."""
    plt = _pyplot()
    lo, hi = f_range or resp.default_range()
    f = np.geomspace(lo, hi, 2000)
    h = resp.evaluate(f)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    a1.loglog(f, np.abs(h))
    a1.set_ylabel(f"|{resp.label}|")
    a1.grid(True, which="both", alpha=0.3)
    a2.semilogx(f, np.degrees(np.unwrap(np.angle(h))))
    a2.set_ylabel("phase [deg]")
    a2.set_xlabel("f [Hz]")
    a2.grid(True, which="both", alpha=0.3)
    for x in marks:
        if lo <= x <= hi and x > 0:
            a1.axvline(x, color="0.6", lw=0.6, ls="--")
            a2.axvline(x, color="0.6", lw=0.6, ls="--")
    a1.set_title(resp.description or resp.label)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


# --- handlers --------------------------------------------------------------------------------------


def plot_sir(sir, path: str, f_range=None, amplitude: float = 1.0) -> None:
    """The chapter 6 panels: mobility ratio with the verdict bands, velocity and force ratios,
    transmissibility and harvested power."""
    plt = _pyplot()
    lo, hi = f_range or (0.1, 100.0)
    f = np.geomspace(lo, hi, 2000)
    tab = sir.table(f, amplitude)
    fig, ax = plt.subplots(3, 2, figsize=(11, 9), sharex=True)
    panels = [("|(Y_R+Y_I)/Y_S|", ax[0, 0]), ("|V_us/V_free|", ax[0, 1]), ("|F_I/F_b|", ax[1, 0]),
              ("|V_r/V_o|", ax[1, 1]), ("P_e [W]", ax[2, 0]), ("|(Y_S+Y_I)/Y_R|", ax[2, 1])]
    for key, a in panels:
        a.loglog(f, tab[key])
        a.set_ylabel(key)
        a.grid(True, which="both", alpha=0.3)
    ax[0, 0].axhline(10, color="g", lw=0.8, ls="--")
    ax[0, 0].axhline(0.1, color="r", lw=0.8, ls="--")
    for a in ax[-1]:
        a.set_xlabel("f [Hz]")
    fig.suptitle(f"source / isolator / receiver: {sir.full.network.name}")
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
