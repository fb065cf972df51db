"""Whole-process start-up of the `regshock` command line (issue 7, item 4).

Each command runs in a fresh process, the best of --repeats wall times (the commands taken in
turn, so that each sees the same phases of a shared host), and is compared with
`python -c "import numpy"` measured in the same run:

- `regshock --help`                                  (target <= 1.5x the numpy import)
- `regshock check models/mmr_rig_velocity.yaml`      (target <= 4x)
- `regshock simulate models/mmr_rig_torque.yaml --json`  (reported)

Also prints `import regshock_net` and which heavy modules it loads (none is the contract),
and which of them `check` and `simulate` load (neither networkx nor pint for these netlists,
whose units are coherent SI: core/units.py reads those without pint). With
Then the wall-time budgets that tests used to assert (tests assert no wall time; tests/README.md),
each the best of --repeats fresh processes on an input generated here, its ratio to the numpy
import of the same run, and ok / MISSED against the budget:

- `regshock mobility` (--json, and the text summary) and `regshock transfer --json` on the 20-mass
  chain of tests/cli/test_mobility_cli_large.py (budget 10 s each: it took 50 s and ended in an
  OverflowError before the nested form)
- `regshock check` on a netlist of 3000 parameters (tests/io/test_hostile.py; the issue's 5 s)

Every process (the numpy baseline too) runs with a bytecode cache, as on an ordinary install
(``bench_cli_ngspice.python_env``): this sandbox sets PYTHONDONTWRITEBYTECODE=1, which would
compile regshock's own modules from source in every process (about 50 ms more); --as-is keeps
the caller's environment, and the table then says so.

Then the disk cache of reduced modes (core.disk_cache), cold against cached: `regshock check
models/mmr_rig_velocity.yaml` and `regshock simulate models/mmr_rig_torque.yaml --t-end 10
--average-from 9 --json`, each with an empty cache folder (a new one per process: cold) and with
the folder a first run filled (cached), interleaved, best wall and CPU of --repeats; and the
cached check against `python -c "import numpy, scipy.linalg"` of the same run (issue 22, item 5:
target <= 2x), and the cached 10 s simulate against it too; then which heavy modules a process
running both commands on a filled cache loads (the numeric snapshot, io.netlist_snapshot: neither
sympy nor pint). Every process here uses a cache folder of its own under the temporary
directory, never the user's; --cache-only runs this part alone.
Usage: python benchmarks/bench_startup.py [--repeats N] [--as-is] [--cache-only] [--json FILE]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

from bench_cli_ngspice import python_env, run

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PY = sys.executable
REGSHOCK = [PY, "-m", "regshock_net"]
CASES = [
    ("python -c 'import numpy'", [PY, "-c", "import numpy"], None),
    ("python -c 'import regshock_net'", [PY, "-c", "import regshock_net"], None),
    ("regshock --help", REGSHOCK + ["--help"], 1.5),
    ("regshock check models/mmr_rig_velocity.yaml", REGSHOCK + ["check", "models/mmr_rig_velocity.yaml"], 4.0),
    ("regshock simulate models/mmr_rig_torque.yaml --json",
     REGSHOCK + ["simulate", "models/mmr_rig_torque.yaml", "--json"], None),
]


def wall(cmd: list[str], repeats: int, env: dict[str, str]) -> float:
    """Best wall time [s] of `cmd` over `repeats` fresh processes (output discarded)."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        best = min(best, time.perf_counter() - t0)
    return best


