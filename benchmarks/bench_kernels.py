"""The compiled kernels (issue 22, item 2; ``regshock_net[fast]``): the same warm runs on the
numpy path and on the numba path, in turn in one process, against scipy's event loops:

- the torque MMR rig (Table 3-5, c_e = 1, 10 s, 399 events) against the hand-written DOP853
  event loop of bench_mmr_torque.py (the compiled per-event loop, ``sim/compiled_loop.py``)
                                                                             target >= 50x scipy
- the 2-DOF MMR car on its 100-sine road (models/quarter_car_2dof_mmr.yaml, 20 s) against the
  scipy event loop of bench_road_scipy.py where that file exists            target >= 20x scipy

Times are CPU seconds (time.process_time), the best of the repeats, taken in turn.
Accuracy: the largest difference of the event instants and the relative difference of the mean
electrical power between the two paths (and against scipy). numba's first compile is not timed
(a warm-up run); it is reported on its own (a fresh process would load it from the disk cache).

With --auto, what `auto`'s threshold (kernels.AUTO_EVENTS) rests on, in a fresh process: a
warm numpy run of the rig, then `import numba`, then the first compiled run against a warm one
(the load of the cached compiled code), the saving per event, and the events that repay both.

    python benchmarks/bench_kernels.py [--repeats 3] [--quick] [--auto]
"""
from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import bench_mmr_torque as torque                  # noqa: E402
import regshock_net as rn                          # noqa: E402
from regshock_net.sim import kernels               # noqa: E402


def torque_model() -> rn.Model:
    nl = rn.load_netlist(HERE.parent / "models" / "mmr_rig_torque.yaml",
                         {"T0": torque.T0, "f": torque.F, "J_2": torque.J2, "c_m": torque.CM, "J_g": torque.JG,
                          "c_e": torque.CE})
    return rn.Model(nl.network)


def car_model() -> rn.Model:
    return rn.Model(rn.load_netlist(HERE.parent / "models" / "quarter_car_2dof_mmr.yaml").network)


def paths(model: rn.Model, t_end: float, t_avg: float, repeats: int) -> dict:
    """Best time [s] and the run on each path, taken in turn."""
    best, runs = {"numpy": np.inf, "numba": np.inf}, {}
    for path in best:                               # reduce the modes; compile or load numba's code
        kernels.use(path)
        rn.simulate(model, min(t_end, 1.0))
    for _ in range(repeats):
        for path in best:
            kernels.use(path)
            t0 = time.process_time()                # CPU time: the machine is shared
            runs[path] = rn.simulate(model, t_end, average_from=t_avg)
            best[path] = min(best[path], time.process_time() - t0)
    kernels.use(None)
    ref, fast = runs["numpy"], runs["numba"]
    same = [(e.element, e.state) for e in ref.events] == [(e.element, e.state) for e in fast.events]
    dt = max((abs(a.t - b.t) for a, b in zip(ref.events, fast.events)), default=0.0) if same else np.inf
    p_ref, p_fast = ref.mean_power("electrical"), fast.mean_power("electrical")
    return {"numpy": best["numpy"], "numba": best["numba"], "events": len(ref.events), "dt": dt,
            "dp": abs(p_fast - p_ref) / abs(p_ref), "p": p_fast}


def road_scipy():
    """bench_road_scipy.run (the car's scipy event loop) if that benchmark exists, else None."""
    if importlib.util.find_spec("bench_road_scipy") is None:
        return None
    import bench_road_scipy
    return getattr(bench_road_scipy, "run", None)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="one repeat, a 5 s car run")
    ap.add_argument("--auto", action="store_true", help="the cost and saving behind auto's threshold, fresh process")
    ap.add_argument("--auto-child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if not kernels.numba_available():
        print("skipped: numba is not installed (pip install 'regshock_net[fast]')")
        return
    if args.auto_child:
        return auto_cost()
    if args.auto:
        subprocess.run([sys.executable, __file__, "--auto-child"], check=True)
        return
    repeats = 1 if args.quick else args.repeats
    t0 = time.perf_counter()
    kernels.use("numba")
    kernels.compiled()
    load = time.perf_counter() - t0
    print(f"numba import + load of the compiled kernels: {load:.2f} s (cache {kernels.cache_dir()})")
    print(f"{'run':<24} {'events':>6} {'numpy ms/ev':>12} {'numba ms/ev':>12} {'scipy/numpy':>12} "
          f"{'numpy/numba':>12} {'scipy/numba':>12} {'max |dt| [s]':>13} {'P_e rel. diff':>14}")
    rig = paths(torque_model(), torque.T_END, torque.T_AVG, repeats)
    t_ivp = min(_cpu(torque.run_solve_ivp) for _ in range(max(1, repeats)))
    _print("torque rig 10 s", rig, t_ivp)
    t_car = 5.0 if args.quick else 20.0
    car = paths(car_model(), t_car, t_car / 2, repeats)
    scipy_run = road_scipy()
    _print(f"2-DOF car K=100 {t_car:.0f} s", car, scipy_run(t_car)[0] if scipy_run else None)


def auto_cost() -> None:
    """In this (fresh) process: numba's import, the cached kernels' load and the rig's saving
    per event, CPU seconds."""
    assert "numba" not in sys.modules, "run in a fresh process"
    model = torque_model()
    kernels.use("numpy")
    rn.simulate(model, torque.T_END, average_from=torque.T_AVG)
    run = lambda: rn.simulate(model, torque.T_END, average_from=torque.T_AVG)     # noqa: E731
    t_numpy = min(_cpu(run) for _ in range(3))
    t_import = _cpu(lambda: __import__("numba"))
    kernels.use("numba")
    t_first = _cpu(run)
    t_numba = min(_cpu(run) for _ in range(3))
    n = len(run().events)
    saving = (t_numpy - t_numba) / n
    print(f"import numba {t_import:.3f} s CPU; load of the cached kernels (first compiled run - warm) "
          f"{t_first - t_numba:.3f} s; numpy {t_numpy / n * 1e3:.3f} ms/ev, numba {t_numba / n * 1e3:.3f} ms/ev, "
          f"saving {saving * 1e3:.3f} ms/ev; repaid after {(t_import + t_first - t_numba) / saving:.0f} events "
          f"(kernels.AUTO_EVENTS = {kernels.AUTO_EVENTS})")


def _cpu(fn) -> float:
    """CPU seconds of one call of fn."""
    t0 = time.process_time()
    fn()
    return time.process_time() - t0


def _print(label: str, r: dict, t_scipy: float | None) -> None:
    n = max(r["events"], 1)
    vs_scipy = f"{t_scipy / r['numba']:.1f}x" if t_scipy else "n/a"
    numpy_vs_scipy = f"{t_scipy / r['numpy']:.1f}x" if t_scipy else "n/a"
    print(f"{label:<24} {r['events']:>6} {r['numpy'] / n * 1e3:>12.3f} {r['numba'] / n * 1e3:>12.3f} "
          f"{numpy_vs_scipy:>12} {r['numpy'] / r['numba']:>11.2f}x {vs_scipy:>12} {r['dt']:>13.1e} {r['dp']:>14.1e}")


if __name__ == "__main__":
    main()
