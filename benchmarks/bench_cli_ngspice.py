"""Whole-process `regshock simulate` against ngspice on the torque MMR rig (issue 10, item 7).

Three commands, each run as a fresh process, interleaved; for each the best of --repeats wall
times and, beside it, the best CPU time (user + system, which depends little on what else the
shared machine runs):

  regshock steady   regshock simulate models/mmr_rig_torque.yaml --json
                    (the netlist's analysis: the exact periodic orbit, one period)
  regshock 10 s     the same with --t-end 10 --average-from 9 (from rest, as the deck)
  ngspice           ngspice -b benchmarks/ngspice/mmr_rig_torque.cir
                    (the same network, ideal clutches as piecewise-linear diodes, loose
                    tolerances: see the deck's header)

The quantity is the mean load (c_e) power P_e. The reference is regshock's steady-state value,
exact up to rounding; bench_mmr_torque.py checks it against an independent DOP853 event loop
at rtol 1e-12 (8e-13 apart). Reported: the times, the ratios regshock / ngspice (the wall
ratio is the target, <= 1.0) and each P_e's relative error; run_all.py reads the line that starts with 'ratio'. Skipped, with a message, where ngspice is not installed
(apt-get install ngspice; or NGSPICE=/path/to/ngspice).

Python processes run with a bytecode cache (PYTHONPYCACHEPREFIX, a folder under the temporary
directory, filled by an untimed warm-up run), as on an ordinary install; this sandbox sets
PYTHONDONTWRITEBYTECODE=1, which recompiles regshock_net in every process: --as-is keeps the
caller's environment instead. --phases adds where the regshock process spends its time.

--work-precision adds the table of issue 22: for each accuracy of P_e (1e-4, 1e-6 and the
tightest ngspice reaches) the cheapest ngspice setting (reltol, time step, clutch on-resistance;
CPU time, from a scan of WORK_PRECISION) against the whole-process 10 s regshock run; its line
'wp ratio R ...' is the 1e-6 row (target <= 0.5).

    python benchmarks/bench_cli_ngspice.py [--repeats 5] [--as-is] [--phases] [--tight] [--work-precision]
                                           [--json FILE]
"""
from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
DECK = HERE / "ngspice" / "mmr_rig_torque.cir"
NETLIST = "models/mmr_rig_torque.yaml"
TARGET = 1.0                      # regshock whole process / ngspice whole process
TIGHT_OPTIONS = ".options reltol=1e-7 abstol=1e-15 vntol=1e-12"
TIGHT_TRAN = ".tran 20u 10 0 20u"


def ngspice_binary() -> str | None:
    """The ngspice executable: $NGSPICE, else the one on PATH; None if absent."""
    path = os.environ.get("NGSPICE") or shutil.which("ngspice")
    return path if path and os.access(path, os.X_OK) else None


def regshock_command() -> list[str]:
    """The `regshock` entry point of this interpreter's install, else `python -m regshock_net`."""
    script = Path(sys.executable).with_name("regshock")
    return [str(script)] if script.exists() else [sys.executable, "-m", "regshock_net"]


def python_env(as_is: bool) -> dict[str, str]:
    """The environment of the Python processes: with a bytecode cache unless `as_is`, and a disk
    cache of reduced modes of the benchmarks' own (REGSHOCK_CACHE_DIR, unless the caller set one)."""
    env = dict(os.environ)
    if not as_is:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = os.path.join(tempfile.gettempdir(), "regshock_bench_pycache")
    # the disk cache of reduced modes: the benchmarks' own folder, never the user's
    env.setdefault("REGSHOCK_CACHE_DIR", os.path.join(tempfile.gettempdir(), "regshock_bench_cache"))
    return env


def run(cmd: list[str], env: dict[str, str] | None = None) -> tuple[float, str, float]:
    """(wall time [s], stdout, CPU time [s], user + system) of one process; a failure stops
    the benchmark with its stderr. The CPU time hardly depends on what else the machine runs."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"failed ({proc.returncode}): {' '.join(cmd)}\n{proc.stderr.strip()[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return elapsed, proc.stdout, cpu


def ngspice_power(stdout: str) -> float:
    """P_e [W] from the deck's `.meas tran p_e` line."""
    match = re.search(r"^p_e\s*=\s*([-+0-9.eE]+)", stdout, re.MULTILINE)
    if not match:
        raise SystemExit("ngspice printed no 'p_e = ...' measurement; its output ends:\n" + stdout[-1500:])
    return float(match.group(1))


