"""95 % intervals of a road-driven run (issue 23 item 4, analyses/road_statistics.py).

The phase variance formula is checked by Monte Carlo over random phases; a run's window mean
against the phasor sum with its own phases; the coverage of the interval over 40 seeds of the
Table 6-1 car against the spectral value of random_response (its own adaptive quadrature of
the PSD); and the command's JSON and text."""
from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.analyses.random_response import _linear_analysis, _responses, random_response, road_convergence
from regshock_net.analyses.road_statistics import (BATCHES, _window_factor, phase_variance, road_source,
                                                   road_statistics)
from regshock_net.cli import main

from helpers import MODELS

SEEDS = range(40)


def car_on_road(seed: int, n: int = 200, t_end: float = 110.0, model: str = "quarter_car_2dof.yaml",
                average_from: float = 10.0) -> str:
    """The Table 6-1 car (with its inerter) on a class C road at 20 m/s, averaged from 10 s."""
    text = (MODELS / model).read_text()
    text = text.replace("waveform: {shape: sine, amplitude: X, frequency: f}}", "}")
    text = text.replace("elements:", f"road: {{class: C, speed: 20, seed: {seed}, source: road, n_frequencies: {n}}}"
                                     f"\nelements:", 1)
    head, _, _ = text.partition("analyses:")
    return head + f"analyses:\n  - {{type: transient, t_end: {t_end} s, average_from: {average_from} s}}\n"


def _phasors(network, element: str):
    fa = _linear_analysis(network, None, {})
    branches, _ = _responses(fa, "road", [])
    road = road_source(rn.Model(network)).waveform
    sines, _ = road.terms()
    omega = np.array([s.omega for s in sines])
    amp = np.array([s.amplitude for s in sines])
    phase = np.array([s.phase for s in sines])
    _, _, h_u, h_f = next(b for b in branches if b[1] == element)
    f = omega / (2 * np.pi)
    return amp * h_f.evaluate(f), amp * h_u.evaluate(f), omega, phase


def _window_mean(F, U, omega, theta, t0, t1) -> float:
    """The window mean of f u for the phases theta, summed term by term (no variance algebra)."""
    e = np.exp(1j * theta)
    M1 = 0.5 * F[:, None] * np.conj(U)[None, :] * _window_factor(omega[:, None] - omega[None, :], t0, t1)
    M2 = 0.5 * F[:, None] * U[None, :] * _window_factor(omega[:, None] + omega[None, :], t0, t1)
    return float(np.real(e @ M1 @ np.conj(e)) + np.real(e @ M2 @ e))


def test_the_phase_variance_is_the_scatter_over_random_phases():
    net = rn.loads_netlist(car_on_road(3, n=60)).network
    F, U, omega, _ = _phasors(net, "damper")
    rng = np.random.default_rng(7)
    means = np.array([_window_mean(F, U, omega, rng.uniform(0, 2 * np.pi, omega.size), 10.0, 60.0)
                      for _ in range(4000)])
    sigma = math.sqrt(phase_variance(F, U, omega, 10.0, 60.0))
    assert means.std(ddof=1) == pytest.approx(sigma, rel=0.05)          # 4000 samples: ~1.1 % scatter
    assert means.mean() == pytest.approx(0.5 * np.sum(np.real(F * np.conj(U))), abs=4 * sigma / math.sqrt(4000))


def test_a_runs_window_mean_is_the_phasor_sum_of_its_own_phases():
    net = rn.loads_netlist(car_on_road(3, n=100, t_end=80.0)).network
    run = rn.simulate(net, 80.0, average_from=40.0)            # the start-up transient has died out
    F, U, omega, phase = _phasors(net, "damper")
    predicted = _window_mean(F, U, omega, phase - np.pi / 2, 40.0, 80.0)       # a sine is cos(. - pi/2)
    assert run.mean_power("damper") == pytest.approx(predicted, rel=1e-6)


@pytest.mark.slow
def test_the_interval_covers_the_spectral_value_over_40_seeds(capsys):
    spectral = random_response(rn.loads_netlist(car_on_road(0)).network, "road").mean_power["damper"]
    covered, widths = 0, []
    for seed in SEEDS:
        run = rn.simulate(rn.loads_netlist(car_on_road(seed)).network, 110.0, average_from=10.0)
        lo, hi = road_statistics(run, quantities=[]).mean_power["damper"]
        covered += lo <= spectral <= hi
        widths.append(hi - lo)
    n, p = len(SEEDS), covered / len(SEEDS)
    margin = 1.96 * math.sqrt(0.95 * 0.05 / n)       # binomial 95 % margin of a true 95 % coverage
    with capsys.disabled():
        print(f"\ncoverage of {spectral:.4f} W over {n} seeds: {covered}/{n} = {100 * p:.0f} % "
              f"(95 % +- {100 * margin:.1f} %); mean interval width {np.mean(widths):.1f} W")
    assert 0.90 <= p <= 1.0


