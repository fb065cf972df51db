"""Thesis chapters 3 and 4 from the shipped netlists in models/, against the independent
values of tests/reference/thesis_cases.json (closed forms and a separate event-driven scipy
integrator, cross-checked with ngspice; see tests/reference/thesis_cases.md for the interpretation
of each table).

Tolerances: 1e-6 relative where the reference's ``precision`` is "full"; where it is given to
6 significant figures the framework value must round to it (|got - ref| <= half a unit in the
6th significant digit). Where the thesis itself is compared, the verdict of the reference
(REPRODUCED = within 2 %) must hold for the framework's value too.

Every case is one command, e.g.
    regshock simulate models/mmr_rig_torque.yaml --set c_e=5 --json
"""
from __future__ import annotations

import json
import math
from functools import lru_cache
from pathlib import Path

import pytest

import regshock_net as rn

from helpers import ROOT, THESIS_CASES
MODELS = ROOT / "models"
REFERENCE = THESIS_CASES          # tests/reference/thesis_cases.json, shipped; checked against the copy below

# Table 4-1's V_max = k_e X w 2 pi / l = 3.600432 f volts, divided by ten (thesis_cases.md,
# finding 4): the machine constant for a shaft swinging one radian (w_shaft = 2 pi f sin).
K_TABLE_4_2 = 0.114 * 0.02 * 2 * math.pi / (0.025 * 10)

