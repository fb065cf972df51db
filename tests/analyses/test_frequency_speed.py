"""The numeric frequency route and the nested symbolic forms (issue 10, item 4): correctness
only, no timing.

References, none of them the code under test: the exact rational functions of the
fraction-free (Bareiss) route evaluated in 40-digit mpmath; a chain's continued fraction in
mpmath; LAPACK (numpy.linalg.solve) for the banded solver; exact rational arithmetic at random
points for the nested forms.
"""
from __future__ import annotations

import math
import os
import random

import mpmath
import numpy as np
import pytest
import sympy as sp

import regshock_net as rn
from regshock_net import AnalysisError, ParameterError, load_netlist
from regshock_net.analyses.frequency import FrequencyAnalysis, mobility
from regshock_net.components import Damper, ForceSource, Mass, Spring
from regshock_net.symbolic.nodal import K_NUM, S, dag_size, nested_elimination
from regshock_net.symbolic.nodal_numeric import banded_solve, laurent_system, laurent_terms

from helpers import MODELS
EPS = np.finfo(float).eps


def chain(n: int, m=1.0, k=1000.0, k0=10.0, c=0.5, symbolic=False) -> rn.Network:
    """n masses (each on a spring k0 to ground) joined by springs k and dampers c; per-mass
    sequences allowed; symbolic: every value its own symbol."""
    def val(x, name, i):
        if symbolic:
            return sp.Symbol(f"{name}{i}", positive=True)
        return x[i] if isinstance(x, (list, np.ndarray)) else x
    net = rn.Network(f"chain-{n}")
    net.add(ForceSource("F", ["x0", "ground"], waveform=rn.Sine()))
    for i in range(n):
        net.add(Mass(f"m{i}", [f"x{i}"], m=val(m, "m", i)))
        if symbolic or k0 is not None:
            net.add(Spring(f"g{i}", [f"x{i}", "ground"], k=val(k0, "g", i)))
        if i:
            net.add(Spring(f"k{i}", [f"x{i - 1}", f"x{i}"], k=val(k, "k", i)),
                    Damper(f"c{i}", [f"x{i - 1}", f"x{i}"], c=val(c, "c", i)))
    return net


def continued_fraction(f, m, k, k0, c) -> np.ndarray:
    """Driving-point mobility of chain() from its far end inwards, in 40-digit mpmath."""
    n = len(m)
    out = []
    with mpmath.workdps(40):
        for fk in f:
            s = mpmath.mpc(0, 2 * mpmath.pi * mpmath.mpf(float(fk)))
            z = m[-1] * s + k0[-1] / s
            for i in range(n - 2, -1, -1):
                z = m[i] * s + k0[i] / s + 1 / (1 / (k[i + 1] / s + c[i + 1]) + 1 / z)
            out.append(complex(1 / z))
    return np.array(out)


def nodal_condition(f, m, k, k0, c) -> np.ndarray:
    """2-norm condition number of the chain's nodal matrix at each frequency."""
    n, out = len(m), []
    for fk in f:
        s = 2j * math.pi * fk
        a = np.diag([m[i] * s + k0[i] / s for i in range(n)])
        for i in range(1, n):
            y = k[i] / s + c[i]
            a[i, i] += y
            a[i - 1, i - 1] += y
            a[i, i - 1] -= y
            a[i - 1, i] -= y
        out.append(np.linalg.cond(a))
    return np.array(out)


def chain_equations(net):
    fa = FrequencyAnalysis(net)
    return fa, fa._equations(inject={"x0": 1, "ground": -1}, outputs=[("across", "x0", "ground")])


# --- the banded solver against LAPACK ------------------------------------------------------------

