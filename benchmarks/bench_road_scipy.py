"""The random-road car against an independent scipy event loop (issue 22, item 1): the 2-DOF MMR
car (models/quarter_car_2dof_mmr.yaml) on its ISO 8608 road with K = 10 ... 400 sines, from
rest, regshock_net warm (modes reduced and the run's transitions recorded by one untimed run of
the same length on each path) against a hand-written solve_ivp event loop, taken in turn in one
process; each time the best of `--repeats` (3: on this shared 2-core VM one run in five or six
is 15-50 % slow, and the first timed run after a short warm-up reduced modes and recorded
transitions, so that best-of-2 held a single warm sample).

The reference writes its own mode equations (below) and shares nothing with regshock_net but
the road's sines (amplitude, omega, phase, read off the netlist's road waveform). States
y = [x_us, x_s, v_us, v_s, w_g, E]: positions from their rest values, v_rel = v_s - v_us (the
screw's lead is 2 pi m, so the rectifier's input turns at v_rel rad/s), E the load's energy,
dE/dt = c_e w_g^2. Road displacement x_r(t) - x_r(0) = sum a_k (sin(w_k t + p_k) - sin p_k).

  engaged (s = +1 forward clutch, -1 backward): w_g = s v_rel; the generator is rigid with the
    input, so between body and wheel act k_s, c = c_m + c_e and the inerter b = b_1 + b_2:
        m_us a_us = F_t + F,  m_s a_s = -F,  F = k_s (x_s - x_us) + c v_rel + b (a_s - a_us)
    F_t = k_t (x_r - x_us); clutch torque T = s (b_2 a_rel + c_e v_rel) >= 0, off when T -> 0
  overrunning: as above with c = c_m, b = b_1; b_2 w_g' = -c_e w_g; slips w_g - v_rel >= 0 and
    w_g + v_rel >= 0, the clutch of the slip that reaches 0 engages (speeds equal there)

DOP853 at rtol 1e-10 (atol 1e-10 of each state's scale), terminal events, the state set onto
the engaged constraint at each engagement. Printed per K: events (both), ms/event of each kernel path
(numpy, and numba where regshock_net[fast] is installed) and of scipy, scipy time / regshock
time per path, the largest event-instant difference and the mean electrical power's relative
difference over [t_end / 2, t_end] against scipy (the worse path), and the two paths against
each other; then (on stderr) the minor page faults of a timed run per path (fresh memory from
the system: resource.getrusage); last, time(K = 400) / time(K = 100) per path.
Times are CPU time of this process (time.process_time), so that a loaded host (other
sessions sharing the cores) does not count against either side.

    python benchmarks/bench_road_scipy.py [--sines 10,100,200,400] [--t-end 5] [--repeats 3]
                                          [--paths numpy,numba] [--quick]
"""
from __future__ import annotations

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import resource  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402
from scipy.optimize import brentq  # noqa: E402

import regshock_net as rn  # noqa: E402
from regshock_net.sim import kernels  # noqa: E402

MODEL = Path(__file__).resolve().parent.parent / "models" / "quarter_car_2dof_mmr.yaml"
CAR = {"m_s": 240.0, "m_us": 36.0, "k_s": 16e3, "k_t": 160e3, "c_m": 750.0, "c_e": 400.0,
       "b_1": 60.0, "b_2": 70.0}           # the netlist's parameters (lead 2 pi m: b_2, c_e as given)
RTOL = 1e-10
SUBSTEPS = 8        # points per DOP853 step at which the dense interpolant is checked for a dip
DIP = 1e-9          # of a guard's scale: how far below zero a missed dip must reach


def netlist(n_sines: int):
    return rn.loads_netlist(MODEL.read_text().replace("n_frequencies: 100", f"n_frequencies: {n_sines}"))


def road_sines(nl) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(amplitude [m], omega [rad/s], phase [rad]) of the road source's sines."""
    sines, _ = nl.network.elements["road"].waveform.terms()
    return tuple(np.array([getattr(s, f) for s in sines]) for f in ("amplitude", "omega", "phase"))


