"""How the reduction scales with network size.

Families (every element has its own parameter symbol, as in a real netlist):

- chain N:  ground -k1,c1- n1 -k2,c2- n2 ... nN, a mass at every node, a force source at nN
            (2N states);
- ladder N: two rails of N/2 masses (u_i, l_i), springs + dampers along the rails, to ground at
            the first rung and across every rung, force source at the last upper mass;
- mixed N:  the chain, and at every mass a lead screw to a flywheel J_i, a gear (r = 3) to a
            second flywheel Jq_i and a rotational damper: mass, J_i and Jq_i are locked, so 2 of
            the 3 inertances per unit are dependent stores (2N states, 2N dependent stores).

Per N: Model(network) (binding the parameter values, topology checks); (a) ModeSystem
construction (structure, dependent stores, M z = K k), best of 3 with the sympy cache cleared;
(b) code generation ModeSystem._evaluator (one-off, what the first .numeric pays: one lambdify
over the nonzero entries of M and K) and the numeric solve .numeric(values) (best of 5, the
generated function cached, the per-values cache cleared); (c) .symbolic_solution (every
unknown: exact sparse Markowitz elimination, symbolic/elimination.py, then back-substitution);
(d) state_equations (with (c) cached: substitution of the user parameters, factor/cancel of
every nonzero entry) and printing it (str and LaTeX); the size of A (sum of sympy count_ops
over its entries).

Steps (b)-(d) are skipped once the power-law prediction from the two previous sizes exceeds
--cap seconds or what is left of --budget; a step that runs past --hard-cap is interrupted
(SIGALRM) and reported as '>cap'. Model and (a) run first for every size; the other steps then
run smallest size first, cheapest predicted first. --check compares (c) at the parameter values
with (b) for every size where both ran.

    python benchmarks/bench_reduction.py            # ~2 min
    python benchmarks/bench_reduction.py --full     # larger caps, no budget (many minutes)

--target measures the target of issue 10 item 5 instead: the symbolic state equations of the
ladder, cold (fresh Model, sympy caches cleared: Model + state_equations, the mode's
elimination solving only for the state derivatives), at --sizes (default 25,35,50,71,100): the
time at the largest size, the log-log slope over the sizes, and the accuracy (the symbolic
rows and A evaluated at the parameter values against the numeric solve):

    python benchmarks/bench_reduction.py --target [--sizes 25,100]
"""
from __future__ import annotations

import os

# one BLAS thread: on the 2-vCPU machine of the README, multi-threaded OpenBLAS made small dense
# linear algebra (a 121 x 121 SVD) take anywhere from 1.6 ms to 500 ms; set OPENBLAS_NUM_THREADS
# yourself to override
for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import json
import math
import sys
import time

import numpy as np
import sympy as sp

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import (Timeout, best_of, fmt_time, loglog_slope, machine, predict, table,  # noqa: E402
                     time_limit)

import regshock_net as rn  # noqa: E402
from regshock_net.components import (Damper, ForceSource, Gear, Inertia, LeadScrew, Mass,  # noqa: E402
                                     RotationalDamper, Spring)
from regshock_net.analyses.equations import state_equations  # noqa: E402
from regshock_net.sim.numeric_mode import numeric_mode  # noqa: E402
from regshock_net.symbolic.reduction import ModeSystem  # noqa: E402


# --- networks -----------------------------------------------------------------------------------

def _force(net, node):
    net.add(ForceSource("F", [node, "ground"], waveform=rn.Sine(amplitude=1.0, frequency=1.0)))


def _p(net: rn.Network, name: str, value: float) -> sp.Symbol:
    """A user parameter: the state equations come out in these symbols."""
    net.set_parameter(name, value, checked=False)      # bound before the element that reads it
    return sp.Symbol(name)