# Frozen copy of the cases used here from tests/reference/thesis_cases.json:
# id: (thesis, independent, unit, full precision?, verdict)
REFERENCE_CASES = {
    'T3-3/ce=1/P_e_MMR': (0.2339, 0.2339402263113461, 'W', True, 'REPRODUCED'),
    'T3-3/ce=1/P_e_lin': (0.1513, 0.15125000000000002, 'W', True, 'REPRODUCED'),
    'T3-3/ce=5/P_e_MMR': (0.8336, 0.8335739326659147, 'W', True, 'REPRODUCED'),
    'T3-3/ce=5/P_e_lin': (0.7563, 0.7562500000000001, 'W', True, 'REPRODUCED'),
    'T3-3/ce=10/P_e_MMR': (1.5487, 1.5486930242252255, 'W', True, 'REPRODUCED'),
    'T3-3/ce=10/P_e_lin': (1.5125, 1.5125000000000002, 'W', True, 'REPRODUCED'),
    'T3-3/ce=20/P_e_MMR': (3.0366, 3.0365686892935777, 'W', True, 'REPRODUCED'),
    'T3-3/ce=20/P_e_lin': (3.025, 3.0250000000000004, 'W', True, 'REPRODUCED'),
    'T3-4/Jg=0.121/P_e_MMR': (0.1549, 0.15486930242252256, 'W', True, 'REPRODUCED'),
    'T3-4/Jg=0.121/P_e_lin': (0.1513, 0.15125000000000002, 'W', True, 'REPRODUCED'),
    'T3-4/Jg=1.21/P_e_MMR': (0.2339, 0.23394, 'W', False, 'REPRODUCED'),
    'T3-4/Jg=1.21/P_e_lin': (0.1513, 0.15125, 'W', False, 'REPRODUCED'),
    'T3-4/Jg=3.21/P_e_MMR': (0.2686, 0.26864478119546614, 'W', True, 'REPRODUCED'),
    'T3-4/Jg=3.21/P_e_lin': (0.1513, 0.15125000000000002, 'W', True, 'REPRODUCED'),
    'T3-4/Jg=5.21/P_e_MMR': (0.2798, 0.2798124250511753, 'W', True, 'REPRODUCED'),
    'T3-4/Jg=5.21/P_e_lin': (0.1513, 0.15125000000000002, 'W', True, 'REPRODUCED'),
    'S3.3.2/improvement/ce=1': (53.9, 54.6712, '%', False, 'REPRODUCED'),
    'S3.3.2/disfrac/f=1/ce=1': (0.7216, 0.721581, 's', False, 'REPRODUCED'),
    'S3.3.2/disfrac/f=4/ce=1': (0.8576, 0.85716, 's', False, 'REPRODUCED'),
    'S3.3.2/disfrac/f=5/ce=1': (0.8716, 0.871953, '-', False, 'REPRODUCED'),
    'S3.3.2/t1t2/ce=1/t1': (None, 0.0208146, 's', False, 'n/a'),
    'S3.3.2/t1t2/ce=1/t2': (None, 0.381605, 's', False, 'n/a'),
    'S3.3.2/t1t2/ce=10/t1': (None, 0.146543, 's', False, 'n/a'),
    'S3.3.2/t1t2/ce=10/t2': (None, 0.281726, 's', False, 'n/a'),
    'T3-5/ce=1/P_e_MMR': (2.35, 2.382795508037671, 'mW', True, 'REPRODUCED'),
    'T3-5/ce=1/P_m_MMR': (23, 22.989700803897005, 'mW', True, 'REPRODUCED'),
    'T3-5/ce=1/P_e_lin': (0.74, 0.7401257993453405, 'mW', True, 'REPRODUCED'),
    'T3-5/ce=1/P_m_lin': (10, 11.101886990180105, 'mW', True, 'DIFFERS'),
    'T3-5/ce=5/P_e_MMR': (5.55, 5.5555095870583395, 'mW', True, 'REPRODUCED'),
    'T3-5/ce=5/P_m_MMR': (14, 13.965968202245604, 'mW', True, 'REPRODUCED'),
    'T3-5/ce=5/P_e_lin': (3.04, 3.0504142043450306, 'mW', True, 'REPRODUCED'),
    'T3-5/ce=5/P_m_lin': (9.135, 9.151242613035093, 'mW', True, 'REPRODUCED'),
    'T3-5/ce=10/P_e_MMR': (6.585, 6.609585659808972, 'mW', True, 'REPRODUCED'),
    'T3-5/ce=10/P_m_MMR': (9.17, 9.203679607561618, 'mW', True, 'REPRODUCED'),
    'T3-5/ce=10/P_e_lin': (4.79, 4.786700641970715, 'mW', True, 'REPRODUCED'),
    'T3-5/ce=10/P_m_lin': (7.18, 7.180050962956073, 'mW', True, 'REPRODUCED'),
    'T3-6/Jg=0.221/P_e_MMR': (6.585, 6.609585659808972, 'mW', True, 'REPRODUCED'),
    'T3-6/Jg=0.221/P_m_MMR': (9.17, 9.203679607561618, 'mW', True, 'REPRODUCED'),
    'T3-6/Jg=0.221/P_e_lin': (4.79, 4.786700641970715, 'mW', True, 'REPRODUCED'),
    'T3-6/Jg=0.221/P_m_lin': (7.18, 7.180050962956073, 'mW', True, 'REPRODUCED'),
    'T3-6/Jg=1.21/P_e_MMR': (6.75, 6.86180750346381, 'mW', True, 'REPRODUCED'),
    'T3-6/Jg=1.21/P_m_MMR': (8.13, 8.260242248830165, 'mW', True, 'REPRODUCED'),
    'T3-6/Jg=1.21/P_e_lin': (0.677, 0.6709872278446547, 'mW', True, 'REPRODUCED'),
    'T3-6/Jg=1.21/P_m_lin': (1.02, 1.006480841766982, 'mW', True, 'REPRODUCED'),
    'T3-6/Jg=2.21/P_e_MMR': (6.79, 6.9256087675392815, 'mW', True, 'REPRODUCED'),
    'T3-6/Jg=2.21/P_m_MMR': (8.04, 8.186809814181295, 'mW', True, 'REPRODUCED'),
    'T3-6/Jg=2.21/P_e_lin': (0.2336, 0.22954340971895415, 'mW', True, 'REPRODUCED'),
    'T3-6/Jg=2.21/P_m_lin': (0.3504, 0.3443151145784312, 'mW', True, 'REPRODUCED'),
    'S3.3.3/gain_rel_MMR': (27.5, 27.5794, '%', False, 'REPRODUCED'),
    'S3.3.3/gain_rel_lin': (27.5, 38.0823, '%', False, 'DIFFERS'),
    'S3.3.3/P_m_lin': (7.17, 7.18005, 'mW', False, 'REPRODUCED'),
    'T4-2/Vm10R1/f=1/P_dc': (0.0, 0.0, 'W', False, 'REPRODUCED'),
    'T4-2/Vm10R1/f=1/eta': (0.0, 0.0, '%', False, 'REPRODUCED'),
    'T4-2/Vm10R1/f=2/P_dc': (4.07e-06, 4.06576e-06, 'W', False, 'REPRODUCED'),
    'T4-2/Vm10R1/f=2/eta': (0.0016, 0.0015682, '%', False, 'REPRODUCED'),
    'T4-2/Vm10R1/f=4/P_dc': (0.1072, 0.10722, 'W', False, 'REPRODUCED'),
    'T4-2/Vm10R1/f=4/eta': (10.34, 10.339, '%', False, 'REPRODUCED'),
    'T4-2/Vm10R1/f=6/P_dc': (0.5597, 0.559679, 'W', False, 'REPRODUCED'),
    'T4-2/Vm10R1/f=6/eta': (23.9, 23.986, '%', False, 'REPRODUCED'),
    'T4-2/Vm10R1/f=8/P_dc': (1.41, 1.4116, 'W', False, 'REPRODUCED'),
    'T4-2/Vm10R1/f=8/eta': (34.02, 34.0292, '%', False, 'REPRODUCED'),
    'T4-2/Vm10R1/f=10/P_dc': (2.67, 2.67507, 'W', False, 'REPRODUCED'),
    'T4-2/Vm10R1/f=10/eta': (41.27, 41.2721, '%', False, 'REPRODUCED'),
    'S3.4/dual/ce=10/P_e_MMR': (None, 12.9854, 'W', False, 'n/a'),
    'S3.4/dual/ce=10/P_e_lin': (None, 12.1, 'W', False, 'n/a'),
    'S3.4/dual/ce=10/gain': (8.0, 7.31741, '%', False, 'DIFFERS'),
    'S3.4/dual/ce=10/n_dis': (3.0, 3.0, '', False, 'REPRODUCED'),
    'S3.4/dual/ce=1/P_e_MMR': (None, 2.64446, 'W', False, 'n/a'),
    'S3.4/dual/ce=1/P_e_lin': (None, 1.21, 'W', False, 'n/a'),
    'S3.4/dual/ce=1/gain': (8.0, 118.551, '%', False, 'DIFFERS'),
    'S3.4/dual/ce=1/n_dis': (3.0, 2.0, '', False, 'DIFFERS'),
}


