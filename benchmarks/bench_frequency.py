"""Numeric frequency response of a chain of masses (issue 10, item 4).

A force source on the first of N masses, each joined to the next by a spring and a damper and
to ground by a spring; the driving-point mobility at the first mass at 1000 frequencies:
  regshock   rn.mobility(net, port).evaluate(f)   (the nodal equations solved numerically per
             frequency, batched; numbers bound)
  baseline   the same nodal matrix assembled by hand in numpy, np.linalg.solve per frequency
Reported: times, ratio (target <= 5), and the largest relative difference of the two.

    python benchmarks/bench_frequency.py [--masses 40] [--points 1000]
"""
from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

import regshock_net as rn
from regshock_net.components import Damper, ForceSource, Mass, Spring

M, K, K0, C = 1.0, 1000.0, 10.0, 0.5


def chain(n: int) -> rn.Network:
    net = rn.Network(f"chain-{n}")
    net.add(ForceSource("F", ["x0", "ground"], waveform=rn.Sine()))
    for i in range(n):
        net.add(Mass(f"m{i}", [f"x{i}"], m=M), Spring(f"g{i}", [f"x{i}", "ground"], k=K0))
        if i:
            net.add(Spring(f"k{i}", [f"x{i - 1}", f"x{i}"], k=K), Damper(f"c{i}", [f"x{i - 1}", f"x{i}"], c=C))
    return net


def by_hand(n: int, f: np.ndarray) -> np.ndarray:
    """Y = V0 / F0: nodal admittance Y(s) v = e0, by numpy, one solve per frequency."""
    out = np.empty(f.size, dtype=complex)
    for k, fk in enumerate(f):
        s = 2j * math.pi * fk
        A = np.zeros((n, n), dtype=complex)
        for i in range(n):
            A[i, i] += M * s + K0 / s
            if i:
                y = K / s + C
                A[i, i] += y
                A[i - 1, i - 1] += y
                A[i, i - 1] -= y
                A[i - 1, i] -= y
        e = np.zeros(n, dtype=complex)
        e[0] = 1.0
        out[k] = np.linalg.solve(A, e)[0]
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--masses", type=int, default=40)
    ap.add_argument("--points", type=int, default=1000)
    args = ap.parse_args()
    f = np.geomspace(0.01, 100.0, args.points)
    net = chain(args.masses)
    t0 = time.perf_counter()
    y = rn.mobility(net, "x0")
    h = y.evaluate(f)
    t_rs = time.perf_counter() - t0
    t0 = time.perf_counter()
    h0 = by_hand(args.masses, f)
    t_np = time.perf_counter() - t0
    err = float(np.max(np.abs(h - h0) / np.abs(h0)))
    print(f"{args.masses}-mass chain, mobility at {args.points} frequencies")
    print(f"  regshock (build + evaluate) {t_rs:.3f} s, numpy solve per frequency {t_np:.3f} s, "
          f"ratio {t_rs / t_np:.2f} (target <= 5), max rel. difference {err:.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