def _batch_mean_and_error(run, element: str, t0: float, t1: float) -> tuple[float, float]:
    edges = np.linspace(t0, t1, BATCHES + 1)
    energies = [run.trajectory.window(a, b).energy[element] / (b - a) for a, b in zip(edges[:-1], edges[1:])]
    return float(np.mean(energies)), float(np.std(energies, ddof=1) / math.sqrt(BATCHES))


HALF_WAVE = """regshock: 1
name: half-wave-harvester
parameters: {{k_t: 160 kN/m, m: 36 kg, k_m: 40 V*s/m, R: 10 ohm}}
road: {{class: C, speed: 20 m/s, seed: 2, source: road, n_frequencies: {n}}}
elements:
  - {{name: road, type: displacement_source, nodes: [r, ground]}}
  - {{name: tyre, type: spring, nodes: [r, wheel], k: k_t}}
  - {{name: wheel_mass, type: mass, nodes: [wheel], m: m}}
  - {{name: machine, type: linear_machine, nodes: [wheel, ground, e, ground], k: k_m}}
  - {{name: rectifier, type: diode, nodes: [e, out]}}
  - {{name: load, type: resistor, nodes: [out, ground], R: R}}
"""


def test_a_switching_network_gets_batch_means_and_the_quadrature_of_a_second_run():
    """A wheel on a half-wave rectified harvester (a diode, about 20 events a second) on a road
    of 8 sines. The quadrature term: the run on N/2 sines is the netlist a user writes with
    n_frequencies N/2 (same seed, class, speed, adaptive peaks), simulated apart; q is the part
    of the difference of the two window means that their batch errors do not explain."""
    run = rn.simulate(rn.loads_netlist(HALF_WAVE.format(n=8)).network, 20.0, average_from=4.0)
    stats = road_statistics(run)
    assert stats.method == "batch means"
    mean, se = _batch_mean_and_error(run, "load", 4.0, 20.0)
    lo, hi = stats.mean_power["load"]
    assert 0.5 * (lo + hi) == pytest.approx(mean, rel=1e-9)
    half = rn.simulate(rn.loads_netlist(HALF_WAVE.format(n=4)).network, 20.0, average_from=4.0)
    half_mean, half_se = _batch_mean_and_error(half, "load", 4.0, 20.0)
    t95 = 2.2621571627
    q = max(0.0, abs(mean - half_mean) - t95 * math.hypot(se, half_se))
    assert q > 4 * se                         # 8 sines against 4: the quadrature error dominates here
    assert stats.quadrature["load"] == pytest.approx(q, rel=1e-9)
    assert 0.5 * (hi - lo) == pytest.approx(t95 * se + q, rel=1e-9)
    assert stats.convergence["load.mean_power"] == pytest.approx([mean, half_mean], rel=1e-9)
    assert road_statistics(run, quadrature=False).quadrature["load"] is None


def test_comfort_on_a_switching_network_adds_the_quadrature_term_too(monkeypatch):
    """Comfort's weighted RMS on the harvester: batch means plus the quadrature term of the run
    on N/2 sines (the netlist of 4 sines, simulated apart), from the weighted mean squares of
    both runs. A short window: the filter's Van Loan integrals per batch and mode are the cost;
    the batch errors computed inside are recorded, not computed twice."""
    from regshock_net.analyses import road_statistics as rs
    from regshock_net.analyses.comfort import weighted_rms
    errors = []
    original = rs._weighted_batch_error
    monkeypatch.setattr(rs, "_weighted_batch_error", lambda *a: errors.append(original(*a)) or errors[-1])
    run = rn.simulate(rn.loads_netlist(HALF_WAVE.format(n=8)).network, 3.0, average_from=0.5)
    half = rn.simulate(rn.loads_netlist(HALF_WAVE.format(n=4)).network, 3.0, average_from=0.5)
    lo, hi = rs.weighted_intervals(run, "wheel", ("Wk",))["Wk"]
    se, half_se = errors
    ms, ms_half = weighted_rms(run, "wheel", "Wk") ** 2, weighted_rms(half, "wheel", "Wk") ** 2   # half: the 4-sine netlist
    t95 = 2.2621571627
    h = t95 * se + max(0.0, abs(ms - ms_half) - t95 * math.hypot(se, half_se))
    assert [lo, hi] == pytest.approx([math.sqrt(max(ms - h, 0.0)), math.sqrt(ms + h)], rel=1e-9)


def test_no_road_no_intervals():
    assert road_statistics(rn.simulate(rn.load_netlist(MODELS / "quarter_car_2dof.yaml").network, 1.0)) is None


