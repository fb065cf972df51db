"""60 s transient of the 2-DOF quarter car (models/quarter_car_2dof.yaml, Table 6-1 car with
inerter, road displacement X sin(2 pi f t)): regshock_net against a plain scipy solve_ivp of the
same equations written by hand, at matched accuracy.

Measured quantity: the damper's mean power over the last second, [59 s, 60 s], from rest.
Reference: an independent closed-form (modal) solution of the same linear ODE in 40-digit
mpmath arithmetic (steady-state phasor plus the decaying free response, the square integrated
term by term). The free response has not died out at 59 s (the slowest mode decays at
0.27 1/s), so the reference is the transient value, not the steady state.

scipy baseline: states v_us, v_s, F_t (tyre force), F_s (suspension spring force) plus the
damper energy E (dE/dt = c (v_us - v_s)^2, an extra ODE state); road velocity = the exact
derivative of the sine; mean power = (E(60) - E(59)) / 1 s from one call with t_eval=[59, 60];
atol = 1e-3 rtol. The matched tolerance is the loosest rtol of the grid whose error, and the error
of every tighter grid rtol, is at most regshock_net's error.

Every time is the best of `--repeats` runs in this one process; ratios are regshock / scipy.

    python benchmarks/bench_quarter_car.py [--repeats 3] [--json out.json]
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

import mpmath as mp
import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import ROOT, best_of, fmt_time, machine, table  # noqa: E402

import regshock_net as rn  # noqa: E402
from regshock_net.sim.numeric_mode import numeric_mode  # noqa: E402
from regshock_net.sim.trajectory import run  # noqa: E402

MODEL = os.path.join(ROOT, "models", "quarter_car_2dof.yaml")
T_END, T_AVG = 60.0, 59.0
KEYS = ("m_s", "m_us", "k_s", "k_t", "c", "b", "X", "f")


# --- independent reference ------------------------------------------------------------------

def _state_matrix(P, num=float):
    """Hand-written A, B of x = [v_us, v_s, F_t, F_s], input v_r (road velocity).
    F_t = k_t (x_r - x_us), F_s = k_s (x_us - x_s), G = F_s + c (v_us - v_s):
    (m_us + b) a_us - b a_s = F_t - G,  -b a_us + (m_s + b) a_s = G."""
    ms, mu, ks, kt, c, b = (num(P[k]) for k in ("m_s", "m_us", "k_s", "k_t", "c", "b"))
    det = mu * ms + b * (mu + ms)
    A = [[-ms * c / det, ms * c / det, (ms + b) / det, -ms / det],
         [mu * c / det, -mu * c / det, b / det, mu / det],
         [-kt, 0, 0, 0],
         [ks, -ks, 0, 0]]
    B = [0, 0, kt, 0]
    return A, B


def exact_mean_damper_power(P, t0: float, t1: float, dps: int = 40):
    """(window mean, steady-state mean) of c (v_us - v_s)^2 from rest, in `dps` digits:
    x = Re(Xp e^{iwt}) + sum_k a_k v_k e^{lambda_k t}, squared and integrated exactly."""
    with mp.workdps(dps):
        A_, B_ = _state_matrix(P, mp.mpf)
        A, B = mp.matrix(A_), mp.matrix(B_)
        X, f, c = mp.mpf(P["X"]), mp.mpf(P["f"]), mp.mpf(P["c"])
        w = 2 * mp.pi * f
        Xp = mp.lu_solve(1j * w * mp.eye(4) - A, B * (X * w))      # v_r = Re(X w e^{iwt})
        xh0 = -mp.matrix([mp.re(v) for v in Xp])                    # x(0) = 0
        lam, V = mp.eig(A)
        a = mp.lu_solve(V, xh0)
        dv = Xp[0] - Xp[1]
        terms = [(1j * w, dv / 2), (-1j * w, mp.conj(dv) / 2)] + \
            [(lam[k], (V[0, k] - V[1, k]) * a[k]) for k in range(4)]
        tot = mp.mpc(0)
        T0, T1 = mp.mpf(t0), mp.mpf(t1)
        for s1, c1 in terms:
            for s2, c2 in terms:
                s = s1 + s2
                if abs(s) < mp.mpf(10) ** (5 - dps):
                    tot += c1 * c2 * (T1 - T0)
                else:
                    tot += c1 * c2 * (mp.exp(s * T1) - mp.exp(s * T0)) / s
        return float(c * mp.re(tot) / (T1 - T0)), float(c * abs(dv) ** 2 / 2), \
            [complex(v) for v in lam]


# --- scipy baseline ----------------------------------------------------------------------------

def make_rhs(P):
    ms, mu, ks, kt, c, b, X, f = (float(P[k]) for k in KEYS)
    w = 2 * math.pi * f
    det = mu * ms + b * (mu + ms)
    Xw = X * w
    cos = math.cos

    def rhs(t, y):
        vu, vs, Ft, Fs, _ = y
        dv = vu - vs
        G = Fs + c * dv
        return [((ms + b) * Ft - ms * G) / det, (b * Ft + mu * G) / det,
                kt * (Xw * cos(w * t) - vu), ks * dv, c * dv * dv]
    return rhs


def scipy_mean_power(rhs, method: str, rtol: float):
    sol = solve_ivp(rhs, (0.0, T_END), [0.0] * 5, method=method, rtol=rtol, atol=rtol * 1e-3,
                    t_eval=[T_AVG, T_END])
    if not sol.success:
        raise RuntimeError(sol.message)
    return (sol.y[4, 1] - sol.y[4, 0]) / (T_END - T_AVG), sol.nfev


# --- regshock_net -----------------------------------------------------------------------------

def regshock_cold():
    """YAML file -> every element's window energy, nothing cached."""
    net = rn.load_netlist(MODEL).network
    r = rn.simulate(net, T_END, average_from=T_AVG)
    return r.element_energies(), r