CASES = {i: {"thesis": v[0], "independent": v[1], "unit": v[2], "full": v[3], "verdict": v[4]}
         for i, v in REFERENCE_CASES.items()}


def test_frozen_copy_matches_reference_file():
    live = {c["id"]: c for c in json.loads(REFERENCE.read_text())["cases"]}
    for i, c in CASES.items():
        assert live[i]["independent"] == c["independent"] and live[i]["thesis"] == c["thesis"], i
        assert live[i]["precision"].startswith("full") == c["full"] and live[i]["verdict"] == c["verdict"], i
    assert {i for i in live if i.startswith(PREFIXES)} == set(CASES)


@lru_cache(maxsize=None)
def steady(model: str, **overrides) -> rn.Result:
    nl = rn.load_netlist(MODELS / model, overrides)
    return rn.steady_state(nl.network)


def _num(text: str) -> float:
    return float(text)


# --- what the framework gives for each reference id ------------------------------------------

def value_of(case_id: str) -> float:
    """The framework's value for a thesis_cases.json id, in the id's unit."""
    parts = case_id.split("/")
    table = parts[0]
    if table in ("T3-3", "T3-4"):
        key, val = parts[1].split("=")
        ov = {"c_e": _num(val)} if key == "ce" else {"J_g": _num(val), "c_e": 1.0}
        model = "mmr_rig_velocity.yaml" if parts[2].endswith("MMR") else "mmr_rig_velocity_linear.yaml"
        return steady(model, **ov).mean_power("load")
    if table in ("T3-5", "T3-6"):
        key, val = parts[1].split("=")
        ov = {"c_e": _num(val)} if key == "ce" else {"J_g": _num(val), "c_e": 10.0}
        model = "mmr_rig_torque.yaml" if parts[2].endswith("MMR") else "mmr_rig_torque_linear.yaml"
        element = "electrical" if parts[2].startswith("P_e") else "mechanical"
        return 1e3 * steady(model, **ov).mean_power(element)                    # mW
    if table == "T4-2":
        f = _num(parts[2].split("=")[1])
        r = steady("rectifier_bridge.yaml", f=f, k=K_TABLE_4_2)
        R_L = 1.0
        p_dc = r.mean("dc") ** 2 / R_L                                          # eq 4-13
        if parts[3] == "P_dc":
            return p_dc
        V_max = K_TABLE_4_2 * 2 * math.pi * f
        return 100 * p_dc / (V_max**2 / (2 * R_L))                             # eq 4-16, %
    if table == "S3.3.2":
        if parts[1] == "improvement":
            mmr = steady("mmr_rig_velocity.yaml", c_e=1.0).mean_power("load")
            lin = steady("mmr_rig_velocity_linear.yaml", c_e=1.0).mean_power("load")
            return 100 * (mmr / lin - 1)
        if parts[1] == "disfrac":
            f = _num(parts[2].split("=")[1])
            r = steady("mmr_rig_velocity.yaml", c_e=1.0, f=f, W=0.55 * f)
            return 1 - sum(s["on_fraction"] for s in r.switch_summary().values())
        if parts[1] == "t1t2":
            c_e = _num(parts[2].split("=")[1])
            (t_off, t_on), *_ = steady("mmr_rig_velocity.yaml", c_e=c_e).switching_instants("rectifier")
            return t_off if parts[3] == "t1" else t_on
    if table == "S3.3.3":
        pe_mmr = value_of("T3-5/ce=10/P_e_MMR")
        pe_lin = value_of("T3-5/ce=10/P_e_lin")
        if parts[1] == "gain_rel_MMR":
            return 100 * (pe_mmr - pe_lin) / pe_mmr
        if parts[1] == "gain_rel_lin":
            return 100 * (pe_mmr - pe_lin) / pe_lin
        if parts[1] == "P_m_lin":
            return value_of("T3-5/ce=10/P_m_lin")
    if table == "S3.4" and parts[1] == "dual":
        c_e = _num(parts[2].split("=")[1])
        mmr = steady("mmr_rig_two_harmonics.yaml", c_e=c_e)
        lin = steady("mmr_rig_two_harmonics_linear.yaml", c_e=c_e)
        if parts[3] == "P_e_MMR":
            return mmr.mean_power("load")
        if parts[3] == "P_e_lin":
            return lin.mean_power("load")
        if parts[3] == "gain":
            return 100 * (mmr.mean_power("load") / lin.mean_power("load") - 1)
        if parts[3] == "n_dis":
            return float(len(mmr.switching_instants("rectifier")))
    raise KeyError(case_id)


