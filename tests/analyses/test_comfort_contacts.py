"""The contact metrics of the comfort report (issue 21, item 4) against independent values: the
time in flight and the lift-offs counted from the run's event list and from a hand-written
event-driven solve_ivp reference of the quarter car on a tyre that lifts off; the dynamic load
coefficient against Gauss-Legendre quadrature of the sampled tyre force between events; the
bump stop's contacts, peak force and peak acceleration against the events and the sampled
flows; the linear-tyre flag against the sampled spring force on a road that makes it pull."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import regshock_net as rn
from regshock_net.analyses.comfort import comfort_report
from regshock_net.analyses.contact_metrics import contacts, passages, tyre_metrics
from regshock_net.cli import main
from regshock_net.components import (Damper, DisplacementSource, EndStop, Inertia, Mass, RotationalBacklash,
                                     RotationalDamper, Spring, TorqueSource, TorsionalSpring, TyreContact)

MS, MU, KSUS, CSUS, KT, CT, G = 250.0, 35.0, 1.6e4, 1.2e3, 1.8e5, 150.0, 9.81
PRELOAD = (MS + MU) * G
AMP, FREQ, T_END = 0.03, 12.0, 0.6
GAP, KB, CB = 0.02, 1e5, 500.0
OFF = ("released", "flight")


def quarter_car(c=CT, tyre=True, bump=False, amplitude=AMP):
    net = rn.Network("quarter")
    net.add(Mass("body", ["b"], m=MS), Mass("wheel", ["w"], m=MU),
            Spring("suspension", ["b", "w"], k=KSUS), Damper("shock", ["b", "w"], c=CSUS),
            DisplacementSource("road", ["r", "ground"], waveform=rn.Sine(amplitude=amplitude, frequency=FREQ)))
    if tyre:
        net.add(TyreContact("tyre", ["r", "w"], k=KT, c=c, preload=PRELOAD))
    else:
        net.add(Spring("tyre", ["r", "w"], k=KT), Damper("tyre_damping", ["r", "w"], c=c))
    if bump:
        net.add(EndStop("bump", ["w", "b"], gap=GAP, k=KB, c=CB))
    return net


def reference_tyre_events(c, t_end):
    """[(t, state)] of the tyre from the equations written by hand: solve_ivp (DOP853, rtol
    1e-10) from event to event, terminal events on the penetration p and the load k p + c p'."""
    w = 2 * math.pi * FREQ
    p = lambda t, y: AMP * math.sin(w * t) - y[0] + PRELOAD / KT              # noqa: E731
    dp = lambda t, y: AMP * w * math.cos(w * t) - y[1]                        # noqa: E731
    load = lambda t, y: KT * p(t, y) + c * dp(t, y)                           # noqa: E731

    def rhs_of(tyre_load):
        def rhs(t, y):
            fs = KSUS * (y[2] - y[0]) + CSUS * (y[3] - y[1])
            return [y[1], (tyre_load(t, y) - PRELOAD + fs) / MU, y[3], -fs / MS]
        return rhs
    flight = rhs_of(lambda t, y: 0.0)
    rhs = {"contact": rhs_of(load), "released": flight, "flight": flight}
    after_contact = "released" if c > 0 else "flight"
    events = {"contact": [(load, -1, after_contact)], "flight": [(p, 1, "contact")],
              "released": [(p, -1, "flight"), (load, 1, "contact")]}
    t, y, state, out = 0.0, np.zeros(4), "contact", []
    while t < t_end:
        evs = []
        for g, direction, _ in events[state]:
            ev = (lambda g: lambda tt, yy: g(tt, yy))(g)
            ev.terminal, ev.direction = True, direction
            evs.append(ev)
        sol = solve_ivp(rhs[state], (t, t_end), y, method="DOP853", rtol=1e-10, atol=1e-14, events=evs,
                        max_step=2e-4)
        hit = [(te[0], i) for i, te in enumerate(sol.t_events) if len(te) and te[0] > t]
        if not hit:
            break
        t, i = min(hit)
        y, state = sol.y_events[i][0], events[state][i][2]
        out.append((t, state))
    return out


def flight_from_events(events, t0, t1, first="contact"):
    """(time off contact within [t0, t1], lift-offs in it) from a list of (t, new state)."""
    state, since, off, lifts = first, 0.0, 0.0, 0
    for t, new in list(events) + [(t1, None)]:
        if state in OFF:
            off += max(0.0, min(t, t1) - max(since, t0))
        if new is None:
            break
        if state == "contact" and new in OFF and t0 <= t <= t1:
            lifts += 1
        state, since = new, t
    return off, lifts