def fresh():
    sp.core.cache.clear_cache()


def breakdown(repeats: int):
    """One-off costs and propagation, each the best of `repeats` from scratch."""
    steps = {}

    def once():
        out, t = {}, time.perf_counter

        def lap(name, fn):
            t0 = t()
            v = fn()
            out[name] = t() - t0
            return v
        net = lap("load YAML", lambda: rn.load_netlist(MODEL).network)
        model = lap("Model (bind values, topology check)", lambda: rn.Model(net))
        key = model.mode_key(None)
        sysm = lap("ModeSystem (structure, dependent stores, M z = K k)", lambda: model.system(key))
        lap("code generation (ModeSystem._evaluator: nonzeros of M, K)", lambda: sysm._evaluator)
        lap("numeric solve (evaluate M, K; T = M^-1 K, rcond check)", lambda: numeric_mode(sysm, model.values, {}))
        lap("augmented matrix (states + node displacements + exosystem)", lambda: model.augmented(key))
        traj = lap("propagation 0..60 s (run)", lambda: run(model, T_END))
        lap("exact window energies 59..60 s (Van Loan)", lambda: traj.window(T_AVG, T_END))
        return out
    for _ in range(repeats):
        fresh()
        for k, v in once().items():
            steps[k] = min(steps.get(k, math.inf), v)
    return steps


FRESH_SNIPPET = r"""
import json, os, sys, time
t0 = time.perf_counter()
import regshock_net as rn
t1 = time.perf_counter()
net = rn.load_netlist(sys.argv[1]).network
r = rn.simulate(net, %(T_END)r, average_from=%(T_AVG)r)
r.element_energies()
t2 = time.perf_counter()
sys.path.insert(0, sys.argv[2])
from bench_quarter_car import make_rhs, scipy_mean_power
P = rn.load_netlist(sys.argv[1]).parameters
t3 = time.perf_counter()
scipy_mean_power(make_rhs(P), "DOP853", 1e-8)
t4 = time.perf_counter()
print(json.dumps(dict(import_rn=t1 - t0, first_rn=t2 - t1, first_scipy=t4 - t3)))
""" % dict(T_END=T_END, T_AVG=T_AVG)


