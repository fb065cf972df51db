"""The shipped vehicles (models/half_car_mmr.yaml, models/full_car_mmr.yaml) through the command
line: simulate (energy balance), comfort (a body point through the levers, the tyres' static
loads from gravity), sweep and fit, each once on a short run. The half car's levers are checked
against an independent property: with I_p = m_b a b (dynamic index 1) the body decouples, so
its front corner moves exactly as a quarter car of sprung mass m_b b / L on the same road."""
from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import regshock_net as rn
from helpers import MODELS, csv_rows
from regshock_net.cli import main
from regshock_net.io.netlist import load_netlist, loads_netlist

HALF, FULL = str(MODELS / "half_car_mmr.yaml"), str(MODELS / "full_car_mmr.yaml")
G = 9.81


def _json(capsys, *argv) -> dict:
    assert main(list(argv)) == 0
    return json.loads(capsys.readouterr().out)


def test_half_car_simulate_balances_energy(capsys):
    out = _json(capsys, "simulate", HALF, "--t-end", "1", "--json")
    assert out["energy_balance_residual"] < 1e-9
    assert {"rectifier_f.forward", "rectifier_r.backward", "bump_f", "rebound_r", "tyre_r"} <= set(out["switches"])
    assert out["initial_modes"]["tyre_f"] == "contact"


def test_full_car_simulate_has_eight_clutches_and_balances_energy(capsys):
    out = _json(capsys, "simulate", FULL, "--t-end", "0.4", "--json")
    assert out["energy_balance_residual"] < 1e-9
    clutches = [s for s in out["switches"] if s.startswith("rectifier_")]
    assert len(clutches) == 8
    assert sum(out["switches"][c]["events"] for c in clutches) > 0
    assert {f"tyre_{c}" for c in ("fl", "fr", "rl", "rr")} <= set(out["switches"])


def test_the_full_car_starts_from_rest_at_a_light_body(capsys):
    """A user's first command. At m_b = 600 kg, 2e-11 s in, the front left generator's speed is
    -2.8e-17 rad/s: the difference of its free and forced responses to the road (0.17 rad/s
    each), rounding. Read against its own size it was a reversal and the run stopped with "no
    consistent state"; read against the rounding of those terms it is zero, the next
    derivative decides, and the run goes on to the first real switch (46 us)."""
    out = _json(capsys, "simulate", FULL, "--t-end", "1e-4", "--set", "m_b=600", "--json")
    assert out["energy_balance_residual"] < 1e-9
    assert out["switches"]["rectifier_rl.backward"]["events"] >= 1


def test_comfort_reports_the_gravity_loads_at_a_body_point(capsys):
    nl = load_netlist(HALF)
    p = nl.parameters
    out = _json(capsys, "comfort", HALF, "--node", "body_f", "--element", "suspension_f", "--tyre", "tyre_f",
                "--stroke", "50 mm", "--t-end", "0.6", "--json")
    assert out["tyres"]["tyre_f"]["static_load"] == pytest.approx(p["m_b"] * G * p["b"] / (p["a"] + p["b"])
                                                                   + p["m_us"] * G, rel=1e-9)
    assert set(out["stops"]) >= {"bump_f", "rebound_f", "bump_r", "rebound_r"}
    assert out["accel_rms"] > 0


# 470 and 520 kg started from rest with the start impulse's rounding (1e-44 N s) deciding the
# jump mode, and no mode was found consistent (at t = 0, resp. at the first event)
@pytest.mark.parametrize("m_b, t_end", [(None, 1.0), (470.0, 0.3), (520.0, 0.3)])
def test_half_car_front_corner_is_the_decoupled_quarter_car(m_b, t_end):
    half = load_netlist(HALF, None if m_b is None else {"m_b": m_b})
    p = half.parameters
    text = (MODELS / "half_car_mmr.yaml").read_text()
    quarter = loads_netlist(_quarter_of(text, p["m_b"] * p["b"] / (p["a"] + p["b"])), path=HALF).network
    quarter.elements["road_f"].waveform = half.network.elements["road_f"].waveform
    t = np.linspace(0.0, t_end, 401)
    got = rn.simulate(half.network, t_end).series(["body_f.x", "wheel_f.x"], t)
    want = rn.simulate(quarter, t_end).series(["body_f.x", "wheel_f.x"], t)
    for q in got:
        scale = np.max(np.abs(want[q]))
        assert scale > 1e-4
        assert np.max(np.abs(got[q] - want[q])) <= 1e-8 * scale, q


