"""The frequency commands on a long chain with numeric parameters (a 20-mass chain took 50 s and
ended in an OverflowError while the CLI formed the expanded rational function): the command
prints the nested form (its size linear in the chain's length) and what it prints is the right
function. How long the commands take is benchmarks/bench_startup.py's, not this file's.

Reference, sharing no code with regshock_net: the chain's nodal admittance matrix written out
here by hand and solved with numpy.linalg.solve at each frequency.
"""
from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp
import yaml

N = 20
S = sp.Symbol("s")
MASS = [1.0 + 0.1 * i for i in range(N)]                 # kg
SPRING = [1000.0 + 25.0 * i for i in range(N)]           # N/m, SPRING[i] joins x(i-1) and x(i); [0] unused
DAMPER = [0.5 + 0.03 * i for i in range(N)]              # N s/m, likewise
BASE_SPRING, BASE_DAMPER = 40.0, 2.0                     # x(N-1) to the base, moved by a velocity source
FREQS = [0.05, 0.37, 1.3, 4.1, 9.7]                      # Hz


def chain_netlist(n: int = N) -> dict:
    """A force source at x0, n masses joined by springs and dampers, the last one on a spring
    and damper to a base node moved by a velocity source."""
    els = [{"name": "push", "type": "force_source", "nodes": ["x0", "ground"],
            "waveform": {"shape": "sine", "amplitude": 1.0, "frequency": 1.0}}]
    for i in range(n):
        els.append({"name": f"m{i}", "type": "mass", "nodes": [f"x{i}"], "m": MASS[i]})
        if i:
            els.append({"name": f"k{i}", "type": "spring", "nodes": [f"x{i - 1}", f"x{i}"], "k": SPRING[i]})
            els.append({"name": f"c{i}", "type": "damper", "nodes": [f"x{i - 1}", f"x{i}"], "c": DAMPER[i]})
    els += [{"name": "kb", "type": "spring", "nodes": [f"x{n - 1}", "base"], "k": f"{BASE_SPRING} N/m"},
            {"name": "cb", "type": "damper", "nodes": [f"x{n - 1}", "base"], "c": BASE_DAMPER},
            {"name": "shaker", "type": "velocity_source", "nodes": ["base", "ground"],
             "waveform": {"shape": "sine", "amplitude": 0.01, "frequency": 2.0}}]
    return {"regshock": 1, "name": f"chain-{n}", "elements": els}


def mck(n: int = N) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass, damping and stiffness matrices of the free nodes x0 .. x(n-1); the base is held (a
    zeroed velocity source is a short), so its spring and damper go to ground."""
    m, c, k = np.diag(MASS[:n]), np.zeros((n, n)), np.zeros((n, n))
    for i in range(1, n):
        for a, v in ((k, SPRING[i]), (c, DAMPER[i])):
            a[i, i] += v
            a[i - 1, i - 1] += v
            a[i, i - 1] -= v
            a[i - 1, i] -= v
    k[n - 1, n - 1] += BASE_SPRING
    c[n - 1, n - 1] += BASE_DAMPER
    return m, c, k


def nodal_matrix(s: complex, n: int = N) -> np.ndarray:
    """Nodal admittance matrix m s + c + k / s (velocities as unknowns, forces as the flows)."""
    m, c, k = mck(n)
    return m * s + c + k / s


def reference_mobility(f: float, n: int = N) -> complex:
    """x0 / F for a unit force into x0."""
    s = 2j * math.pi * f
    return complex(np.linalg.solve(nodal_matrix(s, n), np.eye(n)[0])[0])


def reference_transmissibility(f: float) -> complex:
    """x0 velocity per unit base velocity: the base's spring and damper drive x(N-1)."""
    s = 2j * math.pi * f
    rhs = np.zeros(N, dtype=complex)
    rhs[N - 1] = BASE_SPRING / s + BASE_DAMPER
    return complex(np.linalg.solve(nodal_matrix(s), rhs)[0])


@pytest.fixture(scope="module")
def netlist(tmp_path_factory):
    path = tmp_path_factory.mktemp("chain") / "chain20.yaml"
    path.write_text(yaml.safe_dump(chain_netlist()))
    return path


