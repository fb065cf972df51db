"""One runner for the speed targets of issue 10 (and the start-up of issue 7): every figure is a
ratio against a baseline measured in the same run, printed beside its target, with the
accuracy next to the speed. Targets not yet met say MISSED.

    python benchmarks/run_all.py [--quick]

Measured here (each the best of a few runs in this process unless noted):
  event loop     torque MMR (Table 3-5, c_e = 1, 10 s, 399 events), warm in-process, against the
                 hand-written scipy DOP853 event loop of bench_mmr_torque.py    target >= 20x faster
                 on the default path (REGSHOCK_KERNELS=auto: compiled once the process has located
                 kernels.AUTO_EVENTS = 1000 events, here from the third timed run, where numba is
                 installed; the row says which path its best run took)
  steady state   velocity rig steady_state, warm (best of 20)                    target <= 5 ms
  BLAS threads   the torque MMR run under the default BLAS threading against the same run with
                 BLAS limited by the environment to one thread                   target ratio ~1
  start-up       bench_startup.py: regshock --help and check against python -c 'import numpy'
                                                                                  targets 1.5x, 4x
                 and the disk cache of reduced modes: check and the 10 s simulate cached against
                 cold (an empty cache), and the cached check against python -c 'import numpy,
                 scipy.linalg'                                                    target <= 2x
                 and, from the numeric snapshot, the cached 10 s simulate against that import
                 (reported) and the heavy modules of a cached check + simulate    target: none
  frequency      bench_frequency.py: 40-mass chain mobility at 1000 frequencies against a numpy
                 solve per frequency of the same nodal matrix                    target <= 5x
  reduction      every mode of the quarter car with MMR, cold (a fresh process, after the
                 imports and the YAML: reductions and code generation)          target <= 0.3 s
  ladder         bench_reduction.py --target: symbolic state equations of the 100-section ladder,
                 cold, and the log-log slope from 25 to 100 sections     targets <= 30 s, <= 2.2
  CLI / ngspice  bench_cli_ngspice.py: whole-process regshock simulate models/mmr_rig_torque.yaml
                 --json against ngspice -b benchmarks/ngspice/mmr_rig_torque.cir (loose settings,
                 3.8e-4 off: reported, not a target since issue 22, which compares an exact solver
                 at matched accuracy), skipped where ngspice is absent             (reported)
                 and the work-precision rows: the 10 s run against ngspice's cheapest setting at
                 P_e errors 1e-4, 1e-6 and the tightest it reaches        target at 1e-6 <= 0.5x
  many sines     bench_many_sines.py: quarter car with MMR on a 200-sine iso8608 road against
                 the same run with 10 sines                                       target <= 20x
  road walk      bench_road_sines.py: the 2-DOF MMR car on its road at K = 10 ... 400 sines
                 against the bracketing walk before issue 22 (same process); time(K = 400) /
                 time(K = 100)                                                    target <= 2
  road / scipy   bench_road_scipy.py: the 2-DOF MMR car on its road at K = 10 ... 400 sines against
                 a hand-written scipy DOP853 event loop (rtol 1e-10) of its own mode equations,
                 on the numpy path and (where numba is installed) the compiled path, in turn
                 targets >= 20x at K = 100, >= 10x at K = 400 on the fastest path installed (numba
                 with regshock_net[fast]; the numpy path's rows are reported beside it)
                 and time(K = 400) / time(K = 100) per path                       target <= 2
  comfort        bench_comfort.py: regshock comfort of the 2-DOF MMR car on its 100-sine road
                 against regshock simulate of it (whole processes), and in one process
                 simulate + comfort_report against simulate, on each kernel path  target <= 2x
  records        bench_records.py: rn.read_record of a CSV of 999,999 samples against
                 pandas.read_csv of it, in turn, both warm                        target <= 2x
  compiled       bench_kernels.py: the numba path (regshock_net[fast]) against the numpy path and
                 scipy, warm, in turn: the torque rig's event loop (target >= 50x scipy) and the
                 2-DOF MMR car at K = 100 (target >= 20x scipy, against bench_road_scipy.py
                 where that benchmark exists); skipped without numba
  sweep grid     bench_sweeps.py: (c_e, J_g) grids of velocity-rig steady states through
                 rn.sweep on 2 worker processes, extrapolated to 10,000 points by the marginal
                 cost per point between two grid sizes                            target <= 60 s
                 (beside it: the serial cost per point, the speed-up of the 2 workers over it,
                 target 1.7x on idle cores, the machine's own ceiling, two processes of pure
                 Python against one, and the load average)
  sweep car      bench_sweeps.py: the 2-DOF MMR car on its 100-sine road, 20 s each, c_e swept
                 on 2 workers, 200 points extrapolated by the marginal cost        target <= 300 s
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import bench_mmr_torque as torque                         # noqa: E402
import regshock_net as rn                                 # noqa: E402
from regshock_net.sim import kernels                      # noqa: E402


def best(fn, repeats):
    out, t_best = None, float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        t_best = min(t_best, time.perf_counter() - t0)
    return t_best, out


def row(label, value, target, ok, accuracy=""):
    print(f"{label:<46} {value:>18} {target:>16} {'' if ok is None else 'ok' if ok else 'MISSED':>7} {accuracy}")


def event_loop(repeats):
    nl = rn.load_netlist(HERE.parent / "models" / "mmr_rig_torque.yaml",
                         {"T0": torque.T0, "f": torque.F, "J_2": torque.J2, "c_m": torque.CM, "J_g": torque.JG,
                          "c_e": torque.CE})
    model = rn.Model(nl.network)
    rn.simulate(model, torque.T_END, average_from=torque.T_AVG)          # warm: modes reduced
    paths = []                          # the path each run took (`auto` turns compiled on after 1000 events)

    def timed():
        out = rn.simulate(model, torque.T_END, average_from=torque.T_AVG)
        paths.append("numpy" if kernels.active() is None else "compiled")
        return out
    times = [best(timed, 1) for _ in range(repeats)]
    k = min(range(repeats), key=lambda i: times[i][0])
    t_rs, r = times[k]
    t_ivp, ivp = best(lambda: torque.run_solve_ivp(), max(1, repeats // 2))
    p_rs, p_ivp = r.mean_power("electrical"), ivp[1]
    ratio = t_ivp / t_rs
    row("event loop: scipy DOP853 time / regshock time", f"{ratio:.2f}x ({t_rs * 1e3:.0f} ms)", ">= 20x",
        ratio >= 20, f"P_e rel. diff {abs(p_rs - p_ivp) / p_ivp:.1e}; default path (auto), best run "
        f"{paths[k]}, runs {'/'.join(paths)}")


def steady(repeats):
    model = rn.Model(rn.load_netlist(HERE.parent / "models" / "mmr_rig_velocity.yaml").network)
    rn.steady_state(model)
    t, r = best(lambda: rn.steady_state(model), max(20, repeats))      # a few ms each: best of 20
    row("steady_state, velocity rig, warm", f"{t * 1e3:.1f} ms", "<= 5 ms", t <= 5e-3,
        f"residual {r.steady_state_residual:.1e}")


def blas(repeats):
    code = ("import time, regshock_net as rn; m = rn.Model(rn.load_netlist('models/mmr_rig_torque.yaml').network); "
            "rn.simulate(m, 10); t = time.perf_counter(); rn.simulate(m, 10); print(time.perf_counter() - t)")
    env_default = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
    times = {"default": float("inf"), "one": float("inf")}
    for _ in range(max(2, repeats // 2)):          # in turn, so both see the same phases of the host
        for label, env in (("default", env_default), ("one", {**env_default, "OPENBLAS_NUM_THREADS": "1"})):
            times[label] = min(times[label], float(subprocess.run(
                [sys.executable, "-c", code], cwd=HERE.parent, env=env, capture_output=True, text=True,
                check=True).stdout))
    ratio = times["default"] / times["one"]
    row("BLAS: default threading / one thread", f"{ratio:.2f}", "<= 1.2", ratio <= 1.2)


def frequency():
    out = subprocess.run([sys.executable, str(HERE / "bench_frequency.py")], capture_output=True, text=True,
                         check=True).stdout
    line = out.splitlines()[-1]
    ratio = float(line.split("ratio ")[1].split()[0])
    diff = line.split("difference ")[1]
    row("frequency: 40-mass chain, regshock / numpy", f"{ratio:.2f}x", "<= 5x", ratio <= 5,
        f"max rel. diff {diff}")


def reduction():
    code = ("import time, itertools, regshock_net as rn; import regshock_net.sim.model; "
            "nl = rn.load_netlist('models/quarter_car_mmr.yaml'); t = time.perf_counter(); "
            "m = rn.Model(nl.network); "
            "[m.augmented(m.mode_key(dict(zip(['rectifier.forward', 'rectifier.backward'], c)))) "
            "for c in itertools.product(['on', 'off'], repeat=2)]; print(time.perf_counter() - t)")
    t = min(float(subprocess.run([sys.executable, "-c", code], cwd=HERE.parent, capture_output=True, text=True,
                                 check=True).stdout) for _ in range(3))
    row("reduction: every quarter-car-MMR mode, cold", f"{t:.3f} s", "<= 0.3 s", t <= 0.3)


def ladder(quick):
    """bench_reduction.py --target: the 100-section ladder's symbolic state equations, cold, and the
    log-log slope from 25 to 100 sections (--quick: those two sizes only)."""
    sizes = "25,100" if quick else "25,35,50,71,100"
    out = subprocess.run([sys.executable, str(HERE / "bench_reduction.py"), "--target", "--sizes", sizes],
                         capture_output=True, text=True, check=True).stdout
    line = out.splitlines()[-1]
    t = float(line.split(" s (cpu")[0].split()[-1])
    slope = float(line.split("slope ")[1].split()[1])
    diff = line.split("max rel diff ")[1].split(",")[0]
    row("reduction: 100-section ladder, symbolic; slope", f"{t:.1f} s; {slope:.2f}", "<= 30 s; <= 2.2",
        t <= 30 and slope <= 2.2, f"symbolic vs numeric {diff}")


def startup():
    out = subprocess.run([sys.executable, str(HERE / "bench_startup.py"), "--repeats", "5"], capture_output=True,
                         text=True, check=True).stdout
    for line in out.splitlines():
        if line.startswith("regshock --help") or line.startswith("regshock check"):
            parts = line.split()
            ratio, target = float(parts[-3]), parts[-2]
            row(f"start-up: {' '.join(parts[:2])}", f"{ratio:.2f}x numpy import", target,
                ratio <= float(target.rstrip("x")))
        elif line.startswith("cached / cold, "):    # cached / cold, COMMAND: R (CPU C)
            what, _, value = line[len("cached / cold, "):].rpartition(": ")
            row(f"CLI cached / cold: {what.split()[0]}", value, "(reported)", None, "disk cache of reduced modes")
        elif line.startswith("cache ratio "):       # cache ratio R cpu C target T ok|MISSED
            parts = line.split()
            row("CLI check, cached / import numpy, scipy.linalg", f"{parts[2]}x (CPU {parts[4]}x)",
                f"<= {parts[6]}x", float(parts[2]) <= float(parts[6]))
        elif line.startswith("lean simulate ratio "):   # lean simulate ratio R cpu C (...)
            parts = line.split()
            row("CLI simulate, cached / import numpy, linalg", f"{parts[3]}x (CPU {parts[5]}x)",
                "(reported)", None, "numeric snapshot: no sympy")
        elif line.startswith("heavy modules after the cached commands: "):
            loaded = line.rpartition(": ")[2]
            row("CLI cached check, simulate: sympy, pint", loaded, "[]", loaded == "[]",
                "io.netlist_snapshot")


def cli_ngspice(repeats):
    out = subprocess.run([sys.executable, str(HERE / "bench_cli_ngspice.py"), "--repeats", str(max(3, repeats)),
                          "--work-precision"], capture_output=True, text=True, check=True).stdout
    last = next(line for line in reversed(out.splitlines()) if line.startswith(("ratio ", "skipped")))
    if last.startswith("skipped"):
        print(f"{'CLI: regshock simulate --json / ngspice':<46} {'skipped':>18} {'<= 1.0x':>16} {'':>7} {last}")
        return
    parts = last.split()            # ratio R target T ok|MISSED cpu ratio C ngspice P_e rel. error E
    ratio, cpu, err = float(parts[1]), float(parts[7]), parts[-1]
    row("CLI: regshock simulate --json / ngspice", f"{ratio:.2f}x (CPU {cpu:.2f}x)", "(reported)", None,
        f"ngspice at its loose default, P_e rel. error {err} (regshock exact): issue 22 sets the target "
        f"at matched accuracy, the 1e-6 row")
    lines = out.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("work-precision:"))
    for line in lines[start + 2:]:  # accuracy  reltol, step, ron  error  ms  CPU  ms  CPU  ratio  CPU-ratio
        if not line.startswith(("1e-", "tightest")):
            break
        parts = line.split()
        if "reached" in parts:
            row(f"CLI 10 s / ngspice at {parts[0]}", "not reached", "", False)
            continue
        ratio, cpu = float(parts[-2]), float(parts[-1])
        target = "<= 0.5x" if parts[0] == "1e-06" else "(reported)"
        row(f"CLI 10 s / ngspice at {parts[0]}", f"{ratio:.2f}x (CPU {cpu:.2f}x)", target,
            ratio <= 0.5 if parts[0] == "1e-06" else None, f"ngspice {' '.join(parts[1:4])} error {parts[4]}")


def many_sines(quick):
    out = subprocess.run([sys.executable, str(HERE / "bench_many_sines.py")] + (["--quick"] if quick else []),
                         capture_output=True, text=True, check=True).stdout.splitlines()
    ratio = float(out[-1].split()[1])
    diff = out[-1].split("rel. diff ")[1].split()[0]
    row("many sines: 200-sine / 10-sine road, numpy", f"{ratio:.1f}x", "<= 20x", ratio <= 20,
        f"split vs monolithic expm {diff}")


def road_sines(quick):
    """bench_road_sines.py: the 2-DOF MMR car on its road at K = 10 ... 400 sines against the walk
    before issue 22 (same process, in turn); the growth from K = 100 to 400."""
    out = subprocess.run([sys.executable, str(HERE / "bench_road_sines.py")] + (["--quick"] if quick else []),
                         capture_output=True, text=True, check=True).stdout.splitlines()
    for line in out[1:-1]:
        k, events, now, before, speedup = line.split()[:5]
        row(f"road walk K = {k}: ms/event, before / now", f"{float(now):.2f} ms; {speedup}", "-", True,
            f"{events} events")
    parts = out[-1].split()
    growth, dt, dp = float(parts[1]), parts[-4], parts[-1]
    row("road walk: time(K = 400) / time(K = 100)", f"{growth:.2f}", "<= 2", growth <= 2,
        f"vs before: event instants {dt} s, P_e {dp}")


def road_scipy(quick):
    """bench_road_scipy.py: the 2-DOF MMR car on its road against an independent scipy event loop,
    scipy time / regshock time per K on each kernel path (numpy; numba where installed), in turn."""
    out = subprocess.run([sys.executable, str(HERE / "bench_road_scipy.py")] + (["--quick"] if quick else []),
                         capture_output=True, text=True, check=True).stdout.splitlines()
    paths = out[-1].split(" paths ")[1].split()[0].split(",")
    n = len(paths)
    targets = {100: 20.0, 400: 10.0}
    for line in out[1:-1]:
        parts = line.split()
        k, events = parts[0], parts[1]
        ms, ratios = parts[3:3 + n], parts[4 + n:4 + 2 * n]
        dt, dp, dt_paths, dp_paths = parts[4 + 2 * n:8 + 2 * n]
        for path, ms_path, ratio in zip(paths, ms, ratios):
            speed = float(ratio.rstrip("x"))
            target = targets.get(int(k)) if path == paths[-1] else None   # the fastest path installed
            row(f"road car K = {k} ({path}): scipy / regshock", f"{ratio} ({float(ms_path):.2f} ms/ev)",
                f">= {target:g}x" if target else "(reported)", None if target is None else speed >= target,
                f"{events} events, vs scipy: event instants {dt} s, P_e {dp}"
                + (f"; numpy vs numba {dt_paths} s, {dp_paths}" if n > 1 else ""))
    for part in out[-1].split(" time(400)/time(100) ")[1:]:
        path, growth = part.split()[:2]
        row(f"road car ({path}): time(K = 400) / time(K = 100)", f"{float(growth):.2f}", "<= 2",
            float(growth) <= 2)


def comfort(quick):
    """bench_comfort.py: `regshock comfort` of the 2-DOF MMR car (100-sine road) against `regshock
    simulate` of it, whole processes in turn; in one process, simulate + comfort_report / simulate."""
    out = subprocess.run([sys.executable, str(HERE / "bench_comfort.py")] + (["--quick"] if quick else []),
                         capture_output=True, text=True, check=True).stdout.splitlines()
    parts = out[-1].split()
    ratio, in_process, compiled, diff = float(parts[1]), float(parts[3]), parts[5], out[-1].split("rel. diff ")[1]
    row("comfort: regshock comfort / simulate", f"{ratio:.2f}x (in-process {in_process:.2f}x)", "<= 2x",
        ratio <= 2 and in_process <= 2, f"numpy path; Wk mean square vs whole-state Van Loan {diff}")
    if compiled != "n/a":
        row("comfort: (simulate + comfort) / simulate, numba", f"{float(compiled):.2f}x", "<= 2x",
            float(compiled) <= 2, "in-process, compiled path: the simulation and the report compiled")


def records(quick):
    """bench_records.py: rn.read_record of a 999,999-sample CSV against pandas.read_csv."""
    out = subprocess.run([sys.executable, str(HERE / "bench_records.py"), "--repeats", "3" if quick else "5"],
                         capture_output=True, text=True, check=True).stdout.splitlines()
    parts = out[-1].split()
    ratio, differ = float(parts[1]), parts[-1]
    row("records: rn.read_record / pandas.read_csv", f"{ratio:.2f}x", "<= 2x", ratio <= 2,
        f"{differ} cells differ from pandas (1 M lines)")


def compiled_kernels(quick):
    """bench_kernels.py: numba against numpy and scipy on the torque rig and the road car."""
    out = subprocess.run([sys.executable, str(HERE / "bench_kernels.py")] + (["--quick"] if quick else []),
                         capture_output=True, text=True, check=True).stdout.splitlines()
    if out and out[-1].startswith("skipped"):
        print(f"{'compiled kernels':<46} {'skipped':>18} {'':>16} {'':>7} {out[-1]}")
        return
    for line, target, label in ((out[-2], 50, "torque rig"), (out[-1], 20, "2-DOF car K=100")):
        parts = line.split()
        vs_numpy, vs_scipy, dt, dp = parts[-4], parts[-3], parts[-2], parts[-1]
        ok = vs_scipy != "n/a" and float(vs_scipy.rstrip("x")) >= target
        if label == "torque rig":             # the numpy reference path against scipy, for scale
            row(f"compiled: {label}, scipy / numpy", parts[-5], "(reference)", None, "the numpy path alone")
        row(f"compiled: {label}, scipy / numba", f"{vs_scipy} (numpy/numba {vs_numpy})", f">= {target}x", ok,
            f"vs numpy: event instants {dt} s, P_e {dp}")


def sweep_grid(quick):
    """bench_sweeps.py: (c_e, J_g) grids of velocity-rig steady states through rn.sweep, serial
    and on 2 workers; 10,000 points = the smaller run plus the marginal cost per point (the
    difference of the two runs over the difference of their sizes), so that the pool's start-up
    is counted once, as in a real 10,000-point sweep. Then the 2-DOF MMR car's road transients
    (20 s each) on 2 workers, 200 points extrapolated the same way from two smaller runs."""
    import bench_sweeps as sweeps
    r = sweeps.rig(quick)
    local, serial = r["local"], r["serial"]
    row("sweep: 10,000 steady states, 2 workers", f"{r['per_10k']:.0f} s ({local['per_point'] * 1e3:.1f} ms/pt)",
        "<= 60 s", r["per_10k"] <= 60,
        f"{local['ok']}/{local['n']} points ok; serial {serial['per_point'] * 1e3:.1f} ms/pt, 2 workers "
        f"{r['speedup']:.2f}x of it (target 1.7x on idle cores); 2 processes of pure Python give "
        f"{r['ceiling_before']:.2f}x-{r['ceiling_after']:.2f}x here; CPU {serial['cpu'] * 1e3:.1f} ms/pt serial, "
        f"{local['cpu'] * 1e3:.1f} ms/pt on the workers (summed); load {', '.join(serial['loads'] + local['loads'])}")
    c = sweeps.car((2, 4) if quick else (4, 8))
    row("sweep: 200 car road transients, 2 workers", f"{c['per_200']:.0f} s ({c['per_point']:.2f} s/pt)",
        "<= 300 s", c["per_200"] <= 300,
        f"{c['ok']}/{c['n']} points ok; extrapolated from {c['n1']} and {c['n']} points by the marginal cost; "
        f"CPU {c['cpu']:.2f} s/pt on the workers (summed); load {', '.join(c['loads'])}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    args = ap.parse_args()
    repeats = 2 if args.quick else 5
    print(f"{'figure':<46} {'measured':>18} {'target':>16} {'':>7} accuracy")
    event_loop(repeats)
    steady(repeats)
    blas(repeats)
    frequency()
    reduction()
    ladder(args.quick)
    startup()
    cli_ngspice(repeats)
    many_sines(args.quick)
    road_sines(args.quick)
    road_scipy(args.quick)
    comfort(args.quick)
    records(args.quick)
    compiled_kernels(args.quick)
    sweep_grid(args.quick)
    return 0


if __name__ == "__main__":
    sys.exit(main())
