"""How the reduction scales with network size.

Families (every element has its own parameter symbol, as in a real netlist):

- chain N:  ground -k1,c1- n1 -k2,c2- n2 ... nN, a mass at every node, a force source at nN
            (2N states);
- ladder N: two rails of N/2 masses (u_i, l_i), springs + dampers along the rails, to ground at
            the first rung and across every rung, force source at the last upper mass;
- mixed N:  the chain, and at every mass a lead screw to a flywheel J_i, a gear (r = 3) to a
            second flywheel Jq_i and a rotational damper: mass, J_i and Jq_i are locked, so 2 of
            the 3 inertances per unit are dependent stores (2N states, 2N dependent stores).

Per N: Model(network) (binding the parameter values, topology checks); (a) ModeSystem construction (structure, dependent stores, M z = K k), best of 3 with the
sympy cache cleared; (b) lambdify of M, K (one-off, what the first .numeric pays) and the numeric
solve .numeric(values) (best of 5, lambdified functions cached); (c) .symbolic_solution;
(d) state_equations (with (c) cached: substitution of the user parameters, factor/cancel of every
entry) and printing it (str and LaTeX); the size of A (sum of sympy count_ops over its entries).

What-if columns (clearly not the engine, computed here to size the fixes the README describes):
(b*) lambdify of the nonzero entries only, with identifier-safe argument symbols; (c*) the same
DomainMatrix LU solve with the matrices converted to the fraction field in sparse format.

Expensive steps are skipped once the power-law prediction from the two previous sizes exceeds
--cap seconds (--whatif-cap for the what-if columns) or what is left of --budget; a step that
runs past --hard-cap is interrupted (SIGALRM) and reported as '>cap'. Cheap steps (a) and the
numeric what-if run first for every size; the expensive ones then run cheapest-predicted first.

    python benchmarks/bench_reduction.py            # ~2 min
    python benchmarks/bench_reduction.py --full     # larger caps, no budget (many minutes)
"""
from __future__ import annotations

import os

# one BLAS thread: on the 2-vCPU machine of the README, multi-threaded OpenBLAS made a 121 x 121
# SVD take anywhere from 1.6 ms to 500 ms; set OPENBLAS_NUM_THREADS yourself to override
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
from regshock_net.equations import state_equations  # noqa: E402
from regshock_net.reduction import ModeSystem  # noqa: E402


# --- networks -----------------------------------------------------------------------------------

def _force(net, node):
    net.add(ForceSource("F", [node, "ground"], waveform=rn.Sine(amplitude=1.0, frequency=1.0)))


def _p(net: rn.Network, name: str, value: float) -> sp.Symbol:
    """A user parameter: the state equations come out in these symbols."""
    net.set_parameter(name, value)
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


# --- what-if helpers (not the engine) ----------------------------------------------------------------

def sparse_lambdify(sysm: ModeSystem):
    """Nonzero entries of M and K, lambdified with identifier-safe symbols; returns evaluate()."""
    safe = sp.symbols(f"p0:{len(sysm.symbols)}")
    rep = dict(zip(sysm.symbols, safe))
    parts = []
    for Mat in (sysm.M, sysm.K):
        d = Mat.todok()
        keys = list(d)
        f = sp.lambdify(safe, [d[k].xreplace(rep) for k in keys], "math")
        parts.append((f, np.array([k[0] for k in keys], dtype=int), np.array([k[1] for k in keys], dtype=int),
                      Mat.shape))

    def evaluate(vals):
        out = []
        for f, r, c, shape in parts:
            A = np.zeros(shape)
            A[r, c] = f(*vals)
            out.append(A)
        return np.linalg.solve(out[0], out[1])
    return evaluate


def sparse_symbolic(sysm: ModeSystem) -> sp.Matrix:
    """The engine's DomainMatrix LU solve, with sparse conversion to the fraction field."""
    from sympy.polys.matrices import DomainMatrix
    dom = sp.QQ.frac_field(*([sp.pi] + sysm.symbols))
    Md = DomainMatrix.from_list_sympy(*sysm.M.shape, sysm.M.tolist()).to_sparse().convert_to(dom)
    Kd = DomainMatrix.from_list_sympy(*sysm.K.shape, sysm.K.tolist()).to_sparse().convert_to(dom)
    return Md.lu_solve(Kd).to_Matrix()


# --- the run ----------------------------------------------------------------------------------------