def regshock_power(stdout: str) -> float:
    """P_e [W] from `regshock simulate --json`: elements.electrical.mean_power."""
    return float(json.loads(stdout)["elements"]["electrical"]["mean_power"])


def deck_parameters(deck: Path) -> dict[str, float]:
    """The deck's `.param NAME=VALUE ...` numbers."""
    params: dict[str, float] = {}
    for line in deck.read_text().splitlines():
        if line.lower().startswith(".param"):
            params.update({k: float(v) for k, v in re.findall(r"(\w+)\s*=\s*([-+0-9.eE]+)", line)})
    return params


def check_deck_matches_netlist(deck: Path = DECK) -> None:
    """Stop if a .param of the deck differs from the netlist's value (SI) of the same name."""
    sys.path.insert(0, str(ROOT))
    import regshock_net as rn
    netlist = rn.load_netlist(ROOT / NETLIST).parameters
    params = deck_parameters(deck)
    wrong = {k: (v, netlist.get(k)) for k, v in params.items() if netlist.get(k) is None
             or abs(v - float(netlist[k])) > 1e-12 * abs(v)}
    missing = sorted(set(netlist) - set(params))
    if wrong or missing:
        raise SystemExit(f"{deck.name} and {NETLIST} disagree: (deck, netlist) {wrong}; not in the deck: "
                         f"{missing}; make the .param line equal to the netlist's parameters")


def tight_deck(folder: str) -> Path:
    """A copy of the deck at tight settings (the closeness of its clutches to ideal ones)."""
    text = DECK.read_text()
    text = re.sub(r"^\.options .*$", TIGHT_OPTIONS, text, flags=re.MULTILINE)
    text = re.sub(r"^\.tran .*$", TIGHT_TRAN, text, flags=re.MULTILINE)
    path = Path(folder) / "mmr_rig_torque_tight.cir"
    path.write_text(text)
    return path


# ngspice settings of the work-precision table: (reltol, time step = output step [s], clutch ron
# [ohm]); the error of P_e comes from the step (the loose deck: 3.8e-4 at 1 ms), from the
# clutches' on-resistance (a bias near 1.15e-5 x ron / 1e-6) and from reltol (at 1e-3 it stalls
# near 1.05e-6 whatever the step)
WORK_PRECISION = [("1e-3", "1m", "1e-6"), ("1e-3", "500u", "1e-6"), ("1e-3", "400u", "1e-6"),
                  ("1e-3", "300u", "1e-6"), ("1e-3", "200u", "1e-7"), ("1e-3", "100u", "1e-8"),
                  ("1e-3", "50u", "1e-9"), ("1e-3", "40u", "1e-9"), ("1e-3", "50u", "1e-8"),
                  ("1e-3", "20u", "1e-8"), ("1e-5", "100u", "1e-9"), ("1e-5", "50u", "1e-9"),
                  ("1e-7", "20u", "1e-9"), ("1e-7", "10u", "1e-10")]
ACCURACIES = (1e-4, 1e-6)         # the table's rows, besides the tightest ngspice reaches
WP_TARGET = 0.5                   # regshock 10 s whole process / ngspice at 1e-6 (issue 22, item 5)


def setting_deck(folder: str, reltol: str, step: str, ron: str) -> Path:
    """A copy of the deck at one work-precision setting."""
    text = DECK.read_text()
    text = re.sub(r"^\.options .*$", f".options reltol={reltol}", text, flags=re.MULTILINE)
    text = re.sub(r"^\.tran .*$", f".tran {step} 10 0 {step}", text, flags=re.MULTILINE)
    text = re.sub(r"ron=[0-9.eE+-]+", f"ron={ron}", text)
    path = Path(folder) / f"mmr_rig_torque_{reltol}_{step}_{ron}.cir"
    path.write_text(text)
    return path


