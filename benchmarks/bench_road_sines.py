"""The many-sine walk (issue 22, item 1): the 2-DOF MMR car (models/quarter_car_2dof_mmr.yaml)
on its ISO 8608 class C road with K = 10 ... 400 sines, 5 s from rest, warm (modes reduced).
Two baselines, measured in the same process and taken in turn with it:
  dfd71c7   the many-sine path as it was at dfd71c7: the dense (n + 2K)-square products at an
            event (the rates by aug.M) and per window piece (its moment matrix), and the
            ladder's grid step (0.2 / the fastest eigenvalue, the top road sine) without the
            certificate (``Exosystem.rate``, ``AugmentedMode.rate``, ``MomentParts.pairs``,
            ``event_location._guard_step`` patched back)
  before    also the walk before issue 22: a batch sized by a dim x dim matrix per step (one
            step a batch at K = 400) and the sines' cos/sin formed at every call
            (``event_location.exact_chunk`` and ``propagator.TRIG_TABLES`` patched back)
Accuracy: the largest difference of the event instants and of the mean electrical power
between now and either baseline.
All three run on the numpy path (``kernels.use("numpy")``: the baselines are numpy code;
bench_road_scipy.py times both paths).
Times are CPU time of this process (time.process_time), so that a loaded host (other
sessions sharing the cores) does not count against either side.

    python benchmarks/bench_road_sines.py [--sines 10,100,200,400] [--t-end 5] [--repeats 2] [--quick]
"""
from __future__ import annotations

import argparse
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

import regshock_net as rn
from regshock_net.sim import event_location, kernels, propagator
from regshock_net.sim.exosystem import Exosystem
from regshock_net.sim.model import AugmentedMode
from regshock_net.sim.moment_blocks import MomentParts

MODEL = Path(__file__).resolve().parent.parent / "models" / "quarter_car_2dof_mmr.yaml"


def car(n_sines: int) -> rn.Model:
    text = MODEL.read_text().replace("n_frequencies: 100", f"n_frequencies: {n_sines}")
    return rn.Model(rn.loads_netlist(text).network)


def _chunk_before(aug) -> int:
    return max(1, min(event_location.CHUNK, event_location.CHUNK_ELEMENTS // max(aug.dim * aug.dim, 1)))


def _dense_pairs(self, left, right):
    return np.einsum("ij,ij->i", left @ self.P, right)


def _ladder_step(aug, walker, z):
    return 0.0, np.inf


@contextmanager
def at_dfd71c7():
    """The dense products and the ladder's step, as at dfd71c7."""
    saved = (Exosystem.rate, AugmentedMode.rate, MomentParts.pairs, event_location._guard_step)
    Exosystem.rate = lambda self, xi: self.S @ xi
    AugmentedMode.rate = lambda self, z: self.M @ z
    MomentParts.pairs = _dense_pairs
    event_location._guard_step = _ladder_step
    try:
        yield
    finally:
        Exosystem.rate, AugmentedMode.rate, MomentParts.pairs, event_location._guard_step = saved


@contextmanager
def before_issue_22():
    saved = event_location.exact_chunk, propagator.TRIG_TABLES
    event_location.exact_chunk, propagator.TRIG_TABLES = _chunk_before, 0
    try:
        with at_dfd71c7():
            yield
    finally:
        event_location.exact_chunk, propagator.TRIG_TABLES = saved



VARIANTS = {"now": lambda: _nothing(), "dfd71c7": at_dfd71c7, "before": before_issue_22}


def measure(n_sines: int, t_end: float, repeats: int) -> dict:
    models = {name: car(n_sines) for name in VARIANTS}
    for name, m in models.items():                       # reduce the modes, fill the caches
        with VARIANTS[name]():
            rn.simulate(m, 0.3)
    best, runs = {name: np.inf for name in VARIANTS}, {}
    for _ in range(repeats):
        for name, m in models.items():                   # in turn, one after the other
            with VARIANTS[name]():
                t0 = time.process_time()
                runs[name] = rn.simulate(m, t_end, average_from=t_end / 2)
                best[name] = min(best[name], time.process_time() - t0)
    now = runs["now"]
    dt, dp = 0.0, 0.0
    for name in ("dfd71c7", "before"):
        then = runs[name]
        same = [(e.element, e.state) for e in now.events] == [(e.element, e.state) for e in then.events]
        dt = max(dt, max((abs(a.t - b.t) for a, b in zip(now.events, then.events)), default=0.0) if same else np.inf)
        p_now, p_then = now.mean_power("electrical"), then.mean_power("electrical")
        dp = max(dp, abs(p_now - p_then) / abs(p_then))
    return {"K": n_sines, "events": len(now.events), **best, "dt": dt, "dp": dp}


@contextmanager
def _nothing():
    yield


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sines", default="10,100,200,400")
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--quick", action="store_true", help="2 s runs, one repeat")
    args = ap.parse_args()
    t_end, repeats = (2.0, 1) if args.quick else (args.t_end, args.repeats)
    kernels.use("numpy")
    print(f"{'K':>4} {'events':>6} {'now ms/event':>13} {'before ms/event':>16} {'before / now':>13} "
          f"{'dfd71c7 ms/event':>17} {'dfd71c7 / now':>14} {'max |dt_event| [s]':>19} {'P_e rel. diff':>14}")
    rows = [measure(int(k), t_end, repeats) for k in args.sines.split(",")]
    for r in rows:
        n = max(r["events"], 1)
        print(f"{r['K']:>4} {r['events']:>6} {r['now'] / n * 1e3:>13.2f} {r['before'] / n * 1e3:>16.2f} "
              f"{r['before'] / r['now']:>12.2f}x {r['dfd71c7'] / n * 1e3:>17.2f} {r['dfd71c7'] / r['now']:>13.2f}x "
              f"{r['dt']:>19.1e} {r['dp']:>14.1e}")
    by_k = {r["K"]: r for r in rows}
    growth = {v: by_k[400][v] / by_k[100][v] if 100 in by_k and 400 in by_k else float("nan") for v in VARIANTS}
    speedup = by_k[400]["before"] / by_k[400]["now"] if 400 in by_k else float("nan")
    worst_dt, worst_dp = max(r["dt"] for r in rows), max(r["dp"] for r in rows)
    print(f"growth {growth['now']:.2f} target 2 (dfd71c7 {growth['dfd71c7']:.2f}, before {growth['before']:.2f}) "
          f"speedup400 {speedup:.2f} max dt {worst_dt:.1e} max dP {worst_dp:.1e}")


if __name__ == "__main__":
    main()
