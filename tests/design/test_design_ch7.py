"""Thesis chapter 7's design procedure (issue 12 parts 3 and 4): every design equation against
a hand calculation, Table 7-3 under the reading of tests/reference/thesis_cases.md item 6, Table 7-4's
scale, the designed netlist against its own prediction on the exact simulator, bad specs and
infeasible designs, the CLI, and the optimiser's ranking and Pareto front."""
from __future__ import annotations

import itertools
import json
import math
import random
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

import regshock_net as rn
from regshock_net.cli import main
from regshock_net.core.errors import ParameterError, RegshockError
from regshock_net.design import equations as eq
from regshock_net.design.optimal import design_space, optimise, pareto_front
from regshock_net.design.performance import linear_performance, wk_gain
from regshock_net.design.spec import DesignError, load_catalogue, load_spec
from regshock_net.design.thesis_ch7 import TABLE_7_3, TABLE_7_4, table_7_3_row, table_7_4_row
from regshock_net.design.vehicle_design import design

from helpers import ROOT
SPEC = ROOT / "models" / "design_spec_ch7.yaml"
CATALOGUE = ROOT / "models" / "catalogue_ch7.yaml"
MILD = """regshock_design: 1
name: mild
vehicle: {sprung_mass: 240 kg, suspension_stiffness: 16 kN/m}
road: {amplitude: 25 mm, frequency: 1 Hz}
absorber: {stroke: 50 mm, damping_ratio: 0.3, mechanical_damping: 200 N*s/m}
"""


@pytest.fixture(scope="module")
def catalogue():
    return load_catalogue(CATALOGUE)


@pytest.fixture(scope="module")
def generators(catalogue):
    return {g.name: g for g in catalogue.generators}


# --- design equations against hand calculations ---------------------------------------------------

def test_lead_angle_eq_7_1_for_the_thesis_screw():
    # l = 44 mm on d_m = 42 mm (Table 7-5): tan(lambda) = 0.044 / (pi 0.042) = 0.044 / 0.131947 = 0.333467
    assert math.degrees(eq.lead_angle(0.044, 0.042)) == pytest.approx(18.4427, abs=1e-3)
    # the thesis's "around 20 deg": l = pi 0.042 tan(20 deg) = 0.131947 x 0.363970 = 48.03 mm
    assert eq.lead_for_angle(math.radians(20), 0.042) == pytest.approx(0.048025, rel=1e-4)


def test_screw_speed_eq_7_2_and_the_thesis_89_7_rad_s():
    # Table 7-5: 89.7 rad/s with p = 22 mm is z' = 89.7 x 0.022 / (2 pi) = 0.3141 m/s, i.e. 50 mm x 2 pi rad/s:
    # 2 pi x 0.05 x 2 pi / 0.022 = 4 pi^2 x 0.05 / 0.022 = 1.97392 / 0.022 = 89.724 rad/s
    assert eq.screw_speed(0.022, 0.05 * 2 * math.pi) == pytest.approx(89.724, rel=1e-4)
    # 89.7 rad/s x 60 / (2 pi) = 856.6 rpm, not the thesis's 925 rpm (thesis_cases item 6)
    assert 89.7 * 60 / (2 * math.pi) == pytest.approx(856.6, abs=0.1)


def test_critical_speed_eq_7_3_against_euler_bernoulli_beam():
    """eq 7-3's 4.76e6 (rpm, inches) is the first bending mode of a pinned-pinned steel shaft:
    w = (pi / L)^2 sqrt(E I / (rho A)), I / A = d^2 / 16, E = 30e6 psi, rho = 0.283 lb/in^3."""
    e_mod, rho = 30e6 * 6894.757, 0.283 * 0.45359237 / 0.0254 ** 3       # 206.8 GPa, 7833 kg/m^3
    d, length = 0.020, 0.5
    beam = (math.pi / length) ** 2 * math.sqrt(e_mod / rho) * d / 4       # 1014 rad/s
    assert eq.critical_speed(d, length, "supported-supported") == pytest.approx(beam, rel=5e-3)
    # hand: 4.76e6 x (20 / 25.4) / (500 / 25.4)^2 = 9672 rpm = 1012.9 rad/s
    assert eq.critical_speed(d, length, "supported-supported") == pytest.approx(9672 * 2 * math.pi / 60, rel=1e-3)
    # the end-fixity factors against the beam eigenvalues (beta L)^2 / pi^2
    assert eq.END_FIXITY["fixed-free"] == pytest.approx(1.8751 ** 2 / math.pi ** 2, rel=0.02)
    assert eq.END_FIXITY["fixed-fixed"] == pytest.approx(4.7300 ** 2 / math.pi ** 2, rel=0.02)
    assert eq.allowable_screw_speed(d, length, "fixed-fixed") == pytest.approx(
        0.8 * 2.23 * eq.critical_speed(d, length, "supported-supported"), rel=1e-12)
    with pytest.raises(ValueError, match="end fixity"):
        eq.critical_speed(d, length, "glued")


