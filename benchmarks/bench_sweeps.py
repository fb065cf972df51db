"""Sweeps at scale (issue 22 item 4): rn.sweep of velocity-rig steady states and of the 2-DOF MMR
car's 20 s road transient, in this process and on two worker processes.

    python benchmarks/bench_sweeps.py [--quick] [--car-points N] [--rig-only] [--paths numpy numba]

Each figure is the marginal cost of a point: the difference of two runs of different sizes over
the difference of their sizes, so the pool's start-up and the first reductions count once, as in
a real long sweep; a study of N points is then the smaller run plus (N - its size) marginal
costs. Beside them: the speed-up of two workers over the serial study, and the machine's own
ceiling, two processes of pure Python against one (2.0 on two idle cores). The load average is
printed with every timing: on a shared machine the absolute times are not an idle machine's.
``--paths`` runs the rig's study once per value of REGSHOCK_KERNELS given, in turn in this
process (the workers inherit it), so both paths are measured under the same load.
"""
from __future__ import annotations

import argparse
import multiprocessing
import os
import time
from pathlib import Path

import numpy as np

import regshock_net as rn

ROOT = Path(__file__).resolve().parent.parent
RIG = ROOT / "models" / "mmr_rig_velocity.yaml"
CAR = ROOT / "models" / "quarter_car_2dof_mmr.yaml"


def load() -> str:
    """The 1-minute load average, as uptime prints it."""
    return open("/proc/loadavg").read().split()[0] if os.path.exists("/proc/loadavg") else "?"


def cpu_seconds() -> float:
    """CPU time [s] of this process and of its finished children (the workers, once joined)."""
    import resource
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def _timed_sweep(path, points, executor, workers, metrics):
    """(wall s, CPU s of this process and its workers, the table)."""
    t0, c0 = time.perf_counter(), cpu_seconds()
    table = rn.sweep(path, points=points, metrics=metrics, executor=executor, workers=workers)
    return time.perf_counter() - t0, cpu_seconds() - c0, table


def rig_grid(n: int) -> list[dict]:
    """An n x n (c_e, J_g) grid of the velocity rig."""
    return [{"c_e": float(c), "J_g": float(j)} for c in np.linspace(0.5, 20, n) for j in np.geomspace(0.1, 5, n)]


def marginal(path, sizes, make_points, executor, workers, metrics):
    """(seconds of the smaller run, marginal s per point, the smaller run's size, rows of the
    larger run, load averages, marginal CPU s per point summed over the processes)."""
    runs, loads, table = [], [], None
    for n in sizes:
        pts = make_points(n)
        t, cpu, table = _timed_sweep(path, pts, executor, workers, metrics)
        runs.append((len(pts), t, cpu))
        loads.append(load())
    (n1, t1, c1), (n2, t2, c2) = runs
    return t1, max(t2 - t1, 0.0) / (n2 - n1), n1, table, loads, max(c2 - c1, 0.0) / (n2 - n1)


def cpu_scaling() -> float:
    """How much faster two processes finish two equal pure-Python tasks than one process does
    them in turn: the machine's own parallel ceiling (2.0 on two idle cores)."""
    ctx = multiprocessing.get_context("fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn")
    t0 = time.perf_counter()
    _spin(0)
    _spin(0)
    serial = time.perf_counter() - t0
    with ctx.Pool(2) as pool:
        pool.map(_spin, [0, 0])                       # start the workers
        t0 = time.perf_counter()
        pool.map(_spin, [0, 1])
        parallel = time.perf_counter() - t0
    return serial / parallel


def _spin(_):
    s = 0
    for i in range(2_000_000):
        s += i * i
    return s


