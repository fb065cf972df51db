"""Fits through switching cannot be confidently wrong (issue 20, item 7).

Thesis chapter 5's case: the MMR prototype on the rig (lead screw, MMR with J_in, the
generator's J_g and c_g unknown), a steady-state record of the actuator force and the
generator speed with 1 % noise. The force jumps each time a clutch engages, at an instant
that moves with J_g and c_g. From starts 40 % off in each direction, fitting the force alone
either lands with the truth inside its intervals or says it did not fit; never a converged
fit whose intervals exclude the truth.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.analyses.identification import fit
from regshock_net.analyses.identification_records import RecordError, noise_level
from regshock_net.io.records import write_record

NET = """regshock: 1
name: mmr-prototype-rig
parameters: {X: 10 mm, f: 1 Hz, lead: 25 mm, b_s: 38 kg, c_s: 435 N*s/m, f_c: 25 N,
             J_in: 2e-5 kg*m**2, J_g: 1.14e-4 kg*m**2, c_g: 1.43e-4 N*m*s/rad,
             k_e: 19.1 mV*s/rad, r_i: 1.63 ohm, R_L: 100 ohm}
elements:
  - {name: actuator, type: displacement_source, nodes: [x, ground],
     waveform: {shape: sine, amplitude: X, frequency: f}}
  - {name: load_cell, type: velocity_source, nodes: [cell, ground], waveform: {shape: constant, value: 0}}
  - {name: inertance, type: inerter, nodes: [x, cell], b: b_s}
  - {name: damping, type: damper, nodes: [x, cell], c: c_s}
  - {name: friction, type: coulomb_friction, nodes: [x, cell], f_c: f_c}
  - {name: screw, type: lead_screw, nodes: [x, cell, w_in, ground], l: lead}
  - {name: rectifier, type: mmr, nodes: [w_in, ground, w_g, ground], J_in: J_in}
  - {name: flywheel, type: inertia, nodes: [w_g], J: J_g}
  - {name: generator, type: dc_generator, nodes: [w_g, ground, p, ground], k: k_e, r_i: r_i, c_v: c_g}
  - {name: load, type: resistor, nodes: [p, ground], R: R_L}
analyses:
  - {type: steady_state}
"""
TRUTH = {"J_g": 1.14e-4, "c_g": 1.43e-4}
COLUMNS = ["actuator.flow", "w_g"]
SPP = 200                       # samples per period, two periods


@pytest.fixture(scope="module")
def clean():
    res = rn.steady_state(rn.loads_netlist(NET).network, points=2)
    t = (np.arange(2 * SPP) + 0.5) * res.period / SPP
    y = res.series(COLUMNS, np.mod(t, res.period))
    return {"t": t, **{q: np.asarray(y[q]) for q in COLUMNS}}


def noisy(clean, seed=1, level=0.01):
    rng = np.random.default_rng(seed)
    return {"t": clean["t"], **{q: clean[q] + level * np.max(np.abs(clean[q])) * rng.normal(size=clean["t"].size)
                                for q in COLUMNS}}


def started(factor):
    return rn.loads_netlist(NET, {k: v * factor for k, v in TRUTH.items()})


def inside_or_refused(res):
    """A fit's intervals hold the truth, or it is marked as no fit."""
    if not res.converged:
        assert res.status in ("poor fit", "not converged") and any("not a fit" in w for w in res.warnings)
        return False
    for name, value in TRUTH.items():
        lo, hi = res.parameters[name].ci95
        assert lo <= value <= hi, f"{name}: truth {value:.6g} outside [{lo:.6g}, {hi:.6g}] in a converged fit"
    return True


def test_the_force_jumps_at_engagement_and_the_speed_does_not(clean):
    """Why the comparison needs care: the force through an engaging clutch jumps; the speed
    (a store) is continuous."""
    steps = {q: np.max(np.abs(np.diff(clean[q]))) / np.median(np.abs(np.diff(clean[q]))) for q in COLUMNS}
    assert steps["actuator.flow"] > 20 and steps["w_g"] < 20


@pytest.mark.parametrize("factor", [0.6, 1.4])
def test_force_alone_from_40_percent_off_is_right_or_says_it_cannot(clean, factor):
    res = fit(started(factor), noisy(clean), ["J_g", "c_g"], quantities=["actuator.flow"])
    assert inside_or_refused(res)                     # here it fits: the cost is smooth through the instants
    assert res.weighted_residual_rms < res.goodness_limit
    assert res.units == {"actuator.flow": "N"}


def test_both_starts_land_on_the_same_minimum(clean):
    """The cost no longer has a step at every sample an engagement crosses, so starts on
    either side of the truth end at the same point."""
    a = fit(started(0.6), noisy(clean), ["J_g", "c_g"], quantities=["actuator.flow"])
    b = fit(started(1.4), noisy(clean), ["J_g", "c_g"], quantities=["actuator.flow"])
    for name in TRUTH:
        assert a.values[name] == pytest.approx(b.values[name], rel=0.5 * a.parameters[name].stderr / a.values[name])