def chain(N: int) -> rn.Network:
    net = rn.Network(f"chain{N}")
    prev = "ground"
    for i in range(1, N + 1):
        n = f"n{i}"
        net.add(Mass(f"m{i}", [n], m=_p(net, f"m{i}", 1 + 0.1 * i)),
                Spring(f"k{i}", [prev, n], k=_p(net, f"k{i}", 1000 + 10 * i)),
                Damper(f"c{i}", [prev, n], c=_p(net, f"c{i}", 5 + 0.1 * i)))
        prev = n
    _force(net, prev)
    return net


def ladder(N: int) -> rn.Network:
    half = max(1, N // 2)
    net = rn.Network(f"ladder{N}")
    for rail in ("u", "l"):
        prev = "ground"
        for i in range(1, half + 1):
            n = f"{rail}{i}"
            net.add(Mass(f"m{n}", [n], m=_p(net, f"m_{n}", 1 + 0.1 * i)),
                    Spring(f"k{n}", [prev, n], k=_p(net, f"k_{n}", 1000 + 10 * i)),
                    Damper(f"c{n}", [prev, n], c=_p(net, f"c_{n}", 5 + 0.1 * i)))
            prev = n
    for i in range(1, half + 1):
        net.add(Spring(f"kr{i}", [f"u{i}", f"l{i}"], k=_p(net, f"kr{i}", 500 + i)),
                Damper(f"cr{i}", [f"u{i}", f"l{i}"], c=_p(net, f"cr{i}", 2 + 0.1 * i)))
    _force(net, f"u{half}")
    return net


def mixed(N: int) -> rn.Network:
    net = rn.Network(f"mixed{N}")
    prev = "ground"
    for i in range(1, N + 1):
        n, w, q = f"n{i}", f"w{i}", f"q{i}"
        net.add(Mass(f"m{i}", [n], m=_p(net, f"m{i}", 1 + 0.1 * i)),
                Spring(f"k{i}", [prev, n], k=_p(net, f"k{i}", 1000 + 10 * i)),
                Damper(f"c{i}", [prev, n], c=_p(net, f"c{i}", 5 + 0.1 * i)),
                LeadScrew(f"ls{i}", [n, "ground", w, "ground"], l=_p(net, f"l{i}", 0.01)),
                Inertia(f"J{i}", [w], J=_p(net, f"J{i}", 1e-4)),
                Gear(f"g{i}", [w, "ground", q, "ground"], r=_p(net, f"r{i}", 3)),
                Inertia(f"Jq{i}", [q], J=_p(net, f"Jq{i}", 2e-4)),
                RotationalDamper(f"cq{i}", [q, "ground"], c=_p(net, f"cq{i}", 1e-3)))
        prev = n
    _force(net, prev)
    return net


FAMILIES = {"chain": chain, "ladder": ladder, "mixed": mixed}


# --- the run ----------------------------------------------------------------------------------------

COLUMNS = ["construct", "codegen", "numeric", "symbolic", "equations"]


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description="reduction scaling benchmark")
    ap.add_argument("--sizes", default=None, help="default 2,4,8,16,32,64; with --target 25,35,50,71,100")
    ap.add_argument("--families", default="chain,ladder,mixed")
    ap.add_argument("--cap", type=float, default=30.0, help="skip a step predicted to take longer [s]")
    ap.add_argument("--hard-cap", type=float, default=45.0, help="interrupt a step after this [s]")
    ap.add_argument("--budget", type=float, default=110.0, help="total wall time to stay within [s]")
    ap.add_argument("--full", action="store_true",
                    help="cap 150 s, hard cap 300 s, no budget (tens of minutes)")
    ap.add_argument("--check", action="store_true",
                    help="check the symbolic solution at the parameter values against the numeric one")
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("--target", action="store_true",
                    help="only the ladder target of issue 10 item 5 (cold state equations at --sizes)")
    args = ap.parse_args(argv)
    if args.target:
        print(f"ladder symbolic state equations, cold; machine: {machine()}")
        res = target([int(x) for x in (args.sizes or ",".join(map(str, TARGET_SIZES))).split(",")])
        if args.json:
            with open(args.json, "w") as fh:
                json.dump(res, fh, indent=2)
        return res
    if args.full:
        args.cap, args.hard_cap, args.budget = 150.0, 300.0, math.inf
    sizes = [int(s) for s in (args.sizes or "2,4,8,16,32,64").split(",")]
    families = args.families.split(",")
    start = time.perf_counter()
    print(f"reduction scaling; machine: {machine()}")
    print(f"caps: predicted > {args.cap:g} s skipped, interrupted after "
          f"{args.hard_cap:g} s, budget {args.budget:g} s")
    results: dict = {fam: [] for fam in families}
    ctx: dict = {}

    # pass 1: cheap for every size -- Model, structure ----------------------------------------------
    for fam in families:
        for N in sizes:
            net = FAMILIES[fam](N)
            t_model, model = _timed(lambda: rn.Model(net))
            key = model.mode_key(None)
            br, cp = model.branches(key)
            make = lambda: ModeSystem(br, cp, model.nodes, dict(key))  # noqa: E731
            t1, sysm = _timed(make)
            if t1 < 1.0:                                 # best of 3 where it is cheap
                sp.core.cache.clear_cache()
                t1 = min(t1, best_of(make, 2, setup=sp.core.cache.clear_cache)[0])
            model._systems[key] = sysm
            row = dict(N=N, elements=len(model.elements), nodes=len(model.nodes), model=t_model,
                       construct=t1, states=sysm.n_states,
                       dependent=sum(1 for st in sysm.stores if st.state is None),
                       unknowns=sysm.M.shape[0], knowns=sysm.K.shape[1], symbols=len(sysm.symbols),
                       nnz=len(sysm.M.todok()))
            results[fam].append(row)
            ctx[(fam, N)] = dict(model=model, sysm=sysm, row=row)
            print(f"  {fam} N={N}: {sysm.n_states} states, M {sysm.M.shape[0]}x{sysm.M.shape[1]}, "
                  f"Model {fmt_time(t_model)}, construct {fmt_time(t1)}  "
                  f"[{time.perf_counter() - start:.0f} s]", flush=True)

    # pass 2: the expensive steps, cheapest predicted first, until caps or budget stop them --------
    def check(c):
        """Symbolic T at the parameter values against the numeric T (both must have run)."""
        if not args.check or "T" not in c or "num" not in c:
            return
        Ts = _at_values(c["T"], c["model"].values)
        c["row"]["symbolic = numeric"] = bool(np.allclose(Ts, c["num"].T, rtol=1e-8, atol=1e-10))

    def do_numeric(c):
        t_l, _ = _timed(lambda: c["sysm"]._evaluator)
        t_n, num = best_of(lambda: numeric_mode(c["sysm"], c["model"].values, {}), 5)
        c["row"].update(codegen=t_l, numeric=t_n)
        c["num"] = num
        check(c)
        return t_l + t_n

    def do_symbolic(c):
        t_s, T = _timed(lambda: c["sysm"].symbolic_solution)
        t0 = time.perf_counter()
        eq = state_equations(c["model"])
        t1 = time.perf_counter()
        txt, tex = str(eq), eq.latex()
        t2 = time.perf_counter()
        c["row"].update(symbolic=t_s, equations=t2 - t0, state_equations=t1 - t0, printing=t2 - t1,
                        chars=len(txt), latex_chars=len(tex),
                        ops_A=int(sum(sp.count_ops(e) for e in eq.A)),
                        ops_B=int(sum(sp.count_ops(e) for e in eq.B)))
        c["T"] = T
        check(c)
        return t_s + (t2 - t0)

    groups = {"numeric": (do_numeric, ("codegen", "numeric"), args.cap),
              "symbolic": (do_symbolic, ("symbolic", "equations"), args.cap)}
    order = {"numeric": 0, "symbolic": 1}
    tasks = {(fam, g): dict(i=0, ns=[], ts=[]) for fam in families for g in groups}
    while True:
        # smallest size first (every family gets its small cases), then cheapest predicted
        live = [(sizes[t["i"]], predict(t["ns"], t["ts"], sizes[t["i"]]), order[g], fam, g)
                for (fam, g), t in tasks.items() if t["i"] < len(sizes)]
        if not live:
            break
        _, pred, _, fam, g = min(live)
        task = tasks[(fam, g)]
        N = sizes[task["i"]]
        fn, cols, cap = groups[g]
        row = ctx[(fam, N)]["row"]
        left = args.budget - (time.perf_counter() - start)
        if pred > cap or pred > left:
            for c in cols:
                row[c] = f"(~{fmt_time(pred)})"
            task["i"] = len(sizes)                      # larger sizes: skipped too
            print(f"  {fam} N={N} {g}: skipped, predicted {fmt_time(pred)}", flush=True)
            continue
        try:
            with time_limit(args.hard_cap):
                t = fn(ctx[(fam, N)])
        except Timeout:
            for c in cols:
                row.setdefault(c, f">{args.hard_cap:g} s")
            task["i"] = len(sizes)
            continue
        task["ns"].append(N)
        task["ts"].append(t)
        task["i"] += 1
        print(f"  {fam} N={N} {g}: {fmt_time(t)}  [{time.perf_counter() - start:.0f} s]", flush=True)
    for fam in families:
        for row in results[fam]:
            for c in COLUMNS + ["ops_A"]:
                row.setdefault(c, "skip")

    # --- report ---------------------------------------------------------------------------------
    for fam, rows in results.items():
        print()
        print(f"{fam}:")
        head = ["N", "states", "dep.", "M size", "nnz(M)", "symbols", "Model", "(a) construct", "(b) codegen",
                "(b) numeric", "(c) symbolic", "(d) equations", "ops(A)"]
        body = [[r["N"], r.get("states", "-"), r.get("dependent", "-"),
                 f"{r.get('unknowns', '-')}x{r.get('unknowns', '-')}", r.get("nnz", "-"), r.get("symbols", "-"),
                 fmt_time(r.get("model")), fmt_time(r.get("construct")), fmt_time(r.get("codegen")),
                 fmt_time(r.get("numeric")), fmt_time(r.get("symbolic")), fmt_time(r.get("equations")),
                 r.get("ops_A", "-")]
                for r in rows]
        slopes = ["slope", "", "", "", "", ""]
        for col in ("model", "construct", "codegen", "numeric", "symbolic", "equations", "ops_A"):
            pts = [(r["N"], r[col]) for r in rows if isinstance(r.get(col), (int, float))
                   and not isinstance(r.get(col), bool) and r["N"] >= 4]
            floor = 0 if col == "ops_A" else 1e-4 if col in ("construct", "numeric") else 2e-3
            s = loglog_slope([p[0] for p in pts], [p[1] for p in pts], min_time=floor)
            slopes.append("-" if not np.isfinite(s) else f"{s:.2f}")
        print(table(head, body + [slopes]))
    print()
    print("times: Model once; (a) best of 3 (once if > 1 s), sympy cache cleared; (b) codegen")
    print("(ModeSystem._evaluator) once, numeric best of 5; (c), (d) once; '(~t)' skipped, predicted")
    print("time t; 'skip' skipped after a smaller size was;")
    print("slope = least-squares d log t / d log N over N >= 4 and t >= 2 ms (>= 0.1 ms for the best-of")
    print("columns construct, numeric; every N >= 4 for ops(A));")
    print("Model = rn.Model(network): parameter binding and topology checks, before (a)")
    flags = [r["symbolic = numeric"] for rows in results.values() for r in rows if "symbolic = numeric" in r]
    if flags:
        print(f"symbolic solution at the values equal to the numeric one: {sum(flags)} of {len(flags)} sizes")
    print(f"total {time.perf_counter() - start:.0f} s")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2, default=str)
    return results