def gauss_mean_square(result, name, edges, points=40, sub=20):
    """int y^2 dt / (t1 - t0) of the sampled quantity: Gauss-Legendre (points nodes) on `sub`
    subintervals of each interval between consecutive edges (the events): never at a jump."""
    x, wts = np.polynomial.legendre.leggauss(points)
    ts, ws = [], []
    for a, b in zip(edges, edges[1:]):
        for lo, hi in zip(np.linspace(a, b, sub + 1)[:-1], np.linspace(a, b, sub + 1)[1:]):
            ts.append(0.5 * (hi - lo) * (x + 1) + lo)
            ws.append(0.5 * (hi - lo) * wts)
    ts, ws = np.concatenate(ts), np.concatenate(ws)
    y = result.series([name], times=ts)[name]
    return float(np.sum(ws * y ** 2) / (edges[-1] - edges[0]))


# --- the tyre that lifts off ------------------------------------------------------------------

@pytest.mark.parametrize("c", [CT, 0.0])
def test_flight_and_lift_offs_match_the_events_and_an_event_driven_reference(c):
    r = rn.simulate(quarter_car(c), t_end=T_END)
    m = comfort_report(r, "b").tyres["tyre"]
    got = [(e.t, e.state) for e in r.events if e.element == "tyre"]
    off, lifts = flight_from_events(got, 0.0, T_END)
    ref = reference_tyre_events(c, T_END)
    ref_off, ref_lifts = flight_from_events(ref, 0.0, T_END)
    assert lifts == ref_lifts == m["lift_offs"] >= 5
    states = ["contact"] + [s for _, s in got]
    assert m["lift_off_times"] == [t for (t, s), before in zip(got, states) if before == "contact" and s in OFF]
    assert m["lift_off_times"] == pytest.approx([t for (t, s), before in zip(ref, ["contact"] + [s for _, s in ref])
                                                 if before == "contact" and s in OFF], rel=1e-9)
    assert m["flight_time"] == pytest.approx(off, rel=1e-12)
    assert m["flight_time"] == pytest.approx(ref_off, rel=1e-8)
    assert m["flight_fraction"] == pytest.approx(ref_off / T_END, rel=1e-8)
    assert m["static_load"] == PRELOAD


@pytest.mark.parametrize("c", [CT, 0.0])
def test_the_dynamic_load_coefficient_is_the_rms_of_the_sampled_tyre_force(c):
    r = rn.simulate(quarter_car(c), t_end=T_END)
    rep = comfort_report(r, "b", tyre="tyre")
    m = rep.tyres["tyre"]
    edges = [0.0] + [e.t for e in r.events] + [T_END]
    rms = math.sqrt(gauss_mean_square(r, "tyre.flow", edges))
    assert m["dynamic_load_rms"] == pytest.approx(rms, rel=1e-6)
    assert m["dlc"] == pytest.approx(rms / PRELOAD, rel=1e-6) and m["dlc"] > 1
    assert rep.load_rms == pytest.approx(rms, rel=1e-6)           # --tyre naming a tyre_contact
    fine = r.series(["tyre.flow"], times=np.linspace(0.0, T_END, 200001))["tyre.flow"]
    assert m["dynamic_load_peak"] == pytest.approx(np.max(np.abs(fine)), rel=1e-6)
    assert np.min(fine) == pytest.approx(-PRELOAD, rel=1e-12)    # the load is zero in flight


def test_a_later_window_counts_only_its_own_lift_offs_and_flight():
    t0 = 0.25
    r = rn.simulate(quarter_car(), t_end=T_END, average_from=t0)
    m = comfort_report(r, "b").tyres["tyre"]
    off, lifts = flight_from_events(reference_tyre_events(CT, T_END), t0, T_END)
    assert m["lift_offs"] == lifts and m["flight_time"] == pytest.approx(off, rel=1e-8)
    assert m["flight_fraction"] == pytest.approx(off / (T_END - t0), rel=1e-8)
    edges = [t0] + [e.t for e in r.events if e.t > t0] + [T_END]
    assert m["dynamic_load_rms"] == pytest.approx(math.sqrt(gauss_mean_square(r, "tyre.flow", edges)), rel=1e-6)


