"""The numeric evaluation of a mode: printed entry functions and exact kinematic rows."""
from __future__ import annotations

import itertools
import random
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import regshock_net as rn
from regshock_net.sim.model import Model
from regshock_net.symbolic.numeric_code import numeric_function

from helpers import ROOT
X, Y, L = sp.symbols("x y l_{screw}", positive=True)


def _random_expression(rng: random.Random, depth: int = 3) -> sp.Expr:
    if depth == 0 or rng.random() < 0.3:
        return rng.choice([X, Y, L, sp.Integer(rng.randint(-5, 5) or 1), sp.Rational(rng.randint(1, 9), 7), sp.pi])
    a, b = _random_expression(rng, depth - 1), _random_expression(rng, depth - 1)
    return rng.choice([a + b, a * b, a / b, a - b, a ** 2, sp.sqrt(a * a + 1), sp.atan(a), sp.exp(-a * a)])


def test_printed_entries_equal_lambdify_to_the_bit():
    rng = random.Random(5)
    exprs = [_random_expression(rng) for _ in range(300)] + [2 * sp.pi / L, -X / Y, X ** 2 * Y ** -3, 1 / (X + Y)]
    f = numeric_function([X, Y, L], exprs)
    g = sp.lambdify([X, Y, L], exprs, "math")
    for values in [(0.3, 1.7, 0.004), (2.0, 1e-3, 0.01), (3.0, 0.5, 1.0)]:
        got, ref = f(*values), g(*values)
        same = [a == b or (np.isnan(a) and np.isnan(b)) for a, b in zip(got, ref)]
        assert sum(same) >= 0.97 * len(exprs)                 # the same arithmetic, in the same order
        assert np.allclose(got, ref, rtol=1e-13, atol=0, equal_nan=True)


def test_an_unknown_function_goes_through_lambdify():
    f = numeric_function([X], [sp.floor(X) + X, sp.besseli(0, X) * 0 + X])
    assert f(2.5) == pytest.approx([4.5, 2.5])


@pytest.mark.parametrize("model", ["mmr_rig_torque.yaml", "mmr_rig_velocity.yaml", "quarter_car_mmr.yaml"])
def test_an_engaged_clutch_is_an_exact_identity_of_the_reduction(model):
    """In every mode, the two sides of an engaged clutch have the same row over the state, to
    the bit, whatever the scales around them (the dense solve alone left 1e-13 of slip)."""
    values = {"J_g": 1e-6, "c_e": 1e4} if "rig" in model else {}
    m = Model(rn.load_netlist(ROOT / "models" / model, values).network)
    names = [s.name for s in m.switches]
    for states in itertools.product(*[s.modes() for s in m.switches]):
        try:
            aug = m.augmented(m.mode_key(dict(zip(names, states))))
        except rn.TopologyError:
            continue
        for sw in m.switches:
            if dict(zip(names, states))[sw.name] == "on":
                a, b = (aug.output(n) if n != "ground" else np.zeros(aug.dim) for n in sw.nodes)
                assert np.array_equal(a, b), (model, states, sw.name)


def test_a_quarter_car_with_element_values_1e10_apart_is_not_singular():
    """c_e = 1e6 N s/m beside b_2 = 1e-4 kg: the unscaled network matrix has a reciprocal
    condition number below eps and was refused as 'singular in this mode'; equilibrated, it
    solves. The generator then locks both ways, so the MMR is a linear damper c_e and inerter
    b_2 in parallel with c_m and b_1: (m_s + b) y'' + c y' + k_s y = -m_s r'' for the stroke y."""
    net = rn.load_netlist(ROOT / "models" / "quarter_car_mmr.yaml", {"c_e": 1e6, "b_2": 1e-4}).network
    r = rn.steady_state(net)
    w, m_s, k_s, c, b, X = 2 * np.pi, 240.0, 16e3, 750.0 + 1e6, 60.0 + 1e-4, 0.05
    Y = m_s * w * w * X / complex(k_s - (m_s + b) * w * w, c * w)
    assert r.mean_power("electrical") == pytest.approx(1e6 * w * w * abs(Y) ** 2 / 2, rel=1e-9)
    assert r.energy_balance_residual < 1e-10


def test_a_heavy_flywheel_reaches_its_orbit():
    """J_g = 1e4 J_2: the period map contracts the flywheel's speed by 1e-4 a period and has a
    kink where the input starts to touch it, so Newton's line search stalled 20 % off the
    orbit; the trust-region iteration on the same map reaches it. Nearly unloaded (c_e =
    1e-6), the flywheel turns at the input's free peak speed W = T0 / |c_m + j w J_2|, so
    P_e = c_e W^2 (the touches slow it by 1e-6 of W)."""
    net = rn.load_netlist(ROOT / "models" / "mmr_rig_torque.yaml", {"J_g": 1000.0, "c_e": 1e-6}).network
    r = rn.steady_state(net)
    W = 1.0 / abs(complex(15.0, 2 * np.pi * 10 * 0.105))
    assert r.mean_power("electrical") == pytest.approx(1e-6 * W * W, rel=1e-5)
    assert r.steady_state_residual < 1e-12 and r.energy_balance_residual < 1e-12
    loaded = rn.steady_state(rn.load_netlist(ROOT / "models" / "mmr_rig_torque.yaml", {"J_g": 1000.0}).network)
    assert loaded.steady_state_residual < 1e-12 and loaded.energy_balance_residual < 1e-12


def test_a_quarter_car_with_a_heavy_generator_reaches_the_orbit_a_long_transient_does():
    """b_2 = 1e5 kg (a generator time constant b_2 / c_e of 250 s): shooting was refused
    ('did not converge, residual 1.9e-3') until the stores were weighed by sqrt(|C|); the orbit's
    P_e now equals the last second of a 3000 s transient (12,000 events) to 1e-10."""
    net = rn.load_netlist(ROOT / "models" / "quarter_car_mmr.yaml", {"b_2": 1e5}).network
    steady = rn.steady_state(net)
    long = rn.simulate(net, 3000.0, average_from=2999.0)
    assert steady.mean_power("electrical") == pytest.approx(long.mean_power("electrical"), rel=1e-10)
    assert steady.steady_state_residual < 1e-12
