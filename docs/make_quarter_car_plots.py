"""Plots and numbers of docs/quarter_car_source.md: thesis section 6.2 (source, isolator and
receiver of the Table 6-1 quarter car) worked through with regshock_net.sir.

    python docs/make_quarter_car_plots.py          # writes docs/img/qc_*.png, prints the numbers

Everything comes from models/quarter_car_2dof.yaml through the public API (the same calls a
user makes); nothing is typed in except the thesis's own numbers it is compared with.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import regshock_net as rn  # noqa: E402
from regshock_net.io.plotting import save_figure  # noqa: E402
from regshock_net.analyses.sir import SourceIsolatorReceiver  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "quarter_car_2dof.yaml"
IMG = ROOT / "docs" / "img"
ISOLATOR = "suspension,damper,inerter"
F = np.geomspace(0.1, 100.0, 3000)


def car(b: float | None = 500.0, c: float | None = 980.0) -> SourceIsolatorReceiver:
    """The Table 6-1 car; b = None leaves the inerter out, c = None the damper."""
    overrides, omit = {}, []
    if b is None:
        omit.append("inerter")
    else:
        overrides["b"] = b
    if c is None:
        omit.append("damper")
    else:
        overrides["c"] = c
    return SourceIsolatorReceiver(rn.load_netlist(MODEL, overrides), ISOLATOR, omit=",".join(omit) or None)


def save(fig, name: str) -> None:
    path = IMG / name
    save_figure(fig, path)
    plt.close(fig)


def label(b, c=980.0):
    s = "no inerter" if b is None else f"b = {b:g} kg"
    return s + ("" if c == 980.0 else (", undamped" if c is None else f", c = {c:g}"))


def loglog(ax, x, y, **kw):
    ax.loglog(x, y, **kw)
    ax.grid(True, which="both", alpha=0.3)


def slope(fn, f1=100.0, f2=1000.0) -> float:
    return math.log(abs(np.asarray(fn(f2))[()]) / abs(np.asarray(fn(f1))[()])) / math.log(f2 / f1)


def peaks(f, y, sign=1):
    y = sign * np.asarray(y)
    i = np.nonzero((y[1:-1] > y[:-2]) & (y[1:-1] > y[2:]))[0] + 1
    return f[i]


def main() -> None:
    IMG.mkdir(parents=True, exist_ok=True)
    base = car()
    out = sys.stdout

    def say(line=""):
        out.write(line + "\n")

    # --- mobilities -------------------------------------------------------------------------
    say("## Mobilities (b = 500 kg, c = 980 N s/m)\n")
    for name in ("Y_S", "Y_I", "Y_R"):
        r = getattr(base, name)
        say(f"- {name}(s) = {r.text()}  ->  `{r.latex()}`")
    say()

    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for name, r in (("|Y_S|", base.Y_S), ("|Y_I|", base.Y_I), ("|Y_R|", base.Y_R)):
        loglog(ax[0], F, np.abs(r.evaluate(F)), label=name)
    loglog(ax[0], F, np.abs(base.Y_S.evaluate(F) + base.Y_I.evaluate(F) + base.Y_R.evaluate(F)), ls="--",
           label="|Y_S + Y_I + Y_R| (Fig 6-10)")
    ax[0].set_ylabel("mobility [m/(N s)]")
    ax[0].legend(fontsize=8)
    loglog(ax[1], F, np.abs(base.Y_S.evaluate(F) / base.Y_R.evaluate(F)), label="|Y_S / Y_R| (Fig 6-9)")
    loglog(ax[1], F, np.abs(base.free_transmissibility.evaluate(F)), label="|T| = |V_free / V_o| (Fig 6-7)")
    ax[1].legend(fontsize=8)
    for a in ax:
        a.set_xlabel("f [Hz]")
    fig.suptitle("Table 6-1 car, b = 500 kg: source, isolator and receiver mobilities")
    fig.tight_layout()
    save(fig, "qc_mobilities.png")

    # --- Figure 6-5: source characteristic --------------------------------------------------------
    cases = [(500.0, None), (None, 980.0), (500.0, 980.0)]
    style = {(500.0, None): dict(color="0.6", lw=0.8, ls="--"), (None, 980.0): dict(color="C2"),
             (500.0, 980.0): dict(color="C0", lw=1.8)}
    fig, ax = plt.subplots(3, 1, figsize=(8, 10), sharex=True)
    for b, c in cases:
        s = car(b, c)
        loglog(ax[0], F, np.abs(s.load_ratio.evaluate(F)), label=label(b, c), **style[(b, c)])
        loglog(ax[1], F, np.abs(s.velocity_ratio.evaluate(F)), label=label(b, c), **style[(b, c)])
        loglog(ax[2], F, np.abs(s.force_ratio.evaluate(F)), label=label(b, c), **style[(b, c)])
    ax[0].axhline(10, color="g", lw=0.8, ls="--")
    ax[0].axhline(0.1, color="r", lw=0.8, ls="--")
    ax[0].text(0.12, 14, "velocity source (>= 10)", color="g", fontsize=8)
    ax[0].text(0.12, 0.05, "force source (<= 0.1)", color="r", fontsize=8)
    v = base.verdict(F)
    for a in ax:
        for kind, color in (("velocity", "g"), ("force", "r")):
            m = v == kind
            a.fill_between(F, 0, 1, where=m, color=color, alpha=0.06, transform=a.get_xaxis_transform())
    ax[0].set_ylabel("|(Y_R + Y_I) / Y_S|")
    ax[1].set_ylabel("|V_us / V_free|")
    ax[2].set_ylabel("|F_I / F_b|")
    ax[2].set_xlabel("f [Hz]")
    ax[0].legend(fontsize=8)
    fig.suptitle("Figure 6-5: source characteristic (shading: verdict for b = 500 kg, c = 980)")
    fig.tight_layout()
    save(fig, "qc_fig6_5_source.png")

    say("## Source characteristic (Figure 6-5)\n")
    for b, c in [(500.0, 980.0), (500.0, None), (None, 980.0)]:
        s = car(b, c)
        xs = {lvl: ", ".join(f"{x:.4g}" for x in s.crossover_hz(lvl)) or "never" for lvl in (10.0, 1.0, 0.1)}
        say(f"- {label(b, c)}: ratio = 10 at {xs[10.0]} Hz; = 1 at {xs[1.0]} Hz; = 0.1 at {xs[0.1]} Hz; "
            f"|ratio| at 1 kHz = {abs(s.load_ratio.evaluate(1e3)):.4g}")
    say(f"- |V_us/V_free| at 0.7 Hz (b = 500, c = 980): {abs(base.velocity_ratio.evaluate(0.7)):.4f}")
    say(f"- source natural frequency sqrt(k_t/m_us)/2pi = {abs(base.Y_S.poles_hz()[0]):.4f} Hz (pole of Y_S)")
    say()

    # --- Figure 6-8 and the resonances --------------------------------------------------------------
    bs = [None, 200.0, 500.0, 1000.0]
    fig, ax = plt.subplots(2, 1, figsize=(8, 8), sharex=True)
    for b in bs:
        s = car(b)
        loglog(ax[0], F, np.abs(s.isolation_ratio.evaluate(F)), label=label(b))
        loglog(ax[1], F, np.abs(s.transmissibility.evaluate(F)), label=label(b))
    ax[0].set_ylabel("|(Y_S + Y_I) / Y_R|")
    ax[1].set_ylabel("|V_r / V_o|")
    ax[1].set_xlabel("f [Hz]")
    ax[0].legend(fontsize=8)
    fig.suptitle("Figure 6-8: mobility ratio and transmissibility (c = 980 N s/m)")
    fig.tight_layout()
    save(fig, "qc_fig6_8_transmissibility.png")

    say("## Transmissibility (Figure 6-8)\n")
    say("| isolator | resonances of abs(V_r/V_o) [Hz] | dips [Hz] | isolator natural frequency [Hz] | slope 100-1000 Hz |")
    say("| --- | --- | --- | --- | --- |")
    rows = [(500.0, 980.0), (500.0, 98.0), (500.0, None), (None, 980.0), (None, 98.0), (None, None),
            (200.0, 980.0), (1000.0, 980.0)]
    for b, c in rows:
        s = car(b, c)
        tr = s.transmissibility
        res = ", ".join(f"{x:.4g}" for x in tr.resonances_hz((0.05, 100)))
        dips = ", ".join(f"{x:.4g}" for x in tr.antiresonances_hz((0.05, 100))) or "-"
        fi = f"{math.sqrt(16e3 / b) / (2 * math.pi):.4g}" if b else "-"
        say(f"| {label(b, c)} | {res} | {dips} | {fi} | {slope(tr.evaluate):+.3f} (12-20 Hz: "
            f"{slope(tr.evaluate, 12, 20):+.2f}) |")
    say(f"\neq 6-25 omega_p = sqrt(k_s/(m_s+b)): {math.sqrt(16e3 / 740) / (2 * math.pi):.4f} Hz (b = 500), "
        f"{math.sqrt(16e3 / 240) / (2 * math.pi):.4f} Hz (no inerter)\n")

    # --- Figure 6-11: harvested power ---------------------------------------------------------------
    fig, ax = plt.subplots(figsize=(8, 5))
    say("## Harvested power, eq 6-30, V = 1 m/s (Figure 6-11)\n")
    say("| isolator | peaks [Hz] | peak power [W] | slope 100-1000 Hz |")
    say("| --- | --- | --- | --- |")
    for b in bs:
        s = car(b)
        p = s.harvested_power(F)
        loglog(ax, F, p, label=label(b))
        ff = np.geomspace(0.05, 100, 40001)
        pp = s.harvested_power(ff)
        i = np.nonzero((pp[1:-1] > pp[:-2]) & (pp[1:-1] > pp[2:]))[0] + 1
        local = ", ".join(f"{slope(s.harvested_power, a, z):+.2f} ({a:g}-{z:g} Hz)" for a, z in ((12, 20), (20, 40)))
        say(f"| {label(b)} | {', '.join(f'{x:.4g}' for x in ff[i])} | {', '.join(f'{x:.4g}' for x in pp[i])} | "
            f"{slope(s.harvested_power):+.3f}; local {local} |")
    ref_f = np.array([20.0, 100.0])
    for k, ls in ((4, ":"), (6, "-.")):
        ax.loglog(ref_f, 1e2 * (ref_f / 20.0) ** (-k), color="k", ls=ls, lw=0.8, label=f"slope w^-{k}")
    ax.set_xlabel("f [Hz]")
    ax.set_ylabel("P_e [W] (V_o = 1 m/s peak)")
    ax.legend(fontsize=8)
    ax.set_title("Figure 6-11: harvested power, eq 6-30 (c_e = c = 980 N s/m)")
    fig.tight_layout()
    save(fig, "qc_fig6_11_power.png")
    say()


if __name__ == "__main__":
    main()
