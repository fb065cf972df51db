"""Impacts at rigid contacts (regshock_net/sim/impacts.py) against closed forms and against
hand-written references: each contact state's equations written here, integrated by scipy's
solve_ivp (DOP853, rtol 1e-11) from event to event, with Newton's impact map v+ = -e v-
applied by hand at each terminal event."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import regshock_net as rn
from regshock_net.components import Backlash, Damper, EndStop, ForceSource, Mass, Spring
from regshock_net.analyses.contact_metrics import stop_metrics
from regshock_net.sim.impacts import Accumulation

G, H, M = 9.81, 1.0, 2.0


def _ball(e: float, h: float = H) -> rn.Network:
    net = rn.Network()
    net.add(Mass("ball", ["x"], m=M), ForceSource("weight", ["x", "ground"], waveform=rn.Constant(-M * G)),
            EndStop("floor", ["ground", "x"], gap=h, restitution=e))
    return net


def test_a_bouncing_ball_passes_its_accumulation_point_and_rests():
    e, t_end = 0.8, 6.0
    r = rn.simulate(_ball(e), t_end=t_end)
    t0 = math.sqrt(2 * H / G)
    impacts = [ev.t for ev in r.events if ev.state == "impact"]
    v0 = G * t0                                            # each flight 2 e^k v0 / g
    expected = t0 + np.cumsum([0.0] + [2 * e ** k * v0 / G for k in range(1, 20)])
    assert np.allclose(impacts[:20], expected, rtol=1e-12, atol=0)
    [acc] = r.trajectory.accumulations
    assert isinstance(acc, Accumulation) and acc.element == "floor"
    assert acc.t_limit == pytest.approx(t0 * (1 + 2 * e / (1 - e)), rel=1e-9)      # the closed form
    assert 0 < acc.t_limit - acc.t <= 1e-5                  # passed within its last microseconds
    assert r.events[-1].state == "closed" and r.events[-1].t == acc.t
    assert r.element_energies()["floor"] == pytest.approx(M * G * H, rel=1e-12)    # absorbs m g h
    assert r.element_energies()["ball"] == pytest.approx(0.0, abs=1e-12 * M * G * H)
    stop = stop_metrics(r, "floor", None)             # every impact, the last one plastic, in the report
    assert stop["impacts"] == len(impacts) + 1 and stop["contacts"] == len(impacts) + 1
    assert stop["impact_energy"] == pytest.approx(M * G * H, rel=1e-12)
    s = r.series(["x", "x.x", "floor.flow"], times=np.array([acc.t_limit + 0.1, t_end]))
    assert np.allclose(s["x.x"], -H, rtol=0, atol=1e-12) and np.allclose(s["x"], 0.0, atol=1e-12)
    assert np.allclose(s["floor.flow"], M * G, rtol=1e-12)              # it carries the weight
    assert r.energy_balance_residual < 1e-12


def test_a_plastic_ball_stops_at_its_first_impact():
    r = rn.simulate(_ball(0.0), t_end=2.0)
    [ev] = r.events
    assert (ev.element, ev.state) == ("floor", "closed")
    assert ev.t == pytest.approx(math.sqrt(2 * H / G), rel=1e-13)
    assert r.element_energies()["floor"] == pytest.approx(M * G * H, rel=1e-12)
    assert r.trajectory.accumulations == []
    assert r.energy_balance_residual < 1e-12


def test_the_accumulation_is_reported_by_simulate(tmp_path, capsys):
    from regshock_net.cli import main
    path = tmp_path / "ball.yaml"
    path.write_text("""regshock: 1
name: ball
elements:
  - {name: ball, type: mass, nodes: [x], m: 2 kg}
  - {name: weight, type: force_source, nodes: [x, ground], waveform: {shape: constant, value: -19.62 N}}
  - {name: floor, type: end_stop, nodes: [ground, x], gap: 1 m, restitution: 0.5}
analyses:
  - {type: transient, t_end: 3 s}