COLUMNS = ["construct", "lambdify", "numeric", "symbolic", "equations", "lambdify*", "symbolic*"]


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description="reduction scaling benchmark")
    ap.add_argument("--sizes", default="2,4,8,16,32,64")
    ap.add_argument("--families", default="chain,ladder,mixed")
    ap.add_argument("--cap", type=float, default=30.0, help="skip a step predicted to take longer [s]")
    ap.add_argument("--whatif-cap", type=float, default=10.0, help="the same for the what-if columns [s]")
    ap.add_argument("--hard-cap", type=float, default=45.0, help="interrupt a step after this [s]")
    ap.add_argument("--budget", type=float, default=110.0, help="total wall time to stay within [s]")
    ap.add_argument("--full", action="store_true",
                    help="cap 150 s, hard cap 300 s, no budget (tens of minutes)")
    ap.add_argument("--check", action="store_true", help="check what-if results against the engine")
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args(argv)
    if args.full:
        args.cap, args.whatif_cap, args.hard_cap, args.budget = 150.0, 150.0, 300.0, math.inf
    sizes = [int(s) for s in args.sizes.split(",")]
    families = args.families.split(",")
    start = time.perf_counter()
    print(f"reduction scaling; machine: {machine()}")
    print(f"caps: predicted > {args.cap:g} s (what-if {args.whatif_cap:g} s) skipped, interrupted after "
          f"{args.hard_cap:g} s, budget {args.budget:g} s")
    results: dict = {fam: [] for fam in families}
    ctx: dict = {}

    # pass 1: cheap for every size -- structure, sparse numeric what-if ---------------------------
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
            vals = [model.values[x] for x in sysm.symbols]
            row["lambdify*"], ev = _timed(lambda: sparse_lambdify(sysm))
            row["numeric*"], T_ev = best_of(lambda: ev(vals), 5)
            results[fam].append(row)
            ctx[(fam, N)] = dict(model=model, sysm=sysm, row=row, T_ev=T_ev)
            print(f"  {fam} N={N}: {sysm.n_states} states, M {sysm.M.shape[0]}x{sysm.M.shape[1]}, "
                  f"construct {fmt_time(t1)}, lambdify* {fmt_time(row['lambdify*'])}, "
                  f"numeric* {fmt_time(row['numeric*'])}  [{time.perf_counter() - start:.0f} s]", flush=True)

    # pass 2: the expensive steps, cheapest predicted first, until caps or budget stop them --------
    def do_numeric(c):
        t_l, _ = _timed(lambda: c["sysm"]._lambdas)
        t_n, num = best_of(lambda: c["sysm"].numeric(c["model"].values), 5,
                           setup=lambda: c["sysm"].__dict__.pop("_numeric_cache", None))
        c["row"].update(lambdify=t_l, numeric=t_n)
        c["row"]["numeric* agrees"] = bool(np.allclose(c["T_ev"], num.T, rtol=1e-9, atol=1e-12))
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
        if args.check and "Ts" in c:
            c["row"]["symbolic* agrees"] = bool((c["Ts"] - T).applyfunc(sp.cancel).is_zero_matrix)
        return t_s + (t2 - t0)

    def do_sparse_symbolic(c):
        t, Ts = _timed(lambda: sparse_symbolic(c["sysm"]))
        c["row"]["symbolic*"] = t
        c["Ts"] = Ts
        if args.check and "T" in c:
            c["row"]["symbolic* agrees"] = bool((Ts - c["T"]).applyfunc(sp.cancel).is_zero_matrix)
        return t

    groups = {"numeric": (do_numeric, ("lambdify", "numeric"), args.cap),
              "symbolic": (do_symbolic, ("symbolic", "equations"), args.cap),
              "symbolic*": (do_sparse_symbolic, ("symbolic*",), args.whatif_cap)}
    order = {"numeric": 0, "symbolic": 1, "symbolic*": 2}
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
        head = ["N", "states", "dep.", "M size", "nnz(M)", "symbols", "Model", "(a) construct", "(b) lambdify",
                "(b) numeric", "(c) symbolic", "(d) equations", "ops(A)", "lambdify*", "numeric*",
                "symbolic*"]
        body = [[r["N"], r.get("states", "-"), r.get("dependent", "-"),
                 f"{r.get('unknowns', '-')}x{r.get('unknowns', '-')}", r.get("nnz", "-"), r.get("symbols", "-"),
                 fmt_time(r.get("model")), fmt_time(r.get("construct")), fmt_time(r.get("lambdify")), fmt_time(r.get("numeric")),
                 fmt_time(r.get("symbolic")), fmt_time(r.get("equations")), r.get("ops_A", "-"),
                 fmt_time(r.get("lambdify*")), fmt_time(r.get("numeric*")), fmt_time(r.get("symbolic*"))]
                for r in rows]
        slopes = ["slope", "", "", "", "", ""]
        for col in ("model", "construct", "lambdify", "numeric", "symbolic", "equations", "ops_A", "lambdify*",
                    "numeric*", "symbolic*"):
            pts = [(r["N"], r[col]) for r in rows if isinstance(r.get(col), (int, float))
                   and not isinstance(r.get(col), bool) and r["N"] >= 4]
            floor = 0 if col == "ops_A" else 1e-4 if col in ("construct", "numeric", "numeric*") else 2e-3
            s = loglog_slope([p[0] for p in pts], [p[1] for p in pts], min_time=floor)
            slopes.append("-" if not np.isfinite(s) else f"{s:.2f}")
        print(table(head, body + [slopes]))
    print()
    print("times: (a) best of 3 (once if > 1 s), sympy cache cleared; (b) lambdify once, numeric best of 5;")
    print("(c), (d) once; '(~t)' skipped, predicted time t; 'skip' skipped after a smaller size was;")
    print("slope = least-squares d log t / d log N over N >= 4 and t >= 2 ms (>= 0.1 ms for the best-of")
    print("columns construct, numeric, numeric*; every N >= 4 for ops(A));")
    print("* what-if, not the engine: lambdify* = nonzero entries with safe symbols, symbolic* = sparse")
    print("  conversion before the same LU solve")
    print("Model = rn.Model(network): parameter binding and topology checks, before (a)")
    for what in ("numeric* agrees", "symbolic* agrees"):
        flags = [r[what] for rows in results.values() for r in rows if what in r]
        if flags:
            print(f"{what.split()[0]} equal to the engine's result: {sum(flags)} of {len(flags)} sizes")
    print(f"total {time.perf_counter() - start:.0f} s")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2, default=str)
    return results


def _timed(fn):
    t0 = time.perf_counter()
    v = fn()
    return time.perf_counter() - t0, v


if __name__ == "__main__":
    main()