def test_banded_solver_matches_lapack_where_it_must_pivot():
    rng = np.random.default_rng(7)
    f, n, kl, ku = 40, 25, 2, 3
    dense = np.zeros((f, n, n), dtype=complex)
    for i in range(n):
        for j in range(max(0, i - kl), min(n, i + ku + 1)):
            dense[:, i, j] = rng.normal(size=f) + 1j * rng.normal(size=f)
    dense[:, ::3, :] *= 1e-8 ** (np.arange(n)[::3] % 2)[None, :, None]     # rows of mixed scale
    for i in range(0, n, 2):
        dense[:, i, i] = 0.0                  # zero diagonal: no elimination without row swaps
    dense[5] = 0.0                            # one frequency singular
    b = rng.normal(size=(f, n)) + 1j * rng.normal(size=(f, n))
    band = np.zeros((n, kl + ku + 1, f), dtype=complex)
    for i in range(n):
        for t in range(kl + ku + 1):
            j = i - kl + t
            if 0 <= j < n:
                band[i, t] = dense[:, i, j]
    x = banded_solve(band, b.T, kl, ku).T
    assert np.isnan(x[5]).all()
    ok = [k for k in range(f) if k != 5]
    ref = np.stack([np.linalg.solve(dense[k], b[k]) for k in ok])
    cond = np.array([np.linalg.cond(dense[k]) for k in ok])
    err = np.linalg.norm(x[ok] - ref, axis=1) / np.linalg.norm(ref, axis=1)
    assert np.all(err <= 100 * EPS * cond), (err / (EPS * cond)).max()


# --- the numeric route against the exact rational functions of the models -----------------------

def _exact_values(eqs, subs, s_values) -> np.ndarray:
    """Every output of eqs from the exact rational function over QQ(s, pi), in mpmath."""
    out = np.empty((len(s_values), len(eqs.forms)), dtype=complex)
    with mpmath.workdps(40):
        for k, el in enumerate(eqs.solve(K_NUM, subs)):
            fn = sp.lambdify(S, K_NUM.to_sympy(el), "mpmath")
            out[:, k] = [complex(fn(mpmath.mpc(0, mpmath.mpf(float(sk.imag))))) for sk in s_values]
    return out


def _drives(fa: FrequencyAnalysis):
    """(label, equations) for every source, and for the mobility at the last node, to every
    node across, the last node's displacement, the flows of up to two branches without an
    admittance (transformer ports, across sources) and the first branch's flow, where defined."""
    ports = [f"{b}.flow" for b, br in fa.by_name.items() if br.kind is None or br.kind.name == "ACROSS_SOURCE"]
    outputs = []
    for name in fa.nodes + [f"{fa.nodes[-1]}.x"] + ports[:2] + [f"{fa.branches[0].name}.flow"]:
        q = fa._quantity(name)
        try:
            fa._equations(outputs=[q])
            outputs.append(q)
        except AnalysisError:                 # a floating node in this mode
            pass
    yield "mobility", fa._equations(inject={fa.nodes[-1]: 1, "ground": -1}, outputs=outputs)
    for ch in fa.channels:
        yield ch, fa._equations(drive=ch, outputs=outputs)


@pytest.mark.parametrize("model", ["quarter_car_2dof.yaml", "quarter_car_mmr.yaml", "mmr_rig_velocity.yaml",
                                   "mmr_rig_torque_linear.yaml", "rectifier_bridge.yaml", "clamped_rig_linear.yaml"])
def test_numeric_route_matches_the_exact_rational_functions(model):
    """Both solvers (dense batched LU, banded LU) on the models' nodal equations, with their
    transformers (lead screw, gears, machines: zero diagonals that need row swaps), across
    sources, displacement outputs (1/s) and source-flow constants."""
    fa = FrequencyAnalysis(load_netlist(os.path.join(MODELS, model)))
    s = 2j * math.pi * np.geomspace(0.03, 300.0, 6)
    checked = 0
    for label, eqs in _drives(fa):
        exact = _exact_values(eqs, fa._subs, s)
        system = laurent_system(eqs.n, eqs.rows, eqs.rhs, eqs.forms, fa._subs)
        for method in ("dense", "banded"):
            num = system.evaluate(s, method)
            # relative, with an absolute floor at 1e-13 of the largest output of this drive (an
            # output that is exactly 0, e.g. the across of a shorted port, reads rounding dust)
            bad = np.abs(num - exact) > 1e-10 * np.abs(exact) + 1e-13 * np.max(np.abs(exact))
            assert not bad.any(), (model, label, method, np.argwhere(bad)[:3])
            checked += exact.size
    assert checked >= 24