class ScipyCar:
    """The hand-written event loop of the module docstring."""

    def __init__(self, amplitude, omega, phase, p=CAR):
        self.a, self.w, self.ph = amplitude, omega, phase
        self.aw = amplitude * omega
        self.x0 = float(np.sum(amplitude * np.sin(phase)))
        self.p = p
        self.scale = np.array([0.05, 0.05, 1.0, 1.0, 1.0, 100.0])

    def road(self, t: float) -> tuple[float, float]:
        ang = self.w * t + self.ph
        return float(self.a @ np.sin(ang)) - self.x0, float(self.aw @ np.cos(ang))

    def accelerations(self, t, y, engaged: bool) -> tuple[float, float]:
        """(a_us, a_s) from the 2 x 2 mass matrix of the mode."""
        p = self.p
        c = p["c_m"] + (p["c_e"] if engaged else 0.0)
        b = p["b_1"] + (p["b_2"] if engaged else 0.0)
        xr, _ = self.road(t)
        f_t = p["k_t"] * (xr - y[0])
        f = p["k_s"] * (y[1] - y[0]) + c * (y[3] - y[2])          # F without its inerter term
        # (m_us + b) a_us - b a_s = F_t + f;  -b a_us + (m_s + b) a_s = -f
        m11, m22 = p["m_us"] + b, p["m_s"] + b
        det = m11 * m22 - b * b
        r1, r2 = f_t + f, -f
        return (m22 * r1 + b * r2) / det, (b * r1 + m11 * r2) / det

    def rhs(self, s: int):
        p = self.p

        def f(t, y):
            a_us, a_s = self.accelerations(t, y, s != 0)
            dwg = s * (a_s - a_us) if s else -p["c_e"] * y[4] / p["b_2"]
            return [y[2], y[3], a_us, a_s, dwg, p["c_e"] * y[4] ** 2]
        return f

    def torque(self, s: int):
        p = self.p

        def g(t, y):
            a_us, a_s = self.accelerations(t, y, True)
            return s * (p["b_2"] * (a_s - a_us) + p["c_e"] * (y[3] - y[2]))
        g.terminal, g.direction = True, -1
        return g

    @staticmethod
    def slip(s: int):
        def g(t, y):
            return y[4] - s * (y[3] - y[2])
        g.terminal, g.direction = True, -1
        return g

    def first_mode(self) -> int:
        """At rest every force is zero; the tyre force grows as k_t v_r(0) t, and the clutch
        whose torque grows with it engages: s = the sign of d(a_rel)/dt in the engaged mode."""
        _, vr = self.road(0.0)
        a_us, a_s = self.accelerations_from_force(self.p["k_t"] * vr)
        return 1 if a_s - a_us > 0 else -1

    def accelerations_from_force(self, f_t: float) -> tuple[float, float]:
        """(a_us, a_s) of the engaged mode under a tyre force f_t alone."""
        p = self.p
        b = p["b_1"] + p["b_2"]
        m11, m22 = p["m_us"] + b, p["m_s"] + b
        det = m11 * m22 - b * b
        return m22 * f_t / det, b * f_t / det

    def guards(self, s: int, ts: np.ndarray, Y: np.ndarray) -> np.ndarray:
        """The mode's guards at the times ts (states Y, (6, n)): rows as the event functions."""
        if not s:
            v_rel = Y[3] - Y[2]
            return np.vstack([Y[4] - v_rel, Y[4] + v_rel])
        p = self.p
        b, c = p["b_1"] + p["b_2"], p["c_m"] + p["c_e"]
        xr = np.sin(np.multiply.outer(ts, self.w) + self.ph) @ self.a - self.x0
        f_t, f = p["k_t"] * (xr - Y[0]), p["k_s"] * (Y[1] - Y[0]) + c * (Y[3] - Y[2])
        m11, m22 = p["m_us"] + b, p["m_s"] + b
        a_rel = ((b - m22) * (f_t + f) + (m11 - b) * -f) / (m11 * m22 - b * b)
        return (s * (p["b_2"] * a_rel + p["c_e"] * (Y[3] - Y[2])))[None]

    def dip(self, s: int, sol, t_stop: float):
        """(guard, instant) of the first crossing that solve_ivp's step-end sign test missed (a
        guard below zero only between two steps' ends), from SUBSTEPS points per step of the
        dense interpolant and a root of it; None if none."""
        edges = sol.t
        frac = np.arange(SUBSTEPS) / SUBSTEPS
        ts = (edges[:-1, None] + np.diff(edges)[:, None] * frac[None, :]).ravel()
        if not ts.size:
            return None
        g = self.guards(s, ts, sol.sol(ts))
        low = g < -DIP * self.guard_scale(s)
        if not low.any():
            return None
        j = int(np.argmax(low.any(axis=0)))
        i = int(np.argmax(low[:, j]))
        above = np.flatnonzero(g[i, :j] > 0)
        if not above.size:                    # below from the segment's start: leaves at once
            return i, float(ts[0])
        gi = lambda t: float(self.guards(s, np.array([t]), sol.sol(t)[:, None])[i, 0])  # noqa: E731
        return i, brentq(gi, ts[above[-1]], ts[j], xtol=1e-15, rtol=4 * np.finfo(float).eps)

    @staticmethod
    def guard_scale(s: int) -> float:
        return 100.0 if s else 1.0            # clutch torque [N m] and slip [rad/s] magnitudes

    def run(self, t_end: float, t_avg: float) -> tuple[list[tuple[float, str]], float]:
        """(events (t, 'forward on' ...), mean electrical power over [t_avg, t_end])."""
        t, y, s = 0.0, np.zeros(6), self.first_mode()
        events, marks = [], {}
        atol = RTOL * self.scale
        while t < t_end:
            t_stop = t_avg if t < t_avg else t_end
            evs = [self.torque(s)] if s else [self.slip(+1), self.slip(-1)]
            sol = solve_ivp(self.rhs(s), (t, t_stop), y, method="DOP853", rtol=RTOL, atol=atol, events=evs,
                            dense_output=True)
            missed = self.dip(s, sol, t_stop)
            if missed is not None:
                i, t = missed
                y = sol.sol(t)
            elif sol.status == 1:
                i = next(j for j, te in enumerate(sol.t_events) if te.size)
                t, y = float(sol.t_events[i][0]), sol.y_events[i][0].copy()
            else:
                t, y = t_stop, sol.y[:, -1].copy()
                marks[t] = y[5]
                continue
            if s:
                events.append((t, ("forward" if s > 0 else "backward") + " off"))
                s = 0
            else:
                s = +1 if i == 0 else -1
                y[4] = s * (y[3] - y[2])                   # engaged: on the constraint
                events.append((t, ("forward" if s > 0 else "backward") + " on"))
        return events, (marks[t_end] - marks[t_avg]) / (t_end - t_avg)