def test_on_a_gentle_road_the_tyre_stays_in_contact():
    r = rn.simulate(quarter_car(amplitude=0.002), t_end=1.0)
    m = comfort_report(r, "b").tyres["tyre"]
    assert m["lift_offs"] == 0 and m["flight_time"] == 0.0 and m["lift_off_times"] == []
    assert m["dlc"] == pytest.approx(r.rms("tyre.flow") / PRELOAD, rel=1e-12) and m["dlc"] < 1


def test_the_contact_metrics_module_finds_the_tyre_and_its_passages():
    """analyses.contact_metrics on its own: the tyre is found by its type, its lift-offs are the
    passages out of contact, and its metrics are the report's."""
    r = rn.simulate(quarter_car(), t_end=T_END)
    assert contacts(r.model, ("tyre_contact",)) == ["tyre"]
    lifts = passages(r, "tyre", into_conducting=False)
    _, count = flight_from_events(reference_tyre_events(CT, T_END), 0.0, T_END)
    assert len(lifts) == count
    assert tyre_metrics(r, "tyre") == comfort_report(r, "b").tyres["tyre"]


# --- the bump stop --------------------------------------------------------------------------

def test_bump_stop_contacts_peak_force_and_peak_acceleration_against_the_sampled_run():
    r = rn.simulate(quarter_car(bump=True), t_end=T_END)
    rep = comfort_report(r, "b")
    m = rep.stops["bump"]
    bump = [(e.t, e.state) for e in r.events if e.element == "bump"]
    closings = [t for t, s in bump if s == "closed"]
    opens = [t for (t, s), (_, before) in zip(bump, [(0.0, "open")] + bump) if before == "closed"]
    assert len(opens) == len(closings)
    assert m["contacts"] == len(closings) >= 1
    assert m["contact_time"] == pytest.approx(sum(b - a for a, b in zip(closings, opens)), rel=1e-12)
    ends = [a + 1e-10 for a in closings] + [b - 1e-10 for b in opens]       # both ends of every contact
    t = np.unique(np.concatenate([np.linspace(0.0, T_END, 120001), ends]))
    s = r.series(["bump.flow", "suspension.flow", "shock.flow"], times=t)
    assert m["peak_force"] == pytest.approx(np.max(np.abs(s["bump.flow"])), rel=1e-6)
    assert abs(np.interp(m["peak_force_time"], t, s["bump.flow"])) == pytest.approx(m["peak_force"], rel=1e-6)
    # the body's acceleration from its force balance: the bump pushes b and w apart
    accel = (s["bump.flow"] - s["suspension.flow"] - s["shock.flow"]) / MS
    closed = np.zeros(t.size, bool)
    for a, b in zip(closings, opens):
        closed |= (t > a) & (t < b)
    assert m["peak_decel"] == pytest.approx(np.max(np.abs(accel[closed])), rel=1e-6)
    assert m["force_unit"] == "N" and rep.tyres["tyre"]["lift_offs"] >= 5


def test_rotational_backlash_counts_both_sides_and_reports_n_m():
    net = rn.Network("backlash")
    net.add(Inertia("motor", ["m"], J=0.01), Inertia("load", ["l"], J=0.05),
            TorqueSource("drive", ["m", "ground"], waveform=rn.Sine(amplitude=0.8, frequency=2.0)),
            RotationalBacklash("gear", ["m", "l"], play=0.2, k=400.0, c=0.6),
            TorsionalSpring("shaft", ["l", "ground"], k=20.0), RotationalDamper("brake", ["l", "ground"], c=0.05))
    r = rn.simulate(net, t_end=3.0)
    m = comfort_report(r, "l").stops["gear"]
    states = [e.state for e in r.events if e.element == "gear"]
    assert m["contacts"] == sum(s in ("closed", "closed_neg") for s in states) >= 2
    fine = r.series(["gear.flow"], times=np.linspace(0.0, 3.0, 300001))["gear.flow"]
    assert m["peak_force"] == pytest.approx(np.max(np.abs(fine)), rel=1e-6)
    assert m["force_unit"] == "N*m"


# --- a linear tyre that would pull ----------------------------------------------------------