""")
    assert main(["simulate", str(path), "--json"]) == 0
    import json
    doc = json.loads(capsys.readouterr().out)
    [acc] = doc["accumulations"]
    assert acc["t_limit"] == pytest.approx(math.sqrt(2 / 9.81) * 3, rel=1e-9)
    assert doc["elements"]["floor"]["energy"] == pytest.approx(19.62, rel=1e-12)


def test_two_masses_take_newtons_impact_with_momentum_kept():
    m1, m2, v, gap, e = 1.5, 0.5, 2.0, 0.3, 0.4
    net = rn.Network()
    net.add(Mass("m1", ["x1"], m=m1), Mass("m2", ["x2"], m=m2),
            EndStop("stop", ["x1", "x2"], gap=gap, restitution=e))
    net.set_initial("m1", v)
    r = rn.simulate(net, t_end=0.5)
    [ev] = [ev for ev in r.events if ev.state == "impact"]
    assert ev.t == pytest.approx(gap / v, rel=1e-13)
    s = r.series(["x1", "x2"], times=np.array([0.4]))
    assert s["x1"][0] == pytest.approx((m1 - e * m2) * v / (m1 + m2), rel=1e-12)
    assert s["x2"][0] == pytest.approx((1 + e) * m1 * v / (m1 + m2), rel=1e-12)
    mu = m1 * m2 / (m1 + m2)
    assert r.element_energies()["stop"] == pytest.approx(0.5 * mu * (1 - e * e) * v * v, rel=1e-12)
    assert r.energy_balance_residual < 1e-12


def test_a_contact_that_starts_at_its_gap_while_closing_is_decided_by_the_start():
    net = rn.Network()
    net.add(Mass("m", ["x"], m=1.0), EndStop("stop", ["x", "ground"], gap=0.0, restitution=0.5))
    net.set_initial("m", 1.0)
    r = rn.simulate(net, t_end=0.1)
    assert r.trajectory.initial_modes["stop"] == "closed"              # the start's plastic LCP
    assert r.series(["x"], times=np.array([0.05]))["x"][0] == pytest.approx(0.0, abs=1e-15)


# --- the impact oscillator and the rattle, against solve_ivp --------------------------------------

MO, KO, CO, FO, WO = 1.0, 100.0, 0.5, 20.0, 8.0
RTOL = 1e-11


def _oscillator(stop) -> rn.Network:
    net = rn.Network()
    net.add(Mass("m", ["x"], m=MO), Spring("k", ["x", "ground"], k=KO), Damper("c", ["x", "ground"], c=CO),
            ForceSource("f", ["x", "ground"], waveform=rn.Sine(FO, WO / (2 * math.pi))), stop)
    return net


def _free(t, y):
    return [y[1], (FO * math.sin(WO * t) - KO * y[0] - CO * y[1]) / MO]


def _rebounds(walls: list[tuple[float, int]], e: float, t_end: float):
    """Impact times and the energy absorbed for the oscillator between rigid walls at x = wall
    reached in `direction` (+1 from below, -1 from above), rebounding v -> -e v."""
    t, y, times, absorbed = 0.0, np.zeros(2), [], 0.0
    while True:
        evs = []
        for wall, direction in walls:
            ev = lambda tt, yy, w=wall: yy[0] - w                  # noqa: E731
            ev.terminal, ev.direction = True, direction
            evs.append(ev)
        sol = solve_ivp(_free, (t, t_end), y, method="DOP853", rtol=RTOL, atol=1e-14, events=evs, max_step=1e-2)
        hits = [(te[0], ye[0]) for te, ye in zip(sol.t_events, sol.y_events) if len(te) and te[0] > t + 1e-12]
        if not hits:
            return times, absorbed, sol.y[:, -1]
        t, y = min(hits, key=lambda h: h[0])
        y = np.array([y[0], -e * y[1]])
        absorbed += 0.5 * MO * (1 - e * e) * (y[1] / e) ** 2 if e else 0.0
        times.append(t)


@pytest.mark.parametrize("contact, walls, e, least", [
    (EndStop("stop", ["x", "ground"], gap=0.3, restitution=0.6), [(0.3, 1)], 0.6, 6),           # impact oscillator
    (Backlash("play", ["x", "ground"], play=0.5, restitution=0.7), [(0.25, 1), (-0.25, -1)], 0.7, 10),  # rattle
], ids=["impact_oscillator", "rigid_backlash_rattle"])
def test_rebounds_against_solve_ivp(contact, walls, e, least):
    t_end = 5.0
    r = rn.simulate(_oscillator(contact), t_end=t_end)
    times, absorbed, y = _rebounds(walls, e, t_end)
    mine = [ev.t for ev in r.events if ev.element == contact.name]
    assert len(times) >= least and np.allclose(mine, times, rtol=0, atol=1e-8)
    s = r.series(["x.x", "x"], times=np.array([t_end]))
    assert s["x.x"][0] == pytest.approx(y[0], abs=1e-8) and s["x"][0] == pytest.approx(y[1], abs=1e-7)
    assert r.element_energies()[contact.name] == pytest.approx(absorbed, rel=1e-8)
    assert r.energy_balance_residual < 1e-9


def test_a_plastic_backlash_released_at_zero_force_is_not_taken_for_chattering():
    """Found by the random networks: released at zero force at its wall, the guard starts below
    zero by rounding (-4e-19 m), rises, then falls back later; event location reported a
    crossing at once, 20 times (a Zeno error). The run now goes on and balances."""
    net = rn.Network()
    net.add(Mass("m1", ["x1"], m=6.793821562141942), Spring("k1", ["x1", "ground"], k=8231.220519599487),
            Damper("c1", ["x1", "ground"], c=1.1), Mass("m2", ["x2"], m=6.817792497238899),
            Spring("k2", ["x2", "x1"], k=1870.2918370787631), Mass("m3", ["x3"], m=8.35878507625024),
            Spring("k3", ["x3", "x2"], k=5189.52730809728),
            ForceSource("f", ["x3", "ground"], waveform=rn.Sine(18.27640487914063, 0.2)),
            Backlash("s0", ["x1", "ground"], play=0.001, restitution=0.0))
    r = rn.simulate(net, t_end=2.0)
    assert any(ev.t > 0.2538 for ev in r.events if ev.element == "s0")      # past the old refusal
    assert r.energy_balance_residual < 1e-12


def test_a_plastic_stop_holds_while_it_pushes_and_opens_at_zero_force():
    gap, t_end = 0.1, 4.0
    r = rn.simulate(_oscillator(EndStop("stop", ["x", "ground"], gap=gap, restitution=0.0)), t_end=t_end)
    # reference: free until x = gap, then held (x = gap, v = 0) while F sin(w t) - k gap >= 0
    t, y, ref = 0.0, np.zeros(2), []
    while t < t_end:
        hit = lambda tt, yy: yy[0] - gap                              # noqa: E731
        hit.terminal, hit.direction = True, 1
        sol = solve_ivp(_free, (t, t_end), y, method="DOP853", rtol=RTOL, atol=1e-14, events=[hit], max_step=1e-2)
        if not len(sol.t_events[0]):
            break
        t = sol.t_events[0][0]
        ref.append((t, "closed"))
        # held: the holding force F sin(w t) - k gap falls to zero at the next such root
        phase = math.asin(KO * gap / FO)
        k = math.ceil((WO * t - (math.pi - phase)) / (2 * math.pi))
        t_open = (math.pi - phase + 2 * math.pi * k) / WO
        if t_open > t_end:
            break
        ref.append((t_open, "open"))
        t, y = t_open, np.array([gap, 0.0])
    mine = [(ev.t, ev.state) for ev in r.events if ev.element == "stop"]
    assert [s for _, s in mine] == [s for _, s in ref] and len(ref) >= 4
    assert np.allclose([t for t, _ in mine], [t for t, _ in ref], rtol=0, atol=1e-8)
    assert r.energy_balance_residual < 1e-9


def test_one_mass_striking_two_with_one_restitution_shares_the_impulse():
    m, e = 1.0, 0.5
    net = rn.Network()
    net.add(Mass("m", ["x"], m=m), Mass("m2", ["x2"], m=m), Mass("m3", ["x3"], m=m),
            EndStop("a", ["x", "x2"], gap=0.1, restitution=e), EndStop("b", ["x", "x3"], gap=0.1, restitution=e))
    net.set_initial("m", 1.0)
    r = rn.simulate(net, t_end=0.3)
    # plastic: all three at 1/3; Newton: v+ = v- + (1 + e)(v0 - v-) for each
    s = r.series(["x", "x2", "x3"], times=np.array([0.25]))
    assert s["x"][0] == pytest.approx(1 + (1 + e) * (1 / 3 - 1), rel=1e-12)
    assert s["x2"][0] == pytest.approx((1 + e) / 3, rel=1e-12) and s["x3"][0] == pytest.approx((1 + e) / 3, rel=1e-12)
    assert r.energy_balance_residual < 1e-12


def test_contacts_striking_together_each_keep_newtons_law_with_their_own_restitution():
    net = rn.Network()         # one mass strikes two others at once: u+ = -e u- at each contact
    net.add(Mass("m", ["x"], m=1.0), Mass("m2", ["x2"], m=1.0), Mass("m3", ["x3"], m=1.0),
            EndStop("a", ["x", "x2"], gap=0.1, restitution=0.2), EndStop("b", ["x", "x3"], gap=0.1, restitution=0.7))
    net.set_initial("m", 1.0)
    r = rn.simulate(net, t_end=0.3)
    v = (1 - 0.2 - 0.7) / 3                    # momentum 1 = v + (v + 0.2) + (v + 0.7)
    s = r.series(["x", "x2", "x3"], times=np.array([0.25]))
    assert [s["x"][0], s["x2"][0], s["x3"][0]] == pytest.approx([v, v + 0.2, v + 0.7], rel=1e-12)
    absorbed = 0.5 - 0.5 * (v * v + (v + 0.2) ** 2 + (v + 0.7) ** 2)
    energies = r.element_energies()
    assert energies["a"] + energies["b"] == pytest.approx(absorbed, rel=1e-12)
    assert energies["a"] > 0 and energies["b"] > 0
    assert r.energy_balance_residual < 1e-12


def test_independent_contacts_striking_at_once_keep_their_own_restitutions():
    net = rn.Network()
    for i, e in ((1, 0.2), (2, 0.7)):
        net.add(Mass(f"m{i}", [f"x{i}"], m=1.0), EndStop(f"s{i}", [f"x{i}", "ground"], gap=0.1, restitution=e))
        net.set_initial(f"m{i}", 1.0)
    r = rn.simulate(net, t_end=0.3)
    s = r.series(["x1", "x2"], times=np.array([0.25]))
    assert s["x1"][0] == pytest.approx(-0.2, rel=1e-12) and s["x2"][0] == pytest.approx(-0.7, rel=1e-12)
    energies = r.element_energies()
    assert energies["s1"] == pytest.approx(0.5 * (1 - 0.2 ** 2), rel=1e-12)
    assert energies["s2"] == pytest.approx(0.5 * (1 - 0.7 ** 2), rel=1e-12)
    assert r.energy_balance_residual < 1e-12


def test_a_rotational_rigid_stop_from_yaml_settles_like_the_ball():
    """A flywheel J under a constant torque T turns through the gap theta onto a rigid stop:
    the ball's closed form with g = T / J and h = theta."""
    J, T, theta, e = 0.02, 0.5, 2.0, 0.6
    net = rn.loads_netlist(f"""
regshock: 1
name: flywheel_on_a_stop
elements:
  - {{name: wheel, type: inertia, nodes: [w], J: {J} kg*m^2}}
  - {{name: drive, type: torque_source, nodes: [w, ground], waveform: {{shape: constant, value: {T} N*m}}}}
  - {{name: stop, type: rotational_end_stop, nodes: [w, ground], gap: {theta} rad, restitution: {e}}}
""").network
    r = rn.simulate(net, t_end=4.0)
    alpha = T / J
    [acc] = r.trajectory.accumulations
    assert acc.t_limit == pytest.approx(math.sqrt(2 * theta / alpha) * (1 + 2 * e / (1 - e)), rel=1e-9)
    assert r.element_energies()["stop"] == pytest.approx(T * theta, rel=1e-12)
    assert r.series(["w.x"], times=np.array([4.0]))["w.x"][0] == pytest.approx(theta, rel=1e-12)
    assert r.energy_balance_residual < 1e-12


