"""sim/numeric_mode.py: a mode with numbers bound, every unknown as a row over the knowns
(states, inputs); a torque T on an inertia J geared (r) to a damper c has dw/dt = -(r^2 c / J) w
+ T / J, the gear output r w and the damper torque r c w. The equilibrated generalised inverse
keeps values 1e18 apart from reading as a lost rank."""
from __future__ import annotations

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.components import Gear, Inertia, RotationalDamper, TorqueSource
from regshock_net.core.errors import TopologyError
from regshock_net.sim.model import Model
from regshock_net.sim.numeric_mode import NumericMode, _power_of_two, equilibrated_pinv, norm_1, solve_mode

J, R, C = 0.5, 3.0, 2.0


def test_rows_of_a_geared_damper():
    net = rn.Network("geared")
    net.add(TorqueSource("T", ["w", "ground"], waveform=rn.Sine(amplitude=1, frequency=1)), Inertia("J", ["w"], J=J),
            Gear("g", ["w", "ground", "o", "ground"], r=R), RotationalDamper("c", ["o", "ground"], c=C))
    model = Model(net)
    sysm = model.system(model.mode_key(None))
    num = model.numeric(model.mode_key(None))
    assert isinstance(num, NumericMode)
    assert sysm.known_labels == [("x", 0), ("w", "T", 0)]            # the state, then the input
    np.testing.assert_allclose(num.A, [[-R * R * C / J]], rtol=1e-15)
    np.testing.assert_allclose(num.row(("d", 0)), [-R * R * C / J, 1 / J], rtol=1e-15)
    assert num.node_names == {"w", "o"}
    np.testing.assert_allclose(num.quantity_row("o"), [R, 0.0], rtol=1e-15)
    np.testing.assert_allclose(num.quantity_row("c.flow"), [R * C, 0.0], rtol=1e-15)
    np.testing.assert_allclose(num.quantity_row("c.across"), [R, 0.0], rtol=1e-15)
    np.testing.assert_array_equal(num.quantity_row("ground"), [0.0, 0.0])
    assert num.quantity_row("nowhere") is None



def test_a_mode_at_other_values_reads_its_rows_by_the_same_plans():
    """The rows of c.flow and c.across at damper 2 C come from the plans made at C (structure
    only: the two networks share one cache), and are the closed form there: r c w and r w."""
    from regshock_net.core.cache import NetworkCache

    def geared(c: float) -> rn.Network:
        net = rn.Network("geared")
        net.add(TorqueSource("T", ["w", "ground"], waveform=rn.Sine(amplitude=1, frequency=1)),
                Inertia("J", ["w"], J=J), Gear("g", ["w", "ground", "o", "ground"], r=R),
                RotationalDamper("c", ["o", "ground"], c=c))
        return net
    cache = NetworkCache()
    models = [Model(geared(c), cache=cache) for c in (C, 2 * C)]
    first, second = (m.numeric(m.mode_key(None)) for m in models)
    np.testing.assert_allclose(first.quantity_row("c.flow"), [R * C, 0.0], rtol=1e-15)
    assert first.quantity_row("nowhere") is None
    assert second is not first and second.plans is first.plans and "c.flow" in second.plans
    np.testing.assert_allclose(second.quantity_row("c.flow"), [R * 2 * C, 0.0], rtol=1e-15)
    np.testing.assert_allclose(second.quantity_row("c.across"), [R, 0.0], rtol=1e-15)
    assert second.quantity_row("nowhere") is None

def test_equilibrated_pinv():
    A = np.array([[1e-12, 0.0], [0.0, 6e6]])
    np.testing.assert_allclose(equilibrated_pinv(A) @ A, np.eye(2), rtol=1e-15, atol=1e-15)
    S = np.array([[1.0, 2.0], [2.0, 4.0]])                    # rank 1: a generalised inverse, A G A = A
    np.testing.assert_allclose(S @ equilibrated_pinv(S) @ S, S, rtol=1e-14)


def test_the_dispatch_free_helpers_are_numpys_to_the_bit():
    """norm_1 is np.linalg.norm(A, 1); _power_of_two is 1 / 2^round(log2 s) with 1 for 0 (and
    for NaN, 0 for inf); equilibrated_pinv's pseudo-inverse is np.linalg.pinv's, step by step."""
    rng = np.random.default_rng(3)
    matrices = [rng.standard_normal(shape) * 10.0 ** rng.integers(-9, 9, shape)
                for shape in [(1, 1), (3, 5), (12, 12), (7, 2)]]
    for A in matrices + [np.array([[1.0, 2.0], [2.0, 4.0]])]:        # the last: a singular value dropped
        assert norm_1(A) == np.linalg.norm(A, 1)
        r = np.exp2(-np.round(np.log2(np.abs(A).max(axis=1))))
        c = np.exp2(-np.round(np.log2(np.abs(A * r[:, None]).max(axis=0))))
        As = A * r[:, None] * c[None, :]
        reference = c[:, None] * np.linalg.pinv(As, rcond=np.finfo(float).eps * max(A.shape)) * r[None, :]
        np.testing.assert_array_equal(equilibrated_pinv(A), reference)
    size = np.array([0.0, 3.0, 0.7071067811865476, 1e-300, np.inf, np.nan, 6e6])
    expected = np.ones_like(size)
    finite = (size > 0)
    expected[finite] = np.exp2(-np.round(np.log2(size[finite])))
    np.testing.assert_array_equal(_power_of_two(size), expected)
    assert norm_1(np.zeros((0, 3))) == 0.0


def test_solve_mode_is_the_solve_and_refuses_a_singular_system():
    M = np.array([[2.0, 0.0], [1.0, 4.0]])
    K = np.array([[2.0, 4.0], [0.0, 8.0]])
    exact = (np.array([], dtype=int), np.zeros((0, 2)))
    np.testing.assert_allclose(solve_mode(M, K, [], exact, None), np.linalg.solve(M, K), rtol=1e-15)
    # a row given exactly replaces the solve's
    T = solve_mode(M, K, [], (np.array([0]), np.array([[1.0, 2.0]])), None)
    np.testing.assert_array_equal(T[0], [1.0, 2.0])
    with pytest.raises(TopologyError, match="singular in mode d=off"):
        solve_mode(np.array([[1.0, 2.0], [2.0, 4.0]]), K, [], exact, "d=off")