def test_bearing_speed_eq_7_4():
    # C_r = 500000 mm rpm on D_m = 33.5 mm: 14925 rpm = 1563.0 rad/s
    c_r = 500000 * 1e-3 * 2 * math.pi / 60
    assert eq.bearing_speed_limit(c_r, 0.0335) == pytest.approx(14925.4 * 2 * math.pi / 60, rel=1e-5)


def test_ratios_of_section_7_1_and_the_machine_damping_of_table_7_5():
    # Table 7-3 model a: w_n = sqrt(16000 / 276.13) = 7.6121;
    # zeta = 1064.56 / (2 sqrt(16000 x 276.13)) = 1064.56 / (2 x 2101.923) = 0.253235
    assert eq.natural_frequency(16000, 240, 36.13) == pytest.approx(7.6121, abs=1e-4)
    assert eq.damping_ratio(550.96 + 513.6, 16000, 240, 36.13) == pytest.approx(0.253235, abs=1e-6)
    assert eq.damping_for_ratio(0.25, 16000, 240, 36.13) == pytest.approx(1050.96, abs=0.01)
    assert eq.inertance_ratio(56.39, 240) == pytest.approx(0.23496, abs=1e-5)
    # Table 7-5: 0.28^2 / (73.9 + 10.5) = 9.289e-4 N m s/rad, i.e. the thesis's 928.6 x 1e-6
    assert eq.machine_damping(0.28, 10.5, 73.9) == pytest.approx(9.2891e-4, rel=1e-4)
    assert eq.load_for_damping(eq.machine_damping(0.28, 10.5, 73.9), 0.28, 10.5) == pytest.approx(73.9, rel=1e-12)
    assert eq.load_for_damping(0.28 ** 2 / 10.5 * 2, 0.28, 10.5) < 0          # more than a short circuit gives


def test_quarter_car_response_by_hand():
    # 1-DOF, Table 7-3 model a at 1 Hz: Z / X = m_s w^2 / (k - (m_s + b) w^2 + i c w)
    w = 2 * math.pi
    car = eq.QuarterCar(240, 16000, 1064.56, 36.13)
    hand = 240 * w ** 2 / complex(16000 - 276.13 * w ** 2, 1064.56 * w)     # 9474.8 / (5098.7 + 6688.8 i)
    assert eq.sine_response(car, w).relative == pytest.approx(hand, rel=1e-12)
    assert abs(hand) == pytest.approx(1.12647, rel=1e-4)
    # 2-DOF reduces to 1-DOF as the tyre becomes rigid
    stiff = eq.QuarterCar(240, 16000, 1064.56, 36.13, m_u=36, k_t=1e12)
    assert eq.sine_response(stiff, w).relative == pytest.approx(hand, rel=1e-6)


def test_wk_weighting_against_iso_2631_1_table_3():
    table = {0.5: 0.418, 1.0: 0.482, 2.0: 0.531, 4.0: 0.967, 8.0: 1.036, 16.0: 0.768, 31.5: 0.405}
    for f, w in table.items():
        assert wk_gain(f) == pytest.approx(w, abs=1.5e-3), f


# --- Table 7-3 and 7-4 under the reading of thesis_cases.md item 6 -----------------------------------

