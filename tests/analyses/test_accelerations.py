"""NODE.a, a node's acceleration, is an ordinary quantity (issue 23): Result.series, rms, mean,
the peak metric, outputs: and transfer take it. Checked against a hand-written scipy solve_ivp
of the Table 6-1 quarter car with an inerter (its own equations of motion), against the comfort
module's exact RMS and against s times the velocity transfer function."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import regshock_net as rn
from regshock_net.analyses.accelerations import acceleration_node, split_accelerations
from regshock_net.analyses.comfort import accel_peak, accel_rms
from regshock_net.analyses.frequency import FrequencyAnalysis
from regshock_net.analyses.metrics import metric_value

from helpers import MODELS

CAR = MODELS / "quarter_car_2dof.yaml"
M_S, M_US, K_S, K_T, C, B, X, F = 240.0, 36.0, 16e3, 160e3, 980.0, 500.0, 0.01, 1.0


def _reference(t_end: float) -> tuple[callable, callable]:
    """(state(t), acceleration(t) of the body) by solve_ivp of M q'' = forces, from rest."""
    mass = np.array([[M_US + B, -B], [-B, M_S + B]])

    def forces(t, y):
        xw, xb, vw, vb = y
        r = X * math.sin(2 * math.pi * F * t)
        spring, damper = K_S * (xw - xb), C * (vw - vb)
        return np.array([K_T * (r - xw) - spring - damper, spring + damper])

    def rhs(t, y):
        return np.concatenate([y[2:], np.linalg.solve(mass, forces(t, y))])
    sol = solve_ivp(rhs, (0, t_end), np.zeros(4), method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
    return sol.sol, lambda t: np.linalg.solve(mass, forces(t, sol.sol(t)))[1]


@pytest.fixture(scope="module")
def run():
    nl = rn.load_netlist(CAR)
    return rn.simulate(nl.network, 3.0, average_from=1.0, points=301)


def test_the_body_acceleration_matches_an_independent_solution(run):
    state, accel = _reference(3.0)
    t = np.linspace(0.05, 3.0, 40)
    got = run.series(["body.a", "body", "body.acceleration"], t)
    expected = np.array([accel(x) for x in t])
    scale = np.max(np.abs(expected))
    assert np.max(np.abs(got["body.a"] - expected)) < 1e-8 * scale
    assert np.array_equal(got["body.a"], got["body.acceleration"])
    assert np.allclose(got["body"], state(t)[3], rtol=0, atol=1e-9 * np.max(np.abs(state(t)[3])))


def test_rms_mean_and_peak_of_an_acceleration(run):
    dense = np.linspace(1.0, 3.0, 40001)
    a = run.series(["body.a"], dense)["body.a"]
    assert run.rms("body.a") == pytest.approx(accel_rms(run, "body"), rel=1e-12)
    assert run.rms("body.a") == pytest.approx(np.sqrt(np.trapezoid(a ** 2, dense) / 2.0), rel=1e-6)
    assert run.mean("body.a") == pytest.approx(np.trapezoid(a, dense) / 2.0, rel=1e-5, abs=1e-9)
    assert metric_value(run, "body.a.rms") == run.rms("body.a")
    assert metric_value(run, "body.a.peak") == pytest.approx(accel_peak(run, "body"), rel=1e-3)


def test_outputs_and_transfer_take_node_a(tmp_path):
    text = CAR.read_text().replace("outputs: [r, wheel,", "outputs: [body.a, r, wheel,")
    nl = rn.loads_netlist(text)
    assert nl.outputs[0] == "body.a"
    fa = FrequencyAnalysis(rn.load_netlist(CAR))
    f = np.array([0.5, 1.2, 7.0])
    h_v, h_a = fa.transfer("road", "body"), fa.transfer("road", "body.a")
    assert np.allclose(h_a.evaluate(f), 2j * np.pi * f * h_v.evaluate(f), rtol=1e-12)
    assert h_a.unit == "(m/s^2)/m" and h_v.unit == "(m/s)/m"
    assert "s**2" in h_a.text("numeric")


def test_names_that_are_nodes_are_not_accelerations():
    assert acceleration_node("body.a", {"body"}) == "body"
    assert acceleration_node("body.a", {"body", "body.a"}) is None         # a node of that name is its across
    assert acceleration_node("damper.a", {"body"}) is None
    assert split_accelerations(["body", "w.a"], {"body", "w"}) == (["body"], {"w.a": "w"})
