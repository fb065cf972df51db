"""More independent references for the elastic contacts (issue 21 item 6), in the style of
test_contacts.py: the equations of every contact state written by hand here, integrated by scipy's
solve_ivp (DOP853, rtol 1e-10) from event to event with terminal events at the switching instants
(Kelvin-Voigt unilateral law), compared event by event and in the energies:

- an undamped elastic stop under a periodic force, a lossless network: the source's work is the
  change of the stored energy of mass, spring and stop, and the stop gives back all it takes;
- bump and rebound stops on the quarter car (two end_stops with swapped nodes between body and
  wheel, both damped) on a road that drives the wheel into both, with a product state machine;
- the energy balance of each run to 1e-9 (the window report's residual);
- hypothesis: random small networks of masses, springs, dampers, end stops and backlash with
  random gaps, stiffnesses and drives are never refused by the engine and balance their energy.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import regshock_net as rn
from regshock_net.components import (Backlash, Damper, DisplacementSource, EndStop, ForceSource, Mass, Spring)
from regshock_net.core.errors import SimulationError

RTOL, ATOL = 1e-10, 1e-14


def _hybrid(rhs, events, state, y0, t_end, max_step=2e-4):
    """Integrate y' = rhs(state)(t, y) from event to event. events(state) is a list of
    (g(t, y), direction, next(state) -> state); returns [(t, new state)] and the final y."""
    t, y, out = 0.0, np.asarray(y0, float), []
    while t < t_end:
        guards = events(state)
        evs = []
        for g, direction, _ in guards:
            def ev(tt, yy, g=g):
                return g(tt, yy)
            ev.terminal, ev.direction = True, direction
            evs.append(ev)
        sol = solve_ivp(rhs(state), (t, t_end), y, method="DOP853", rtol=RTOL, atol=ATOL, events=evs,
                        max_step=max_step)
        hit = [(te[0], i) for i, te in enumerate(sol.t_events) if len(te) and te[0] > t]
        if not hit:
            return out, sol.y[:, -1]
        t, i = min(hit)
        y = sol.y_events[i][0]
        state = guards[i][2](state)
        out.append((t, state))
    return out, y


# --- an undamped elastic stop under a periodic force ---------------------------------------------

M, KS, F0, FREQ, GAP, K = 2.0, 150.0, 40.0, 1.1, 0.12, 8e3


def _undamped_network():
    net = rn.Network("undamped-stop")
    net.add(Mass("body", ["x"], m=M), Spring("hold", ["x", "ground"], k=KS),
            ForceSource("push", ["x", "ground"], waveform=rn.Sine(amplitude=F0, frequency=FREQ)),
            EndStop("stop", ["x", "ground"], gap=GAP, k=K))
    return net


def _undamped_reference(t_end):
    """y = [x, v, work of the force, work on the stop]; states open and closed (c = 0: the stop
    opens where its force k p reaches zero, p = 0, so it is never released)."""
    w = 2 * math.pi * FREQ
    push = lambda t: F0 * math.sin(w * t)                                   # noqa: E731

    def rhs(state):
        def f(t, y):
            stop = K * (y[0] - GAP) if state == "closed" else 0.0
            return [y[1], (push(t) - KS * y[0] - stop) / M, push(t) * y[1], stop * y[1]]
        return f

    def events(state):
        p = lambda t, y: y[0] - GAP                                           # noqa: E731
        return [(p, 1, lambda s: "closed")] if state == "open" else [(p, -1, lambda s: "open")]
    return _hybrid(rhs, events, "open", [0.0] * 4, t_end)


def test_an_undamped_elastic_stop_under_a_periodic_force_matches_its_reference_and_loses_nothing():
    t_end = 5.0
    ref, y = _undamped_reference(t_end)
    r = rn.simulate(_undamped_network(), t_end=t_end)
    got = [(e.t, e.state) for e in r.events if e.element == "stop"]
    assert [s for _, s in got] == [s for _, s in ref] and len(got) >= 6
    assert "released" not in {s for _, s in got}
    assert [t for t, _ in got] == pytest.approx([t for t, _ in ref], rel=1e-10)
    s = r.series(["x.x", "x"], times=np.array([t_end]))
    assert [s["x.x"][0], s["x"][0]] == pytest.approx([y[0], y[1]], rel=1e-9, abs=1e-12)
    assert -r.energy("push") == pytest.approx(y[2], rel=1e-9)
    assert r.energy("stop") == pytest.approx(y[3], rel=1e-9, abs=1e-10 * F0 * GAP)
    # lossless: the work in is the stored energy at the end (the stop's own only while closed)
    closed = ref[-1][1] == "closed"
    stored = 0.5 * M * y[1] ** 2 + 0.5 * KS * y[0] ** 2 + (0.5 * K * (y[0] - GAP) ** 2 if closed else 0.0)
    assert y[2] == pytest.approx(stored, rel=1e-9)
    assert r.energy_balance_residual < 1e-9 or r.window.dissipated == 0.0
    w = r.window
    assert abs(w.energy_in - w.dissipated - w.stored_change) <= 1e-9 * abs(w.energy_in)


# --- bump and rebound stops on the quarter car ---------------------------------------------------

MS, MU, KSUS, CSUS, KT, CT = 250.0, 35.0, 1.6e4, 300.0, 1.8e5, 100.0
SGAP, KB, CB = 0.015, 6e4, 400.0
AMP, RFREQ = 0.04, 2.6


def _quarter_car_with_stops():
    net = rn.Network("quarter-stops")
    net.add(Mass("body", ["b"], m=MS), Mass("wheel", ["w"], m=MU),
            Spring("suspension", ["b", "w"], k=KSUS), Damper("shock", ["b", "w"], c=CSUS),
            Spring("tyre", ["r", "w"], k=KT), Damper("tyre_damping", ["r", "w"], c=CT),
            DisplacementSource("road", ["r", "ground"], waveform=rn.Sine(amplitude=AMP, frequency=RFREQ)),
            EndStop("bump", ["w", "b"], gap=SGAP, k=KB, c=CB), EndStop("rebound", ["b", "w"], gap=SGAP, k=KB, c=CB))
    return net


def _kv(p, dp):
    """One Kelvin-Voigt side: (force(t, y), guards of each state) with penetration p, rate dp."""
    force = lambda t, y: KB * p(t, y) + CB * dp(t, y)                         # noqa: E731
    guards = {"open": [(p, 1, "closed")], "closed": [(force, -1, "released")],
              "released": [(p, -1, "open"), (force, 1, "closed")]}
    return force, guards


def _quarter_car_reference(t_end):
    """y = [x_w, v_w, x_b, v_b, work on bump, work on rebound]; the state is (bump, rebound)."""
    w = 2 * math.pi * RFREQ
    road = lambda t: (AMP * math.sin(w * t), AMP * w * math.cos(w * t))       # noqa: E731
    f_bump, g_bump = _kv(lambda t, y: y[0] - y[2] - SGAP, lambda t, y: y[1] - y[3])
    f_reb, g_reb = _kv(lambda t, y: y[2] - y[0] - SGAP, lambda t, y: y[3] - y[1])

    def rhs(state):
        def f(t, y):
            xw, vw, xb, vb = y[:4]
            xr, vr = road(t)
            fb = f_bump(t, y) if state[0] == "closed" else 0.0      # pushes the wheel down, the body up
            fr = f_reb(t, y) if state[1] == "closed" else 0.0       # pushes the body down, the wheel up
            fs = KSUS * (xb - xw) + CSUS * (vb - vw)
            ft = KT * (xr - xw) + CT * (vr - vw)
            return [vw, (ft + fs - fb + fr) / MU, vb, (-fs + fb - fr) / MS, fb * (vw - vb), fr * (vb - vw)]
        return f

    def events(state):
        out = [(g, d, (lambda s, n=n: (n, s[1]))) for g, d, n in g_bump[state[0]]]
        return out + [(g, d, (lambda s, n=n: (s[0], n))) for g, d, n in g_reb[state[1]]]
    return _hybrid(rhs, events, ("open", "open"), [0.0] * 6, t_end)


def test_bump_and_rebound_stops_on_the_quarter_car_match_their_reference():
    t_end = 2.5
    ref, y = _quarter_car_reference(t_end)
    r = rn.simulate(_quarter_car_with_stops(), t_end=t_end)
    got = [(e.t, e.element, e.state) for e in r.events if e.element in ("bump", "rebound")]
    expected, before = [], ("open", "open")
    for t, state in ref:
        name = "bump" if state[0] != before[0] else "rebound"
        expected.append((t, name, state[0] if name == "bump" else state[1]))
        before = state
    assert [g[1:] for g in got] == [e[1:] for e in expected]
    for name in ("bump", "rebound"):
        assert sum(1 for _, n, s in got if n == name and s == "closed") >= 2
    assert "released" in {s for _, _, s in got}
    assert [g[0] for g in got] == pytest.approx([e[0] for e in expected], rel=1e-10)
    s = r.series(["w.x", "w", "b.x", "b"], times=np.array([t_end]))
    assert [s["w.x"][0], s["w"][0], s["b.x"][0], s["b"][0]] == pytest.approx(list(y[:4]), rel=1e-9, abs=1e-12)
    assert r.energy("bump") == pytest.approx(y[4], rel=1e-9)
    assert r.energy("rebound") == pytest.approx(y[5], rel=1e-9)
    assert r.energy("bump") > 0 and r.energy("rebound") > 0          # damped stops absorb
    assert r.energy_balance_residual < 1e-9


# --- hypothesis: random networks of masses, springs, dampers and contacts -----------------------

SETTINGS = dict(max_examples=20, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@st.composite
def contact_networks(draw):
    """A chain of 1-3 masses, each held to ground by a spring (and maybe a damper), neighbours
    joined by springs or dampers, a force or a displacement drive, and 1-3 elastic contacts
    (end_stop or backlash) between random nodes, with random gaps, stiffnesses and damping."""
    n = draw(st.integers(1, 3))
    log = lambda lo, hi: 10 ** draw(st.floats(lo, hi))                       # noqa: E731
    nodes = [f"n{i}" for i in range(n)]
    parts = []
    for i, node in enumerate(nodes):
        parts.append(("mass", node, log(-1, 1)))
        parts.append(("spring", (node, "ground"), log(1, 3)))
        if draw(st.booleans()):
            parts.append(("damper", (node, "ground"), log(-1, 1.5)))
        if i:
            parts.append((draw(st.sampled_from(["spring", "damper"])), (nodes[i - 1], node), log(0, 3)))
    drive = draw(st.sampled_from(["force", "displacement"]))
    amp, freq = log(-2, 0), draw(st.floats(0.2, 3.0))       # m: the size of the motion, and Hz
    gain = draw(st.floats(0.5, 3.0))                         # a force drive moves n0 about gain x amp
    contacts = []
    for j in range(draw(st.integers(1, 3))):
        a = draw(st.sampled_from(nodes))
        b = draw(st.sampled_from([x for x in nodes + ["ground"] if x != a]))
        kind = draw(st.sampled_from(["end_stop", "backlash"]))
        size = amp * draw(st.floats(0.02, 1.5) | st.just(0.0) if kind == "end_stop" else st.floats(0.02, 1.5))
        c = draw(st.sampled_from([0.0, log(-1, 2)]))
        contacts.append((kind, (a, b) if draw(st.booleans()) else (b, a), size, log(2, 5), c))
    return {"parts": parts, "drive": (drive, amp, freq, gain), "contacts": contacts}


def _network(d: dict) -> rn.Network:
    net = rn.Network("random-contacts")
    for i, (kind, nodes, value) in enumerate(d["parts"]):
        if kind == "mass":
            net.add(Mass(f"m{i}", [nodes], m=value))
        elif kind == "spring":
            net.add(Spring(f"k{i}", list(nodes), k=value))
        else:
            net.add(Damper(f"c{i}", list(nodes), c=value))
    drive, amp, freq, gain = d["drive"]
    first = d["parts"][0][1]
    if drive == "force":            # about gain x amp of static deflection on n0's spring to ground
        force = gain * amp * d["parts"][1][2]
        net.add(ForceSource("drive", [first, "ground"], waveform=rn.Sine(amplitude=force, frequency=freq)))
    else:
        net.add(DisplacementSource("road", ["r", "ground"], waveform=rn.Sine(amplitude=amp, frequency=freq)),
                Spring("link", ["r", first], k=1e3))
    for j, (kind, nodes, size, k, c) in enumerate(d["contacts"]):
        if kind == "end_stop":
            net.add(EndStop(f"stop{j}", list(nodes), gap=size, k=k, c=c))
        else:
            net.add(Backlash(f"play{j}", list(nodes), play=size, k=k, c=c))
    return net


@settings(**SETTINGS)
@given(contact_networks())
def test_random_contact_networks_are_never_refused_and_balance_their_energy(d):
    try:
        r = rn.simulate(_network(d), t_end=3.0, average_from=0.5)
    except SimulationError as exc:
        pytest.fail(f"refused: {exc}\n{d}")
    w = r.window
    scale = max(abs(w.energy_in), abs(w.dissipated), abs(w.stored_change), 1e-300)
    assert abs(w.energy_in - w.dissipated - w.stored_change) <= 1e-9 * scale, d


# --- a case the random networks found (issue 21): kept as a strict xfail for the engine's owner ---

def test_a_damped_stop_that_releases_is_not_refused():
    """Found by the random networks below: at the release the closed mode's core (five zero
    eigenvalues) had an eigenbasis singular to rounding whose inverse came back NaN without an
    error, and the condition test let it pass (sim/propagator.py now refuses a non-finite one)."""
    c = math.sqrt(1000.0)
    net = rn.Network("refused-release")
    net.add(Mass("m0", ["n0"], m=0.12290718611381553), Spring("k1", ["n0", "ground"], k=c),
            Damper("c2", ["n0", "ground"], c=1.0),
            DisplacementSource("road", ["r", "ground"], waveform=rn.Sine(amplitude=1.0, frequency=1.0)),
            Spring("link", ["r", "n0"], k=1e3), EndStop("stop", ["n0", "ground"], gap=0.5, k=1e5, c=c))
    r = rn.simulate(net, t_end=0.2)
    assert [e.state for e in r.events][:3] == ["closed", "released", "open"]
    assert r.energy_balance_residual < 1e-9