@pytest.mark.parametrize("model", list("abcdef"))
def test_table_7_3_reproduces(model, generators):
    row = table_7_3_row(generators[model])
    w_n, b, r_load, c_e, c_mv = TABLE_7_3[model]
    assert row.natural_frequency == pytest.approx(w_n, rel=2e-3)
    assert row.inertance == pytest.approx(b, rel=1e-3)
    assert row.c_e == pytest.approx(c_e, rel=5e-3)                  # printed to three figures
    assert row.c_m_plus_c_v == pytest.approx(c_mv, rel=1e-9)
    if model != "f":
        assert row.r_load == pytest.approx(r_load, rel=0.01)
    else:       # 112.6 is a typo for 122.6: with 112.6 the row's own c_e would be 280^2 / 123.1 = 636.9
        assert row.r_load == pytest.approx(122.65, abs=0.01)
        assert 280 ** 2 / (112.6 + 10.5) == pytest.approx(636.9, abs=0.1)
    # the printed c_e leaves c_v out of the budget: the row's damping ratio overshoots 0.25 by 1-5 %
    assert 0.25 < row.damping_ratio < 0.265


def test_table_7_4_is_2_pi_below_the_exact_steady_state(generators):
    got = table_7_4_row(generators["a"])
    # thesis_cases.json T7-4/a: independent event-driven integrator, 6 significant figures
    assert got["P_eL"] == pytest.approx(83.9467, rel=1e-4)
    assert got["P_m"] == pytest.approx(128.792, rel=1e-4)
    p_thesis, pm_thesis, eta_e, eta_em = TABLE_7_4["a"]
    assert got["P_eL"] / p_thesis == pytest.approx(2 * math.pi, rel=0.02)
    assert got["P_m"] / pm_thesis == pytest.approx(2 * math.pi, rel=0.02)
    assert 100 * got["eta_e"] == pytest.approx(eta_e, abs=0.01)
    assert 100 * got["eta_em"] == pytest.approx(eta_em, rel=0.02)


# --- the pipeline on the exact simulator --------------------------------------------------------------

@pytest.fixture(scope="module")
def mild_design():
    return design(MILD, CATALOGUE, verify=1)


def test_designed_netlist_reproduces_its_exact_prediction(mild_design, tmp_path):
    """The file is the design: simulated afresh from disk it gives the verified power (same
    solver, 17-digit parameters: the tolerance is the shooting residual, 1e-6 with margin)."""
    path = tmp_path / "design.yaml"
    mild_design.write_netlist(path)
    res = rn.steady_state(rn.load_netlist(path).network)
    exact = mild_design.exact.performance
    assert res.mean_power("load") == pytest.approx(exact.p_load, rel=1e-6)
    absorbed = sum(res.mean_power(n) for n in ("load", "generator.winding", "generator.loss", "mechanical"))
    assert res.mean_power("load") / absorbed == pytest.approx(exact.efficiency, rel=1e-6)
    assert mild_design.exact.feasible and mild_design.chosen.feasible
    assert exact.stroke <= 0.05


def test_linear_twin_reproduces_the_closed_form_prediction(mild_design, tmp_path):
    """The closed form assumes engaged clutches, which the linear twin is: the exact simulator
    must agree to rounding (1e-8)."""
    path = tmp_path / "linear.yaml"
    mild_design.write_netlist(path, linear=True)
    res = rn.steady_state(rn.load_netlist(path).network)
    pred = mild_design.predicted
    assert res.mean_power("load") == pytest.approx(pred.p_load, rel=1e-8)
    assert res.mean_power("generator.winding") == pytest.approx(pred.p_winding, rel=1e-8)
    assert res.mean_power("mechanical") == pytest.approx(pred.p_mechanical, rel=1e-8)
    z = res.series(["suspension.flow"])["suspension.flow"] / 16000
    assert abs(z).max() == pytest.approx(pred.stroke, rel=1e-5)
    # the MMR's rectification changes the power only by what the freewheeling rotor keeps
    assert mild_design.exact.performance.p_load == pytest.approx(pred.p_load, rel=0.10)


def test_two_dof_car_linear_twin_matches_closed_form(tmp_path):
    spec = MILD.replace("vehicle: {sprung_mass: 240 kg, suspension_stiffness: 16 kN/m}",
                        "vehicle: {sprung_mass: 240 kg, suspension_stiffness: 16 kN/m, unsprung_mass: 36 kg, "
                        "tyre_stiffness: 160 kN/m, wheel: on_tyre}")
    d = design(spec, CATALOGUE, verify=0)
    res = rn.steady_state(rn.loads_netlist(d.netlist(linear=True)).network)
    assert res.mean_power("load") == pytest.approx(d.predicted.p_load, rel=1e-8)
    assert res.rms("sprung.flow") / 240 == pytest.approx(d.predicted.body_acceleration_rms, rel=1e-8)


