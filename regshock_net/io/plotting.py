"""Plots (matplotlib, the optional `plot` extra). Files are written atomically."""
from __future__ import annotations

from typing import Sequence

import numpy as np

from ..core.errors import AnalysisError
from ..core.quantities import BRANCH_WHATS, ENERGY_WHATS, QUANTITY_WHATS, resolve_quantity, split_quantity_name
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


_ACROSS = {"translational": ("velocity", "m/s"), "rotational": ("angular velocity", "rad/s"),
           "electrical": ("voltage", "V")}


def _label(model, name: str) -> tuple[str, str]:
    """(quantity, unit) of a plotted name: a node's across, a displacement, a flow, a power."""
    domains = model.network.node_domains(model.env)
    base, what = split_quantity_name(name, QUANTITY_WHATS, domains)
    if name in domains:
        return _ACROSS.get(domains[name], ("across", ""))
    if what == "x" and base in domains:
        return {"translational": ("displacement", "m"), "rotational": ("angle", "rad"),
                "electrical": ("flux linkage", "V s")}.get(domains[base], ("displacement", ""))
    if what in ENERGY_WHATS:
        return ("power", "W") if what == "power" else ("stored energy", "J")
    q = resolve_quantity(name, domains, model.element_of, whats=BRANCH_WHATS)
    domain = model.element_of[q.element].domains[0] if q is not None and q.element else ""
    if what == "flow":
        return {"translational": ("force", "N"), "rotational": ("torque", "N m"),
                "electrical": ("current", "A")}.get(domain, ("flow", ""))
    if what == "across":
        return _ACROSS.get(domain, ("across", ""))
    return (name, "")


def plot_series(result, path: str, names: Sequence[str] | None = None) -> None:
    """One panel per quantity kind (velocity, angular velocity, voltage, force, power, ...),
    each axis labelled with its quantity and unit; switching events as faint lines."""
    plt = _pyplot()
    model = result.model
    shown = list(names) if names else list(model.nodes) + [f"{e.name}.power" for e in model.elements]
    data = result.series(shown)
    panels: dict[tuple[str, str], list[str]] = {}
    for n in shown:
        panels.setdefault(_label(model, n), []).append(n)
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 2.6 * len(panels) + 0.8), sharex=True, squeeze=False)
    for ax, ((quantity, unit), members) in zip(axes[:, 0], panels.items()):
        for n in members:
            ax.plot(data["t"], data[n], label=n if names else split_quantity_name(n, ("power",), model.node_index)[0])
        ax.set_ylabel(f"{quantity} [{unit}]" if unit else quantity)
        ax.legend(fontsize=8, ncol=3)
        ax.grid(True, alpha=0.3)
        for e in result.events:
            ax.axvline(e.t, color="0.85", lw=0.5, zorder=0)
    axes[-1, 0].set_xlabel("time [s]")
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
