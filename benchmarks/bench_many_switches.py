"""How the cost of a switched run grows with the number of switches (issue 8, item 3).

- n independent half-wave branches (source, 1 ohm, diode v_f 0.3 V, 1 mF || R_L) on one
  ideal 10 V, 50 Hz source, two periods (0.04 s), n = 1, 5, 10, 20, 50 (--max-n);
- one full bridge against four bridges (16 diodes) on one source, each with its own
  smoothing capacitor and load, 0.04 s.

Each run is cold (a fresh Model: every mode visited is reduced) and the best of --repeats.
Printed: seconds, the ratio to the single case, events, modes visited, and the time the mode
selection itself took (the LCP pivoting), to separate it from reduction and propagation.
Usage: python benchmarks/bench_many_switches.py [--max-n 50] [--repeats 1]
"""
from __future__ import annotations

import argparse
import os
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import regshock_net as rn                                  # noqa: E402
from regshock_net.sim import switching                    # noqa: E402

SOURCE = ("  - {name: src, type: voltage_source, nodes: [a, ground], "
          "waveform: {shape: sine, amplitude: 10, frequency: 50}}")


def half_waves(n: int) -> str:
    lines = ["regshock: 1", f"name: half-waves-{n}", "elements:", SOURCE]
    for k in range(n):
        lines += [f"  - {{name: rs{k}, type: resistor, nodes: [a, b{k}], R: 1}}",
                  f"  - {{name: d{k}, type: diode, nodes: [b{k}, o{k}], v_f: 0.3}}",
                  f"  - {{name: cap{k}, type: capacitor, nodes: [o{k}, ground], C: 1 mF}}",
                  f"  - {{name: load{k}, type: resistor, nodes: [o{k}, ground], R: {10 + 3 * k}}}"]
    return "\n".join(lines) + "\n"


def bridges(n: int) -> str:
    lines = ["regshock: 1", f"name: bridges-{n}", "elements:", SOURCE]
    for k in range(n):
        lines += [f"  - {{name: rs{k}, type: resistor, nodes: [a, p{k}], R: 0.5}}",
                  f"  - {{name: br{k}, type: bridge_rectifier, nodes: [p{k}, ground, dc{k}, n{k}], v_f: 0.35}}",
                  f"  - {{name: cap{k}, type: capacitor, nodes: [dc{k}, n{k}], C: 2 mF}}",
                  f"  - {{name: load{k}, type: resistor, nodes: [dc{k}, n{k}], R: {5 + k}}}"]
    return "\n".join(lines) + "\n"


def measure(text: str, repeats: int) -> dict:
    best = None
    for _ in range(repeats):
        net = rn.loads_netlist(text).network
        selection = [0.0]
        original = switching.SwitchingLogic.transition

        def timed(self, *a, **k):
            t0 = time.perf_counter()
            try:
                return original(self, *a, **k)
            finally:
                selection[0] += time.perf_counter() - t0
        switching.SwitchingLogic.transition = timed
        try:
            t0 = time.perf_counter()
            model = rn.Model(net)
            r = rn.simulate(model, 0.04)
            wall = time.perf_counter() - t0
        finally:
            switching.SwitchingLogic.transition = original
        row = {"s": wall, "events": len(r.events), "modes": len(model._systems), "selection_s": selection[0],
               "fallbacks": switching.switching_logic(model).fallbacks}
        if best is None or wall < best["s"]:
            best = row
    return best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-n", type=int, default=50)
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args()
    measure(half_waves(1), 1)                                 # imports and caches warm
    print(f"{'case':<24} {'switches':>8} {'time [s]':>9} {'ratio':>7} {'events':>7} {'modes':>6} "
          f"{'selection [s]':>13} {'fallbacks':>9}")
    base = None
    for n in [n for n in (1, 5, 10, 20, 50) if n <= args.max_n]:
        row = measure(half_waves(n), args.repeats)
        base = base or row["s"]
        print(f"{'half-wave branches':<24} {n:>8} {row['s']:>9.3f} {row['s'] / base:>7.1f} {row['events']:>7} "
              f"{row['modes']:>6} {row['selection_s']:>13.3f} {row['fallbacks']:>9}")
    one = measure(bridges(1), args.repeats)
    four = measure(bridges(4), args.repeats)
    for n, row in ((1, one), (4, four)):
        print(f"{'full bridges':<24} {4 * n:>8} {row['s']:>9.3f} {row['s'] / one['s']:>7.1f} {row['events']:>7} "
              f"{row['modes']:>6} {row['selection_s']:>13.3f} {row['fallbacks']:>9}")
    print("targets (issue 8): 50 branches ~50x one; four bridges ~ a few single bridges")
    return 0


if __name__ == "__main__":
    sys.exit(main())
