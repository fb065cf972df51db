"""Exact sparse elimination of the reduction (issue 10 item 5) against independent references.

- The 20-section ladder's symbolic state equations, evaluated at the parameter values, equal a
  state-space assembled here by hand from Newton's law and Hooke's law (no engine code).
- On networks with transformers, locked (dependent) inertias and a massless node, the exact
  solution equals sympy's dense LU over the field of fractions entry by entry (the previous
  method, a different algorithm) and the numeric solve at the parameter values.
- The elimination on its own: small systems against sympy's LUsolve, an entry that cancels
  exactly during elimination (must not become a pivot), singular systems (typed error).
- Size: the symbolic A, B of the ladder grow linearly with the number of sections (sympy
  operation count at 8, 16, 32 sections), as does the elimination's fill.
"""
from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from helpers import close

import regshock_net as rn
from regshock_net.components import (Damper, ForceSource, Gear, Inertia, LeadScrew, Mass, RotationalDamper,
                                     Spring)
from regshock_net.symbolic.elimination import SingularSystem, SparseElimination, lowest_terms

from helpers import ROOT


# --- the ladder and its hand-written state space ----------------------------------------------

def ladder_spec(sections: int) -> dict:
    """Two rails of sections/2 masses u_i, l_i; rail springs + dampers (the first to ground),
    a spring + damper across every rung; the force F on the last upper mass."""
    half = sections // 2
    masses, springs, dampers = {}, [], []
    for rail in ("u", "l"):
        prev = "ground"
        for i in range(1, half + 1):
            n = f"{rail}{i}"
            masses[n] = 1.0 + 0.13 * i + (0.05 if rail == "l" else 0.0)
            springs.append((f"k{n}", prev, n, 900.0 + 17 * i))
            dampers.append((f"c{n}", prev, n, 4.0 + 0.3 * i))
            prev = n
    for i in range(1, half + 1):
        springs.append((f"kr{i}", f"u{i}", f"l{i}", 450.0 + 7 * i))
        dampers.append((f"cr{i}", f"u{i}", f"l{i}", 1.5 + 0.2 * i))
    return dict(masses=masses, springs=springs, dampers=dampers, force_at=f"u{half}")


def ladder_network(spec: dict) -> rn.Network:
    """The spec as a network, every value a user parameter of its own."""
    net = rn.Network("ladder")

    def p(name: str, value: float) -> sp.Symbol:
        net.set_parameter(name, value, checked=False)      # bound before the element that reads it
        return sp.Symbol(name)
    for n, m in spec["masses"].items():
        net.add(Mass(f"m{n}", [n], m=p(f"m_{n}", m)))
    for name, a, b, k in spec["springs"]:
        net.add(Spring(name, [a, b], k=p(f"p_{name}", k)))
    for name, a, b, c in spec["dampers"]:
        net.add(Damper(name, [a, b], c=p(f"p_{name}", c)))
    net.add(ForceSource("F", [spec["force_at"], "ground"], waveform=rn.Sine(amplitude=1.0, frequency=1.0)))
    return net


