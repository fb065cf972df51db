"""The elastic contacts (components/contacts.py) against independent references: the equations
of each contact state written by hand here, integrated by scipy's solve_ivp (rtol 1e-10) from
event to event with terminal events for the state changes (Kelvin-Voigt unilateral law: a
contact opens when its force k p + c p' reaches zero, is ``released`` while p > 0 and the force
would pull, and closes when that force turns compressive or when p rises through zero)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import regshock_net as rn
from regshock_net.components import (Backlash, Damper, DisplacementSource, EndStop, ForceSource, Inertia, Mass,
                                     RotationalBacklash, RotationalDamper, Spring, TorqueSource, TorsionalSpring,
                                     TyreContact)
from regshock_net.core.errors import ParameterError

RTOL, ATOL = 1e-10, 1e-14


def _hybrid(rhs, events, state, y0, t_end, max_step=2e-4):
    """Integrate y' = rhs[state](t, y) from event to event. events[state] is a list of
    (g(t, y), direction, next(t, y) -> state); returns [(t, new state)] and the final y. Steps
    are at most `max_step`, so that a short excursion of a guard (a released contact whose force
    turns compressive again within a few ms) cannot fall inside one step."""
    t, y, out = 0.0, np.asarray(y0, float), []
    while t < t_end:
        evs = []
        for g, direction, _ in events[state]:
            def ev(tt, yy, g=g):
                return g(tt, yy)
            ev.terminal, ev.direction = True, direction
            evs.append(ev)
        sol = solve_ivp(rhs[state], (t, t_end), y, method="DOP853", rtol=RTOL, atol=ATOL, events=evs,
                        max_step=max_step)
        hit = [(te[0], i) for i, te in enumerate(sol.t_events) if len(te) and te[0] > t]
        if not hit:
            return out, sol.y[:, -1]
        te, i = min(hit)
        y = sol.y_events[i][0]
        t = te
        state = events[state][i][2](t, y)
        out.append((t, state))
    return out, y


def _kv_events(p, dp, k, c, names=("open", "closed", "released")):
    """The Kelvin-Voigt state machine of one contact side with penetration p(t, y), rate dp."""
    op, cl, rel = names
    force = lambda t, y: k * p(t, y) + c * dp(t, y)           # noqa: E731
    after = (lambda t, y: rel) if c > 0 else (lambda t, y: op)
    return {op: [(p, 1, lambda t, y: cl)],
            cl: [(force, -1, after)],
            rel: [(p, -1, lambda t, y: op), (force, 1, lambda t, y: cl)]}


# --- (i) a damped end stop under a periodic force -----------------------------------------------

M, KS, CS, F0, FREQ, GAP, K, C = 1.0, 100.0, 0.5, 30.0, 1.2, 0.1, 5e3, 40.0


def _stop_network(c):
    net = rn.Network("stop")
    net.add(Mass("body", ["x"], m=M), Spring("hold", ["x", "ground"], k=KS), Damper("air", ["x", "ground"], c=CS),
            ForceSource("push", ["x", "ground"], waveform=rn.Sine(amplitude=F0, frequency=FREQ)),
            EndStop("stop", ["x", "ground"], gap=GAP, k=K, c=c))
    return net


def _stop_reference(c, t_end):
    w = 2 * math.pi * FREQ
    base = lambda t, y: F0 * math.sin(w * t) - KS * y[0] - CS * y[1]          # noqa: E731
    f = lambda t, y: K * (y[0] - GAP) + c * y[1]                              # noqa: E731
    free = lambda t, y: [y[1], base(t, y) / M, 0.0]                           # noqa: E731
    rhs = {"open": free, "released": free,
           "closed": lambda t, y: [y[1], (base(t, y) - f(t, y)) / M, f(t, y) * y[1]]}
    events = _kv_events(lambda t, y: y[0] - GAP, lambda t, y: y[1], K, c)
    return _hybrid(rhs, events, "open", [0.0, 0.0, 0.0], t_end)


@pytest.mark.parametrize("c", [C, 0.0])
def test_a_damped_end_stop_under_a_periodic_force_matches_its_event_driven_reference(c):
    t_end = 4.0
    ref_events, y = _stop_reference(c, t_end)
    r = rn.simulate(_stop_network(c), t_end=t_end)
    got = [(e.t, e.state) for e in r.events if e.element == "stop"]
    assert [s for _, s in got] == [s for _, s in ref_events]
    assert len(got) >= 6 and ("released" in [s for _, s in got]) == (c > 0)
    assert [t for t, _ in got] == pytest.approx([t for t, _ in ref_events], rel=1e-10)
    assert r.energy("stop") == pytest.approx(y[2], rel=1e-10, abs=1e-10 * F0 * GAP)      # c = 0: lossless
    if c > 0:
        assert r.energy("stop") > 1e-3 * F0 * GAP
    assert r.series(["x.x"], times=np.array([t_end]))["x.x"][0] == pytest.approx(y[0], rel=1e-10, abs=1e-12)
    assert r.energy_balance_residual < 1e-9


def test_a_closed_damped_stop_reports_the_total_force_of_its_spring_and_damper():
    r = rn.simulate(_stop_network(C), t_end=1.0)
    t_close = next(e.t for e in r.events if e.state == "closed")
    t = np.array([t_close + 1e-3])
    s = r.series(["x", "x.x", "stop.flow"], times=t)
    assert s["stop.flow"][0] == pytest.approx(K * (s["x.x"][0] - GAP) + C * s["x"][0], rel=1e-9)
    assert s["stop.flow"][0] > 0


def test_a_contact_is_elastic_or_rigid_by_its_parameters():
    assert type(EndStop("stop", ["x", "ground"], gap=0.01, k=1e4)).__name__ == "ElasticEndStop"
    assert type(EndStop("stop", ["x", "ground"], gap=0.01, restitution=0.5)).__name__ == "RigidEndStop"
    with pytest.raises(ParameterError, match="not both"):
        EndStop("stop", ["x", "ground"], gap=0.01, k=1e4, restitution=0.5)
    with pytest.raises(ParameterError, match="needs k .* or restitution"):
        Backlash("play", ["x", "ground"], play=0.01)
    text = """