def work_precision(ngspice: str, env: dict[str, str], repeats: int, reference: float) -> dict:
    """Each setting of WORK_PRECISION run once for its error and CPU time; then, per accuracy of
    ACCURACIES and the tightest reached, the cheapest setting (CPU) that reaches it, timed again
    (best of `repeats`) interleaved with `regshock simulate --t-end 10 --average-from 9`."""
    rs = regshock_command() + ["simulate", NETLIST, "--json", "--t-end", "10", "--average-from", "9"]
    with tempfile.TemporaryDirectory() as folder:
        scan = []
        for setting in WORK_PRECISION:
            deck = setting_deck(folder, *setting)
            t, stdout, cpu = run([ngspice, "-b", str(deck)])
            scan.append({"setting": setting, "deck": str(deck), "seconds": t, "cpu_seconds": cpu,
                         "rel_error": rel(ngspice_power(stdout), reference)})
        tightest = min(r["rel_error"] for r in scan)
        chosen = {}
        for label, level in [(f"{a:.0e}", a) for a in ACCURACIES] + [("tightest", tightest)]:
            ok = [r for r in scan if r["rel_error"] <= level]
            chosen[label] = min(ok, key=lambda r: r["cpu_seconds"]) if ok else None
        run(rs, env)                                   # warm-up
        best = {"regshock": [float("inf"), float("inf")]}
        best.update({label: [float("inf"), float("inf")] for label, r in chosen.items() if r})
        for _ in range(repeats):
            t, stdout, cpu = run(rs, env)
            best["regshock"] = [min(best["regshock"][0], t), min(best["regshock"][1], cpu)]
            p_rs = regshock_power(stdout)
            for label, r in chosen.items():
                if r:
                    t, _, cpu = run([ngspice, "-b", r["deck"]])
                    best[label] = [min(best[label][0], t), min(best[label][1], cpu)]
    rows = {}
    for label, r in chosen.items():
        if r is None:
            rows[label] = None
            continue
        wall, cpu = best[label]
        rows[label] = {"setting": dict(zip(("reltol", "step", "ron"), r["setting"])), "rel_error": r["rel_error"],
                       "ngspice_seconds": wall, "ngspice_cpu_seconds": cpu, "regshock_seconds": best["regshock"][0],
                       "regshock_cpu_seconds": best["regshock"][1], "ratio": best["regshock"][0] / wall,
                       "cpu_ratio": best["regshock"][1] / cpu}
    return {"scan": [{k: v for k, v in r.items() if k != "deck"} for r in scan], "rows": rows,
            "regshock_rel_error": rel(p_rs, reference)}


def print_work_precision(wp: dict) -> None:
    print("work-precision: whole-process regshock simulate --t-end 10 --average-from 9 --json against ngspice's "
          "cheapest setting reaching each accuracy of P_e")
    print(f"{'accuracy':<9} {'ngspice reltol, step, ron':<26} {'ngspice error':>13} {'ngspice [ms]':>12} "
          f"{'CPU [ms]':>9} {'regshock [ms]':>13} {'CPU [ms]':>9} {'ratio':>6} {'CPU ratio':>9}")
    for label, r in wp["rows"].items():
        if r is None:
            print(f"{label:<9} not reached by any setting")
            continue
        st = r["setting"]
        print(f"{label:<9} {st['reltol'] + ', ' + st['step'] + ', ' + st['ron']:<26} {r['rel_error']:>13.1e} "
              f"{r['ngspice_seconds'] * 1e3:>12.0f} {r['ngspice_cpu_seconds'] * 1e3:>9.0f} "
              f"{r['regshock_seconds'] * 1e3:>13.0f} {r['regshock_cpu_seconds'] * 1e3:>9.0f} {r['ratio']:>6.2f} "
              f"{r['cpu_ratio']:>9.2f}")
    print(f"  regshock's P_e rel. error {wp['regshock_rel_error']:.1e} (10 s from rest against the exact orbit)")
    at = wp["rows"].get("1e-06")
    if at:
        print(f"wp ratio {at['ratio']:.2f} cpu {at['cpu_ratio']:.2f} target {WP_TARGET} "
              f"{'ok' if at['ratio'] <= WP_TARGET else 'MISSED'}")
    for r in wp["scan"]:
        print(f"  scanned reltol {r['setting'][0]:>5} step {r['setting'][1]:>5} ron {r['setting'][2]:>5}: "
              f"error {r['rel_error']:.1e}, CPU {r['cpu_seconds'] * 1e3:.0f} ms")