def regshock_events(result) -> list[tuple[float, str]]:
    return [(float(e.t), f"{e.element.split('.')[-1]} {e.state}") for e in result.events]


def measure(n_sines: int, t_end: float, repeats: int, paths: list[str]) -> dict:
    """Best CPU times [s] of regshock on each kernel path and of the scipy loop, taken in turn;
    the events and powers of each path against scipy and against each other."""
    nl = netlist(n_sines)
    model = rn.Model(nl.network)
    for path in paths:                                  # reduce the modes, record the transitions, load numba
        kernels.use(path)
        rn.simulate(model, t_end, average_from=t_end / 2)
    ref = ScipyCar(*road_sines(nl))
    best = {**{path: np.inf for path in paths}, "scipy": np.inf}
    runs = {}
    faults = {path: 0 for path in paths}
    for _ in range(repeats):
        for path in paths:
            kernels.use(path)
            f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
            t0 = time.process_time()
            runs[path] = rn.simulate(model, t_end, average_from=t_end / 2)
            best[path] = min(best[path], time.process_time() - t0)
            faults[path] += resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0
        t0 = time.process_time()
        ev_ref, p_ref = ref.run(t_end, t_end / 2)
        best["scipy"] = min(best["scipy"], time.process_time() - t0)
    kernels.use(None)
    out = {"K": n_sines, "events_ref": len(ev_ref), **best, **{f"faults {p}": f / repeats for p, f in faults.items()}}
    for path, result in runs.items():
        out[f"dt {path}"], out[f"dp {path}"] = _differences(regshock_events(result), result.mean_power("electrical"),
                                                            ev_ref, p_ref)
    out["events"] = len(runs[paths[0]].events)
    if len(paths) > 1:                                  # the two paths against each other
        a, b = runs[paths[0]], runs[paths[1]]
        out["dt paths"], out["dp paths"] = _differences(regshock_events(a), a.mean_power("electrical"),
                                                        regshock_events(b), b.mean_power("electrical"))
    return out