def rig(quick: bool) -> dict:
    """The velocity rig: 10,000 steady states on 2 workers, extrapolated by the marginal cost."""
    sizes = (8, 16) if quick else (16, 40)
    metrics = ["load.mean_power"]
    rn.sweep(RIG, grid={"c_e": [1.0, 2.0]}, executor="serial", metrics=metrics)      # imports, reductions
    out = {"ceiling_before": cpu_scaling()}
    for label, executor in (("serial", "serial"), ("local", "local")):
        t1, per, n1, table, loads, cpu = marginal(RIG, sizes, rig_grid, executor, 2, metrics)
        out[label] = {"first": t1, "per_point": per, "n1": n1, "loads": loads, "cpu": cpu,
                      "ok": int((np.asarray(table["status"]) == "ok").sum()), "n": len(table["status"])}
    out["ceiling_after"] = cpu_scaling()
    local = out["local"]
    out["per_10k"] = local["first"] + local["per_point"] * (10_000 - local["n1"])
    out["speedup"] = out["serial"]["per_point"] / max(local["per_point"], 1e-12)
    return out


def car(points: tuple[int, int]) -> dict:
    """The 2-DOF MMR car on its 100-sine road (20 s each, the netlist's transient), c_e swept on
    2 workers; 200 points extrapolated by the marginal cost between two smaller runs."""
    metrics = ["electrical.mean_power"]
    make = lambda n: [{"c_e": float(c)} for c in np.linspace(200.0, 800.0, n)]      # noqa: E731
    t1, per, n1, table, loads, cpu = marginal(CAR, points, make, "local", 2, metrics)
    return {"first": t1, "per_point": per, "n1": n1, "loads": loads, "per_200": t1 + per * (200 - n1), "cpu": cpu,
            "ok": int((np.asarray(table["status"]) == "ok").sum()), "n": len(table["status"])}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller grids")
    ap.add_argument("--car-points", type=int, nargs=2, default=None, metavar=("N1", "N2"),
                    help="the two car runs' sizes (default 4 8; 2 4 with --quick)")
    ap.add_argument("--rig-only", action="store_true", help="the velocity rig's study only, not the car's")
    ap.add_argument("--paths", nargs="+", choices=("numpy", "numba", "auto"), default=None,
                    help="run the rig's study once per REGSHOCK_KERNELS value (default: the environment's)")
    args = ap.parse_args()
    for path in args.paths or [None]:
        if path is not None:
            os.environ["REGSHOCK_KERNELS"] = path
        rig_rows(args.quick, os.environ.get("REGSHOCK_KERNELS", "auto"))
    if args.rig_only:
        return 0
    c = car(tuple(args.car_points or ((2, 4) if args.quick else (4, 8))))
    print(f"car: 200 points of 20 s on 2 workers {c['per_200']:.0f} s; marginal {c['per_point']:.2f} s/pt; "
          f"{c['ok']}/{c['n']} ok; load {', '.join(c['loads'])}; CPU {c['cpu']:.2f} s/pt summed over the workers "
          f"(200 points on two idle cores: about {c['cpu'] * 200 / 2:.0f} s)")
    return 0


def rig_rows(quick: bool, path: str) -> None:
    """The rig's study on one path (REGSHOCK_KERNELS), printed."""
    r = rig(quick)
    print(f"rig [{path}]: 10,000 steady states on 2 workers {r['per_10k']:.0f} s; marginal {r['local']['per_point'] * 1e3:.2f} "
          f"ms/pt on 2 workers, {r['serial']['per_point'] * 1e3:.2f} ms/pt serial: 2 workers {r['speedup']:.2f}x; "
          f"{r['local']['ok']}/{r['local']['n']} ok; pure-Python ceiling {r['ceiling_before']:.2f}x before, "
          f"{r['ceiling_after']:.2f}x after; load {', '.join(r['serial']['loads'] + r['local']['loads'])}")
    print(f"rig [{path}] CPU per point: {r['serial']['cpu'] * 1e3:.2f} ms serial, {r['local']['cpu'] * 1e3:.2f} ms on "
          f"the workers (summed); 10,000 points on two idle cores would take about "
          f"{r['local']['cpu'] * 10_000 / 2:.0f} s of wall time")


if __name__ == "__main__":
    raise SystemExit(main())
