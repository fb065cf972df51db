"""The contact metrics of a sweep (``TYRE.dlc``, ``TYRE.flight_time``, ``TYRE.flight_fraction``,
``TYRE.lift_offs``, ``STOP.contacts``, ``STOP.contact_time``, ``STOP.peak_force``: issue 21 items 4
and 5) against independent values: the lift-offs and closings counted from the run's own event
list, the flight and contact times summed from those event times, the peak stop force and the DLC
against dense samples of the flow (a sampled peak is a lower bound within the sampling error; the
RMS by the trapezoid rule on a fine grid); and the names checked before anything runs."""
from __future__ import annotations

import math

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.analyses.metrics import STOP_STATS, TYRE_STATS, check_metrics, metric_value
from regshock_net.cli import main
from regshock_net.components import Damper, DisplacementSource, EndStop, Mass, Spring, TyreContact
from regshock_net.core.errors import AnalysisError
from regshock_net.sim.model import Model

MS, MU, KSUS, CSUS, KT, CT, G = 250.0, 35.0, 1.6e4, 1.2e3, 1.8e5, 150.0, 9.81
PRELOAD = (MS + MU) * G
GAP, KB, CB = 0.02, 1e5, 500.0
METRICS = ["tyre.dlc", "tyre.flight_time", "tyre.flight_fraction", "tyre.lift_offs",
           "bump.contacts", "bump.contact_time", "bump.peak_force", "rebound.contacts"]


def quarter_car(amplitude=0.03, freq=12.0):
    net = rn.Network("quarter")
    net.add(Mass("body", ["b"], m=MS), Mass("wheel", ["w"], m=MU),
            Spring("suspension", ["b", "w"], k=KSUS), Damper("shock", ["b", "w"], c=CSUS),
            DisplacementSource("road", ["r", "ground"], waveform=rn.Sine(amplitude=amplitude, frequency=freq)),
            TyreContact("tyre", ["r", "w"], k=KT, c=CT, preload=PRELOAD),
            EndStop("bump", ["w", "b"], gap=GAP, k=KB, c=CB), EndStop("rebound", ["b", "w"], gap=GAP, k=KB, c=CB))
    return net


def _time_in(result, name, states, t0, t1):
    """Time the switch `name` spends in `states` over [t0, t1], from the event list alone."""
    state = result.trajectory.initial_modes[name]
    t, total = 0.0, 0.0
    for e in [e for e in result.events if e.element == name] + [None]:
        te = t1 if e is None else e.t
        lo, hi = max(t, t0), min(te, t1)
        if state in states and hi > lo:
            total += hi - lo
        if e is None:
            break
        t, state = e.t, e.state
    return total


def test_the_contact_metrics_agree_with_the_event_list_and_the_sampled_flows():
    t_end, t0 = 0.6, 0.1
    r = rn.simulate(quarter_car(), t_end=t_end, average_from=t0)
    values = {m: metric_value(r, m) for m in METRICS}
    in_window = [e for e in r.events if t0 <= e.t <= t_end]
    lifts = sum(e.element == "tyre" and e.state in ("released", "flight") and prev in ("contact",)
                for e, prev in _with_previous(r, "tyre", in_window))
    assert values["tyre.lift_offs"] == lifts >= 3
    assert values["bump.contacts"] == sum(e.element == "bump" and e.state == "closed" for e in in_window) >= 1
    assert values["rebound.contacts"] == sum(e.element == "rebound" and e.state == "closed" for e in in_window)
    flight = _time_in(r, "tyre", ("released", "flight"), t0, t_end)
    assert values["tyre.flight_time"] == pytest.approx(flight, rel=1e-12, abs=1e-15)
    assert values["tyre.flight_fraction"] == pytest.approx(flight / (t_end - t0), rel=1e-12)
    assert values["bump.contact_time"] == pytest.approx(_time_in(r, "bump", ("closed",), t0, t_end), rel=1e-12)
    t = np.linspace(t0, t_end, 200001)
    s = r.series(["tyre.flow", "bump.flow"], times=t)
    sampled_peak = np.max(np.abs(s["bump.flow"]))
    assert sampled_peak <= values["bump.peak_force"] <= sampled_peak * (1 + 1e-6)
    rms = math.sqrt(np.trapezoid(s["tyre.flow"] ** 2, t) / (t_end - t0))
    assert values["tyre.dlc"] == pytest.approx(rms / PRELOAD, rel=1e-6)


def _with_previous(result, name, events):
    """(event, state of `name` before it) for the events of `name`."""
    state, out = result.trajectory.initial_modes[name], []
    for e in result.events:
        if e.element != name:
            continue
        if e in events:
            out.append((e, state))
        state = e.state
    return out