def test_forty_mass_chain_within_the_backward_error_bound_of_its_conditioning():
    """The 40-mass benchmark chain at 200 frequencies against its continued fraction: the error
    at each frequency is within a small multiple of eps x cond (backward stable: 3.8 eps cond at
    most was seen), by the dense and the banded solver alike."""
    n = 40
    f = np.geomspace(0.01, 100.0, 200)
    m, k, k0, c = [1.0] * n, [1000.0] * n, [10.0] * n, [0.5] * n
    ref = continued_fraction(f, m, k, k0, c)
    bound = 50 * EPS * nodal_condition(f, m, k, k0, c)
    y = mobility(chain(n), "x0")
    assert y._direct is not None                              # the numeric route is the one taken
    assert np.all(np.abs(y.evaluate(f) - ref) / np.abs(ref) <= bound)
    _, eqs = chain_equations(chain(n))
    system = laurent_system(eqs.n, eqs.rows, eqs.rhs, eqs.forms, FrequencyAnalysis(chain(n))._subs)
    assert system._banded_is_cheaper(f.size)                  # a chain is tridiagonal
    for method in ("dense", "banded"):
        h = system.evaluate(2j * math.pi * f, method)[:, 0]
        assert np.all(np.abs(h - ref) / np.abs(ref) <= bound), method


def test_stiff_lightly_damped_chain_spanning_ten_decades_against_mpmath():
    """Masses from 1e-4 to 1e3 kg, springs from 1 to 1e10 N/m, dampers 1e-6 to 1e-3 N s/m,
    frequencies 1e-3 to 1e6 Hz (nodal condition numbers up to 3e10): every error within the
    conditioning bound as above (seen: 5.8e-13 at most, where numpy's per-frequency solve of
    the plain nodal matrix reaches 1.9e-10)."""
    rng = np.random.default_rng(3)
    n = 30
    m, k = 10.0 ** rng.uniform(-4, 3, n), 10.0 ** rng.uniform(0, 10, n)
    k0, c = 10.0 ** rng.uniform(-2, 8, n), 10.0 ** rng.uniform(-6, -3, n)
    f = np.geomspace(1e-3, 1e6, 200)
    ref = continued_fraction(f, m, k, k0, c)
    bound = 50 * EPS * nodal_condition(f, m, k, k0, c)
    h = mobility(chain(n, m, k, k0, c), "x0").evaluate(f)
    err = np.abs(h - ref) / np.abs(ref)
    assert np.all(err <= bound), (err / bound).max()
    assert np.median(err) < 1e-15


def test_zero_frequency_and_nonfinite_input():
    """Each equation is multiplied by the power of s that clears 1/s, so s = 0 is an ordinary
    point: the grounded chain's mobility there is exactly 0 (the springs hold it); a free chain
    (no ground springs) is singular at s = 0 and reads non-finite, as does a NaN frequency."""
    y = mobility(chain(30), "x0")
    assert y._direct is not None
    h = y.evaluate(np.array([0.0, 1.0, np.nan]))
    assert h[0] == 0 and np.isfinite(h[1]) and np.isnan(h[2])
    free = mobility(chain(30, k0=None), "x0").evaluate(np.array([0.0, 1.0]))
    assert not np.isfinite(free[0]) and np.isfinite(free[1])


def test_numeric_route_errors_are_typed_and_named():
    fa, eqs = chain_equations(chain(3))
    subs = dict(fa._subs)
    missing = next(iter(subs))
    del subs[missing]
    with pytest.raises(ParameterError, match=str(missing).replace("{", r"\{").replace("}", r"\}")):
        laurent_system(eqs.n, eqs.rows, eqs.rhs, eqs.forms, subs)
    with pytest.raises(ParameterError, match="not a polynomial in s"):
        laurent_terms(1 / (S + 1))
    assert laurent_terms((S + 2) ** 2 / S) == {1: 1.0, 0: 4.0, -1: 4.0}
    system = laurent_system(eqs.n, eqs.rows, eqs.rhs, eqs.forms, fa._subs)
    with pytest.raises(ValueError, match="method 'lu' unknown"):
        system.evaluate([1j], "lu")