def commands(ngspice: str) -> dict[str, list[str]]:
    rs = regshock_command() + ["simulate", NETLIST, "--json"]
    return {"regshock steady": rs, "regshock 10 s": rs + ["--t-end", "10", "--average-from", "9"],
            "ngspice": [ngspice, "-b", str(DECK)]}


def measure(cmds: dict[str, list[str]], repeats: int, env: dict[str, str]) -> dict[str, dict]:
    """Best wall time and P_e of each command; the commands alternate, so load is shared."""
    for label, cmd in cmds.items():                 # warm-up: disk caches, bytecode cache
        run(cmd, None if label == "ngspice" else env)
    out = {label: {"seconds": float("inf"), "cpu_seconds": float("inf")} for label in cmds}
    for _ in range(repeats):
        for label, cmd in cmds.items():
            t, stdout, cpu = run(cmd, None if label == "ngspice" else env)
            out[label]["seconds"] = min(out[label]["seconds"], t)
            out[label]["cpu_seconds"] = min(out[label]["cpu_seconds"], cpu)
            out[label]["p_e"] = ngspice_power(stdout) if label == "ngspice" else regshock_power(stdout)
    return out


HEAVY = ("numpy", "networkx", "sympy", "scipy.linalg", "scipy.optimize", "pint", "dask", "yaml", "threadpoolctl",
         "tqdm", "matplotlib", "pandas")
PROBE_CODE = rf"""
import contextlib, io, sys
from regshock_net.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    main(["simulate", "{NETLIST}", "--json"])
print(",".join(m for m in {HEAVY!r} if m in sys.modules))
"""
PHASES_CODE = r"""
import importlib, json, sys, time, types
wall0, cpu0 = time.perf_counter(), time.process_time()
needed = sys.argv[1].split(",")
out = {}
def step(name, fn):
    wall, cpu = time.perf_counter(), time.process_time()
    value = fn()
    out[name] = [time.perf_counter() - wall, time.process_time() - cpu]
    return value
imp = importlib.import_module
step("import regshock_net.cli (argparse, the command modules)", lambda: imp("regshock_net.cli"))
for name in ("numpy", "networkx", "sympy", "scipy.linalg", "scipy.optimize"):
    if name in needed:
        step("import " + name, lambda name=name: imp(name))
step("import the engine (core, symbolic, sim, analyses)", lambda: imp("regshock_net.analyses.results"))
step("import yaml + regshock_net.io.netlist", lambda: (imp("yaml"), imp("regshock_net.io.netlist")))
from regshock_net.cli.common import absent, load
if "pint" in needed:
    with absent("dask"):                 # as cli.common.load imports it
        step("import pint (without dask, as cli.common.load)", lambda: imp("pint"))
    from regshock_net.core.units import registry
    step("pint unit registry (from its disk cache)", registry)
args = types.SimpleNamespace(file=sys.argv[2], set=None, allow_outside=False)
nl = step("read the YAML netlist: units, expressions, checks", lambda: load(args))
from regshock_net.analyses.results import steady_state
from regshock_net.sim.model import Model
model = step("Model", lambda: Model(nl.network))
result = step("steady_state (reduction, codegen, shooting)", lambda: steady_state(model, periods=1, points=2001))
step("JSON", lambda: json.dumps(result.to_json(), default=float))
out["in-process total"] = [time.perf_counter() - wall0, time.process_time() - cpu0]
print(json.dumps(out))
"""


def phases(repeats: int, env: dict[str, str]) -> tuple[list[str], dict[str, list[float]]]:
    """The heavy modules `simulate` imports, and [wall, CPU] time [s] of each step of the
    command in a fresh process (those imports first, in the order the command needs them),
    each the best of `repeats` processes, with the interpreter's own start-up (`python -c pass`)."""
    needed = run([sys.executable, "-c", PROBE_CODE], env)[1].strip()
    start = [run([sys.executable, "-c", "pass"], env) for _ in range(repeats)]
    best = {"python start-up (python -c pass)": [min(r[0] for r in start), min(r[2] for r in start)]}
    for _ in range(repeats):
        steps = json.loads(run([sys.executable, "-c", PHASES_CODE, needed, NETLIST], env)[1])
        for name, (wall, cpu) in steps.items():
            old = best.get(name, [float("inf")] * 2)
            best[name] = [min(old[0], wall), min(old[1], cpu)]
    return needed.split(","), best