def _at_values(T: sp.Matrix, values) -> np.ndarray:
    """A symbolic matrix evaluated at the parameter values (only its nonzero entries)."""
    out = np.zeros(T.shape)
    for (i, j), e in T.todok().items():
        out[i, j] = float(e.xreplace({x: values[x] for x in e.free_symbols}))
    return out


# --- the target of issue 10 item 5 ------------------------------------------------------------

TARGET_SIZES = (25, 35, 50, 71, 100)
TARGET_TIME, TARGET_SLOPE = 30.0, 2.2


def cold_state_equations(N: int):
    """(wall s, cpu s, model, equations): Model + state_equations of ladder(N), caches cleared."""
    from regshock_net.symbolic.elimination import _field
    net = ladder(N)
    sp.core.cache.clear_cache()
    _field.cache_clear()
    t0, c0 = time.perf_counter(), time.process_time()
    model = rn.Model(net)
    eq = state_equations(model)
    return time.perf_counter() - t0, time.process_time() - c0, model, eq


def target_accuracy(model, eq) -> float:
    """Largest difference, relative to the largest entry, between the symbolic state-derivative
    rows (element symbols) and A (user parameters) at the parameter values and the numeric
    solve of the same mode."""
    sysm = model.system(model.mode_key(None))
    num = model.numeric(model.mode_key(None))
    rows = [sysm.unknown_index[("d", i)] for i in range(sysm.n_states)]
    T = sp.zeros(len(rows), len(sysm.known_labels))
    for i, row in enumerate(sysm.symbolic_rows([("d", i) for i in range(sysm.n_states)])):
        for k, v in row.items():
            T[i, k] = v
    err_T = np.abs(_at_values(T, model.values) - num.T[rows]).max() / np.abs(num.T[rows]).max()
    err_A = np.abs(_at_values(eq.A, model.env) - num.A).max() / np.abs(num.A).max()
    return float(max(err_T, err_A))


