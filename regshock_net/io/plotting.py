"""Plots (matplotlib, the optional `plot` extra). A figure is written in the format its file's
suffix names (``FIGURE_FORMATS``: PNG, PDF, SVG; vector for PDF and SVG), atomically, at
``dpi`` for PNG. Axes read ``quantity [unit]`` (io.quantity_units), names in mathtext."""
from __future__ import annotations

from typing import Sequence

import numpy as np

from ..core.errors import AnalysisError
from ..core.quantities import split_quantity_name
from .files import atomic_output
from .quantity_units import quantity_unit

FIGURE_FORMATS = {".png": "png", ".pdf": "pdf", ".svg": "svg"}
DPI = 150           # default resolution of a PNG [dots per inch]


def _pyplot():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise AnalysisError("plotting needs matplotlib: pip install 'regshock_net[plot]'") from None
    return plt


def figure_format(path: str) -> str:
    """'png', 'pdf' or 'svg' from the suffix of `path`; an AnalysisError for any other."""
    import os
    suffix = os.path.splitext(path)[1].lower()
    if suffix not in FIGURE_FORMATS:
        raise AnalysisError(f"cannot write the figure '{path}': "
                            f"{'unknown suffix ' + repr(suffix) if suffix else 'no suffix'}; a figure is "
                            f"{' or '.join(FIGURE_FORMATS)}")
    return FIGURE_FORMATS[suffix]


def save_figure(fig, path: str, dpi: float | None = None) -> None:
    """Write `fig` atomically in the format of `path`'s suffix (PNG at `dpi`, default DPI)."""
    fmt = figure_format(path)
    with atomic_output(path, "." + fmt) as tmp:
        fig.savefig(tmp, dpi=dpi or DPI, format=fmt, metadata=_no_dates(fmt))


def _no_dates(fmt: str) -> dict:
    """Metadata without a creation date, so that the same figure is the same file."""
    return {"pdf": {"CreationDate": None}, "svg": {"Date": None}}.get(fmt, {})


def axis_label(quantity: str, unit: str) -> str:
    """'quantity [unit]' with the unit in mathtext (m/s^2 -> m/s$^{2}$)."""
    if not unit:
        return quantity
    return f"{quantity} [{mathtext_unit(unit)}]"


def mathtext_unit(unit: str) -> str:
    """A unit with its powers raised: 'kg*m^2' -> 'kg m$^{2}$', 'm/s^1.75' -> 'm/s$^{1.75}$'."""
    import re
    text = unit.replace("*", " ")
    return re.sub(r"\^(-?[0-9.]+)", lambda m: f"$^{{{m[1]}}}$", text)


def mathtext_name(name: str) -> str:
    """A symbol as mathtext: 'Y_{body,ground}' or 'Y_body,ground' -> '$Y_{\\mathrm{body,ground}}$';
    a name without '_' (or already holding '$') as it is."""
    if "_" not in name or "$" in name:
        return name
    head, _, tail = name.partition("_")
    tail = tail[1:-1] if tail.startswith("{") and tail.endswith("}") else tail
    tail = tail.replace("_", "\\_").replace("{", "").replace("}", "")
    return f"${head}_{{\\mathrm{{{tail}}}}}$"


def power_carriers(result, every: bool = False) -> list[str]:
    """The top-level elements whose power is not identically zero (ideal gears, screws,
    machines and clutches are left out); every element with `every`."""
    names = [e.name for e in result.model.elements]
    return names if every else [n for n in result.power_carriers() if n in set(names)]


def plot_series(result, path: str, names: Sequence[str] | None = None, dpi: float | None = None,
                every: bool = False, road=None) -> None:
    """One panel per quantity kind (velocity, angular velocity, voltage, force, power, ...),
    each axis labelled with its quantity and unit; switching events as faint lines. With a
    road-driven run's `road` (analyses.road_statistics.RoadStatistics) a last panel shows the
    road's convergence figure: each leading element's window mean power with its 95 % interval
    and its values from N and N/2 sines."""
    plt = _pyplot()
    model = result.model
    shown = list(names) if names else list(model.nodes) + [f"{e}.power" for e in power_carriers(result, every)]
    data = result.series(shown)
    panels: dict[tuple[str, str], list[str]] = {}
    for n in shown:
        panels.setdefault(quantity_unit(model, n), []).append(n)
    extra = road is not None and bool(road.convergence)
    rows = len(panels) + extra
    fig, axes = plt.subplots(rows, 1, figsize=(9, 2.6 * rows + 0.8), squeeze=False)
    for ax in axes[1:len(panels), 0]:
        ax.sharex(axes[0, 0])
    for ax in axes[:len(panels) - 1, 0]:
        ax.tick_params(labelbottom=False)
    for ax, ((quantity, unit), members) in zip(axes[:, 0], panels.items()):
        for n in members:
            ax.plot(data["t"], data[n], label=n if names else split_quantity_name(n, ("power",), model.node_index)[0])
        ax.set_ylabel(axis_label(quantity, unit))
        ax.legend(fontsize=8, ncol=min(len(members), 4), loc="upper left", bbox_to_anchor=(1.0, 1.0),
                  frameon=False)
        ax.grid(True, alpha=0.3)
        for e in result.events:
            ax.axvline(e.t, color="0.85", lw=0.5, zorder=0)
    axes[len(panels) - 1, 0].set_xlabel("time [s]")
    if extra:
        _convergence_panel(axes[-1, 0], result, road, power_carriers(result, every))
    fig.suptitle(f"{model.network.name} ({result.analysis})")
    fig.tight_layout()
    save_figure(fig, path, dpi)
    plt.close(fig)