def test_thesis_spec_linear_procedure_and_its_binding_constraint():
    d = design(SPEC, CATALOGUE, verify=0)
    c = d.chosen
    assert c.feasible and d.binding == "stroke"
    # R_L from the damping ratio: recompute zeta by hand from the chosen values
    n = 2 * math.pi * c.values.gear_ratio / c.values.lead
    b = c.values.j_screw * (2 * math.pi / c.values.lead) ** 2 + (c.values.j_generator + c.values.j_flywheel) * n ** 2
    c_total = 500 + n ** 2 * (c.values.c_v + c.values.k_e ** 2 / (c.values.r_in + c.values.r_load))
    assert c_total / (2 * math.sqrt(16000 * (240 + b))) == pytest.approx(0.25, rel=1e-10)
    assert "lead angle" in d.report() and "* binding: stroke" in d.report()
    # no better combination is feasible
    assert all(not k.feasible for k in d.candidates if k.performance.p_load > c.performance.p_load)


# --- bad specs, infeasible designs ---------------------------------------------------------------------

def test_infeasible_spec_names_the_constraint_and_the_shortfall():
    with pytest.raises(DesignError, match=r"infeasible.*stroke.*FAILS by") as info:
        design(MILD.replace("stroke: 50 mm", "stroke: 2 mm"), CATALOGUE, verify=0)
    assert "combinations" in str(info.value)


def test_spec_errors_name_line_and_field(tmp_path):
    bad = tmp_path / "spec.yaml"
    bad.write_text(MILD.replace("sprung_mass: 240 kg, ", ""))
    with pytest.raises(DesignError, match=r"spec.yaml:3: vehicle: missing 'sprung_mass'"):
        load_spec(bad)
    with pytest.raises(ParameterError, match=r"sprung_mass.*dimension \[length\].*kg"):
        load_spec(MILD.replace("240 kg", "240 m"))
    with pytest.raises(DesignError, match="unknown field 'strok'"):
        load_spec(MILD.replace("stroke:", "strok:"))
    with pytest.raises(DesignError, match="give an angle with its unit"):
        load_spec(MILD.replace("damping_ratio: 0.3", "damping_ratio: 0.3, lead_angle: {min: 10}"))
    with pytest.raises(DesignError, match="regshock_design: 1"):
        load_spec("regshock: 1\nelements: []\n")


def test_catalogue_errors(tmp_path):
    text = CATALOGUE.read_text()
    with pytest.raises(DesignError, match="is a frequency; give an angular speed"):
        load_catalogue(text.replace("rated_speed: 4000 rpm, diameter: 23 mm, length: 84.6 mm",
                                    "rated_speed: 60 Hz, diameter: 23 mm, length: 84.6 mm"))
    with pytest.raises(DesignError, match="no bearing named '9999'"):
        load_catalogue(text.replace('bearing: "6200"', 'bearing: "9999"'))
    with pytest.raises(DesignError, match="end_fixity"):
        load_catalogue(text.replace("end_fixity: fixed-supported", "end_fixity: welded", 1))


# --- the CLI ----------------------------------------------------------------------------------------