def test_both_columns_recover_the_truth(clean):
    res = fit(started(0.6), noisy(clean), ["J_g", "c_g"])
    assert res.converged and inside_or_refused(res)
    assert res.units == {"actuator.flow": "N", "w_g": "rad/s"}
    doc = res.to_json()
    assert doc["residual_rms"] is None and doc["fit"] is True           # no RMS mixing N and rad/s
    assert set(doc["residuals"]) == set(COLUMNS) and doc["residuals"]["w_g"]["unit"] == "rad/s"
    with pytest.raises(AttributeError, match="different units"):
        res.residual_rms


def test_noiseless_record_gives_the_truth(clean):
    res = fit(started(0.6), clean, ["J_g", "c_g"], quantities=["actuator.flow"])
    assert res.converged
    for name, value in TRUTH.items():
        assert res.values[name] == pytest.approx(value, rel=1e-6)


def test_one_noise_estimator_for_every_column(clean):
    """The MAD of the 4th differences: 1 % noise is found within 15 % on both the jumping
    force and the smooth speed; their shapes barely count."""
    rec = noisy(clean)
    for q in COLUMNS:
        assert noise_level(rec[q]) == pytest.approx(0.01 * np.max(np.abs(clean[q])), rel=0.15)
        assert noise_level(clean[q]) < 1e-3 * np.max(np.abs(clean[q]))


def test_a_wrong_model_is_not_a_fit(clean):
    """A generator loss fixed 3x too high: the residual is far above the noise, so the
    result is marked as not a fit, with advice."""
    net = rn.loads_netlist(NET, {"c_g": 3 * TRUTH["c_g"]})
    res = fit(net, noisy(clean), ["J_g"], quantities=["actuator.flow"])
    assert not res.converged and res.status == "poor fit"
    assert res.weighted_residual_rms > res.goodness_limit
    assert any("more of the record's quantities (w_g)" in w and "linear fit" in w for w in res.warnings)


def test_the_evaluation_budget_is_not_a_fit(clean):
    res = fit(started(0.6), noisy(clean), ["J_g", "c_g"], quantities=["actuator.flow"], max_evaluations=1)
    assert not res.converged and res.status == "not converged"
    assert any("max_evaluations" in w for w in res.warnings)


@pytest.mark.parametrize("where", ["values", "times"])
def test_records_outside_the_float_range_are_refused(clean, where):
    rec = dict(noisy(clean))
    if where == "values":
        rec["actuator.flow"] = rec["actuator.flow"] * 1e300
    else:
        rec["t"] = rec["t"] * 1e300
    with pytest.raises(RecordError, match="outside the range a fit can square"):
        fit(started(0.6), rec, ["J_g", "c_g"], quantities=["actuator.flow"])


def test_duplicate_quantities_are_refused(clean):
    with pytest.raises(rn.AnalysisError, match="named twice"):
        fit(started(0.6), noisy(clean), ["J_g"], quantities=["actuator.flow", "actuator.flow"])


def _cli(capsys, *args):
    from regshock_net.cli import main
    capsys.readouterr()
    try:
        code = main(["fit", *map(str, args)])
    except SystemExit as exc:
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.slow
def test_cli_exit_codes_of_no_fit(tmp_path, capsys, clean):
    net = tmp_path / "mmr.yaml"
    net.write_text(NET)
    rec = noisy(clean)
    write_record(tmp_path / "rec.csv", rec["t"], {q: rec[q] for q in COLUMNS})
    big = tmp_path / "big.csv"
    write_record(big, rec["t"], {"actuator.flow": rec["actuator.flow"] * 1e300})
    base = [net, "--data", tmp_path / "rec.csv", "--params", "J_g,c_g", "--set", "J_g=0.684e-4",
            "--set", "c_g=0.858e-4"]
    code, out, err = _cli(capsys, *base, "--quantities", "actuator.flow", "--max-evaluations", "1", "--json")
    assert code == 1 and "not a fit" in err
    doc = json.loads(out)
    assert doc["fit"] is False and doc["status"] == "not converged" and doc["converged"] is False
    code, out, err = _cli(capsys, *base, "--quantities", "actuator.flow,actuator.flow")
    assert code == 2 and "named twice" in err and err.count("\n") == 1
    code, out, err = _cli(capsys, net, "--data", big, "--params", "J_g")
    assert code == 1 and "outside the range a fit can square" in err and err.count("\n") == 1
    code, out, err = _cli(capsys, *base, "--quantities", "actuator.flow")
    assert code == 0, err
    assert "residual rms actuator.flow:" in out and " N (noise" in out and "MAD of its 4th differences" in out
