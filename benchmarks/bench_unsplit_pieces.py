"""Pieces where the split form cancels, taken unsplit (sim/unsplit_pieces.py): what the check
costs where it is not needed, and what it buys where it is. Both in one process, in turn, the
check on (now) and off (``state_cancels`` and ``moment_cancels`` patched to False: the split
form everywhere, as before):

  road      the 2-DOF MMR car (models/quarter_car_2dof_mmr.yaml) on its K-sine road, 5 s from
            rest, warm, mean over [2.5, 5] s: CPU time now / off (best of --repeats, and the
            median of the paired ratios), the largest event-instant difference and the mean
            electrical power's relative difference
  resonance the mass on a spring driven at 0.96 of its natural frequency from rest (the lead's
            defect): m1's window energy against 1/2 m v(T)^2 from the closed form in mpmath,
            and the run's energy balance residual, at T = 1 ms, 10 ms, 1 s

Times are CPU time of this process (time.process_time).

    python benchmarks/bench_unsplit_pieces.py [--sines 100] [--repeats 9]
"""
from __future__ import annotations

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import time  # noqa: E402
from contextlib import contextmanager  # noqa: E402
from pathlib import Path  # noqa: E402

import mpmath as mp  # noqa: E402
import numpy as np  # noqa: E402

import regshock_net as rn  # noqa: E402
from regshock_net.components import ForceSource, Mass, Spring  # noqa: E402
from regshock_net.sim import propagator  # noqa: E402

MODEL = Path(__file__).resolve().parent.parent / "models" / "quarter_car_2dof_mmr.yaml"


@contextmanager
def split_only():
    """The split form everywhere (no piece redone unsplit)."""
    saved = propagator.state_cancels, propagator.moment_cancels
    propagator.state_cancels = propagator.moment_cancels = lambda *args: False
    try:
        yield
    finally:
        propagator.state_cancels, propagator.moment_cancels = saved


@contextmanager
def as_now():
    yield


def road(n_sines: int, repeats: int) -> None:
    text = MODEL.read_text().replace("n_frequencies: 100", f"n_frequencies: {n_sines}")
    model = rn.Model(rn.loads_netlist(text).network)
    rn.simulate(model, 0.3)                                  # reduce the modes, fill the caches
    times: dict[str, list[float]] = {"now": [], "off": []}
    runs = {}
    for _ in range(repeats):
        for name, ctx in (("now", as_now), ("off", split_only)):
            with ctx():
                t0 = time.process_time()
                runs[name] = rn.simulate(model, 5.0, average_from=2.5)
                times[name].append(time.process_time() - t0)
    now, off = runs["now"], runs["off"]
    same = [(e.element, e.state) for e in now.events] == [(e.element, e.state) for e in off.events]
    dt = max((abs(a.t - b.t) for a, b in zip(now.events, off.events)), default=0.0) if same else np.inf
    dp = abs(now.mean_power("electrical") / off.mean_power("electrical") - 1)
    ratio = np.median(np.array(times["now"]) / np.array(times["off"]))
    print(f"road K={n_sines}: {len(now.events)} events, now {min(times['now']) * 1e3:.1f} ms, split only "
          f"{min(times['off']) * 1e3:.1f} ms, best/best {min(times['now']) / min(times['off']):.3f}, "
          f"median pair {ratio:.3f}; max |dt_event| {dt:.1e} s, P_e rel. diff {dp:.1e}")


def resonance() -> None:
    m, k, A = 5.8921609320195305, 10.0, 13.108061150913091
    net = rn.Network()
    net.add(Mass("m1", ["x1"], m=m), Spring("k1", ["x1", "ground"], k=k),
            ForceSource("f", ["x1", "ground"], waveform=rn.Sine(A, 0.2)))
    model = rn.Model(net)
    mp.mp.dps = 40
    (w,) = model.exo.omegas
    a, b, w = mp.mpf(1.0 / m), mp.mpf(A / m), mp.mpf(float(w))
    wn, c = mp.sqrt(a * k), b / (a * k - w ** 2)
    for T in (1e-3, 1e-2, 1.0):
        v = c * w * (mp.cos(w * T) - mp.cos(wn * T))
        row = []
        for ctx in (split_only, as_now):
            with ctx():
                r = rn.simulate(model, t_end=T)
            row.append((float(abs(r.element_energies()["m1"] / (m * v * v / 2) - 1)), r.energy_balance_residual))
        print(f"resonance T={T:g} s: m1 energy rel. error split only {row[0][0]:.1e} (balance {row[0][1]:.1e}), "
              f"now {row[1][0]:.1e} (balance {row[1][1]:.1e})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sines", default="100")
    ap.add_argument("--repeats", type=int, default=9)
    args = ap.parse_args()
    resonance()
    for k in args.sines.split(","):
        road(int(k), args.repeats)


if __name__ == "__main__":
    main()