def hand_state_space(spec: dict, names: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """dx/dt = A x + b F with x ordered as `names` ('mNODE.across' velocities, 'kNAME.flow'
    spring forces from a to b): m dv_n/dt = F [n is driven] + (flows into n) - (flows out of n);
    dF_k/dt = k (v_a - v_b); a damper's force is c (v_a - v_b)."""
    idx = {name: i for i, name in enumerate(names)}
    n = len(names)
    A, b = np.zeros((n, n)), np.zeros(n)

    def vel(node: str) -> np.ndarray:
        row = np.zeros(n)
        if node != "ground":
            row[idx[f"m{node}.across"]] = 1.0
        return row
    force_rows = {node: np.zeros(n) for node in spec["masses"]}
    for name, a, bb, k in spec["springs"]:
        A[idx[f"{name}.flow"]] = k * (vel(a) - vel(bb))
        f = np.zeros(n)
        f[idx[f"{name}.flow"]] = 1.0
        for node, sign in ((a, -1.0), (bb, 1.0)):
            if node != "ground":
                force_rows[node] += sign * f
    for name, a, bb, c in spec["dampers"]:
        f = c * (vel(a) - vel(bb))
        for node, sign in ((a, -1.0), (bb, 1.0)):
            if node != "ground":
                force_rows[node] += sign * f
    for node, m in spec["masses"].items():
        A[idx[f"m{node}.across"]] = force_rows[node] / m
    b[idx[f"m{spec['force_at']}.across"]] = 1.0 / spec["masses"][spec["force_at"]]
    return A, b


def numbers(M: sp.Matrix, env) -> np.ndarray:
    return np.array([[float(e.xreplace(env)) for e in row] for row in M.tolist()]).reshape(M.shape)


def test_ladder20_state_equations_equal_hand_assembled_state_space():
    spec = ladder_spec(20)
    net = ladder_network(spec)
    eq = rn.state_equations(net)
    assert len(eq.states) == 20 + 30                     # 20 masses, 20 rail + 10 rung springs
    assert [str(u) for u in eq.inputs] == ["u_{F}(t)"]
    A_ref, b_ref = hand_state_space(spec, eq.state_names)
    env = dict(net.parameters)
    close(numbers(eq.A, env), A_ref, 1e-13)
    close(numbers(eq.B, env)[:, 0], b_ref, 1e-13)
    # and in symbols: the driven mass's equation is exactly (F + forces) / m, factored
    i = eq.state_names.index("mu10.across")
    assert eq.B[i, 0] == 1 / sp.Symbol("m_u10")
    j = eq.state_names.index("ku10.flow")
    assert eq.A[i, j] == 1 / sp.Symbol("m_u10")
    assert sp.cancel(eq.A[i, i] + (sp.Symbol("p_cu10") + sp.Symbol("p_cr10")) / sp.Symbol("m_u10")) == 0
    # every entry in the printed form factor(cancel(.)), also where no work was spent on it
    assert all(e == sp.factor(sp.cancel(e)) for e in list(eq.A) + list(eq.B))


def _ops(eq) -> int:
    return int(sum(sp.count_ops(e) for e in eq.A) + sum(sp.count_ops(e) for e in eq.B))


def test_ladder_symbolic_size_and_fill_grow_linearly():
    sizes, ops, fill, nnz = (8, 16, 32), [], [], []
    for n in sizes:
        model = rn.Model(ladder_network(ladder_spec(n)))
        eq = rn.state_equations(model)
        elim = model.system(model.mode_key(None))._elimination
        ops.append(_ops(eq))
        fill.append(sum(len(p.others) + len(p.rhs) for p in elim.pivots))
        nnz.append(sum(1 for e in eq.A if e != 0))
    slope = lambda ys: float(np.polyfit(np.log(sizes), np.log(ys), 1)[0])  # noqa: E731
    # every state equation couples a node to its few neighbours: linear, not N^2 or worse
    assert 0.9 <= slope(ops) <= 1.1, ops
    assert 0.9 <= slope(fill) <= 1.1, fill
    assert 0.9 <= slope(nnz) <= 1.1, nnz


# --- exactness against the dense LU over the field of fractions ---------------------------------

def dense_lu_solution(sysm) -> sp.Matrix:
    """The previous method: dense LU over QQ(pi, every element symbol)."""
    from sympy.polys.matrices import DomainMatrix
    dom = sp.QQ.frac_field(*([sp.pi] + sysm.symbols))

    def dm(A: sp.Matrix) -> DomainMatrix:
        return DomainMatrix([[dom.from_sympy(e) for e in row] for row in A.tolist()], A.shape, dom)
    return dm(sysm.M).lu_solve(dm(sysm.K)).to_Matrix()


def geared_network() -> rn.Network:
    """Force on a mass driving, by a lead screw, a flywheel and (by a gear) a second flywheel
    with a damper: three inertances locked into one state (two dependent stores); a Maxwell
    spring-damper (massless node y) and a grounding spring."""
    net = rn.Network("geared")
    net.add(ForceSource("F", ["x", "ground"], waveform=rn.Sine(amplitude=2.0, frequency=1.5)),
            Mass("m", ["x"], m=3.0), Spring("k0", ["x", "ground"], k=800.0),
            LeadScrew("screw", ["x", "ground", "w", "ground"], l=0.02), Inertia("J", ["w"], J=2e-4),
            Gear("gear", ["w", "ground", "q", "ground"], r=sp.Rational(5, 2)), Inertia("Jq", ["q"], J=5e-4),
            RotationalDamper("cq", ["q", "ground"], c=1e-3),
            Spring("k1", ["x", "y"], k=1500.0), Damper("c1", ["y", "ground"], c=12.0))
    return net


@lru_cache(maxsize=None)
def quarter_car() -> rn.Model:
    return rn.Model(rn.load_netlist(ROOT / "models" / "quarter_car_mmr.yaml").network)


CASES = [(f"quarter-car-forward-{f}-backward-{b}", {"rectifier.forward": f, "rectifier.backward": b})
         for f in ("on", "off") for b in ("on", "off")] + [("geared", None)]


@pytest.mark.parametrize("label, mode", CASES, ids=[c[0] for c in CASES])
def test_exact_solution_equals_dense_lu_and_numeric_solve(label, mode):
    model = rn.Model(geared_network()) if mode is None else quarter_car()
    sysm = model.system(model.mode_key(mode))
    T = sysm.symbolic_solution
    assert T.shape == sysm.K.shape
    assert T == dense_lu_solution(sysm)                          # identical entries, same canonical form
    env = {s: model.values[s] for s in sysm.symbols}
    close(numbers(T, env), model.numeric(model.mode_key(mode)).T, 1e-12)  # numpy LU, a different solver


def test_geared_network_state_equations_closed_form():
    """One state for the three locked inertances, s = g v (g = 1, n or n r as the reduction keeps
    the mass, J or Jq; n = 2 pi / l), plus the two spring forces:
    (m + J n^2 + Jq (n r)^2) dv/dt = F - F0 - F1 - cq (n r)^2 v; dF0/dt = k0 v; the Maxwell
    node y carries c1 v_y = F1, so dF1/dt = k1 (v - F1 / c1)."""
    eq = rn.state_equations(geared_network())
    names = eq.state_names
    n, r = 2 * math.pi / 0.02, 2.5
    (inertance,) = [x for x in names if x.endswith(".across")]
    assert sorted(names) == sorted([inertance, "k0.flow", "k1.flow"])
    g = {"m.across": 1.0, "J.across": n, "Jq.across": n * r}[inertance]
    m_eff = 3.0 + 2e-4 * n**2 + 5e-4 * (n * r) ** 2
    i_s, i0, i1 = names.index(inertance), names.index("k0.flow"), names.index("k1.flow")
    A_ref = np.zeros((3, 3))
    A_ref[i_s, i_s], A_ref[i_s, i0], A_ref[i_s, i1] = -1e-3 * (n * r) ** 2 / m_eff, -g / m_eff, -g / m_eff
    A_ref[i0, i_s] = 800.0 / g
    A_ref[i1, i_s], A_ref[i1, i1] = 1500.0 / g, -1500.0 / 12.0
    close(numbers(eq.A, {}), A_ref, 1e-13)
    close(numbers(eq.B, {})[:, 0], [g / m_eff if i == i_s else 0.0 for i in range(3)], 1e-13)


# --- the elimination on its own -------------------------------------------------------------------

def _solve(M: sp.Matrix, K: sp.Matrix, wanted=None) -> sp.Matrix:
    lhs = [{j: M[i, j] for j in range(M.cols) if M[i, j] != 0} for i in range(M.rows)]
    rhs = [{j: K[i, j] for j in range(K.cols) if K[i, j] != 0} for i in range(K.rows)]
    sol = SparseElimination(lhs, rhs, M.cols).solve(range(M.cols) if wanted is None else wanted)
    T = sp.zeros(len(sol), K.cols)
    for r, row in enumerate(sol.values()):
        for k, v in row.items():
            T[r, k] = v
    return T


def test_random_sparse_symbolic_systems_against_lusolve():
    rng = np.random.default_rng(7)
    syms = sp.symbols("a0:6", positive=True)
    at = {x: sp.Rational(int(rng.integers(2, 50)), 7) for x in syms}
    solved = 0
    for trial in range(8):
        n = 6
        M = sp.eye(n) * syms[trial % 6]
        for _ in range(9):
            i, j = rng.integers(0, n, 2)
            M[i, j] += int(rng.integers(-3, 4)) * (syms[int(rng.integers(0, 6))] if rng.random() < 0.5 else 1)
        if M.xreplace(at).det() == 0:          # nonzero at a point: nonsingular as rational functions
            continue
        K = sp.Matrix(n, 2, lambda i, j: int(rng.integers(-2, 3)) + (syms[j] if i == j else 0))
        T = _solve(M, K)
        assert all(lowest_terms(e) == 0 for e in M * T - K)                  # exact: it solves the system
        assert T.xreplace(at) == M.LUsolve(K).xreplace(at)                  # sympy's LU, at a point
        part = _solve(M, K, wanted=[n - 1, 0])
        assert part.row(0) == T.row(n - 1) and part.row(1) == T.row(0)
        solved += 1
    assert solved >= 6


def test_entry_cancelling_exactly_is_dropped_not_pivoted():
    """z0 + z1 = k0; z0 + z1 + a z2 = k1; b z1 + z2 = k2: eliminating z0 leaves 1 - 1 = 0 on z1
    in the second row; the solution needs z2 = (k1 - k0)/a from there."""
    a, b = sp.symbols("a b", positive=True)
    M = sp.Matrix([[1, 1, 0], [1, 1, a], [0, b, 1]])
    T = _solve(M, sp.eye(3))
    k0, k1, k2 = sp.symbols("k0:3")
    z = T * sp.Matrix([k0, k1, k2])
    assert sp.cancel(z[2] - (k1 - k0) / a) == 0
    assert sp.cancel(z[1] - (k2 - (k1 - k0) / a) / b) == 0
    assert sp.cancel(z[0] - (k0 - z[1])) == 0


@pytest.mark.parametrize("M", [sp.Matrix([[1, 1], [1, 1]]),
                               sp.Matrix([[sp.Symbol("a"), sp.Symbol("b")], [2 * sp.Symbol("a"), 2 * sp.Symbol("b")]]),
                               sp.Matrix([[1, 0], [0, 0]])])
def test_singular_system_raises_typed_error(M):
    with pytest.raises(SingularSystem, match="has no unknown left|has no nonzero coefficient left"):
        _solve(M, sp.eye(2))


def test_zero_in_disguise_is_never_a_pivot():
    """(a + 1)^2 - a^2 - 2 a - 1 is zero although sympy keeps it as written: as the only entry
    of a row (the cheapest pivot by fill) it would divide by zero; the system is singular."""
    a = sp.Symbol("a", positive=True)
    zero = (a + 1) ** 2 - a**2 - 2 * a - 1
    assert zero != 0                                        # sympy does not see it
    with pytest.raises(SingularSystem, match="equation 0 has no unknown left"):
        _solve(sp.Matrix([[zero, 0], [1, 1]]), sp.eye(2))
    T = _solve(sp.Matrix([[zero, 1], [2, 1]]), sp.eye(2))
    assert T == sp.Matrix([[-sp.Rational(1, 2), sp.Rational(1, 2)], [1, 0]])


def test_wrong_shape_raises_typed_error():
    with pytest.raises(SingularSystem, match="2 equations for 3 unknowns"):
        SparseElimination([{0: 1}, {1: 1}], [{}, {}], 3)


def test_lowest_terms_is_canonical_whatever_the_computation():
    x, y, c = sp.symbols("x y c", positive=True)
    assert lowest_terms(x / (x + y) + y / (x + y)) == 1
    assert lowest_terms((x**2 - y**2) / (x - y)) == x + y
    one_way = lowest_terms((x + y) / (2 * c) - y / (2 * c) + 1)
    other = lowest_terms((x + 2 * c) / (2 * c))
    assert one_way == other and sp.srepr(one_way) == sp.srepr(other)
    assert lowest_terms(2 * sp.pi / x - sp.pi / x) == sp.pi / x
    assert sp.srepr(lowest_terms(1 / (-x - y))) == sp.srepr(-1 / (x + y))   # sign in the numerator
