"""Thesis Tables 6-3 and 6-4 (MMR shock absorber in a quarter car under a velocity-source road)
against the independent values of tests/reference/thesis_cases.json (6 significant figures), with
models/quarter_car_mmr.yaml and its linear counterpart. Values are copied here so the test
runs where the shared reference is absent."""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import pytest

import regshock_net as rn

from helpers import MODELS
# (id, model, c_e [N s/m], b_2 [kg], quantity, independent [W])
CASES = [
    ('T6-3/ce=50/ms=240/steady/MMR/P_e', 'MMR', 50.0, 70.0, 'P_e', 8.0819),
    ('T6-3/ce=50/ms=240/steady/MMR/P_m', 'MMR', 50.0, 70.0, 'P_m', 78.2406),
    ('T6-3/ce=50/ms=240/steady/lin/P_e', 'lin', 50.0, 70.0, 'P_e', 8.14156),
    ('T6-3/ce=50/ms=240/steady/lin/P_m', 'lin', 50.0, 70.0, 'P_m', 122.123),
    ('T6-3/ce=100/ms=240/steady/MMR/P_e', 'MMR', 100.0, 70.0, 'P_e', 13.47),
    ('T6-3/ce=100/ms=240/steady/MMR/P_m', 'MMR', 100.0, 70.0, 'P_m', 74.7775),
    ('T6-3/ce=100/ms=240/steady/lin/P_e', 'lin', 100.0, 70.0, 'P_e', 14.5422),
    ('T6-3/ce=100/ms=240/steady/lin/P_m', 'lin', 100.0, 70.0, 'P_m', 109.067),
    ('T6-3/ce=200/ms=240/steady/MMR/P_e', 'MMR', 200.0, 70.0, 'P_e', 21.2078),
    ('T6-3/ce=200/ms=240/steady/MMR/P_m', 'MMR', 200.0, 70.0, 'P_m', 68.1042),
    ('T6-3/ce=200/ms=240/steady/lin/P_e', 'lin', 200.0, 70.0, 'P_e', 23.5833),
    ('T6-3/ce=200/ms=240/steady/lin/P_m', 'lin', 200.0, 70.0, 'P_m', 88.4373),
    ('T6-3/ce=400/ms=240/steady/MMR/P_e', 'MMR', 400.0, 70.0, 'P_e', 30.3508),
    ('T6-3/ce=400/ms=240/steady/MMR/P_m', 'MMR', 400.0, 70.0, 'P_m', 54.0622),
    ('T6-3/ce=400/ms=240/steady/lin/P_e', 'lin', 400.0, 70.0, 'P_e', 32.7241),
    ('T6-3/ce=400/ms=240/steady/lin/P_m', 'lin', 400.0, 70.0, 'P_m', 61.3578),
    ('T6-4/b2=10/ms=240/steady/MMR/P_e', 'MMR', 400.0, 10.0, 'P_e', 26.6083),
    ('T6-4/b2=10/ms=240/steady/MMR/P_m', 'MMR', 400.0, 10.0, 'P_m', 49.8759),
    ('T6-4/b2=10/ms=240/steady/lin/P_e', 'lin', 400.0, 10.0, 'P_e', 26.7031),
    ('T6-4/b2=10/ms=240/steady/lin/P_m', 'lin', 400.0, 10.0, 'P_m', 50.0683),
    ('T6-4/b2=70/ms=240/steady/MMR/P_e', 'MMR', 400.0, 70.0, 'P_e', 30.3508),
    ('T6-4/b2=70/ms=240/steady/MMR/P_m', 'MMR', 400.0, 70.0, 'P_m', 54.0622),
    ('T6-4/b2=70/ms=240/steady/lin/P_e', 'lin', 400.0, 70.0, 'P_e', 32.7241),
    ('T6-4/b2=70/ms=240/steady/lin/P_m', 'lin', 400.0, 70.0, 'P_m', 61.3578),
    ('T6-4/b2=100/ms=240/steady/MMR/P_e', 'MMR', 400.0, 100.0, 'P_e', 31.2787),
    ('T6-4/b2=100/ms=240/steady/MMR/P_m', 'MMR', 400.0, 100.0, 'P_m', 53.3586),
    ('T6-4/b2=100/ms=240/steady/lin/P_e', 'lin', 400.0, 100.0, 'P_e', 33.9121),
    ('T6-4/b2=100/ms=240/steady/lin/P_m', 'lin', 400.0, 100.0, 'P_m', 63.5851),
    ('T6-4/b2=200/ms=240/steady/MMR/P_e', 'MMR', 400.0, 200.0, 'P_e', 32.7383),
    ('T6-4/b2=200/ms=240/steady/MMR/P_m', 'MMR', 400.0, 200.0, 'P_m', 49.9812),
    ('T6-4/b2=200/ms=240/steady/lin/P_e', 'lin', 400.0, 200.0, 'P_e', 26.7711),
    ('T6-4/b2=200/ms=240/steady/lin/P_m', 'lin', 400.0, 200.0, 'P_m', 50.1959),
]


@lru_cache(maxsize=None)
def powers(kind: str, c_e: float, b_2: float) -> tuple[float, float]:
    name = "quarter_car_mmr.yaml" if kind == "MMR" else "quarter_car_mmr_linear.yaml"
    r = rn.steady_state(rn.load_netlist(MODELS / name, {"c_e": c_e, "b_2": b_2}).network)
    assert r.steady_state_residual < 1e-9 and r.energy_balance_residual < 1e-9
    return r.mean_power("electrical"), r.mean_power("mechanical")


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_table_6_3_and_6_4_against_independent_values(case):
    _, kind, c_e, b_2, quantity, independent = case
    p_e, p_m = powers(kind, c_e, b_2)
    got = p_e if quantity == "P_e" else p_m
    assert got == pytest.approx(independent, rel=5e-6)


def test_start_from_rest_shares_the_road_impulse_by_momentum_then_overruns():
    """At t = 0 the road steps to v0 = X w. During the impulse the clutch that is driven forward
    locks the generator b_2 to the suspension stroke, so momentum balance on the body gives
    v_s = (b_1 + b_2) v0 / (m_s + b_1 + b_2); then the generator's torque would be negative and
    that clutch overruns at once (initial mode: both off)."""
    m_s, b_1, b_2, X, w = 240.0, 60.0, 70.0, 0.05, 2 * 3.141592653589793
    v0 = X * w
    v_s = (b_1 + b_2) * v0 / (m_s + b_1 + b_2)
    r = rn.simulate(rn.load_netlist(MODELS / "quarter_car_mmr.yaml", {"c_e": 50}).network, 0.05)
    assert r.trajectory.initial_modes == {"rectifier.forward": "off", "rectifier.backward": "off"}
    at0 = r.series(["body", "r", "generator.across"], [0.0])
    assert at0["r"][0] == pytest.approx(v0, rel=1e-12)
    assert at0["body"][0] == pytest.approx(v_s, rel=1e-12)
    assert abs(at0["generator.across"][0]) == pytest.approx(v0 - v_s, rel=1e-12)
    stored = 0.5 * m_s * v_s**2 + 0.5 * (b_1 + b_2) * (v0 - v_s) ** 2
    assert r.initial_jump_energy == pytest.approx(stored, rel=1e-12)