def fresh_process() -> dict:
    """First calls in a new interpreter (import of regshock_net timed separately)."""
    import subprocess
    out = subprocess.run([sys.executable, "-c", FRESH_SNIPPET, MODEL, os.path.dirname(os.path.abspath(__file__))],
                         capture_output=True, text=True, check=True, env=dict(os.environ))
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args(argv)
    R = args.repeats

    nl = rn.load_netlist(MODEL)
    P = dict(nl.parameters)
    ref, ref_ss, lam = exact_mean_damper_power(P, T_AVG, T_END)
    print(f"quarter car 2-DOF, {T_END:g} s from rest, damper mean power over [{T_AVG:g}, {T_END:g}] s")
    print(f"machine: {machine()}")
    print(f"reference (40-digit modal solution): {ref:.16g} W   (steady state {ref_ss:.16g} W; "
          f"slowest decay rate {-max(l.real for l in lam if abs(l) > 1e-9):.4f} 1/s)")

    # regshock_net ----------------------------------------------------------------------------
    t_cold, (energies, res) = best_of(regshock_cold, R, setup=fresh)
    p_rs = res.mean_power("damper")
    err_rs = abs(p_rs - ref) / ref
    model = res.model
    key = model.mode_key(None)
    aug = model.augmented(key)

    def warm_setup():
        # no per-step caches from the previous repeat: the propagator keeps exponentials per step
        # length (_expm) and the sines' cos/sin tables per (step, count) (_trig)
        prop = aug.propagator
        for cache in (getattr(prop, "_expm", {}), getattr(prop, "_trig", {})):
            cache.clear()

    t_warm, res_w = best_of(lambda: rn.simulate(model, T_END, average_from=T_AVG), R, setup=warm_setup)
    assert res_w.mean_power("damper") == p_rs
    steps = breakdown(R)
    # Van Loan steps of the 1 s window, as second_moment counts them (1-norm of the balanced
    # matrix B = D^-1 M D); the 1-norm of M itself is printed for scale
    bal_norm = float(np.linalg.norm(aug.propagator.balanced[0], 1))
    raw_norm = float(np.linalg.norm(aug.M, 1))
    n_steps = max(1, int(np.ceil((T_END - T_AVG) * bal_norm / 0.5)))

    # scipy -----------------------------------------------------------------------------------
    rhs = make_rhs(P)
    grids = {"RK45": [1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11],
             "DOP853": [1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13]}
    sweep = {}
    for method, grid in grids.items():
        for rtol in grid:
            t0 = time.perf_counter()
            p, nfev = scipy_mean_power(rhs, method, rtol)
            sweep[(method, rtol)] = dict(time=time.perf_counter() - t0, err=abs(p - ref) / ref, nfev=nfev,
                                         value=p)
    matched = {}
    for method, grid in grids.items():
        ok = [all(sweep[(method, r)]["err"] <= err_rs for r in grid[i:]) for i in range(len(grid))]
        matched[method] = next((grid[i] for i in range(len(grid)) if ok[i]), None)

    selected = []
    for method in grids:
        if matched[method] == 1e-8:
            selected.append((method, 1e-8, "matched = fixed 1e-8"))
            continue
        if matched[method] is not None:
            selected.append((method, matched[method], "matched"))
        selected.append((method, 1e-8, "fixed 1e-8"))
    selected.append(("DOP853", 1e-13, "tightest"))
    rows, results = [], {}
    for method, rtol, why in selected:
        t, (p, nfev) = best_of(lambda: scipy_mean_power(rhs, method, rtol), R)
        e = abs(p - ref) / ref
        results[f"{method} rtol={rtol:g} ({why})"] = dict(time=t, err=e, nfev=nfev, value=p)
        rows.append([f"scipy {method}", f"rtol {rtol:g} ({why})", fmt_time(t), nfev, f"{e:.1e}",
                     f"{t_cold / t:.3g}", f"{t_warm / t:.3g}"])

    head = ["solver", "setting", "time", "nfev", "rel. error", "cold rs / this", "warm rs / this"]
    top = [["regshock_net", "cold: YAML -> all energies", fmt_time(t_cold), "-", f"{err_rs:.1e}", "1", "-"],
           ["regshock_net", "warm: Model reused", fmt_time(t_warm), "-", f"{err_rs:.1e}", "-", "1"]]
    print()
    print(table(head, top + rows))
    print("  rel. error: |P - P_ref| / P_ref of the damper's mean power over the last second")
    print(f"  regshock_net energy-balance residual {res.energy_balance_residual:.1e}; "
          f"Van Loan steps in the 1 s window: {n_steps} (1-norm of the balanced matrix {bal_norm:.1f}; "
          f"of M itself {raw_norm:.0f})")
    print()
    fp = fresh_process()
    print(f"first call in a fresh process: import regshock_net {fmt_time(fp['import_rn'])}, then "
          f"regshock_net cold {fmt_time(fp['first_rn'])} vs scipy DOP853 rtol 1e-8 "
          f"{fmt_time(fp['first_scipy'])} (ratio {fp['first_rn'] / fp['first_scipy']:.3g})")
    print()
    print("regshock_net error against the window length (damper mean power, against the 40-digit reference):")
    wrows, window_err = [], {}
    for t0 in (0.0, 30.0, T_AVG):
        ex_w = exact_mean_damper_power(P, t0, T_END)[0]
        e = abs(rn.simulate(model, T_END, average_from=t0).mean_power("damper") - ex_w) / ex_w
        window_err[f"{t0:g}-{T_END:g}"] = e
        wrows.append([f"[{t0:g}, {T_END:g}] s", f"{e:.1e}"])
    print(table(["window", "rel. error"], wrows))
    print()
    print("one-off costs vs propagation (regshock_net, each step best of "
          f"{R}, sympy cache cleared):")
    print(table(["step", "time"], [[k, fmt_time(v)] for k, v in steps.items()] +
                [["sum", fmt_time(sum(steps.values()))]]))
    print()
    print("solve_ivp sweep (single runs; atol = 1e-3 rtol):")
    print(table(["method", "rtol", "time", "nfev", "rel. error", "<= regshock error"],
                [[m, f"{r:g}", fmt_time(v["time"]), v["nfev"], f"{v['err']:.1e}",
                  "yes" if v["err"] <= err_rs else "no"] for (m, r), v in sweep.items()]))
    for method in grids:
        print(f"  matched rtol for {method}: {matched[method] if matched[method] else 'none on the grid'}")

    out = dict(reference=ref, reference_steady_state=ref_ss, regshock=dict(
        cold=t_cold, warm=t_warm, err=err_rs, window_errors=window_err, value=p_rs, steps=steps,
        energy_balance_residual=res.energy_balance_residual, van_loan_steps=n_steps, norm=raw_norm,
        balanced_norm=bal_norm),
        fresh_process=fp, scipy=results, sweep={f"{m} {r:g}": v for (m, r), v in sweep.items()},
        matched={k: v for k, v in matched.items()})
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=2)
    return out


if __name__ == "__main__":
    main()
