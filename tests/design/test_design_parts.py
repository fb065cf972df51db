"""design/constraints.py and design/netlist.py: a constraint's verdict, utilisation and
shortfall by hand; a candidate's load from the target damping ratio (given back as r_load, the
damping ratio is the target); the designed netlist carries every value as a named parameter,
exactly, and its linear twin swaps the MMR for a rigid coupling."""
from __future__ import annotations

import math

import pytest

import regshock_net as rn
from regshock_net.design import equations as eq
from regshock_net.design.constraints import Candidate, Constraint, evaluate_candidate
from regshock_net.design.netlist import AbsorberValues, netlist_text, translational_ratio
from regshock_net.design.spec import load_catalogue, load_spec

from helpers import MODELS


def test_a_constraint_by_hand():
    c = Constraint("stroke", "suspension travel", 0.03, 0.04, "<=", "m")
    assert c.holds and c.utilisation == pytest.approx(0.75) and c.shortfall == pytest.approx(-0.01)
    assert c.describe() == "suspension travel: 30 mm <= 40 mm (ok)"
    low = Constraint("wn_min", "natural frequency", 4.0, 5.0, ">=", "1/s")
    assert not low.holds and low.utilisation == pytest.approx(1.25) and low.shortfall == pytest.approx(1.0)
    assert low.describe() == "natural frequency: 4 rad/s >= 5 rad/s (FAILS by 1 rad/s)"
    assert low.to_json() == {"key": "wn_min", "name": "natural frequency", "value": 4.0, "limit": 5.0, "sense": ">=",
                             "unit": "1/s", "holds": False, "utilisation": pytest.approx(1.25)}


@pytest.fixture(scope="module")
def parts():
    spec, cat = load_spec(MODELS / "design_spec_example.yaml"), load_catalogue(MODELS / "catalogue_ch7.yaml")
    screw = next(s for s in cat.lead_screws if s.name == "BS2020")
    mmr = next(m for m in cat.mmr_modules if m.name == "MMR3")
    gen = next(g for g in cat.generators if g.name == "e")
    fly = next(f for f in cat.flywheels if f.name == "FW1")
    return spec, (screw, cat.bearings[screw.bearing], mmr, gen, fly)


def test_a_candidate_meets_the_target_damping_ratio(parts):
    spec, chosen = parts
    cand = evaluate_candidate(spec, *chosen)
    assert isinstance(cand, Candidate) and cand.feasible
    screw = chosen[0]
    assert cand.constraint("lead_angle_min").value == eq.lead_angle(screw.lead, screw.mean_diameter)
    assert cand.values.lead == screw.lead and cand.values.gear_ratio == 3.0 and cand.values.r_load > 0
    assert cand.worst is max(cand.constraints, key=lambda c: c.utilisation)
    given = evaluate_candidate(spec, *chosen, r_load=cand.values.r_load, damping_tolerance=1e-6)
    assert given.constraint("damping_ratio_min").value == pytest.approx(spec.absorber.damping_ratio, rel=1e-9)
    assert given.feasible
    too_soft = evaluate_candidate(spec, *chosen, r_load=100 * cand.values.r_load, damping_tolerance=0.05)
    assert not too_soft.constraint("damping_ratio_min").holds


def test_the_designed_netlist_names_every_value(parts):
    spec, chosen = parts
    values = evaluate_candidate(spec, *chosen).values
    assert isinstance(values, AbsorberValues)
    assert translational_ratio(values) == pytest.approx(2 * math.pi * values.gear_ratio / values.lead, rel=1e-15)
    nl = rn.loads_netlist(netlist_text("car", "a design", spec.vehicle, spec.road, values))
    p = nl.parameters
    assert (p["lead"], p["r_g"], p["k_e"], p["R_in"], p["R_L"], p["c_m"]) == \
        (values.lead, values.gear_ratio, values.k_e, values.r_in, values.r_load, values.c_m)       # exactly
    assert p["m_s"] == spec.vehicle.sprung_mass and p["X"] == spec.road.amplitude
    types = {e.name: e.type_name for e in nl.network.elements.values()}
    assert types["rectifier"] == "mmr" and types["screw"] == "lead_screw" and types["load"] == "resistor"
    assert [a.type for a in nl.analyses] == ["steady_state"]
    twin = rn.loads_netlist(netlist_text("car", "a design", spec.vehicle, spec.road, values, linear=True))
    assert twin.network.name == "car-linear"
    twin_types = {e.name: e.type_name for e in twin.network.elements.values()}
    assert "rectifier" not in twin_types and twin_types["coupling"] == "gear"
    assert twin.network.elements["coupling"].values["r"] == 1
