"""Benchmark: the torque-source MMR clamped rig (thesis 3.2.3, Table 3-5 row c_e = 1).

T0 sin(2 pi 10 t) on the primary inertia J_2 = 0.105 with c_m = 15 on it, an MMR, generator
J_g = 0.221 loaded by c_e = 1; a 10 s transient from rest. Three solvers, each run once:

  regshock_net   models/mmr_rig_torque.yaml, exact within each mode, events by root finding
                 on the exact solution (time includes building the model: symbolic reduction)
  solve_ivp      a hand-written event loop: DOP853, rtol 1e-12, atol 1e-16, terminal events
                 for the clutch torque reaching zero (engaged) and a slip reaching zero
                 (disengaged), the two modes' equations written out below
  fixed step     the thesis's search (Appendix A(ii)): a fixed step dt (classical RK4 here),
                 the mode switched at the first grid point where the sign test changes, the
                 re-engaged state set to the input shaft's speed, as the MATLAB scripts do

Reported: wall time and ratio to regshock_net, mean electrical (load) power over the last
second relative to regshock_net's and to solve_ivp's, and the largest event-time difference.

    python benchmarks/bench_mmr_torque.py [--dt 1e-4]
"""
from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parents[1]
T0, F, J2, CM, JG, CE = 1.0, 10.0, 0.105, 15.0, 0.221, 1.0
W = 2 * math.pi * F
T_END, T_AVG = 10.0, 9.0


def torque(t):
    return T0 * math.sin(W * t)


# --- (0) regshock_net --------------------------------------------------------------------------

def run_regshock():
    import regshock_net as rn
    rn.load_netlist, rn.simulate                 # the package loads these lazily: import before timing
    t = time.perf_counter()
    nl = rn.load_netlist(ROOT / "models" / "mmr_rig_torque.yaml",
                         {"T0": T0, "f": F, "J_2": J2, "c_m": CM, "J_g": JG, "c_e": CE})
    r = rn.simulate(nl.network, T_END, average_from=T_AVG)
    p = r.mean_power("electrical")
    elapsed = time.perf_counter() - t
    events = [(e.t, "off" if e.state == "off" else ("on+" if e.element.endswith("forward") else "on-"))
              for e in r.events]
    return elapsed, p, events, r.energy_balance_residual


# --- (a) solve_ivp event loop ------------------------------------------------------------------
# engaged with sign s (s = +1 forward clutch, -1 backward): w_g = s w_in and
#     (J_2 + J_g) w_in' = T - (c_m + c_e) w_in,   clutch torque T_c = s (J_g w_in' + c_e w_in) >= 0
# disengaged: J_2 w_in' = T - c_m w_in,  J_g w_g' = -c_e w_g,  slips w_g - w_in >= 0, w_g + w_in >= 0
# y = [w_in, w_g, E] with E' = c_e w_g^2 (the load's energy)

def _engaged_rhs(s):
    def f(t, y):
        a = (torque(t) - (CM + CE) * y[0]) / (J2 + JG)
        return [a, s * a, CE * y[1] ** 2]
    return f


def _disengaged_rhs(t, y):
    return [(torque(t) - CM * y[0]) / J2, -CE * y[1] / JG, CE * y[1] ** 2]


def run_solve_ivp(rtol=1e-12, atol=1e-16):
    t0 = time.perf_counter()
    t, y, mode = 0.0, np.zeros(3), +1          # from rest the forward clutch engages (T' > 0)
    events, marks = [], {}
    while t < T_END:
        t_stop = T_AVG if t < T_AVG else T_END
        if mode == 0:
            evs = [lambda t, y: y[1] - y[0], lambda t, y: y[1] + y[0]]
            rhs = _disengaged_rhs
        else:
            s = mode
            evs = [lambda t, y, s=s: s * (JG * (torque(t) - (CM + CE) * y[0]) / (J2 + JG) + CE * y[0])]
            rhs = _engaged_rhs(s)
        for e in evs:
            e.terminal, e.direction = True, -1
        sol = solve_ivp(rhs, (t, t_stop), y, method="DOP853", rtol=rtol, atol=atol, events=evs)
        if sol.status == 1:
            i = next(j for j, te in enumerate(sol.t_events) if te.size)
            t, y = float(sol.t_events[i][0]), sol.y_events[i][0].copy()
            if mode == 0:
                mode = +1 if i == 0 else -1
                y[1] = mode * y[0]                 # engaged: locked (the speeds are equal here)
                events.append((t, "on+" if mode > 0 else "on-"))
            else:
                mode = 0
                events.append((t, "off"))
        else:
            t, y = t_stop, sol.y[:, -1].copy()
            marks[t] = y[2]
    elapsed = time.perf_counter() - t0
    return elapsed, (marks[T_END] - marks[T_AVG]) / (T_END - T_AVG), events


