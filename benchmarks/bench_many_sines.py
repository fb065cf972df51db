"""Many sines (issue 10, item 3): the quarter car with MMR (models/quarter_car_mmr.yaml) on an
iso8608 class C road at 20 m/s, 20 s from rest, with 200 sines against the same run with 10.
The run with fewer sines is the baseline measured in the same process, both on the numpy path
(``kernels.use("numpy")``: under the default `auto` a run may turn compiled part-way, after
AUTO_EVENTS events in the process, and pay numba's import, or a first compile, inside the timed
run; bench_road_scipy.py times both paths). Accuracy: the 200-sine
run's mean electrical power against a run with the sines kept inside the mode's exponential
(the monolithic expm path, forced by marking every sine resonant), over a shorter window.

    python benchmarks/bench_many_sines.py [--t-end 20] [--quick]
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import regshock_net as rn
from regshock_net.sim import kernels, propagator

HERE = Path(__file__).resolve().parent
TEXT = (HERE.parent / "models" / "quarter_car_mmr.yaml").read_text().replace(
    "waveform: {shape: sine, amplitude: X, frequency: f}",
    "waveform: {shape: iso8608, road_class: C, speed: 20, n_frequencies: NF}")


def model(nf: int) -> rn.Model:
    return rn.Model(rn.loads_netlist(TEXT.replace("NF", str(nf))).network)


def timed(nf: int, t_end: float) -> tuple[float, float, int]:
    m = model(nf)
    rn.simulate(m, 0.2)                                    # reduce the modes once
    t0 = time.perf_counter()
    r = rn.simulate(m, t_end)
    return time.perf_counter() - t0, r.mean_power("electrical"), len(r.events)


def accuracy(nf: int, t_end: float) -> float:
    """Relative difference of the split propagation from the monolithic exponential."""
    split = rn.simulate(model(nf), t_end).mean_power("electrical")
    saved = propagator.RESONANCE_COND
    propagator.RESONANCE_COND = 0.0                        # every sine stays in the core
    try:
        whole = rn.simulate(model(nf), t_end).mean_power("electrical")
    finally:
        propagator.RESONANCE_COND = saved
    return abs(split - whole) / abs(whole)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=20.0)
    ap.add_argument("--quick", action="store_true", help="5 s instead of 20 s")
    args = ap.parse_args()
    t_end = 5.0 if args.quick else args.t_end
    kernels.use("numpy")
    t10, p10, e10 = timed(10, t_end)
    t200, p200, e200 = timed(200, t_end)
    err = accuracy(40, 1.0)
    print(f"10 sines: {t10:.2f} s ({e10} events, P_e {p10:.6g} W); 200 sines: {t200:.2f} s ({e200} events, "
          f"P_e {p200:.6g} W)")
    print(f"ratio {t200 / t10:.2f} target 20 split vs monolithic P_e rel. diff {err:.1e} (40 sines, 1 s)")


if __name__ == "__main__":
    main()