def regshock(*argv) -> str:
    out = subprocess.run([sys.executable, "-m", "regshock_net", *map(str, argv)], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr
    return out.stdout


def evaluate(text: str, freqs) -> np.ndarray:
    expr = sp.sympify(text, locals={"s": S})
    assert expr.free_symbols <= {S}
    fn = sp.lambdify(S, expr, "numpy")
    return np.array([complex(fn(2j * math.pi * f)) for f in freqs])


def assert_rel(got, want, rtol=1e-9):
    got, want = np.asarray(got), np.asarray(want)
    err = np.abs(got - want) / np.abs(want)
    assert np.all(err <= rtol), err.max()


def test_json_prints_the_nested_form_fast_and_it_is_the_mobility(netlist):
    # took 50 s and an OverflowError before; the wall time is benchmarks/bench_startup.py's (budget 10 s)
    out = regshock("mobility", netlist, "--port", "x0", "--at", ",".join(map(str, FREQS)), "--json")
    js = json.loads(out)
    assert set(js) == {"expression", "values"}
    want = np.array([reference_mobility(f) for f in FREQS])
    assert_rel(evaluate(js["expression"], FREQS), want)
    assert [row[0] for row in js["values"]] == FREQS
    assert_rel([complex(re, im) for _, re, im in js["values"]], want)
    assert len(js["expression"]) < 5000                 # nested: linear in the chain's length


def test_text_summary_prints_the_nested_form_values_and_resonances(netlist):
    out = regshock("mobility", netlist, "--port", "x0,ground", "--at", ",".join(map(str, FREQS)))
    lines = out.splitlines()
    assert lines[0] == "mobility at (x0, ground) [m/(N s)]:"
    label, _, text = lines[1].partition("(s) = ")
    assert label.strip() == "Y_{x0,ground}"
    want = np.array([reference_mobility(f) for f in FREQS])
    assert_rel(evaluate(text, FREQS), want)
    assert "nested form" in out and "poles [Hz]" not in out and "bound:" not in out   # numbers only
    res = [float(x) for x in next(l for l in lines if "resonances (peaks" in l).split(":")[1].split(",")]
    assert 10 <= len(res) <= N and all(0.01 < x < 20 for x in res)
    table = [l.split() for l in lines if l.strip() and l.split()[0] in {f"{f:g}" for f in FREQS}]
    assert len(table) == len(FREQS)
    for row, h in zip(table, want):
        assert complex(float(row[3]), float(row[4])) == pytest.approx(h, rel=1e-6)      # printed to 7 digits


def test_transfer_from_the_velocity_source_and_latex(netlist):
    out = regshock("transfer", netlist, "--input", "shaker", "--output", "x0", "--at",
                   ",".join(map(str, FREQS)), "--json")
    js = json.loads(out)
    want = np.array([reference_transmissibility(f) for f in FREQS])
    assert_rel(evaluate(js["expression"], FREQS), want)
    assert_rel([complex(re, im) for _, re, im in js["values"]], want)
    out = regshock("impedance", netlist, "--port", "x0", "--latex")
    assert out.count(r"\frac") > N and "s^{" not in out      # a continued fraction, no powers of s


def natural_frequencies_hz() -> np.ndarray:
    """|eigenvalues| / 2 pi of m x'' + c x' + k x = 0 (the chain with its base held), by the
    companion matrix of the quadratic eigenproblem."""
    m, c, k = mck()
    comp = np.block([[np.zeros((N, N)), np.eye(N)], [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
    return np.abs(np.linalg.eigvals(comp)) / (2 * math.pi)


def test_library_route_and_the_threshold():
    """A chain is large from 5 masses (14 element values with its springs and dampers; 4 masses
    have 11 and keep the expanded form, as the thesis models do): large responses are evaluated
    by the numeric solve, whatever the number of unknowns, and their default range is a decade
    beyond the natural frequencies."""
    from regshock_net import loads_netlist
    from regshock_net.analyses.frequency import EXPANDED_SYMBOLS, mobility
    assert EXPANDED_SYMBOLS == 12
    for n, large in ((4, False), (5, True), (N, True)):
        d = chain_netlist(n)
        d["elements"] = [e for e in d["elements"] if e["name"] not in ("cb", "kb", "shaker")]
        d["elements"].append({"name": "kb", "type": "spring", "nodes": [f"x{n - 1}", "ground"], "k": 1.0})
        y = mobility(loads_netlist(yaml.safe_dump(d)), "x0")
        assert y.large is large, n
        assert (y._direct is not None) is large, n
        if large:
            assert y.text() == y.text(nested=True)
        else:
            assert y.text() == y.text(nested=False) != y.text(nested=True)
    y = mobility(loads_netlist(yaml.safe_dump(chain_netlist())), "x0")
    f_n = natural_frequencies_hz()
    assert y.default_range() == pytest.approx((f_n.min() / 10, f_n.max() * 10), rel=1e-9)
    want = [reference_mobility(f) for f in FREQS]
    assert_rel(y.evaluate(np.array(FREQS)), want)
    assert_rel(evaluate(y.text("numeric"), FREQS), want)