def target(sizes) -> dict:
    """Cold symbolic state equations of the ladder at `sizes`; prints one line per size and a
    final summary line (parsed by run_all.py)."""
    walls, cpus, errs = [], [], []
    for N in sizes:
        wall, cpu, model, eq = cold_state_equations(N)
        err = target_accuracy(model, eq)
        walls.append(wall)
        cpus.append(cpu)
        errs.append(err)
        ops = int(sum(sp.count_ops(e) for e in eq.A) + sum(sp.count_ops(e) for e in eq.B))
        print(f"  ladder N={N}: {model.system(model.mode_key(None)).n_states} states, {fmt_time(wall)} "
              f"(cpu {fmt_time(cpu)}), ops(A, B) {ops}, symbolic vs numeric {err:.1e}", flush=True)
    slope = loglog_slope(sizes, walls, min_time=0.0)
    slope_cpu = loglog_slope(sizes, cpus, min_time=0.0)
    ok = walls[-1] <= TARGET_TIME and slope <= TARGET_SLOPE
    print(f"ladder target: N={sizes[-1]} {walls[-1]:.2f} s (cpu {cpus[-1]:.2f} s), slope {sizes[0]}-{sizes[-1]} "
          f"{slope:.2f} (cpu {slope_cpu:.2f}), max rel diff {max(errs):.1e}, "
          f"targets {TARGET_TIME:g} s and {TARGET_SLOPE:g}: {'ok' if ok else 'MISSED'}")
    return dict(sizes=list(sizes), wall=walls, cpu=cpus, slope=slope, slope_cpu=slope_cpu, max_rel_diff=max(errs),
                ok=ok)


def _timed(fn):
    t0 = time.perf_counter()
    v = fn()
    return time.perf_counter() - t0, v


if __name__ == "__main__":
    main()