def chain20(n: int = 20) -> dict:
    """The chain of tests/cli/test_mobility_cli_large.py (chain_netlist): a force source at x0, n
    masses joined by springs and dampers, the last one on a spring and damper to a base node moved
    by a velocity source."""
    mass = [1.0 + 0.1 * i for i in range(n)]
    spring = [1000.0 + 25.0 * i for i in range(n)]
    damper = [0.5 + 0.03 * i for i in range(n)]
    els = [{"name": "push", "type": "force_source", "nodes": ["x0", "ground"],
            "waveform": {"shape": "sine", "amplitude": 1.0, "frequency": 1.0}}]
    for i in range(n):
        els.append({"name": f"m{i}", "type": "mass", "nodes": [f"x{i}"], "m": mass[i]})
        if i:
            els.append({"name": f"k{i}", "type": "spring", "nodes": [f"x{i - 1}", f"x{i}"], "k": spring[i]})
            els.append({"name": f"c{i}", "type": "damper", "nodes": [f"x{i - 1}", f"x{i}"], "c": damper[i]})
    els += [{"name": "kb", "type": "spring", "nodes": [f"x{n - 1}", "base"], "k": "40.0 N/m"},
            {"name": "cb", "type": "damper", "nodes": [f"x{n - 1}", "base"], "c": 2.0},
            {"name": "shaker", "type": "velocity_source", "nodes": ["base", "ground"],
             "waveform": {"shape": "sine", "amplitude": 0.01, "frequency": 2.0}}]
    return {"regshock": 1, "name": f"chain-{n}", "elements": els}


def many_parameters(n: int = 3000) -> str:
    """The netlist of tests/io/test_hostile.py::test_3000_parameters_are_checked."""
    lines = ["regshock: 1", "name: many-parameters", "parameters:"]
    for i in range(n):
        lines.append(f"  p{i}: {1 + i / 1000:g} N*s/m" if i % 2 == 0 or i < 2 else f"  p{i}: 0.5*p{i - 1} + 0.5*p{i - 2}")
    lines += ["elements:",
              "  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}",
              "  - {name: body, type: mass, nodes: [x], m: 1}",
              "  - {name: drag, type: damper, nodes: [x, ground], c: p%d}" % (n - 1),
              "analyses:", "  - {type: transient, t_end: 1}"]
    return "\n".join(lines) + "\n"


def budgets(folder: str) -> list[tuple[str, list[str], float]]:
    """(label, command, budget [s]) of the commands whose wall time tests used to assert."""
    import yaml
    chain, many = os.path.join(folder, "chain20.yaml"), os.path.join(folder, "many.yaml")
    with open(chain, "w") as fh:
        yaml.safe_dump(chain20(), fh)
    with open(many, "w") as fh:
        fh.write(many_parameters())
    at = ",".join(map(str, [0.05, 0.37, 1.3, 4.1, 9.7]))
    return [("mobility, 20-mass chain, --json", REGSHOCK + ["mobility", chain, "--port", "x0", "--at", at, "--json"], 10.0),
            ("mobility, 20-mass chain, text", REGSHOCK + ["mobility", chain, "--port", "x0,ground", "--at", at], 10.0),
            ("transfer, 20-mass chain, --json", REGSHOCK + ["transfer", chain, "--input", "shaker", "--output", "x0",
                                                           "--at", at, "--json"], 10.0),
            ("check, 3000 parameters", REGSHOCK + ["check", many], 5.0)]


HEAVY = ('sympy', 'pint', 'matplotlib', 'networkx', 'scipy.optimize', 'scipy.linalg', 'numpy')