def _quarter_of(text: str, sprung: float) -> str:
    """The half car's front corner alone, its body point a mass of `sprung` kg."""
    head, _, rest = text.partition("elements:\n")
    front = rest.split("  # --- rear corner ---")[0]
    head = head.split("road:")[0]
    lines = [ln for ln in front.splitlines() if "lever_f" not in ln and not ln.strip().startswith("- {name: body_mass")
             and "pitch_inertia" not in ln]
    lines = [ln.replace("nodes: [r_f, ground]}", "nodes: [r_f, ground], waveform: {shape: constant, value: 0}}")
             for ln in lines]
    return (head + "elements:\n" + "\n".join(lines) +
            f"\n  - {{name: corner_mass, type: mass, nodes: [body_f], m: {sprung!r}}}\n")


def test_half_car_sweep_moves_the_static_loads(tmp_path, capsys):
    out = tmp_path / "sweep.csv"
    assert main(["sweep", HALF, "--grid", "m_b=400,500", "--metric", "electrical_f.mean_power", "--t-end", "0.3",
                 "--workers", "1", "--out", str(out)]) == 0
    capsys.readouterr()
    rows = csv_rows(out.read_text())
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert float(rows[0]["electrical_f.mean_power"]) != float(rows[1]["electrical_f.mean_power"])


def _record(tmp_path, netlist: str, column: str, t_end: str, setting: str, step: int) -> str:
    full = tmp_path / "run.csv"
    assert main(["simulate", netlist, "--t-end", t_end, "--set", setting, "--out", str(full)]) == 0
    rows = list(csv.reader(full.open()))
    names = [h.split(" [")[0] for h in rows[0]]          # headers read 'name [unit]'
    keep = [names.index("t"), names.index(column)]
    rec = tmp_path / "record.csv"
    with rec.open("w", newline="") as fh:
        csv.writer(fh).writerows([r[i] for i in keep] for r in [rows[0], *rows[1::step]])
    return str(rec)


@pytest.mark.slow
def test_half_car_fit_recovers_the_generator_load(tmp_path, capsys):
    rec = _record(tmp_path, HALF, "body_f.x", "0.4", "c_e=500", 10)
    capsys.readouterr()
    out = _json(capsys, "fit", HALF, "--data", rec, "--params", "c_e", "--from-rest", "--json")
    assert out["parameters"]["c_e"]["value"] == pytest.approx(500.0, rel=1e-6)
    assert out["residual_rms"] < 1e-9


@pytest.mark.slow
def test_full_car_comfort_sweep_and_fit(tmp_path, capsys):
    p = load_netlist(FULL).parameters
    full = _json(capsys, "comfort", FULL, "--node", "body_fl", "--tyre", "tyre_rr", "--t-end", "0.1", "--json")
    assert full["tyres"]["tyre_rr"]["static_load"] == pytest.approx(
        p["m_b"] * G * p["a"] / (p["a"] + p["b"]) / 2 + p["m_us"] * G, rel=1e-9)
    out = tmp_path / "sweep.csv"
    assert main(["sweep", FULL, "--grid", "c_e=300,500", "--metric", "electrical_fl.mean_power", "--t-end", "0.1",
                 "--workers", "1", "--out", str(out)]) == 0
    rows = csv_rows(out.read_text())
    assert [r["status"] for r in rows] == ["ok", "ok"]
    rec = _record(tmp_path, FULL, "body_fl.x", "0.2", "c_e=500", 20)
    capsys.readouterr()
    fit = _json(capsys, "fit", FULL, "--data", rec, "--params", "c_e", "--from-rest", "--json")
    assert fit["parameters"]["c_e"]["value"] == pytest.approx(500.0, rel=1e-6)


def test_a_massless_seat_point_on_a_lever_moves_with_the_body():
    """A node reached only through a lever (nothing else attached) is a rigid point of the
    body: v_seat = v_body + 0.3 m w_pitch, its acceleration likewise (its modes once gave NaN)."""
    text = (MODELS / "half_car_mmr.yaml").read_text().replace(
        "\noutputs:", "\n  - {name: lever_s, type: lead_screw, nodes: [seat, body, pitch, ground], l: 2*pi*0.3}"
        "\noutputs:")
    net = loads_netlist(text, path=HALF).network
    t = np.linspace(0.01, 0.1, 50)
    s = rn.simulate(net, 0.1).series(["seat.a", "body.a", "pitch.a", "seat", "body", "pitch"], t)
    for q in ("", ".a"):
        scale = np.max(np.abs(s["seat" + q]))
        assert scale > 0
        assert np.max(np.abs(s["seat" + q] - s["body" + q] - 0.3 * s["pitch" + q])) <= 1e-12 * scale
