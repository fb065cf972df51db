"""Comfort at the cost of its simulation (issue 22, item 3): `regshock comfort
models/quarter_car_2dof_mmr.yaml --node body` (the 2-DOF MMR car on its 100-sine ISO 8608 road,
20 s, window [10, 20] s) against `regshock simulate` of the same netlist, both whole processes,
taken in turn repeat after repeat (each one's best); and in one process, simulate plus
`comfort_report` against simulate alone, each repeat on a fresh Model, CPU time, on the numpy
path and (where numba is installed) the compiled path. Accuracy: the report's Wk mean square
against the whole augmented state's second moment per piece (``Piece.P``, the implementation
before issue 22). Under each path's row, the report's Taylor parts alone (the
peaks of acceleration and jerk in one pass, the Wk VDV's power integrals; compiled in
``compiled_taylor`` on the numba path), CPU, best of the repeats on fresh runs.

    python benchmarks/bench_comfort.py [--repeats 3] [--quick]
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import regshock_net as rn
from regshock_net.analyses.comfort import comfort_report
from regshock_net.sim import kernels
from regshock_net.analyses.exact_signals import mean_square, signal_cache
from regshock_net.analyses.weighting import weighting_filter

HERE = Path(__file__).resolve().parent
MODEL = HERE.parent / "models" / "quarter_car_2dof_mmr.yaml"
REGSHOCK = [sys.executable, "-m", "regshock_net"]


def in_process(repeats: int, t_end: float, path: str = "numpy") -> tuple[float, float, float]:
    """(best simulate [s], best simulate + comfort_report [s], Wk rel. diff against Piece.P) on
    kernel path `path`, CPU time."""
    net = rn.load_netlist(MODEL).network
    kernels.use(path)
    comfort_report(rn.simulate(rn.Model(net), 1.0), "body")            # numba's code loaded, if compiled
    t_sim = t_all = float("inf")
    result = None
    for _ in range(repeats):
        model = rn.Model(net)
        t0 = time.process_time()
        result = rn.simulate(model, t_end, average_from=t_end / 2)
        t1 = time.process_time()
        comfort_report(result, "body")
        t2 = time.process_time()
        t_sim, t_all = min(t_sim, t1 - t0), min(t_all, t2 - t0)
    kernels.use(None)
    sig = signal_cache(result).filtered_acceleration("body", "Wk", weighting_filter("Wk"))
    whole = sum(float(row @ p.P @ row) for p, row in sig) / sum(p.T for p, _ in sig)
    return t_sim, t_all, abs(mean_square(sig) - whole) / whole


def moment_parts(repeats: int, t_end: float, path: str) -> float:
    """Best CPU [s] of the report's exact mean squares and filters on kernel path `path` (the
    acceleration and jerk in one pass, Wk and Wd carried in one sweep, their mean squares in
    one pass: ``SignalCache.prefetch_mean_squares``, ``filtered_accelerations``), each repeat on
    a fresh cache of one run."""
    from regshock_net.analyses.comfort import _derivative
    kernels.use(path)
    result = rn.simulate(rn.Model(rn.load_netlist(MODEL).network), t_end, average_from=t_end / 2)
    comfort_report(result, "body")
    best = float("inf")
    for _ in range(repeats):
        result._signal_cache = None
        t0 = time.process_time()
        cache = signal_cache(result)
        cache.prefetch_mean_squares([_derivative(result, "body", k) for k in (1, 2)])
        weighted = cache.filtered_accelerations("body", {w: weighting_filter(w) for w in ("Wk", "Wd")})
        cache.prefetch_mean_squares(list(weighted.values()))
        best = min(best, time.process_time() - t0)
    kernels.use(None)
    return best


def taylor_parts(repeats: int, t_end: float, path: str) -> tuple[float, float]:
    """(best CPU [s] of the acceleration's and jerk's peaks in one pass, of the Wk signal's VDV
    power integrals) on kernel path `path`, each repeat on a fresh run (the report's Taylor parts)."""
    from regshock_net.analyses.comfort import _derivative, _weighted
    from regshock_net.analyses.exact_signals import peaks, power_integrals
    net = rn.load_netlist(MODEL).network
    kernels.use(path)
    best = [float("inf")] * 2
    for _ in range(repeats):
        result = rn.simulate(rn.Model(net), t_end, average_from=t_end / 2)
        derivs, wk = [_derivative(result, "body", k) for k in (1, 2)], _weighted(result, "body", "Wk")
        t0 = time.process_time()
        peaks(derivs)
        t1 = time.process_time()
        power_integrals(wk)
        t2 = time.process_time()
        best = [min(best[0], t1 - t0), min(best[1], t2 - t1)]
    kernels.use(None)
    return best[0], best[1]


def processes(repeats: int, t_end: float) -> tuple[float, float]:
    """(best `regshock simulate --json`, best `regshock comfort --node body --json`) [s]."""
    flags = ["--t-end", str(t_end), "--average-from", str(t_end / 2), "--json"]
    cmds = {"simulate": REGSHOCK + ["simulate", str(MODEL)] + flags,
            "comfort": REGSHOCK + ["comfort", str(MODEL), "--node", "body"] + flags}
    best = {k: float("inf") for k in cmds}
    env = {**os.environ, "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS", "1")}
    for _ in range(repeats):
        for name, cmd in cmds.items():
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True, env=env, cwd=HERE.parent)
            best[name] = min(best[name], time.perf_counter() - t0)
    return best["simulate"], best["comfort"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="a 6 s run instead of 20 s, 2 repeats")
    args = ap.parse_args()
    t_end, repeats = (6.0, 2) if args.quick else (20.0, args.repeats)
    ratios = {}
    for path in ("numpy", "numba") if kernels.numba_available() else ("numpy",):
        t_sim, t_all, err = in_process(repeats, t_end, path)
        ratios[path] = t_all / t_sim
        print(f"in one process, {path} path: simulate {t_sim:.2f} s, simulate + comfort_report {t_all:.2f} s "
              f"(CPU), ratio {t_all / t_sim:.2f}")
        t_peaks, t_vdv = taylor_parts(repeats, t_end, path)
        print(f"  its Taylor parts, {path} path: peaks of acceleration and jerk {1e3 * t_peaks:.1f} ms, VDV "
              f"{1e3 * t_vdv:.1f} ms (CPU), together {1e3 * (t_peaks + t_vdv):.1f} ms")
    for path in ratios:
        print(f"{path} path: the report's exact mean squares and filters {1e3 * moment_parts(repeats, t_end, path):.1f} ms "
              f"(CPU)")
    p_sim, p_comfort = processes(repeats, t_end)
    print(f"processes: regshock simulate {p_sim:.2f} s, regshock comfort {p_comfort:.2f} s")
    compiled = f"{ratios['numba']:.2f}" if "numba" in ratios else "n/a"
    print(f"ratio {p_comfort / p_sim:.2f} in-process {ratios['numpy']:.2f} compiled {compiled} target 2 Wk mean "
          f"square vs whole-state Van Loan rel. diff {err:.1e}")


if __name__ == "__main__":
    main()