# --- nested symbolic forms ----------------------------------------------------------------------

def _same_rational_function(a: sp.Expr, b: sp.Expr, trials: int = 3) -> bool:
    """a == b as rational functions: equal in exact arithmetic at random rational points."""
    rng = random.Random(11)
    syms = sorted(a.free_symbols | b.free_symbols, key=str)
    for _ in range(trials):
        point = {x: sp.Rational(rng.randint(1, 97), rng.randint(1, 89)) for x in syms}
        if sp.nsimplify(a.xreplace(point) - b.xreplace(point)) != 0:
            return False
    return True


def test_nested_forms_equal_the_exact_forms_of_chains():
    for n in (1, 2, 3):
        y = mobility(chain(n, symbolic=True), "x0")
        assert _same_rational_function(y.nested("elements"), y.symbolic)
        assert _same_rational_function(y.nested(), y.expression)
    y = mobility(chain(2, symbolic=True), "x0")
    assert not _same_rational_function(y.nested(), y.expression + 1 / S)    # the check can fail


def test_nested_chain_with_numbers_matches_its_continued_fraction():
    """A 12-mass symbolic chain's nested mobility, random values substituted, against the
    continued fraction in mpmath."""
    n, rng = 12, np.random.default_rng(5)
    m, k, k0, c = (list(10.0 ** rng.uniform(-1, 2, n)) for _ in range(4))
    expr = mobility(chain(n, symbolic=True), "x0").nested()
    values = {sp.Symbol(f"{name}{i}", positive=True): v[i]
              for name, v in (("m", m), ("k", k), ("g", k0), ("c", c)) for i in range(n)}
    f = np.geomspace(0.01, 30.0, 25)
    got = sp.lambdify(S, expr.xreplace(values), "numpy")(2j * np.pi * f)
    ref = continued_fraction(f, m, k, k0, c)
    assert np.max(np.abs(got - ref) / np.abs(ref)) < 1e-9


@pytest.mark.parametrize("model, node", [("quarter_car_2dof.yaml", "body"), ("quarter_car_mmr.yaml", "w_g"),
                                         ("mmr_rig_velocity.yaml", "w_g"), ("rectifier_bridge.yaml", "dc")])
def test_nested_forms_equal_the_exact_forms_of_the_models(model, node):
    """Mobility, impedance, transfer functions to across, displacement and flow and a response
    combined by arithmetic, in element symbols and in the user's parameters, and with the
    numbers bound against the numeric route; where the exact route finds the equations
    singular, so does the nested one."""
    fa = FrequencyAnalysis(load_netlist(os.path.join(MODELS, model)))
    src = fa.sources()[0]
    last_flow = [b for b in fa.by_name if fa.by_name[b].kind is not None][-1]
    responses = [fa.mobility(node), fa.transfer(src, node)]
    responses.append(responses[0] * responses[1] + 2)
    if len(fa.branches) < 10:                 # the exact symbolic forms of the bigger model are slow
        responses += [fa.transfer(src, f"{node}.x"), fa.transfer(src, f"{last_flow}.flow")]
        try:
            responses.append(fa.impedance(node))
        except AnalysisError as exc:          # the port is shorted by an across source
            assert "shorted" in exc.message
    f = np.array([0.3, 3.0, 30.0])
    for y in responses:
        try:
            exact = y.symbolic
        except AnalysisError as exc:
            assert "singular" in exc.message
            with pytest.raises(AnalysisError, match="singular"):
                y.nested()
            continue
        assert _same_rational_function(y.nested("elements"), exact), y.label
        assert _same_rational_function(y.nested("parameters"), y.expression), y.label
        parsed = sp.sympify(y.text("nested"), locals={str(x): x for x in y.nested().free_symbols})
        assert _same_rational_function(parsed, y.expression), y.label
        got = np.broadcast_to(sp.lambdify(S, y.nested("numeric"), "numpy")(2j * np.pi * f), f.shape)
        want = y.evaluate(f)
        assert np.allclose(got, want, rtol=1e-9, atol=1e-12 * np.max(np.abs(want))), y.label