def test_a_linear_tyre_on_a_road_that_pulls_is_flagged_at_its_deepest_pull():
    r = rn.simulate(quarter_car(tyre=False), t_end=T_END)
    rep = comfort_report(r, "b", tyre="tyre", static_load=PRELOAD)
    t = np.linspace(0.0, T_END, 600001)
    f = r.series(["tyre.flow"], times=t)["tyre.flow"]
    assert np.min(f) < -PRELOAD
    assert rep.tyre_pulls and rep.tyre_min_load == pytest.approx(np.min(f), rel=1e-8)
    assert rep.tyre_pull_time == pytest.approx(t[np.argmin(f)], abs=2e-6)
    assert rep.tyres == {} and rep.stops == {}
    calm = comfort_report(r, "b", tyre="tyre", static_load=-2 * np.min(f))
    assert calm.tyre_pulls is False and calm.tyre_pull_time is None
    with pytest.raises(rn.AnalysisError, match="static load needs a linear tyre"):
        comfort_report(rn.simulate(quarter_car(), t_end=0.1), "b", tyre="tyre", static_load=PRELOAD)


LINEAR = f"""
regshock: 1
name: linear
elements:
  - {{name: body, type: mass, nodes: [b], m: {MS} kg}}
  - {{name: wheel, type: mass, nodes: [w], m: {MU} kg}}
  - {{name: suspension, type: spring, nodes: [b, w], k: 16 kN/m}}
  - {{name: shock, type: damper, nodes: [b, w], c: 1200 N*s/m}}
  - {{name: road, type: displacement_source, nodes: [r, ground],
     waveform: {{shape: sine, amplitude: 3 cm, frequency: 12 Hz}}}}
  - {{name: tyre, type: spring, nodes: [r, w], k: 180 kN/m}}
"""


def _run(capsys, *argv):
    try:
        code = main(list(argv))
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_flags_the_linear_tyre_and_prints_the_contact_sections(capsys, tmp_path):
    path = tmp_path / "linear.yaml"
    path.write_text(LINEAR)
    code, out, err = _run(capsys, "comfort", str(path), "--node", "b", "--tyre", "tyre", "--static-load",
                          "2.79585 kN", "--t-end", "0.6")
    assert code == 0, err
    assert "the tyre would pull the wheel down (dynamic load below -static load at t = " in out
    assert out.rstrip().endswith("s): use tyre_contact")
    code, out, err = _run(capsys, "comfort", str(path), "--node", "b", "--tyre", "tyre", "--static-load",
                          "1e9 N", "--t-end", "0.6", "--json")
    doc = json.loads(out)
    assert doc["tyre_pulls"] is False and doc["static_load"] == 1e9 and doc["tyres"] == {} and doc["stops"] == {}
    code, out, err = _run(capsys, "comfort", str(path), "--node", "b", "--static-load", "100")
    assert code == 2 and "--static-load needs --tyre" in err
    code, out, err = _run(capsys, "comfort", str(path), "--node", "b", "--tyre", "tyre", "--static-load", "3 m")
    assert code == 2 and "--static-load 3 m" in err


def test_cli_json_has_the_tyres_and_stops_of_the_python_report(capsys, tmp_path):
    path = tmp_path / "contacts.yaml"
    path.write_text(LINEAR.replace("type: spring, nodes: [r, w], k: 180 kN/m",
                                   f"type: tyre_contact, nodes: [r, w], k: 180 kN/m, c: 150 N*s/m, "
                                   f"preload: {PRELOAD} N") +
                    "  - {name: bump, type: end_stop, nodes: [w, b], gap: 2 cm, k: 100 kN/m, c: 500 N*s/m}\n")
    code, out, err = _run(capsys, "comfort", str(path), "--node", "b", "--t-end", "0.6", "--json")
    assert code == 0, err
    doc = json.loads(out)
    rep = comfort_report(rn.simulate(rn.load_netlist(path).network, t_end=0.6), "b")
    assert doc["tyres"]["tyre"]["dlc"] == pytest.approx(rep.tyres["tyre"]["dlc"], rel=1e-12)
    assert doc["tyres"]["tyre"]["lift_offs"] == rep.tyres["tyre"]["lift_offs"] >= 5
    assert doc["stops"]["bump"]["contacts"] == rep.stops["bump"]["contacts"] >= 1
    assert doc["tyre"] is None and doc["load_rms"] is None           # the existing fields as before
    code, out, err = _run(capsys, "comfort", str(path), "--node", "b", "--t-end", "0.6")
    assert f"{rep.tyres['tyre']['dlc']:.8g}" in out and "lift-offs (tyre)" in out
    assert f"contacts (bump)                    {rep.stops['bump']['contacts']}, closed" in out
    assert f"{rep.stops['bump']['peak_force']:.8g} N at t = " in out