def heavy_modules(argv: list[str] | None = None) -> str:
    """The heavy modules loaded by `import regshock_net`, or by `regshock ARGV...` run in-process."""
    run = "" if argv is None else f"from regshock_net.cli import main; main({argv!r}); "
    code = f"import sys, io, contextlib, regshock_net\nwith contextlib.redirect_stdout(io.StringIO()): {run or 'pass'}\n" \
           f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))"
    return subprocess.run([PY, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()


CACHE_TARGET = 2.0        # cached check / python -c "import numpy, scipy.linalg"
CACHE_CASES = [("check models/mmr_rig_velocity.yaml", REGSHOCK + ["check", "models/mmr_rig_velocity.yaml"]),
               ("simulate models/mmr_rig_torque.yaml --t-end 10",
                REGSHOCK + ["simulate", "models/mmr_rig_torque.yaml", "--t-end", "10", "--average-from", "9", "--json"])]
LINALG = [PY, "-c", "import numpy, scipy.linalg"]


def cold_versus_cached(repeats: int, env: dict[str, str]) -> dict:
    """Best (wall, CPU) [s] of each CACHE_CASES command with an empty disk cache and a filled one,
    and of the numpy + scipy.linalg import, interleaved."""
    with tempfile.TemporaryDirectory() as folder:
        filled = dict(env, REGSHOCK_CACHE_DIR=os.path.join(folder, "filled"))
        for _, cmd in CACHE_CASES:
            run(cmd, filled)                                   # fills the cache (and the bytecode cache)
        best: dict[str, list[float]] = {}

        def keep(label: str, timing: tuple) -> None:
            old = best.get(label, [float("inf")] * 2)
            best[label] = [min(old[0], timing[0]), min(old[1], timing[2])]
        for i in range(repeats):
            keep("import numpy, scipy.linalg", run(LINALG, env))
            for label, cmd in CACHE_CASES:
                keep(f"{label}, cold", run(cmd, dict(env, REGSHOCK_CACHE_DIR=os.path.join(folder, f"cold{i}"))))
                keep(f"{label}, cached", run(cmd, filled))
    return best


def print_cold_versus_cached(best: dict, repeats: int) -> dict:
    base = best["import numpy, scipy.linalg"]
    print(f"disk cache of reduced modes, best of {repeats} processes (wall, CPU = user + system):")
    print(f"{'command':<56} {'wall [ms]':>10} {'CPU [ms]':>9} {'/ linalg import (wall, CPU)':>28}")
    for label, (wall, cpu) in best.items():
        print(f"{label:<56} {wall * 1e3:>10.0f} {cpu * 1e3:>9.0f} {wall / base[0]:>18.2f} {cpu / base[1]:>9.2f}")
    summary = {}
    for label, _ in CACHE_CASES:
        cold, cached = best[f"{label}, cold"], best[f"{label}, cached"]
        summary[label] = {"cached_over_cold": cached[0] / cold[0], "cpu_cached_over_cold": cached[1] / cold[1]}
        print(f"cached / cold, {label}: {cached[0] / cold[0]:.2f} (CPU {cached[1] / cold[1]:.2f})")
    check = best[f"{CACHE_CASES[0][0]}, cached"]
    ratio, cpu = check[0] / base[0], check[1] / base[1]
    print(f"cache ratio {ratio:.2f} cpu {cpu:.2f} target {CACHE_TARGET:.1f} {'ok' if ratio <= CACHE_TARGET else 'MISSED'}"
          f" (cached check / python -c 'import numpy, scipy.linalg')")
    summary["check_over_linalg_import"] = {"wall": ratio, "cpu": cpu, "target": CACHE_TARGET}
    run10 = best[f"{CACHE_CASES[1][0]}, cached"]
    print(f"lean simulate ratio {run10[0] / base[0]:.2f} cpu {run10[1] / base[1]:.2f} (cached 10 s simulate / "
          f"python -c 'import numpy, scipy.linalg')")
    summary["simulate_over_linalg_import"] = {"wall": run10[0] / base[0], "cpu": run10[1] / base[1]}
    return summary


LEAN_CODE = """import contextlib, io, sys
from regshock_net.cli import main
for argv in {argvs!r}:
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(argv) == 0
print(sorted(m for m in ('sympy', 'pint', 'numba') if m in sys.modules))
"""


def cached_heavy_modules(env: dict[str, str]) -> str:
    """The heavy modules a process running every CACHE_CASES command on a filled cache loads
    (issue 22, item 5: neither sympy nor pint); the cache filled by a first process."""
    code = LEAN_CODE.format(argvs=[cmd[len(REGSHOCK):] for _, cmd in CACHE_CASES])
    with tempfile.TemporaryDirectory() as folder:
        filled = dict(env, REGSHOCK_CACHE_DIR=folder)
        run([PY, "-c", code], filled)
        return run([PY, "-c", code], filled)[1].strip()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--as-is", action="store_true", help="keep the caller's environment (no bytecode cache "
                    "where PYTHONDONTWRITEBYTECODE is set)")
    ap.add_argument("--json", help="write every number to this file")
    ap.add_argument("--cache-only", action="store_true", help="only the disk cache's cold-versus-cached rows")
    args = ap.parse_args()
    env = python_env(args.as_is)
    if args.cache_only:
        summary = print_cold_versus_cached(cold_versus_cached(args.repeats, env), args.repeats)
        summary["cached_heavy_modules"] = lean = cached_heavy_modules(env)
        print(f"heavy modules after the cached commands: {lean}")
        if args.json:
            with open(args.json, "w") as fh:
                json.dump({"disk_cache": summary}, fh, indent=1)
        return 0
    for _, cmd, _ in CASES:        # warm the disk caches (pint, .pyc)
        subprocess.run(cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, check=True)
    times = {label: float("inf") for label, _, _ in CASES}
    for _ in range(args.repeats):          # interleaved: every command sees the same phases of a noisy host
        for label, cmd, _ in CASES:
            times[label] = min(times[label], wall(cmd, 1, env))
    base = times[CASES[0][0]]
    print(f"start-up, best of {args.repeats} processes; baseline python -c 'import numpy' = {base * 1e3:.0f} ms")
    if env.get("PYTHONDONTWRITEBYTECODE"):
        print("(PYTHONDONTWRITEBYTECODE is set: regshock's modules are compiled in every process)")
    print(f"{'command':<56} {'time [ms]':>10} {'ratio':>7} {'target':>7}")
    rows = []
    for label, _, target in CASES:
        ratio = times[label] / base
        verdict = "" if target is None else ("ok" if ratio <= target else "MISSED")
        print(f"{label:<56} {times[label] * 1e3:>10.0f} {ratio:>7.2f} "
              f"{'' if target is None else f'{target:.1f}x':>7} {verdict}")
        rows.append({"command": label, "seconds": times[label], "ratio": ratio, "target": target})
    with tempfile.TemporaryDirectory() as folder:
        jobs = budgets(folder)
        spent = {label: float("inf") for label, _, _ in jobs}
        for _ in range(args.repeats):
            for label, cmd, _ in jobs:
                spent[label] = min(spent[label], wall(cmd, 1, env))
    print(f"budgets (wall time the tests no longer assert), best of {args.repeats} processes:")
    print(f"{'command':<56} {'time [ms]':>10} {'ratio':>7} {'budget':>7}")
    budget_rows = []
    for label, _, budget in jobs:
        ok = "ok" if spent[label] <= budget else "MISSED"
        print(f"{label:<56} {spent[label] * 1e3:>10.0f} {spent[label] / base:>7.2f} {budget:>6.0f}s {ok}")
        budget_rows.append({"command": label, "seconds": spent[label], "ratio": spent[label] / base, "budget": budget})
    cache_best = cold_versus_cached(args.repeats, env)
    cache_summary = print_cold_versus_cached(cache_best, args.repeats)
    cache_summary["cached_heavy_modules"] = lean = cached_heavy_modules(env)
    print(f"heavy modules after the cached commands: {lean}")
    mods = heavy_modules()
    print(f"heavy modules after 'import regshock_net': {mods}")
    by_command = {label: heavy_modules(cmd[len(REGSHOCK):]) for label, cmd, _ in CASES[3:]}
    for label, loaded in by_command.items():
        print(f"heavy modules after '{label}': {loaded}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"rows": rows, "budgets": budget_rows, "disk_cache": {"best": cache_best, **cache_summary}, "heavy_modules": mods, "heavy_modules_by_command": by_command}, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