def test_nested_size_grows_linearly_along_a_chain():
    """count_ops of the nested mobility of a symbolic chain grows by the same amount per mass
    (the expanded form grows about 6.5x per mass: 39, 251, 1683 for 2, 3, 4 masses)."""
    ops = [sp.count_ops(mobility(chain(n, symbolic=True), "x0").nested()) for n in range(2, 9)]
    steps = set(np.diff(ops))
    assert len(steps) == 1 and 0 < steps.pop() < 30, ops
    assert sp.count_ops(mobility(chain(3, symbolic=True), "x0").symbolic) > 5 * ops[1]


def ladder(n: int) -> rn.Network:
    """Two rails of n masses joined by springs along each rail and a damper at every rung."""
    net = rn.Network(f"ladder-{n}")
    net.add(ForceSource("F", ["a0", "ground"], waveform=rn.Sine()))
    net.add(Spring("g", ["b0", "ground"], k=sp.Symbol("g")))
    for i in range(n):
        for r in "ab":
            net.add(Mass(f"m{r}{i}", [f"{r}{i}"], m=sp.Symbol(f"m{r}{i}")))
            if i:
                net.add(Spring(f"k{r}{i}", [f"{r}{i - 1}", f"{r}{i}"], k=sp.Symbol(f"k{r}{i}")))
        net.add(Damper(f"c{i}", [f"a{i}", f"b{i}"], c=sp.Symbol(f"c{i}")))
    return net


def test_nested_ladder_has_linearly_many_distinct_subexpressions():
    """On a ladder (a mesh) the printed tree of the nested form grows geometrically, but it is
    a shared expression: its distinct subexpressions (a straight-line program) grow linearly."""
    y = mobility(ladder(2), "a0")
    assert _same_rational_function(y.nested(), y.expression)
    sizes = [dag_size(mobility(ladder(n), "a0").nested()) for n in (4, 8, 12, 16)]
    steps = set(np.diff(sizes))
    assert len(steps) == 1, sizes


def test_nested_errors_are_typed_and_named():
    nl = load_netlist(os.path.join(MODELS, "mmr_rig_velocity.yaml"))
    both = FrequencyAnalysis(nl, "rectifier.forward=on,rectifier.backward=on")
    with pytest.raises(AnalysisError, match="singular in this mode"):
        both.mobility(both.nodes[-1]).nested()
    with pytest.raises(AnalysisError, match="form 'tree' unknown"):
        mobility(chain(2), "x0").nested("tree")
    with pytest.raises(ParameterError, match="not all bound"):
        mobility(chain(2, symbolic=True), "x0").nested("numeric")
    x = sp.Symbol("x", positive=True)
    with pytest.raises(AnalysisError, match="not a rational function"):
        nested_elimination(1, {0: {0: sp.sqrt(x) * S}}, {0: 1}, [("lin", {0: 1})])
    # an entry that vanishes only as a function (b + b^2/a - (a + b) b/a, which sympy leaves
    # as it stands) is recognised as zero at the random points and never taken as a pivot:
    # the matrix [[a, b], [a + b, b + b^2/a]] is singular
    a, b = sp.symbols("a b", positive=True)
    rows = {0: {0: a, 1: b}, 1: {0: a + b, 1: b + b ** 2 / a}}
    with pytest.raises(AnalysisError, match="singular"):
        nested_elimination(2, rows, {0: 1, 1: 1}, [("lin", {0: 1})])
    rows[1][1] += 1                                          # now det M = a
    x0 = nested_elimination(2, rows, {0: 1, 1: 1}, [("lin", {0: 1})])[0]
    exact = sp.Matrix([[a, b], [a + b, b + b ** 2 / a + 1]]).solve(sp.Matrix([1, 1]))[0]
    assert _same_rational_function(x0, exact)
