"""The design procedure with the real stops and tyre (issue 21 item 5, design/contact_check.py):
the thesis's case, whose exact travel breaks the 50 mm stroke once the clutches switch, verified
with bump and rebound end stops at +-50 mm; what the report says (relies on the stops, lifts the
wheel); the spec's policies (stop contact forbidden, a stop force limit, lift-off); and the
checks against independent readings: the elastic stop's peak force against its stiffness times
the spring-measured penetration, the half-wave symmetry of the orbit (bump and rebound alike),
a run twice as long (settling), the steady-state shortcut against a run with the stops, the
written netlist against the design's numbers and its energy balance."""
from __future__ import annotations

import json

import pytest

import regshock_net as rn
from regshock_net.cli import main
from regshock_net.design.contact_check import SETTLED, contact_check, contacts_of, static_load
from regshock_net.design.netlist import STOP_NAMES, netlist_text
from regshock_net.design.performance import result_performance, run_netlist
from regshock_net.design.spec import DesignError, load_spec
from regshock_net.design.vehicle_design import design

from helpers import MODELS

SPEC = MODELS / "design_spec_ch7.yaml"
EXAMPLE = MODELS / "design_spec_example.yaml"
CATALOGUE = MODELS / "catalogue_ch7.yaml"
K_STOP = 2.0e5          # N/m, the spec's default stop stiffness


def _spec(path, old: str, new: str) -> str:
    text = path.read_text()
    assert old in text
    return text.replace(old, new)


@pytest.fixture(scope="module")
def thesis():
    return design(SPEC, CATALOGUE, verify=1)


def test_the_thesis_case_rests_on_its_stops(thesis):
    c = thesis.contacts
    assert c.method == "transient" and c.relies_on_stops and not c.lifts_wheel and c.tyre is None
    assert c.settling <= SETTLED
    # one closing of each stop per period, the travel beyond the stroke by the stops' compression
    assert [c.stops[n]["contacts"] for n in STOP_NAMES] == [1, 1]
    travel = thesis.exact.performance.stroke
    assert 0.05 < travel < 0.0768
    assert c.peak_stop_force == pytest.approx(K_STOP * (travel - 0.05), rel=1e-6)
    # the MMR quarter car is odd-symmetric under a sine road: the orbit's half-waves mirror
    bump, rebound = (c.stops[n] for n in STOP_NAMES)
    assert bump["peak_force"] == pytest.approx(rebound["peak_force"], rel=1e-6)
    assert bump["contact_time"] == pytest.approx(rebound["contact_time"], rel=1e-6)
    keys = {k.key for k in thesis.exact.constraints}
    assert "stroke" not in keys and thesis.exact.feasible        # the stops bound the travel
    report = thesis.report()
    assert "RELIES ON THE STOPS" in report and "into the stops at +-50 mm" in report


def test_a_run_twice_as_long_gives_the_same_window(thesis):
    spec = thesis.spec
    text = netlist_text("check", "twice as long", spec.vehicle, spec.road, thesis.chosen.values,
                        contacts=contacts_of(spec, 2 * thesis.contacts.periods))
    longer = result_performance(run_netlist(text), spec.vehicle)
    e = thesis.exact.performance
    assert longer.p_load == pytest.approx(e.p_load, rel=1e-6)
    assert longer.stroke == pytest.approx(e.stroke, rel=1e-6)


def test_the_written_netlist_is_the_verified_design(thesis, tmp_path):
    path = tmp_path / "design.yaml"
    thesis.write_netlist(path)
    nl = rn.load_netlist(path)
    text = path.read_text()
    assert "type: end_stop, nodes: [r, body], gap: stroke" in text and "type: end_stop, nodes: [body, r]" in text
    a = nl.analyses[0]
    r = rn.simulate(nl.network, a.t_end, average_from=a.average_from)
    assert r.mean_power("load") == pytest.approx(thesis.exact.performance.p_load, rel=1e-9)
    assert r.energy_balance_residual < 1e-9
    assert r.switch_summary()["bump_stop"]["events"] == 2 * thesis.contacts.periods


def test_forbidding_stop_contact_restores_the_stroke_limit():
    spec = _spec(SPEC, "  fitting_length: 60 mm", "  fitting_length: 60 mm\n  end_stops: {contact: forbidden}")
    with pytest.raises(DesignError, match=r"suspension travel .*FAILS by .*RELIES ON THE STOPS"):
        design(spec, CATALOGUE, verify=1)


