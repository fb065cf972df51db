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
Every process (the numpy baseline too) runs with a bytecode cache, as on an ordinary install
(``bench_cli_ngspice.python_env``): this sandbox sets PYTHONDONTWRITEBYTECODE=1, which would
compile regshock's own modules from source in every process (about 50 ms more); --as-is keeps
the caller's environment, and the table then says so.
Usage: python benchmarks/bench_startup.py [--repeats N] [--as-is] [--json FILE]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

from bench_cli_ngspice import python_env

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


HEAVY = ('sympy', 'pint', 'matplotlib', 'networkx', 'scipy.optimize', 'scipy.linalg', 'numpy')


def heavy_modules(argv: list[str] | None = None) -> str:
    """The heavy modules loaded by `import regshock_net`, or by `regshock ARGV...` run in-process."""
    run = "" if argv is None else f"from regshock_net.cli import main; main({argv!r}); "
    code = f"import sys, io, contextlib, regshock_net\nwith contextlib.redirect_stdout(io.StringIO()): {run or 'pass'}\n" \
           f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))"
    return subprocess.run([PY, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--as-is", action="store_true", help="keep the caller's environment (no bytecode cache "
                    "where PYTHONDONTWRITEBYTECODE is set)")
    ap.add_argument("--json", help="write every number to this file")
    args = ap.parse_args()
    env = python_env(args.as_is)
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
    mods = heavy_modules()
    print(f"heavy modules after 'import regshock_net': {mods}")
    by_command = {label: heavy_modules(cmd[len(REGSHOCK):]) for label, cmd, _ in CASES[3:]}
    for label, loaded in by_command.items():
        print(f"heavy modules after '{label}': {loaded}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"rows": rows, "heavy_modules": mods, "heavy_modules_by_command": by_command}, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