regshock: 1
name: rigid
elements:
  - {name: body, type: mass, nodes: [x], m: 1 kg}
  - {name: stop, type: end_stop, nodes: [x, ground], gap: 1 cm, restitution: RESTITUTION}
"""
    assert rn.loads_netlist(text.replace("RESTITUTION", "0.5")).network.elements["stop"].restitution(
        {"restitution": 0.5}) == 0.5
    with pytest.raises(rn.RegshockError, match="restitution = 1.5 is out of range"):
        rn.simulate(rn.loads_netlist(text.replace("RESTITUTION", "1.5")).network, t_end=0.1)
    with pytest.raises(rn.RegshockError, match=":6: .*not both"):
        rn.loads_netlist(text.replace("RESTITUTION", "0.5, k: 1 kN/m"))


# --- (ii) rotational backlash with elastic contacts ----------------------------------------------

J1, J2, KR, CR, T0, WFREQ, PLAY, KB, CB = 0.01, 0.05, 20.0, 0.05, 0.8, 2.0, 0.2, 400.0, 0.6


def _backlash_reference(t_end):
    w = 2 * math.pi * WFREQ
    rel = lambda t, y: y[0] - y[2]                                # noqa: E731
    drel = lambda t, y: y[1] - y[3]                               # noqa: E731

    def rhs_of(force):
        def rhs(t, y):
            f = force(t, y)
            return [y[1], (T0 * math.sin(w * t) - f) / J1, y[3], (f - KR * y[2] - CR * y[3]) / J2, f * drel(t, y)]
        return rhs
    zero = lambda t, y: 0.0                                       # noqa: E731
    rhs = {"free": rhs_of(zero), "released": rhs_of(zero), "released_neg": rhs_of(zero),
           "closed": rhs_of(lambda t, y: KB * (rel(t, y) - PLAY / 2) + CB * drel(t, y)),
           "closed_neg": rhs_of(lambda t, y: KB * (rel(t, y) + PLAY / 2) + CB * drel(t, y))}
    pos = _kv_events(lambda t, y: rel(t, y) - PLAY / 2, drel, KB, CB, ("free", "closed", "released"))
    neg = _kv_events(lambda t, y: -rel(t, y) - PLAY / 2, lambda t, y: -drel(t, y), KB, CB,
                     ("free", "closed_neg", "released_neg"))
    events = {**pos, **neg, "free": pos["free"] + neg["free"]}
    return _hybrid(rhs, events, "free", [0.0] * 5, t_end)


def test_rotational_backlash_with_elastic_contacts_matches_its_event_driven_reference():
    t_end = 3.0
    net = rn.Network("backlash")
    net.add(Inertia("motor", ["m"], J=J1), Inertia("load", ["l"], J=J2),
            TorqueSource("drive", ["m", "ground"], waveform=rn.Sine(amplitude=T0, frequency=WFREQ)),
            RotationalBacklash("gear", ["m", "l"], play=PLAY, k=KB, c=CB),
            TorsionalSpring("shaft", ["l", "ground"], k=KR), RotationalDamper("brake", ["l", "ground"], c=CR))
    ref_events, y = _backlash_reference(t_end)
    r = rn.simulate(net, t_end=t_end)
    got = [(e.t, e.state) for e in r.events if e.element == "gear"]
    states = [s for _, s in got]
    assert states == [s for _, s in ref_events]
    assert {"closed", "closed_neg", "released", "released_neg"} <= set(states)
    assert [t for t, _ in got] == pytest.approx([t for t, _ in ref_events], rel=1e-10)
    assert r.energy("gear") == pytest.approx(y[4], rel=1e-10)
    s = r.series(["m.x", "l.x"], times=np.array([t_end]))
    assert [s["m.x"][0], s["l.x"][0]] == pytest.approx([y[0], y[2]], rel=1e-10)
    assert r.energy_balance_residual < 1e-9


def test_translational_backlash_reads_from_yaml():
    net = rn.loads_netlist("""