def test_a_stop_force_limit_is_a_constraint_of_the_exact_check(thesis):
    peak = thesis.contacts.peak_stop_force
    low = _spec(SPEC, "  fitting_length: 60 mm", f"  fitting_length: 60 mm\n  end_stops: {{max_force: {peak / 2} N}}")
    with pytest.raises(DesignError, match=r"peak end-stop force .*FAILS by"):
        design(low, CATALOGUE, verify=1)
    high = _spec(SPEC, "  fitting_length: 60 mm",
                 f"  fitting_length: 60 mm\n  end_stops: {{stiffness: 200 kN/m, damping: 0 N*s/m, "
                 f"max_force: {2 * peak} N}}")
    d = design(high, CATALOGUE, verify=1)
    limit = d.exact.constraint("stop_force")
    assert limit.holds and limit.value == pytest.approx(peak, rel=1e-12)


def test_a_design_that_never_touches_its_stops_keeps_the_steady_state():
    d = design(EXAMPLE, CATALOGUE, verify=1)
    assert d.contacts.method == "steady_state" and not d.contacts.relies_on_stops
    assert "type: end_stop" not in d.netlist() and "type: steady_state" in d.netlist()
    # the shortcut's claim: with the stops, from the static equilibrium, the same orbit is reached
    spec = d.spec
    text = netlist_text("check", "with stops", spec.vehicle, spec.road, d.chosen.values, contacts=contacts_of(spec, 40))
    result = run_netlist(text)
    assert all(result.switch_summary()[n]["events"] == 0 for n in STOP_NAMES)
    assert result_performance(result, spec.vehicle).p_load == pytest.approx(d.exact.performance.p_load, rel=1e-6)


TYRE_8HZ = [("wheel: follows_road", "wheel: on_tyre"), ("frequency: 1 Hz", "frequency: 8 Hz"),
            ("amplitude: 100 mm", "amplitude: 15 mm")]


def _tyre_spec(lift_off: str | None = None) -> str:
    text = SPEC.read_text()
    for old, new in TYRE_8HZ:
        text = text.replace(old, new)
    if lift_off:
        text = text.replace("  wheel: on_tyre", f"  wheel: on_tyre\n  lift_off: {lift_off}")
    return text


def test_a_wheel_that_lifts_off_fails_unless_allowed():
    with pytest.raises(DesignError, match=r"wheel lift-offs .*FAILS by 1.*LIFTS THE WHEEL"):
        design(_tyre_spec(), CATALOGUE, verify=1)
    d = design(_tyre_spec("allowed"), CATALOGUE, verify=1)
    t = d.contacts.tyre
    assert d.contacts.lifts_wheel and t["lift_offs"] == 1 and 0 < t["flight_fraction"] < 1 and t["dlc"] > 0.5
    assert t["flight_time"] == pytest.approx(t["flight_fraction"] / 8.0, rel=1e-12)   # window: one period
    assert "LIFTS THE WHEEL" in d.report()
    text = d.netlist()
    assert "type: tyre_contact, nodes: [r, wheel], k: k_t, preload: W_t" in text
    net = rn.loads_netlist(text)
    a = net.analyses[0]
    r = rn.simulate(net.network, a.t_end, average_from=a.average_from)
    preload = r.model.numeric_params["tyre"]["preload"]
    assert preload == pytest.approx(static_load(d.spec), rel=1e-12) == (240 + 36) * 9.81
    # in flight the tyre carries no load: its deviation force is -preload, never below
    t = [e.t for e in r.events if e.element == "tyre" and e.state == "flight" and e.t >= a.average_from]
    force = r.series(["tyre.flow"], times=[t[0] + 1e-4])["tyre.flow"]
    assert force[0] == pytest.approx(-preload, rel=1e-12)
    assert r.energy_balance_residual < 1e-9


def test_contact_fields_of_the_spec_are_checked():
    with pytest.raises(DesignError, match="absorber end_stops: unknown field 'stiff'"):
        load_spec(_spec(SPEC, "  fitting_length: 60 mm", "  fitting_length: 60 mm\n  end_stops: {stiff: 1 N/m}"))
    with pytest.raises(DesignError, match="contact: 'maybe' is not one of allowed, forbidden"):
        load_spec(_spec(SPEC, "  fitting_length: 60 mm", "  fitting_length: 60 mm\n  end_stops: {contact: maybe}"))
    with pytest.raises(DesignError, match="lift_off: 'never' is not one of allowed, forbidden"):
        load_spec(_spec(SPEC, "  wheel: follows_road", "  wheel: follows_road\n  lift_off: never"))
    s = load_spec(SPEC)
    assert (s.absorber.stop_stiffness, s.absorber.stop_damping, s.absorber.stop_force_max,
            s.absorber.stop_contact, s.vehicle.lift_off) == (K_STOP, 0.0, None, "allowed", "forbidden")


def test_cli_json_has_the_contacts(capsys):
    assert main(["design", str(SPEC), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    c = doc["contacts"]
    assert c["relies_on_stops"] and c["stop_contacts"] == 2 and c["method"] == "transient"
    assert doc["exact"]["stroke"] > 0.05 and c["peak_stop_force"] > 0