def test_a_gentle_road_never_lifts_off_nor_touches_a_stop():
    r = rn.simulate(quarter_car(amplitude=0.002, freq=3.0), t_end=1.0)
    values = {m: metric_value(r, m) for m in METRICS}
    assert values["tyre.lift_offs"] == 0 and values["tyre.flight_time"] == 0.0
    assert values["bump.contacts"] == values["rebound.contacts"] == 0
    assert values["bump.peak_force"] == 0.0 and values["bump.contact_time"] == 0.0
    assert 0 < values["tyre.dlc"] < 1


def test_contact_metric_names_are_checked_against_the_network():
    model = Model(quarter_car())
    check_metrics(model, METRICS)
    assert set(TYRE_STATS) == {"dlc", "flight_time", "flight_fraction", "lift_offs"}
    assert set(STOP_STATS) == {"contacts", "contact_time", "peak_force", "impacts", "impact_energy"}
    with pytest.raises(AnalysisError, match="'bump' is no tyre_contact.*such elements: tyre"):
        check_metrics(model, ["bump.dlc"])
    with pytest.raises(AnalysisError, match="'tyre' is no end stop or backlash.*such elements: bump, rebound"):
        check_metrics(model, ["tyre.contacts"])
    with pytest.raises(AnalysisError, match="TYRE.dlc|flight_time"):
        check_metrics(model, ["tyre.flights"])


def _netlist(tmp_path):
    netlist = tmp_path / "car.yaml"
    netlist.write_text(f"""
regshock: 1
name: quarter-stops
parameters: {{X: 3 cm}}
elements:
  - {{name: body, type: mass, nodes: [b], m: {MS} kg}}
  - {{name: wheel, type: mass, nodes: [w], m: {MU} kg}}
  - {{name: suspension, type: spring, nodes: [b, w], k: {KSUS} N/m}}
  - {{name: shock, type: damper, nodes: [b, w], c: {CSUS} N*s/m}}
  - {{name: road, type: displacement_source, nodes: [r, ground], waveform: {{shape: sine, amplitude: X, frequency: 12 Hz}}}}
  - {{name: tyre, type: tyre_contact, nodes: [r, w], k: {KT} N/m, c: {CT} N*s/m, preload: {PRELOAD} N}}
  - {{name: bump, type: end_stop, nodes: [w, b], gap: {GAP} m, k: {KB} N/m, c: {CB} N*s/m}}
  - {{name: rebound, type: end_stop, nodes: [b, w], gap: {GAP} m, k: {KB} N/m, c: {CB} N*s/m}}
analyses:
  - {{type: transient, t_end: 0.6 s, average_from: 0.1 s}}
""")
    return netlist


def test_sweep_from_python_gives_the_contact_metrics_of_each_point(tmp_path):
    rows = rn.sweep(str(_netlist(tmp_path)), grid={"X": [0.002, 0.03]}, metrics=METRICS, executor="serial")
    rows = rows.to_dict("records") if hasattr(rows, "to_dict") else [dict(zip(rows, v)) for v in zip(*rows.values())]
    direct = rn.simulate(quarter_car(), t_end=0.6, average_from=0.1)
    assert [r["status"] for r in rows] == ["ok", "ok"]
    for m in METRICS:
        assert rows[1][m] == pytest.approx(metric_value(direct, m), rel=1e-9, abs=1e-12)
    assert rows[0]["tyre.lift_offs"] == 0 and rows[0]["bump.contacts"] == 0


def test_sweep_on_the_command_line_gives_contact_columns(tmp_path):
    netlist = _netlist(tmp_path)
    out = tmp_path / "rows.csv"
    code = main(["sweep", str(netlist), "--grid", "X=0.002,0.03", "--workers", "1", "--out", str(out),
                 *sum((["--metric", m] for m in METRICS), [])])
    assert code == 0
    import csv
    rows = list(csv.DictReader(out.open()))
    assert [r["status"] for r in rows] == ["ok", "ok"]
    gentle, rough = rows
    assert float(gentle["tyre.lift_offs"]) == 0 and float(rough["tyre.lift_offs"]) >= 3
    assert float(rough["bump.contacts"]) >= 1 and float(rough["bump.peak_force"]) > 0
    direct = rn.simulate(quarter_car(), t_end=0.6, average_from=0.1)
    for m in METRICS:
        assert float(rough[m]) == pytest.approx(metric_value(direct, m), rel=1e-9, abs=1e-12)