def _differences(ev, p, ev_ref, p_ref) -> tuple[float, float]:
    """(largest event-instant difference [s], inf if the events differ; relative power difference)."""
    same = [e[1] for e in ev] == [e[1] for e in ev_ref]
    dt = max((abs(a[0] - b[0]) for a, b in zip(ev, ev_ref)), default=0.0) if same else np.inf
    return dt, abs(p - p_ref) / abs(p_ref)


def run(t_end: float, n_sines: int = 100) -> tuple[float, list, float]:
    """(CPU time [s], events, mean electrical power over [t_end / 2, t_end]) of the scipy loop
    alone (``bench_kernels.py``)."""
    ref = ScipyCar(*road_sines(netlist(n_sines)))
    t0 = time.process_time()
    events, p = ref.run(t_end, t_end / 2)
    return time.process_time() - t0, events, p


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sines", default="10,100,200,400")
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--paths", default=None, help="kernel paths, in turn (default numpy,numba where numba is "
                                                   "installed, else numpy)")
    ap.add_argument("--quick", action="store_true", help="2 s runs, one repeat")
    args = ap.parse_args()
    t_end, repeats = (2.0, 1) if args.quick else (args.t_end, args.repeats)
    paths = args.paths.split(",") if args.paths else ["numpy"] + (["numba"] if kernels.numba_available() else [])
    head = f"{'K':>4} {'events':>6} {'scipy ev':>8}"
    for path in paths:
        head += f" {path + ' ms/ev':>14}"
    head += f" {'scipy ms/ev':>12}"
    for path in paths:
        head += f" {'scipy / ' + path:>14}"
    head += f" {'max |dt_event| [s]':>19} {'P_e rel. diff':>14} {'paths: dt [s]':>14} {'dP':>8}"
    print(head)
    rows = [measure(int(k), t_end, repeats, paths) for k in args.sines.split(",")]
    for r in rows:
        n = max(r["events"], 1)
        line = f"{r['K']:>4} {r['events']:>6} {r['events_ref']:>8}"
        for path in paths:
            line += f" {r[path] / n * 1e3:>14.3f}"
        line += f" {r['scipy'] / n * 1e3:>12.2f}"
        for path in paths:
            line += f" {r['scipy'] / r[path]:>13.2f}x"
        dt, dp = max(r[f"dt {p}"] for p in paths), max(r[f"dp {p}"] for p in paths)
        line += f" {dt:>19.1e} {dp:>14.1e} {r.get('dt paths', 0.0):>14.1e} {r.get('dp paths', 0.0):>8.1e}"
        print(line)
    growth = {p: r400[p] / r100[p] for p in paths
              for r100 in rows if r100["K"] == 100 for r400 in rows if r400["K"] == 400}
    print("minor page faults a timed run (K: " + ", ".join(p for p in paths) + "): "     # stderr: run_all.py reads
          + "; ".join(f"{r['K']}: " + ", ".join(f"{r[f'faults {p}']:.0f}" for p in paths) for r in rows),  # the rows
          file=sys.stderr)
    print(f"worst dt {max(r[f'dt {p}'] for r in rows for p in paths):.1e} worst dP "
          f"{max(r[f'dp {p}'] for r in rows for p in paths):.1e} paths {','.join(paths)}"
          + "".join(f" time(400)/time(100) {p} {g:.2f}" for p, g in growth.items()))


if __name__ == "__main__":
    main()