PREFIXES = ("T3-3/", "T3-4/", "T3-5/", "T3-6/", "T4-2/", "S3.3.2/", "S3.3.3/", "S3.4/dual/")
IDS = [i for i in CASES if i.startswith(PREFIXES)]
# T3-6 J_g = 1.21 and 2.21 (MMR) failed at t = 0 ("no switching mode is consistent") until the
# engine's guard zero test got a norm-wise floor (switching._zero_tolerance); see
# docs/thesis_cases.md, "Engine issues".


def _param(i):
    return pytest.param(i, id=i)


def half_unit_6_sig(x: float) -> float:
    """Half a unit in the 6th significant digit of x (the rounding of a 6-figure value)."""
    if x == 0:
        return 1e-15
    return 0.5 * 10 ** (math.floor(math.log10(abs(x))) - 5) * (1 + 1e-9)


def test_reference_ids_are_covered():
    assert len(IDS) >= 70
    for prefix in PREFIXES:
        assert any(i.startswith(prefix) for i in IDS), prefix


@pytest.mark.parametrize("case_id", [_param(i) for i in IDS])
def test_independent_value(case_id):
    case = CASES[case_id]
    got = value_of(case_id)
    ref = case["independent"]
    if case_id.endswith("n_dis"):
        assert got == ref
    elif case["full"]:
        assert abs(got - ref) <= 1e-6 * abs(ref), f"{case_id}: {got!r} vs {ref!r}"
    else:
        assert abs(got - ref) <= half_unit_6_sig(ref), f"{case_id}: {got!r} does not round to {ref!r}"


