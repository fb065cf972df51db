"""Plots and numbers of docs/vehicles.md: the shipped half car and full car.

    python docs/make_vehicle_plots.py          # writes docs/img/vehicle_*.png, prints the numbers

Everything comes from models/half_car_mmr.yaml and models/full_car_mmr.yaml through the public
API (the calls a user makes).
"""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import regshock_net as rn  # noqa: E402
from regshock_net.core import road_tracks as rt  # noqa: E402
from regshock_net.io.plotting import save_figure  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
HALF, FULL = ROOT / "models" / "half_car_mmr.yaml", ROOT / "models" / "full_car_mmr.yaml"
IMG = ROOT / "docs" / "img"


def static_loads(net: rn.Network) -> dict[str, float]:
    return {str(k).split(".")[0]: v for k, v in net.environment().items() if str(k).endswith(".static_load")}


def half_car() -> None:
    nl = rn.load_netlist(HALF)
    net, a = nl.network, nl.analyses[0]
    loads = static_loads(net)
    res = rn.simulate(net, a.t_end, average_from=a.average_from)
    t = np.linspace(0.0, a.t_end, 3001)
    s = res.series(["r_f.x", "r_r.x", "body_f.x", "body_r.x", "wheel_f.x", "wheel_r.x", "tyre_f.flow",
                    "tyre_r.flow"], t)
    road = {c: net.elements[f"road_{c}"].waveform for c in "fr"}
    height = {c: road[c](t) for c in "fr"}
    lag = (nl.parameters["a"] + nl.parameters["b"]) / nl.parameters["V"]
    print(f"half car: static loads {', '.join(f'{k} {v:.2f} N' for k, v in loads.items())}; "
          f"rear road - front road delayed by {lag:.4f} s: {np.max(np.abs(height['r'] - road['f'](t - lag))):.1e} m")
    print(f"  window [{res.window.t0:g}, {res.window.t1:g}] s: energy balance residual "
          f"{res.energy_balance_residual:.2e}; "
          + ", ".join(f"{e} {res.mean_power(e):.2f} W" for e in ("electrical_f", "electrical_r", "mechanical_f",
                                                                 "mechanical_r", "road_f", "road_r")))
    flights = [(e.t, e.element, e.state) for e in res.events if e.element.startswith("tyre")]
    print(f"  tyre events: {len(flights)}; first: " + ", ".join(f"{x[1]} {x[2]} {x[0]:.3f} s" for x in flights[:4]))
    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    ax[0].plot(t, 1e3 * height["f"], label="front road z_f(t)")
    ax[0].plot(t, 1e3 * height["r"], label=f"rear road = z_f(t - {lag:.3f} s)")
    ax[0].set_ylabel("road height [mm]")
    for c, name in (("f", "front"), ("r", "rear")):
        ax[1].plot(t, 1e3 * (s[f"body_{c}.x"] - s[f"wheel_{c}.x"]), label=f"{name} suspension travel")
        ax[2].plot(t, 1e-3 * (loads[f"tyre_{c}"] + s[f"tyre_{c}.flow"]), label=f"{name} tyre load")
    ax[1].axhline(-1e3 * nl.parameters["stroke"], color="k", lw=0.6, ls="--", label="bump / rebound stop")
    ax[1].axhline(1e3 * nl.parameters["stroke"], color="k", lw=0.6, ls="--")
    ax[1].set_ylabel("body - wheel [mm]")
    ax[2].axhline(0.0, color="k", lw=0.6)
    ax[2].set_ylabel("tyre load [kN]")
    ax[2].set_xlabel("t [s]")
    for x in ax:
        x.legend(loc="upper right", fontsize=8)
        x.grid(alpha=0.3)
    ax[0].set_title("half car with two MMR absorbers, class C road at 20 m/s")
    fig.tight_layout()
    save_figure(fig, IMG / "vehicle_half_car.png")


def full_car() -> None:
    nl = rn.load_netlist(FULL)
    net, a, p = nl.network, nl.analyses[0], nl.parameters
    print("full car: static loads " + ", ".join(f"{k} {v:.2f} N" for k, v in static_loads(net).items()))
    left, right = net.elements["road_fl"].waveform, net.elements["road_fr"].waveform
    n = left.spatial_frequencies()
    ratio = rt.co_spectrum_ratio(left, right)
    grid = np.geomspace(0.011, 2.83, 400)
    gamma = rt.track_coherence("isotropic", grid, p["w_t"])
    model = rt.track_coherence("isotropic", n, p["w_t"])
    print(f"  coherence per sine against the model: {np.max(np.abs(ratio - model)):.1e}")
    res = rn.simulate(net, a.t_end, average_from=a.average_from)
    print(f"  window [{res.window.t0:g}, {res.window.t1:g}] s: energy balance residual "
          f"{res.energy_balance_residual:.2e}; electrical "
          + ", ".join(f"{c} {res.mean_power('electrical_' + c):.2f} W" for c in ("fl", "fr", "rl", "rr"))
          + f"; clutch events {sum(1 for e in res.events if e.element.startswith('rectifier'))}")
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].semilogx(grid, gamma, label=f"isotropic model, B = {p['w_t']:g} m: x K1(x), x = 2 pi n B")
    ax[0].semilogx(n, ratio, "o", ms=3, label="full car's sines: cos(phi_right - phi_left)")
    ax[0].set_xlabel("spatial frequency n [cycles/m]")
    ax[0].set_ylabel("coherence (co-spectrum / PSD)")
    ax[0].legend(fontsize=8)
    ax[0].grid(alpha=0.3)
    t = np.linspace(0.0, 10.0, 2001)
    ax[1].plot(t, 1e3 * left(t), label="left track")
    ax[1].plot(t, 1e3 * right(t), label="right track")
    ax[1].set_xlabel("t [s]")
    ax[1].set_ylabel("road height [mm]")
    ax[1].legend(fontsize=8)
    ax[1].grid(alpha=0.3)
    ax[1].set_title(f"two tracks, class C at {p['V']:g} m/s ({len(n)} sines)")
    fig.tight_layout()
    save_figure(fig, IMG / "vehicle_tracks.png")


if __name__ == "__main__":
    half_car()
    full_car()
    print(f"(gamma at n B = 0.25: {float(rt.track_coherence('isotropic', [0.25], 1.0)[0]):.4f}; "
          f"at n = 0.1 cycles/m, B = 1.5 m: {float(rt.track_coherence('isotropic', [0.1], 1.5)[0]):.4f}; "
          f"pi = {math.pi:.4f})")