# --- (b) the thesis's fixed-step search --------------------------------------------------------

def run_fixed_step(dt=1e-4):
    t0 = time.perf_counter()
    n = int(round(T_END / dt))
    n_avg = int(round(T_AVG / dt))
    y = np.zeros(3)
    mode = +1
    events = []
    e_avg = None

    def rhs(t, y, mode):
        if mode == 0:
            return np.array(_disengaged_rhs(t, y))
        return np.array(_engaged_rhs(mode)(t, y))
    for k in range(n):
        t = k * dt
        k1 = rhs(t, y, mode)
        k2 = rhs(t + dt / 2, y + dt / 2 * k1, mode)
        k3 = rhs(t + dt / 2, y + dt / 2 * k2, mode)
        k4 = rhs(t + dt, y + dt * k3, mode)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t = (k + 1) * dt
        if k + 1 == n_avg:
            e_avg = y[2]
        if mode == 0:                              # re-engage when the input catches up
            if y[1] - abs(y[0]) < 0:
                mode = 1 if y[0] > 0 else -1
                y[1] = mode * y[0]                 # the thesis restarts from the input's speed
                events.append((t, "on+" if mode > 0 else "on-"))
        else:                                      # disengage when the generator torque < 0
            a = (torque(t) - (CM + CE) * y[0]) / (J2 + JG)
            if mode * (JG * a + CE * y[0]) < 0:
                mode = 0
                events.append((t, "off"))
    elapsed = time.perf_counter() - t0
    return elapsed, (y[2] - e_avg) / (T_END - T_AVG), events


# --- report ------------------------------------------------------------------------------------

def event_error(a, b):
    """Largest |t_a - t_b| over events matched in order; None if the sequences differ."""
    if len(a) != len(b) or any(x[1] != y[1] for x, y in zip(a, b)):
        return None
    return max((abs(x[0] - y[0]) for x, y in zip(a, b)), default=0.0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dt", type=float, default=1e-4, help="fixed step of the thesis-style search")
    args = ap.parse_args(argv)

    t_rs, p_rs, ev_rs, balance = run_regshock()
    t_iv, p_iv, ev_iv = run_solve_ivp()
    t_fx, p_fx, ev_fx = run_fixed_step(args.dt)

    def fmt(x, spec=".2e"):
        return "n/a" if x is None else format(x, spec)

    rows = [("regshock_net", t_rs, p_rs, ev_rs), ("solve_ivp DOP853 1e-12", t_iv, p_iv, ev_iv),
            (f"fixed step dt={args.dt:g}", t_fx, p_fx, ev_fx)]
    print(f"torque-source MMR: T0 = {T0} N m at {F:g} Hz, J_2 = {J2}, c_m = {CM}, J_g = {JG}, c_e = {CE}; "
          f"{T_END:g} s from rest, P_e over [{T_AVG:g}, {T_END:g}] s")
    print()
    print("| method | wall time [s] | time / regshock | events | P_e [mW] | rel. err vs regshock | "
          "rel. err vs solve_ivp | max abs dt_event vs regshock [s] | vs solve_ivp [s] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, t, p, ev in rows:
        print(f"| {name} | {t:.3f} | {t / t_rs:.3g} | {len(ev)} | {1e3 * p:.10f} | "
              f"{fmt(abs(p - p_rs) / p_rs)} | {fmt(abs(p - p_iv) / p_iv)} | "
              f"{fmt(event_error(ev, ev_rs))} | {fmt(event_error(ev, ev_iv))} |")
    print()
    print(f"regshock_net energy-balance residual over the window: {balance:.2e}")
    print("independent (thesis_cases.json, periodic steady state): P_e = 2.382795508037671 mW")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