def _convergence_panel(ax, result, road, carriers: Sequence[str], share: float = 0.1) -> None:
    """Mean power [W] of the elements that move `share` or more of the largest: the window's
    value with its 95 % interval, and the values from N and N/2 sines (long-run values on a
    linear network, the window means of two runs where it switches)."""
    pairs = {k[:-len(".mean_power")]: v for k, v in road.convergence.items() if k.endswith(".mean_power")}
    top = max((abs(v[0]) for n, v in pairs.items() if n in carriers), default=0.0)
    names = [n for n in carriers if n in pairs and abs(pairs[n][0]) >= share * top > 0]
    y = np.arange(len(names))
    value = np.array([result.mean_power(n) for n in names])
    lo, hi = (np.array([road.mean_power[n][k] for n in names]) for k in (0, 1))
    ax.errorbar(value, y, xerr=[value - lo, hi - value], fmt="o", color="k", capsize=4, label="window, 95 % interval")
    kind = "long run" if road.method == "random phases" else "window"
    if kind == "long run":                  # where it switches the N-sine value is the window's own
        ax.plot([pairs[n][0] for n in names], y + 0.15, "s", color="C0", label=f"{kind}, {road.n_frequencies} sines")
    ax.plot([pairs[n][1] for n in names], y + 0.3, "D", color="C1",
            label=f"{kind}, {max(1, road.n_frequencies // 2)} sines")
    ax.set_yticks(y, names)
    ax.set_ylim(-0.6, len(names) - 0.2)
    ax.set_xlabel(axis_label("mean power", "W"))
    ax.set_title(f"the road on '{road.source}': convergence and 95 % intervals ({road.method})", fontsize="medium")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)
    ax.grid(True, alpha=0.3)


def plot_bode(resp, path: str, f_range=None, marks: Sequence[float] = (), dpi: float | None = None,
              decibels: bool = False) -> None:
    """Bode magnitude (|H| in its unit, or 20 log10 |H| in dB re 1 of that unit) and phase
    [deg] of a response, in the format of `path`'s suffix; `marks` as dashed lines, the poles'
    natural frequencies as dotted ones."""
    plt = _pyplot()
    lo, hi = f_range or resp.default_range()
    f = np.geomspace(lo, hi, 2000)
    h = resp.evaluate(f)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    name, unit = mathtext_name(resp.label), getattr(resp, "unit", "")
    if decibels:
        a1.semilogx(f, 20 * np.log10(np.abs(h)))
        a1.set_ylabel(f"|{name}| [dB re 1 {mathtext_unit(unit)}]" if unit else f"|{name}| [dB]")
    else:
        a1.loglog(f, np.abs(h))
        a1.set_ylabel(axis_label(f"|{name}|", unit))
    a1.grid(True, which="both", alpha=0.3)
    a2.semilogx(f, np.degrees(np.unwrap(np.angle(h))))
    a2.set_ylabel(f"phase of {name} [deg]")
    a2.set_xlabel("frequency [Hz]")
    a2.grid(True, which="both", alpha=0.3)
    for x in marks:
        if lo <= x <= hi and x > 0:
            a1.axvline(x, color="0.6", lw=0.6, ls="--")
            a2.axvline(x, color="0.6", lw=0.6, ls="--")
    import textwrap
    a1.set_title("\n".join(textwrap.wrap(resp.description or resp.label, 90)), fontsize="medium")
    fig.tight_layout()
    save_figure(fig, path, dpi)
    plt.close(fig)


# --- handlers --------------------------------------------------------------------------------------


def plot_sir(sir, path: str, f_range=None, amplitude: float = 1.0, dpi: float | None = None) -> None:
    """The chapter 6 panels: mobility ratio with the verdict bands, velocity and force ratios,
    transmissibility and harvested power."""
    plt = _pyplot()
    lo, hi = f_range or (0.1, 100.0)
    f = np.geomspace(lo, hi, 2000)
    tab = sir.table(f, amplitude)
    fig, ax = plt.subplots(3, 2, figsize=(11, 9), sharex=True)
    panels = [("|(Y_R+Y_I)/Y_S|", r"$|(Y_R+Y_I)/Y_S|$ [1]", ax[0, 0]),
              ("|V_us/V_free|", r"$|V_{us}/V_{free}|$ [1]", ax[0, 1]),
              ("|F_I/F_b|", r"$|F_I/F_b|$ [1]", ax[1, 0]), ("|V_r/V_o|", r"$|V_r/V_o|$ [1]", ax[1, 1]),
              ("P_e [W]", r"harvested power $P_e$ [W]", ax[2, 0]),
              ("|(Y_S+Y_I)/Y_R|", r"$|(Y_S+Y_I)/Y_R|$ [1]", ax[2, 1])]
    for key, text, a in panels:
        a.loglog(f, tab[key])
        a.set_ylabel(text)
        a.grid(True, which="both", alpha=0.3)
    ax[0, 0].axhline(10, color="g", lw=0.8, ls="--")
    ax[0, 0].axhline(0.1, color="r", lw=0.8, ls="--")
    for a in ax[-1]:
        a.set_xlabel("frequency [Hz]")
    fig.suptitle(f"source / isolator / receiver: {sir.full.network.name}")
    fig.tight_layout()
    save_figure(fig, path, dpi)
    plt.close(fig)