def test_simulate_prints_the_intervals(tmp_path, capsys):
    path = tmp_path / "car.yaml"
    path.write_text(car_on_road(3, n=100))
    assert main(["simulate", str(path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    lo, hi = doc["elements"]["damper"]["mean_power_ci95"]
    assert lo < doc["elements"]["damper"]["mean_power"] < hi
    lo, hi = doc["nodes"]["body"]["rms_ci95"]
    assert lo < doc["nodes"]["body"]["rms"] < hi
    assert doc["road"]["method"] == "random phases" and doc["road"]["n_frequencies"] == 100
    assert "damper.mean_power" in doc["road"]["convergence"] and doc["road"]["advice"]
    figure = tmp_path / "run.svg"
    assert main(["simulate", str(path), "--plot", str(figure)]) == 0
    text = capsys.readouterr().out
    assert "95 % interval (road)" in text and "±" in text and "too short for this road" in text
    full, half = doc["road"]["convergence"]["damper.mean_power"]
    assert "convergence (100 against 50 sines, long-run values): road " in text
    assert f"damper {full:.4g} / {half:.4g} W" in text
    # the figure: one panel per quantity kind (velocity, displacement, power) and the convergence panel
    svg = figure.read_text()
    assert len(re.findall(r'<g id="axes_\d+">', svg)) == 4 and "convergence and 95 % intervals" in svg


def test_a_sweep_of_road_runs_carries_the_interval_columns(tmp_path, capsys):
    import pandas as pd
    path = tmp_path / "car.yaml"
    path.write_text(car_on_road(3, n=60, t_end=40.0))
    out = tmp_path / "s.parquet"
    assert main(["sweep", str(path), "--grid", "c=800,1000", "--metric", "damper.mean_power", "--metric", "body.rms",
                 "--metric", "body.a.peak", "--workers", "1", "--out", str(out), "--plot", str(tmp_path / "s.png")]) == 0
    table = pd.read_parquet(out)
    assert list(table.columns) == ["c", "damper.mean_power", "damper.mean_power_ci95_lo", "damper.mean_power_ci95_hi",
                                   "damper.mean_power_convergence", "body.rms", "body.rms_ci95_lo", "body.rms_ci95_hi",
                                   "body.rms_convergence", "body.a.peak", "status", "error"]
    base = rn.loads_netlist(path.read_text()).network     # the road's sines are placed once, at load
    for row in table.itertuples(index=False):
        run = rn.simulate(rn.Model(base, {"c": row.c}), 40.0, average_from=10.0)
        stats = road_statistics(run, ["body"])
        assert [row[2], row[3]] == pytest.approx(stats.mean_power["damper"], rel=1e-12)
        assert [row[6], row[7]] == pytest.approx(stats.rms["body"], rel=1e-12)
        # the convergence figure: long-run values from N and N/2 sines, as random-response prints them
        conv = road_convergence(base, ["damper.mean_power", "body.rms"], overrides={"c": row.c})["metrics"]
        for column, name in ((4, "damper.mean_power"), (8, "body.rms")):
            assert row[column] == pytest.approx(conv[name]["value"] - conv[name]["half"], rel=1e-9)
    assert main(["sweep", str(path), "--grid", "c=800,1000", "--metric", "damper.mean_power", "--metric", "body.rms",
                 "--metric", "body.a.peak", "--workers", "1", "--out", str(out)]) == 0      # resumes: same study
    assert "2 points: 2 ok" in capsys.readouterr().err
    import pyarrow.parquet as pq
    assert pq.read_schema(out).field("damper.mean_power_ci95_hi").metadata == {b"unit": b"W"}


def test_comfort_weighted_rms_gets_an_interval(capsys, tmp_path):
    from regshock_net.analyses.comfort import weighted_rms
    from regshock_net.analyses.random_response import road_for
    from regshock_net.analyses.road_statistics import _weighted_phasors, weighted_intervals
    path = tmp_path / "car.yaml"
    path.write_text(car_on_road(3, n=200))
    net = rn.load_netlist(path).network
    run = rn.simulate(net, 110.0, average_from=10.0)
    intervals = weighted_intervals(run, "body")
    fine = road_for(net, "C", 20.0, source="road", n_frequencies=4000)          # the PSD's long-run value
    el = road_source(run.model)
    for name in ("Wk", "Wd"):
        lo, hi = intervals[name]
        assert lo < weighted_rms(run, "body", name) < hi
        Y, _ = _weighted_phasors(run, el, "body", name, fine)
        spectral = math.sqrt(0.5 * float(np.sum(np.abs(Y) ** 2)))
        assert lo < spectral < hi, (name, lo, spectral, hi)
    assert main(["comfort", str(path), "--node", "body", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["wk_rms_ci95"] == pytest.approx(intervals["Wk"], rel=1e-12)


def test_the_roads_page_example_is_what_the_command_prints(tmp_path, capsys):
    """docs/roads.md's interval example (400 adaptive sines, seed 3, window [10, 110] s): its
    rows are the command's rows, its advice the command's (the page wraps it), its sigma the run's."""
    from helpers import ROOT
    page = (ROOT / "docs" / "roads.md").read_text()
    block = page.split("## Intervals on a road-driven run", 1)[1].split("```\n", 2)[1]
    path = tmp_path / "car.yaml"
    path.write_text(car_on_road(3, n=400))
    assert main(["simulate", str(path)]) == 0
    printed = capsys.readouterr().out.splitlines()
    lines = block.splitlines()
    advice = " ".join(line.strip() for line in lines if not line.startswith(("quarter", "  element", "  damper",
                                                                              "  ...")))
    assert "  advice: " + advice.removeprefix("advice: ") in printed
    for line in lines[:3]:                              # the title, the header and the damper's row
        assert line in printed, line
    run = rn.simulate(rn.load_netlist(path).network, 110.0, average_from=10.0)
    assert f"sigma = {road_statistics(run, []).sigma['damper']:.3g} W for the 100 s window" in page


HELD_OUT = range(40, 50)            # seeds the coverage test above never saw


def test_held_out_roads_read_back_from_the_study_file(tmp_path, capsys):
    """The held-out check: a sweep over 10 road seeds it was not developed on (the seed is a
    parameter, so each point is its own road) writes a Parquet file; read back with pandas, its
    interval columns hold the spectral value of random_response in at least 8 of 10 rows (for a
    true 95 % interval P(at most 7 of 10) = 1.2 %, the criterion fixed before the run)."""
    import pandas as pd
    text = car_on_road(0, n=100, t_end=60.0).replace("seed: 0", "seed: S").replace("parameters:", "parameters:\n  S: 0")
    path = tmp_path / "car.yaml"
    path.write_text(text)
    out = tmp_path / "held.parquet"
    assert main(["sweep", str(path), "--grid", "S=" + ",".join(map(str, HELD_OUT)), "--metric", "damper.mean_power",
                 "--workers", "1", "--out", str(out)]) == 0
    capsys.readouterr()
    table = pd.read_parquet(out)
    assert sorted(table["S"]) == list(HELD_OUT) and (table["status"] == "ok").all()
    assert len(set(table["damper.mean_power"])) == len(HELD_OUT)                # ten different roads
    spectral = random_response(rn.loads_netlist(text).network, "road").mean_power["damper"]
    covered = int(((table["damper.mean_power_ci95_lo"] <= spectral) & (spectral <= table["damper.mean_power_ci95_hi"])).sum())
    with capsys.disabled():
        print(f"\nheld-out seeds {HELD_OUT.start}-{HELD_OUT.stop - 1}: {covered}/{len(HELD_OUT)} intervals hold "
              f"{spectral:.4f} W")
    assert covered >= 8


def test_a_road_on_several_sources_gets_no_switching_quadrature():
    """The half car's road is two delayed copies (front, rear): with_n_frequencies would lose the
    delay, so no second run is made and q is None (the full car's simulate once failed there)."""
    from regshock_net.analyses.road_statistics import single_road
    assert single_road(rn.Model(rn.loads_netlist(HALF_WAVE.format(n=8)).network))
    assert not single_road(rn.Model(rn.load_netlist(MODELS / "half_car_mmr.yaml").network))


def test_a_linear_network_on_a_road_of_two_sources_gets_batch_means():
    """The exact random-phase form reads one source's transfer functions: a linear network on
    two delayed wheel paths must not get it (each path a mass on a spring and damper)."""
    from regshock_net.analyses.road_statistics import road_statistics
    text = ("regshock: 1\nname: two-paths\n"
            "road: {class: C, speed: 20 m/s, seed: 4, n_frequencies: 20, sources: {r1: 0 m, r2: 2.5 m}}\n"
            "elements:\n"
            "  - {name: r1, type: displacement_source, nodes: [a, ground]}\n"
            "  - {name: r2, type: displacement_source, nodes: [b, ground]}\n"
            "  - {name: k1, type: spring, nodes: [a, m1], k: 160000}\n"
            "  - {name: c1, type: damper, nodes: [a, m1], c: 500}\n"
            "  - {name: m1, type: mass, nodes: [m1], m: 240}\n"
            "  - {name: k2, type: spring, nodes: [b, m2], k: 160000}\n"
            "  - {name: c2, type: damper, nodes: [b, m2], c: 500}\n"
            "  - {name: m2, type: mass, nodes: [m2], m: 240}\n")
    net = rn.loads_netlist(text).network
    stats = road_statistics(rn.simulate(net, 4.0, average_from=1.0))
    assert stats.method == "batch means"
    for name in ("c1", "c2"):
        lo, hi = stats.mean_power[name]
        assert lo < hi and np.isfinite(lo)