def test_a_wall_strikes_two_touching_masses_as_one_body():
    """Two masses moving together, in contact (a rigid stop at gap 0 between them, touching and
    unloaded), reach a wall that strikes the first. The impulse through the first presses the
    second: Newton's law at the wall (u+ = -e u-) and at the touching contact (u- = 0, so
    u+ = 0) send both back at e v, the wall absorbing (1 - e^2)(m1 + m2) v^2 / 2."""
    m1, m2, v, gap, e = 0.2, 8.5, 1.5e-3, 2e-5, 0.8
    net = rn.Network()
    net.add(Mass("m1", ["x1"], m=m1), Mass("m2", ["x2"], m=m2),
            EndStop("wall", ["ground", "x1"], gap=gap, restitution=e),
            EndStop("touch", ["x1", "x2"], gap=0.0, restitution=0.0))
    net.set_initial("m1", -v)
    net.set_initial("m2", -v)
    r = rn.simulate(net, t_end=0.02)
    [ev] = [ev for ev in r.events if ev.element == "wall"]
    assert ev.t == pytest.approx(gap / v, rel=1e-12)
    s = r.series(["x1.v", "x2.v"], times=np.array([0.015]))
    assert s["x1.v"][0] == pytest.approx(e * v, rel=1e-12) and s["x2.v"][0] == pytest.approx(e * v, rel=1e-12)
    energies = r.element_energies()
    assert energies["wall"] == pytest.approx(0.5 * (1 - e * e) * (m1 + m2) * v * v, rel=1e-12)
    assert abs(energies["touch"]) < 1e-12 * energies["wall"]
    assert r.energy_balance_residual < 1e-12