def rel(value: float, reference: float) -> float:
    return abs(value - reference) / abs(reference)


def report(res: dict[str, dict], cmds: dict[str, list[str]], repeats: int, cached: bool) -> dict:
    ref = res["regshock steady"]["p_e"]
    print(f"torque MMR rig (c_e = 1), whole processes, best of {repeats}; Python "
          f"{'with a bytecode cache' if cached else 'in the caller environment'}")
    print(f"{'command':<16} {'wall [ms]':>10} {'/ ngspice':>10} {'CPU [ms]':>9} {'/ ngspice':>10} "
          f"{'P_e [W]':>22} {'rel. error':>11}")
    for label, r in res.items():
        r["ratio_to_ngspice"] = r["seconds"] / res["ngspice"]["seconds"]
        r["cpu_ratio_to_ngspice"] = r["cpu_seconds"] / res["ngspice"]["cpu_seconds"]
        r["rel_error"] = rel(r["p_e"], ref)
        print(f"{label:<16} {r['seconds'] * 1e3:>10.0f} {r['ratio_to_ngspice']:>10.2f} {r['cpu_seconds'] * 1e3:>9.0f} "
              f"{r['cpu_ratio_to_ngspice']:>10.2f} {r['p_e']:>22.15g} {r['rel_error']:>11.1e}")
    for label, cmd in cmds.items():
        print(f"  {label}: {' '.join(Path(c).name if c == cmd[0] else c for c in cmd)}")
    ratio = res["regshock steady"]["ratio_to_ngspice"]
    print(f"ratio {ratio:.2f} target {TARGET:.1f} {'ok' if ratio <= TARGET else 'MISSED'} cpu ratio "
          f"{res['regshock steady']['cpu_ratio_to_ngspice']:.2f} ngspice P_e rel. error {res['ngspice']['rel_error']:.1e}")
    return {"rows": res, "ratio": ratio, "target": TARGET}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--as-is", action="store_true", help="run Python in the caller's environment unchanged")
    ap.add_argument("--phases", action="store_true", help="also time the steps of the regshock process")
    ap.add_argument("--tight", action="store_true", help="also run the deck at tight settings (about 15 s)")
    ap.add_argument("--work-precision", action="store_true", help="also the work-precision table: ngspice's "
                    "cheapest setting at 1e-4, 1e-6 and the tightest it reaches against the regshock 10 s run")
    ap.add_argument("--json", help="write every number to this file")
    args = ap.parse_args()
    ngspice = ngspice_binary()
    if ngspice is None:
        print("skipped: ngspice not found (apt-get install ngspice, or set NGSPICE=/path/to/ngspice)")
        return 0
    check_deck_matches_netlist()
    env = python_env(args.as_is)
    cmds = commands(ngspice)
    out = report(measure(cmds, args.repeats, env), cmds, args.repeats, not args.as_is)
    ref = out["rows"]["regshock steady"]["p_e"]
    if args.tight:
        with tempfile.TemporaryDirectory() as folder:
            t, stdout, _ = run([ngspice, "-b", str(tight_deck(folder))])
        p = ngspice_power(stdout)
        out["tight"] = {"seconds": t, "p_e": p, "rel_error": rel(p, ref), "settings": [TIGHT_OPTIONS, TIGHT_TRAN]}
        print(f"ngspice tight ({TIGHT_OPTIONS[9:]}, {TIGHT_TRAN}): {t:.2f} s, P_e {p:.7g} W, "
              f"signed rel. error {(p - ref) / ref:+.2e} (the clutches' distance from ideal)")
    if args.work_precision:
        out["work_precision"] = work_precision(ngspice, env, args.repeats, ref)
        print_work_precision(out["work_precision"])
    if args.phases:
        out["heavy_modules"], out["phases"] = phases(args.repeats, env)
        print(f"heavy modules the simulate command imports: {', '.join(out['heavy_modules'])}")
        print(f"where the regshock process spends its time (best of {args.repeats} fresh processes):")
        print(f"  {'step':<58} {'wall [ms]':>9} {'CPU [ms]':>9}")
        for name, (wall, cpu) in out["phases"].items():
            print(f"  {name:<58} {wall * 1e3:9.1f} {cpu * 1e3:9.1f}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
