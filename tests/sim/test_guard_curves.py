"""Event location on the guards' modal form (sim.guard_curves) against the exact propagation.

The modal form replaces, inside the bracketing and the root search only, expm(M tau) z by
Re(V (c e^(lam tau))) over the states the guards see. References here: scipy's expm of the
same matrix (values), and the same runs with the modal form switched off (event instants,
powers), which walk the exact propagation as before; the thesis closed forms are checked by
tests/sim/test_switching.py with the modal form on (the default).
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import expm

import regshock_net as rn
from regshock_net.sim.guard_curves import GuardCurves
from regshock_net.sim.propagator import _complement, state_support
from regshock_net.sim.model import Model
from regshock_net.sim.switching import SwitchingLogic
from regshock_net.sim.trajectory import run

from helpers import ROOT
sys.path.insert(0, str(Path(__file__).parent))
from test_switching_corpus import bridges_behind_a_winding  # noqa: E402


def _same_events(fast, slow, rel=2e-12):
    """The same switches in the same order, each instant within rel max(1, t)."""
    assert [(e.element, e.state) for e in fast.events] == [(e.element, e.state) for e in slow.events]
    for a, b in zip(fast.events, slow.events):
        assert abs(a.t - b.t) <= rel * max(1.0, b.t), (a, b)


def _oscillator_with_sine(w=7.0):
    """x = [v, u] of a damped oscillator driven by a sine block, plus a displacement q of v
    that nothing reads and an unused constant state: M is 6 x 6, the guards see 4 states."""
    M = np.zeros((6, 6))
    M[0, :2] = [-0.4, -25.0]
    M[1, 0] = 1.0
    M[0, 3] = 3.0                       # sine state drives v
    M[2, 0] = 1.0                       # q' = v
    M[3, 4], M[4, 3] = w, -w            # (sin, cos) block
    return M


def test_state_support_is_the_closure_of_the_guard_columns():
    M = _oscillator_with_sine()
    G = np.array([[1.0, 0, 0, 0, 0, 0]])
    assert state_support(M, G).tolist() == [0, 1, 3, 4]           # q and the constant left out
    assert state_support(M, np.array([[0, 0, 1.0, 0, 0, 0]])).tolist() == [0, 1, 2, 3, 4]
    assert state_support(M, np.zeros((0, 6))).tolist() == []
    for taken in ([4, 1], [], [0, 1, 2, 3, 4, 5]):               # the propagator's core: setdiff1d's
        assert _complement(6, np.array(taken, dtype=int)).tolist() == np.setdiff1d(np.arange(6), taken).tolist()


def test_modal_values_equal_the_matrix_exponential():
    M = _oscillator_with_sine()
    G = np.array([[1.0, 0, 0, 0, 0, 0], [0.3, -2.0, 0, 0.5, 0, 0]])
    cv = GuardCurves.build(M, G)
    assert cv is not None
    rng = np.random.default_rng(3)
    z = rng.normal(size=6)
    c = cv.coordinates(z)
    taus = np.array([0.0, 1e-6, 0.013, 0.5, 2.0, 7.5])
    exact = np.array([expm(M * t) @ z for t in taus])
    np.testing.assert_allclose(cv.states(c, taus), exact[:, cv.S], rtol=0, atol=1e-12 * np.abs(exact).max())
    for row in range(2):
        at = cv.curve(c, row)
        for t in taus:
            zt = expm(M * t) @ z
            want = [G[row] @ zt, G[row] @ M @ zt, G[row] @ M @ M @ zt]
            np.testing.assert_allclose(at(t), want, rtol=1e-11, atol=1e-12)


def test_a_jordan_block_keeps_the_exact_propagation():
    """A ramp input (t as an integrator of the constant) makes M defective: no modal form."""
    M = np.zeros((3, 3))
    M[0, 0], M[0, 1] = -2.0, 1.0        # v' = -2 v + t
    M[1, 2] = 1.0                       # t' = 1
    G = np.array([[1.0, 0, 0]])
    assert GuardCurves.build(M, G) is None


def _compare(model: Model, t_end: float):
    modal = run(model, t_end, switching=SwitchingLogic(model))
    exact = run(model, t_end, switching=SwitchingLogic(model, modal=False))
    return modal, exact


def test_torque_rig_events_agree_with_the_exact_walk():
    """Table 3-5 torque rig, c_e = 1: 399 events in 10 s, each within the root tolerance
    (1e-13 max(1, t)) of the exact walk, the same modes, and P_e equal to 1e-12."""
    nl = rn.load_netlist(ROOT / "models" / "mmr_rig_torque.yaml", {"c_e": 1.0})
    model = Model(nl.network)
    logic = SwitchingLogic(model)
    modal = run(model, 10.0, switching=logic)
    exact = run(model, 10.0, switching=SwitchingLogic(model, modal=False))
    assert any(k.curves is not None for k in logic.locator.kernels.values())     # the modal path ran
    assert len(modal.events) == 399
    _same_events(modal, exact, 2e-13)
    pm, pe = modal.window(9, 10).mean_power("electrical"), exact.window(9, 10).mean_power("electrical")
    assert abs(pm - pe) <= 1e-12 * abs(pe)


@pytest.mark.parametrize("n", [1, 3])
def test_bridges_behind_a_winding_agree_with_the_exact_walk(n):
    """Diode bridges joining the conduction one by one: guards start on their boundary after
    every commutation (the case where the modal form's rounding would read as a crossing)."""
    net = rn.loads_netlist(bridges_behind_a_winding(n, lambda k: 1 + k, lambda k: 4 + k)).network
    model = Model(net)
    modal, exact = _compare(model, 0.03)
    _same_events(modal, exact, 1e-12)
    wm, we = modal.window(0.01, 0.03), exact.window(0.01, 0.03)
    for k in range(n):
        assert abs(wm.mean_power(f"load{k}") - we.mean_power(f"load{k}")) <= 1e-11 * abs(we.mean_power(f"load{k}"))


# --- the core exponential from its eigenbasis (sim.propagator.Propagator.eigenbasis) ---------------

def test_eigenbasis_exponential_equals_scipy_expm_and_falls_back_on_a_jordan_block():
    from regshock_net.sim.propagator import Propagator
    M = _oscillator_with_sine()
    P = Propagator(M, np.array([3, 4]), np.array([7.0]))
    import mpmath
    assert P.eigenbasis is not None
    mpmath.mp.dps = 40
    for h in (1e-7, 0.01, 0.37, 6.0):
        ref = np.array(mpmath.expm(mpmath.matrix(P.Mc.tolist()) * h).tolist(), dtype=float)
        assert np.abs(P.core_expm(h) - ref).max() <= 1e-15 * max(1.0, np.abs(ref).max())
        assert np.abs(expm(P.Mc * h) - ref).max() <= 1e-13 * max(1.0, np.abs(ref).max())   # scipy: less
    J = np.zeros((3, 3))
    J[0, 0], J[0, 1], J[1, 2] = -2.0, 1.0, 1.0            # a ramp: defective
    assert Propagator(J, np.zeros(0, int), np.zeros(0)).eigenbasis is None


def test_torque_rig_with_the_eigenbasis_equals_the_run_with_expm(monkeypatch):
    """The whole 10 s run (399 events) with expm at every new step against the default, which
    takes the core's exponential from its eigenbasis: instants within 2e-13 max(1, t), P_e 1e-12."""
    import regshock_net.sim.propagator as propagator
    nl = rn.load_netlist(ROOT / "models" / "mmr_rig_torque.yaml", {"c_e": 1.0})
    fast = run(Model(nl.network), 10.0)
    monkeypatch.setattr(propagator, "EIGEN_COND", 0.0)
    nl.network.cache.propagators.clear()             # Models of one network share propagators
    model = Model(nl.network)
    slow = run(model, 10.0)
    assert all(model.augmented(s.key).propagator.eigenbasis is None for s in slow.segments)
    assert len(fast.events) == 399
    _same_events(fast, slow, 2e-13)
    pf, ps = fast.window(9, 10).mean_power("electrical"), slow.window(9, 10).mean_power("electrical")
    assert abs(pf - ps) <= 1e-12 * abs(ps)


# --- adversarial: the fast paths against the exact walk with expm at odd scales -------------------

def _both_ways(net: rn.Network, t_end: float, monkeypatch):
    """The same run with the fast paths (modal guards, eigenbasis exponentials) and with both
    off (exact walk, scipy expm at every new step)."""
    import regshock_net.sim.propagator as propagator
    fast = run(Model(net), t_end)
    with monkeypatch.context() as m:
        m.setattr(propagator, "EIGEN_COND", 0.0)
        net.cache.propagators.clear()                 # Models of one network share propagators
        model = Model(net)
        slow = run(model, t_end, switching=SwitchingLogic(model, modal=False))
    return fast, slow


@pytest.mark.parametrize("values", [
    {"J_g": 1e3, "c_e": 1e-6, "c_m": 1e-6},        # a heavy flywheel that barely decays
    {"f": 1e3, "T0": 1e-9},                          # kHz and a nN m torque (a micro harvester)
    {"f": 1e3, "T0": 1e-9, "J_2": 1e-7, "J_g": 2e-7, "c_m": 1e-5, "c_e": 1e-5},
])
def test_torque_rig_at_odd_scales_agrees_with_the_exact_walk(values, monkeypatch):
    """Until 2026-12-19 the nN m cases stopped with 'no consistent state': the zero tolerance's
    floor was relative to the exosystem's unit amplitudes, far above guards of 1e-12."""
    net = rn.load_netlist(ROOT / "models" / "mmr_rig_torque.yaml", values).network
    period = 1.0 / values.get("f", 10.0)
    fast, slow = _both_ways(net, 12 * period, monkeypatch)
    assert fast.events
    _same_events(fast, slow)
    wf, ws = fast.window(2 * period, 12 * period), slow.window(2 * period, 12 * period)
    assert wf.energy_balance_residual < 1e-13             # an engagement off its crossing would show here
    for name in ("electrical", "mechanical"):
        assert abs(wf.energy[name] - ws.energy[name]) <= 1e-11 * max(abs(ws.energy[name]), 1e-300)


def test_late_events_keep_their_resolution(monkeypatch):
    """Events near t = 2000 s (the root tolerance is relative to t there)."""
    net = rn.load_netlist(ROOT / "models" / "mmr_rig_torque.yaml", {"f": 0.01, "c_e": 5.0}).network
    fast, slow = _both_ways(net, 2000.0, monkeypatch)
    assert len(fast.events) > 30 and fast.events[-1].t > 1900
    _same_events(fast, slow)


def test_stiff_bridge_agrees_with_the_exact_walk(monkeypatch):
    """A diode bridge with r_on C far below the period (tests/netlists/switching/stiff_bridge.yaml)."""
    net = rn.load_netlist(ROOT / "tests" / "netlists" / "switching" / "stiff_bridge.yaml").network
    fast, slow = _both_ways(net, 0.05, monkeypatch)
    _same_events(fast, slow)
    wf, ws = fast.window(0.02, 0.05), slow.window(0.02, 0.05)
    scale = max(abs(ws.dissipated), abs(ws.energy_in))       # the energy that moved
    for name, e in ws.energy.items():
        assert abs(wf.energy[name] - e) <= 1e-10 * scale, name


@pytest.mark.parametrize("J_g", [1e-6, 1e-3])
def test_steady_state_of_a_light_generator_under_a_heavy_load(J_g):
    """The orbit starts at a reversal, within 1e-14 s of an engagement, so the period map's
    end stores a slip of 1e-15 that closes at the free generator's deceleration: the start
    judged it an impact (its rates were taken as zero) and stopped with 'no consistent state'.
    Against the rigid-lock closed form, J = J_2 + J_g."""
    net = rn.load_netlist(ROOT / "models" / "mmr_rig_torque.yaml", {"J_g": J_g, "c_e": 1e4}).network
    r = rn.steady_state(net)
    w, c_e, J = 2 * np.pi * 10, 1e4, 0.105 + J_g
    assert r.mean_power("electrical") == pytest.approx(c_e * 0.5 / ((15.0 + c_e) ** 2 + (J * w) ** 2), rel=1e-10)
    assert r.energy_balance_residual < 1e-12


def test_a_light_generator_under_a_heavy_load_locks_both_ways():
    """J_g / c_e = 1e-10 s: the generator follows the input within 1e-10 s of each reversal, so
    the MMR is a linear damper c_e with the inertia J_g on the primary, and the powers are
    those of J w' = T0 sin(w t) - (c_m + c_e) w with J = J_2 + J_g. The engaged mode once read
    a 1e-8 slip from rounding in its reduction and stopped at the first reversal."""
    net = rn.load_netlist(ROOT / "models" / "mmr_rig_torque.yaml", {"J_g": 1e-6, "c_e": 1e4}).network
    r = rn.simulate(net, 1.2, average_from=1.0)
    assert r.energy_balance_residual < 1e-12
    w, c_m, c_e, J = 2 * np.pi * 10, 15.0, 1e4, 0.105 + 1e-6
    half_square = 0.5 / ((c_m + c_e) ** 2 + (J * w) ** 2)         # |w|^2 / 2 per unit damping, T0 = 1
    assert r.mean_power("electrical") == pytest.approx(c_e * half_square, rel=1e-10)
    assert r.mean_power("mechanical") == pytest.approx(c_m * half_square, rel=1e-10)


def test_a_crossing_inside_the_zero_tolerance_is_located_where_it_happens():
    """A gap that is the difference of two large speeds (a stroke of 1e-9 m/s between body and
    wheel moving at 0.3 m/s) crosses zero by less than its zero tolerance within one grid step
    and is flagged a step later: the event was put at the grid point, 1.2e-9 s late with the
    gap at -5e-10, and the next mode needed an impact ('no consistent state', quarter car on
    a road with a 1e-8 s generator). Each event instant must hold a guard at zero to its
    slope times 1e-12 s."""
    from regshock_net.sim.switching import switching_logic
    net = rn.load_netlist(ROOT / "models" / "quarter_car_2dof_mmr.yaml", {"c_e": 1e5, "b_2": 1e-3}).network
    model = Model(net)
    traj = run(model, 2.0)
    assert len(traj.events) > 20
    logic = switching_logic(model)
    for seg in traj.segments[:-1]:
        aug = model.augmented(seg.key)
        z = aug.propagate(seg.t1 - seg.t0, seg.z0)
        G = logic.guards(seg.key).G
        lag = np.abs(G @ z) / np.maximum(np.abs(G @ (aug.M @ z)), 1e-300)      # time to the crossing [s]
        assert lag.min() <= 1e-12 * max(1.0, seg.t1), seg.t1
    r = rn.simulate(net, 2.0)
    assert r.energy_balance_residual < 1e-10