regshock: 1
name: play
elements:
  - {name: body, type: mass, nodes: [x], m: 1 kg}
  - {name: gear, type: backlash, nodes: [x, ground], play: 2 cm, k: 1e4 N/m}
initial: {body: 0.5}
""")
    r = rn.simulate(net, t_end=0.2)
    # coasting at 0.5 m/s: touches +1 cm at 0.02 s, bounces for pi sqrt(m/k), crosses the play back
    t1 = 0.01 / 0.5
    t2 = t1 + math.pi / 100.0
    assert [(e.state) for e in r.events][:3] == ["closed", "free", "closed_neg"]
    assert [e.t for e in r.events][:3] == pytest.approx([t1, t2, t2 + 0.02 / 0.5], rel=1e-10)
    assert r.energy_balance_residual < 1e-9


# --- (iii) a quarter car on a tyre that can lift off --------------------------------------------

MS, MU, KSUS, CSUS, KT, CT, G = 250.0, 35.0, 1.6e4, 1.2e3, 1.8e5, 150.0, 9.81
PRELOAD = (MS + MU) * G


def _quarter_car(amplitude, freq, tyre=True, c=CT):
    net = rn.Network("quarter")
    net.add(Mass("body", ["b"], m=MS), Mass("wheel", ["w"], m=MU),
            Spring("suspension", ["b", "w"], k=KSUS), Damper("shock", ["b", "w"], c=CSUS),
            DisplacementSource("road", ["r", "ground"], waveform=rn.Sine(amplitude=amplitude, frequency=freq)))
    if tyre:
        net.add(TyreContact("tyre", ["r", "w"], k=KT, c=c, preload=PRELOAD))
    else:
        net.add(Spring("tyre", ["r", "w"], k=KT))
        if c:
            net.add(Damper("tyre_damping", ["r", "w"], c=c))
    return net


def _quarter_car_reference(amplitude, freq, t_end, c=CT):
    w = 2 * math.pi * freq
    road = lambda t: (amplitude * math.sin(w * t), amplitude * w * math.cos(w * t))    # noqa: E731
    p = lambda t, y: road(t)[0] - y[0] + PRELOAD / KT                                 # noqa: E731
    dp = lambda t, y: road(t)[1] - y[1]                                               # noqa: E731

    def rhs_of(load):
        def rhs(t, y):
            xw, vw, xb, vb = y[:4]
            fs = KSUS * (xb - xw) + CSUS * (vb - vw)
            f = load(t, y) - PRELOAD                     # the tyre's deviation force on the wheel
            return [vw, (f + fs) / MU, vb, -fs / MS, f * dp(t, y)]
        return rhs
    flight = rhs_of(lambda t, y: 0.0)
    rhs = {"contact": rhs_of(lambda t, y: KT * p(t, y) + c * dp(t, y)), "released": flight, "flight": flight}
    events = _kv_events(p, dp, KT, c, ("flight", "contact", "released"))
    return _hybrid(rhs, events, "contact", [0.0] * 5, t_end)


@pytest.mark.parametrize("c", [CT, 0.0])
def test_a_quarter_car_lifts_off_each_cycle_as_its_event_driven_reference(c):
    amplitude, freq, t_end = 0.03, 12.0, 0.6
    ref_events, y = _quarter_car_reference(amplitude, freq, t_end, c)
    r = rn.simulate(_quarter_car(amplitude, freq, c=c), t_end=t_end)
    got = [(e.t, e.state) for e in r.events if e.element == "tyre"]
    assert [s for _, s in got] == [s for _, s in ref_events]
    assert sum(s == "flight" for _, s in got) >= 5
    assert [t for t, _ in got] == pytest.approx([t for t, _ in ref_events], rel=1e-10)
    assert r.energy("tyre") == pytest.approx(y[4], rel=1e-10)
    s = r.series(["w.x", "b.x"], times=np.array([t_end]))
    assert [s["w.x"][0], s["b.x"][0]] == pytest.approx([y[0], y[2]], rel=1e-10)
    assert r.energy_balance_residual < 1e-9


def test_on_a_gentle_road_the_tyre_never_lifts_off_and_is_the_linear_tyre():
    amplitude, freq, t_end = 0.002, 3.0, 2.0
    r = rn.simulate(_quarter_car(amplitude, freq), t_end=t_end)
    lin = rn.simulate(_quarter_car(amplitude, freq, tyre=False), t_end=t_end)
    assert [e for e in r.events if e.element == "tyre"] == []
    t = np.linspace(0.0, t_end, 101)
    a, b = r.series(["w.x", "b.x", "w", "b"], times=t), lin.series(["w.x", "b.x", "w", "b"], times=t)
    for name in ("w.x", "b.x", "w", "b"):
        assert np.max(np.abs(a[name] - b[name])) <= 1e-12 * np.max(np.abs(b[name]))
    tyre = r.series(["tyre.flow"], times=t)["tyre.flow"]
    linear = lin.series(["tyre.flow", "tyre_damping.flow"], times=t)
    dev = linear["tyre.flow"] + linear["tyre_damping.flow"]
    assert np.max(np.abs(tyre - dev)) <= 1e-12 * PRELOAD
    assert np.min(tyre) > -PRELOAD
    assert r.energy_balance_residual < 1e-9 and lin.energy_balance_residual < 1e-9
    assert r.initial_jump_energy == 0.0          # the static load's spring energy is no jump


def test_the_tyre_and_a_damped_bump_stop_read_from_yaml_with_units():
    net = rn.loads_netlist(f"""
regshock: 1
name: quarter
elements:
  - {{name: body, type: mass, nodes: [b], m: {MS} kg}}
  - {{name: wheel, type: mass, nodes: [w], m: {MU} kg}}
  - {{name: suspension, type: spring, nodes: [b, w], k: 16 kN/m}}
  - {{name: shock, type: damper, nodes: [b, w], c: 1200 N*s/m}}
  - {{name: road, type: displacement_source, nodes: [r, ground], waveform: {{shape: sine, amplitude: 3 cm, frequency: 12 Hz}}}}
  - {{name: tyre, type: tyre_contact, nodes: [r, w], k: 180 kN/m, c: 150 N*s/m, preload: {PRELOAD} N}}
  - {{name: bump, type: end_stop, nodes: [w, b], gap: 2 cm, k: 100 kN/m, c: 500 N*s/m}}
""")
    r = rn.simulate(net, t_end=0.6)
    assert {"contact", "flight"} <= {e.state for e in r.events if e.element == "tyre"}
    assert "closed" in {e.state for e in r.events if e.element == "bump"}
    assert r.energy("bump") > 0 and r.energy_balance_residual < 1e-9 and r.initial_jump_energy == 0.0