def test_cli_writes_the_netlist_and_json(tmp_path, capsys):
    out = tmp_path / "d.yaml"
    assert main(["design", str(SPEC), "--verify", "0", "--out", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["binding"] == "stroke" and doc["netlist"] == str(out)
    assert {k["key"] for k in doc["constraints"]} >= {"lead_angle_min", "critical_speed", "bearing_speed",
                                                     "rated_speed", "stroke", "inertance_ratio"}
    assert rn.load_netlist(out).network.name == "thesis-ch7-passenger-car-design"
    assert main(["design", str(SPEC), "--verify", "0"]) == 0
    text = capsys.readouterr().out
    assert "1. Vibration source" in text and "* binding: stroke" in text and "give --out" in text


def test_cli_exit_codes(tmp_path, capsys):
    spec = tmp_path / "tight.yaml"
    spec.write_text(MILD.replace("stroke: 50 mm", "stroke: 2 mm"))
    out = tmp_path / "never.yaml"
    assert main(["design", str(spec), "--verify", "0", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "stroke" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
    assert main(["design", str(tmp_path / "missing.yaml")]) == 1
    with pytest.raises(SystemExit) as info:
        main(["design", str(spec), "--verify", "-1"])
    assert info.value.code == 2
    assert main(["design", str(spec), "--out", str(spec)]) == 2


# --- the optimiser -----------------------------------------------------------------------------------

def test_pareto_front_against_brute_force():
    rng = random.Random(7)
    pts = [(rng.random(), rng.random()) for _ in range(300)] + [(0.5, 0.5), (0.5, 0.5)]
    front = pareto_front(pts, maximise=lambda p: p[0], minimise=lambda p: p[1])
    dominated = {p for p, q in itertools.product(pts, pts)
                 if q[0] >= p[0] and q[1] <= p[1] and (q[0] > p[0] or q[1] < p[1])}
    assert set(front) == set(pts) - dominated
    assert [p[1] for p in front] == sorted(p[1] for p in front)
    assert pareto_front([(1, 2), (2, 1), (3, 3)], lambda p: p[0], lambda p: p[1]) == [(2, 1), (3, 3)]


def test_optimise_ranks_feasible_first_then_power():
    d = design(SPEC, CATALOGUE, verify=0)
    points = design_space(lead=[0.016, 0.02, 0.025], gear_ratio=[2, 3, 4], j_flywheel=[0, 3e-4, 6e-4, 1e-3])
    opt = optimise(d.spec, d.chosen, points)
    feasible = [e for e in opt.ranked if e.feasible]
    assert opt.feasible and opt.best.power == max(e.power for e in feasible)
    assert all(e.feasible for e in opt.ranked[:len(feasible)])
    for e in feasible:               # with r_load free, each point meets the damping ratio exactly
        car_b = linear_performance(d.spec.vehicle, d.spec.road, e.candidate.values)
        assert car_b.p_load == pytest.approx(e.power, rel=1e-12)
    assert opt.best.power >= d.chosen.performance.p_load        # the catalogue's point is in the space
    with ThreadPoolExecutor(2) as pool:                           # the executor hook gives the same answer
        same = optimise(d.spec, d.chosen, points, executor=pool)
    assert [e.point for e in same.ranked] == [e.point for e in opt.ranked]
    limited = optimise(d.spec, d.chosen, points, comfort_limit=0.5 * opt.best.comfort)
    assert all(e.comfort <= 0.5 * opt.best.comfort for e in limited.ranked if e.feasible)
    assert not limited.best.feasible or limited.best.power < opt.best.power


def test_optimise_with_given_loads_checks_the_damping_band():
    d = design(SPEC, CATALOGUE, verify=0)
    points = design_space([d.chosen.values.lead], [d.chosen.values.gear_ratio], [d.chosen.values.j_flywheel],
                          r_load=[d.chosen.values.r_load, 10 * d.chosen.values.r_load])
    opt = optimise(d.spec, d.chosen, points, damping_tolerance=0.01)
    by_load = {e.point.r_load: e for e in opt.ranked}
    assert by_load[d.chosen.values.r_load].feasible
    assert "damping_ratio_max" in by_load[10 * d.chosen.values.r_load].to_json()["violated"] or \
        "damping_ratio_min" in by_load[10 * d.chosen.values.r_load].to_json()["violated"]
    with pytest.raises(RegshockError, match="method"):
        optimise(d.spec, d.chosen, points, method="guess")


def test_shipped_example_spec_passes_on_the_exact_simulator(tmp_path):
    """models/design_spec_example.yaml gives a design that meets every limit with the clutches
    switching, and its written netlist simulates to the power the design reports."""
    d = design(str(ROOT / "models" / "design_spec_example.yaml"))
    assert d.exact is not None
    assert all(k.holds for k in d.exact.constraints)
    out = tmp_path / "design.yaml"
    d.write_netlist(out)
    r = rn.steady_state(rn.load_netlist(out).network)
    assert r.mean_power("load") == pytest.approx(d.exact.performance.p_load, rel=1e-6)