@pytest.mark.parametrize("case_id", [_param(i) for i in IDS
                                     if CASES[i]["thesis"] is not None and CASES[i]["verdict"] != "n/a"])
def test_verdict_against_thesis(case_id):
    """REPRODUCED: the framework is within 2 % of the thesis's number; DIFFERS: it is not
    (every such case is named and explained in docs/thesis_cases.md)."""
    case = CASES[case_id]
    got, thesis = value_of(case_id), case["thesis"]
    if thesis == 0:
        off = abs(got)
        within = off < 1e-12
    else:
        within = abs(got - thesis) <= 0.02 * abs(thesis)
    assert within == (case["verdict"] == "REPRODUCED"), f"{case_id}: {got} vs thesis {thesis}"


# --- Table 4-2 against the closed form eq 4-11 ---------------------------------------------------

def vdc_eq_4_11(V_max: float, V_D: float) -> float:
    """Mean rectified voltage: (2/pi)[sqrt(V_max^2 - V_D^2) + V_D asin(V_D / V_max)] - V_D."""
    if V_max <= V_D:
        return 0.0
    return 2 / math.pi * (math.sqrt(V_max**2 - V_D**2) + V_D * math.asin(V_D / V_max)) - V_D


@pytest.mark.parametrize("f", [1, 2, 4, 6, 8, 10])
@pytest.mark.parametrize("k", [K_TABLE_4_2, None], ids=["k_table_4_1_over_10", "k_as_shipped"])
def test_rectifier_mean_voltage_eq_4_11(f, k):
    ov = {"f": float(f)} if k is None else {"f": float(f), "k": k}
    nl = rn.load_netlist(MODELS / "rectifier_bridge.yaml", ov)
    kk = nl.parameters["k"]
    r = steady("rectifier_bridge.yaml", **ov)
    V_max = kk * 2 * math.pi * f
    expected = vdc_eq_4_11(V_max, 0.7)          # whole-bridge drop: two diodes of 0.35 V
    got = r.mean("dc")
    if expected == 0:
        assert got == 0.0 and r.events == []
    else:
        assert abs(got - expected) <= 1e-10 * expected
        # P_dc = Vdc^2 / R_L is the DC part only; the load's total mean power also holds the ripple
        assert r.mean_power("load") > got**2
    assert r.energy_balance_residual < 1e-10


def test_ideal_bridge_limits():
    """8/pi^2 = 81.06 % ("ideal 81 %") is the V_D -> 0 limit of eta; the half-wave figure
    2/pi^2 = 20.26 % is what the thesis prints as "20.25 %"."""
    assert 100 * (2 / math.pi) ** 2 * 2 == pytest.approx(81.057, abs=1e-3)
    V_max = 1e6
    eta = vdc_eq_4_11(V_max, 0.7) ** 2 / (V_max**2 / 2)
    assert eta == pytest.approx(8 / math.pi**2, rel=2e-3)
    assert 100 * 2 / math.pi**2 == pytest.approx(20.26, abs=0.01)
