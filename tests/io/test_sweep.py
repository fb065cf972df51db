"""Parameter studies (issue 11): rows equal single runs whatever the executor, resumable files,
failing points, point generation and the command line."""
from __future__ import annotations

import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.analyses.sweep_points import latin_hypercube, linear_axis, grid
from regshock_net.core.errors import AnalysisError
from regshock_net.analyses.sweep import Execution, StudyMetrics, StudyPoints
from regshock_net.io.sweep_study import models_for, resumable_study, sweep

from helpers import ROOT, csv_rows
RIG = str(ROOT / "models" / "mmr_rig_velocity.yaml")
METRICS = ["load.mean_power", "rectifier.forward.on_fraction", "w_g.rms"]


def _single(overrides: dict) -> dict:
    """The same metrics from one ordinary run of the netlist loaded with --set values."""
    nl = rn.load_netlist(RIG, {k: repr(v) for k, v in overrides.items()})
    r = rn.steady_state(nl.network)
    return {"load.mean_power": r.mean_power("load"),
            "rectifier.forward.on_fraction": r.switch_summary()["rectifier.forward"]["on_fraction"],
            "w_g.rms": r.rms("w_g")}


def _rows(table) -> list[dict]:
    return table.to_dict("records") if hasattr(table, "to_dict") else \
        [dict(zip(table, vals)) for vals in zip(*table.values())]


@pytest.mark.parametrize("axis", [{"c_e": [0.5, 3.0]},            # an element value: one network
                                  {"W": [0.3, 1.1]}])              # a waveform field: reloaded per point
def test_sweep_rows_equal_single_runs(axis):
    rows = _rows(sweep(RIG, grid=axis, metrics=METRICS, executor="serial"))
    (name, values), = axis.items()
    assert [r[name] for r in rows] == values
    for r in rows:
        assert r["status"] == "ok" and r["error"] == ""
        single = _single({name: r[name]})
        for m in METRICS:
            assert r[m] == pytest.approx(single[m], rel=1e-12, abs=1e-15), m


def test_local_processes_give_the_serial_rows():
    grid_ = {"c_e": [0.5, 1.0, 2.0], "W": [0.55, 1.1]}
    serial = _rows(sweep(RIG, grid=grid_, metrics=METRICS, executor="serial"))
    local = _rows(sweep(RIG, grid=grid_, metrics=METRICS, executor="local", workers=2))
    assert local == serial


def test_dask_local_cluster_gives_the_serial_rows(tmp_path):
    pytest.importorskip("dask.distributed")
    code = (f"import regshock_net.io.sweep_study as s\n"
            f"if __name__ == '__main__':\n"
            f"    d = s.sweep({RIG!r}, grid={{'c_e': [0.5, 2.0]}}, metrics={METRICS!r}, executor='dask', workers=1)\n"
            f"    print(repr(d.to_dict('records')))\n")
    script = tmp_path / "dask_probe.py"          # a file: dask's worker processes import the main module
    script.write_text(code)
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert out.returncode == 0, out.stderr[-2000:]
    dask_rows = eval(out.stdout.strip().splitlines()[-1], {"nan": math.nan})   # our own repr of floats
    assert dask_rows == _rows(sweep(RIG, grid={"c_e": [0.5, 2.0]}, metrics=METRICS, executor="serial"))


def test_a_failing_point_gives_an_error_row_and_the_sweep_goes_on():
    rows = _rows(sweep(RIG, grid={"c_e": [1.0, -1.0, 2.0]}, metrics=["load.mean_power"], executor="serial"))
    assert [r["status"] for r in rows] == ["ok", "error", "ok"]
    assert "c" in rows[1]["error"] and "\n" not in rows[1]["error"]
    assert math.isnan(rows[1]["load.mean_power"])
    assert rows[2]["load.mean_power"] > rows[0]["load.mean_power"] > 0


def test_unknown_parameter_and_metric_are_refused_before_running():
    with pytest.raises(AnalysisError, match="no parameter 'c_x'"):
        sweep(RIG, grid={"c_x": [1.0]}, executor="serial")
    with pytest.raises(AnalysisError, match="unknown metric 'load.mean_pwr'"):
        sweep(RIG, grid={"c_e": [1.0]}, metrics=["load.mean_pwr"], executor="serial")


def test_resume_computes_only_missing_points_and_duplicates_nothing(tmp_path):
    out = tmp_path / "r.csv"
    points = StudyPoints(grid([linear_axis("c_e", 0.5, 2.0, 4)]))
    metrics, serial = StudyMetrics(["load.mean_power"]), Execution("serial")
    full = resumable_study(models_for(RIG), points, metrics, serial, out=out)
    complete = out.read_text()
    # an interrupted run: two rows finished, a third half written
    lines = complete.splitlines(keepends=True)
    out.write_text("".join(lines[:3]) + lines[3][:7])
    seen = []
    resumed = resumable_study(models_for(RIG), points, metrics, Execution("serial", progress=seen.append), out=out)
    assert [r["c_e"] for r in seen] == [points.points[2]["c_e"], points.points[3]["c_e"]]      # only the missing two
    assert out.read_text() == complete
    assert [r["load.mean_power"] for r in resumed] == [r["load.mean_power"] for r in full]


def test_a_results_file_of_another_study_is_not_overwritten(tmp_path):
    out = tmp_path / "r.csv"
    out.write_text("a,b\n1,2\n")
    with pytest.raises(rn.RegshockError, match="another study"):
        sweep(RIG, grid={"c_e": [1.0]}, executor="serial", out=out)
    assert out.read_text() == "a,b\n1,2\n"


def test_parquet_results_round_trip_and_resume(tmp_path):
    pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq
    out = tmp_path / "r.parquet"
    first = _rows(sweep(RIG, grid={"c_e": [0.5, 1.0]}, metrics=["load.mean_power"], executor="serial", out=out))
    seen = []
    both = _rows(sweep(RIG, grid={"c_e": [0.5, 1.0, 2.0]}, metrics=["load.mean_power"], executor="serial", out=out,
                       progress=seen.append))
    assert [r["c_e"] for r in seen] == [2.0]
    assert both[:2] == first
    assert pq.read_table(out).to_pylist() == both


def test_latin_hypercube_is_stratified_and_reproducible():
    pts = latin_hypercube({"a": (0.0, 1.0), "b": (10.0, 1000.0)}, 20, seed=3, log=["b"])
    a = np.array([p["a"] for p in pts])
    b = np.array([p["b"] for p in pts])
    assert sorted(np.floor(a * 20).astype(int)) == list(range(20))                 # one point per stratum
    assert sorted(np.floor(np.log10(b / 10) / 2 * 20).astype(int)) == list(range(20))
    assert pts == latin_hypercube({"a": (0.0, 1.0), "b": (10.0, 1000.0)}, 20, seed=3, log=["b"])


def test_log_grid_spacing():
    ax = linear_axis("J_g", 0.1, 10.0, 5, log=True)
    assert np.allclose(np.diff(np.log10(ax.values)), 0.5, rtol=1e-12)
    assert ax.values[0] == 0.1 and ax.values[-1] == pytest.approx(10.0, rel=1e-15)


def _cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "regshock_net", *args], capture_output=True, text=True,
                          cwd=kw.get("cwd", ROOT), timeout=300)


def test_cli_sweep_prints_csv_and_plots(tmp_path):
    png = tmp_path / "s.png"
    out = _cli("sweep", RIG, "--grid", "c_e=0.5,2", "--metric", "load.mean_power", "--workers", "1",
               "--plot", str(png))
    assert out.returncode == 0, out.stderr
    rows = list(csv.DictReader(out.stdout.splitlines()))
    assert [float(r["c_e"]) for r in rows] == [0.5, 2.0]
    assert float(rows[0]["load.mean_power"]) == pytest.approx(_single({"c_e": 0.5})["load.mean_power"], rel=1e-12)
    assert png.stat().st_size > 1000 and "2 points: 2 ok" in out.stderr


@pytest.mark.parametrize("args, code, message", [
    (["--grid", "c_e=1:2"], 2, "START:STOP:N"),
    (["--grid", "c_e=a,b"], 2, "not a number"),
    (["--grid", "c_e=1,2", "--list", "x.csv"], 2, "one way"),
    (["--random", "4"], 2, "--range"),
    (["--grid", "nope=1,2"], 1, "no parameter 'nope'"),
    (["--grid", "c_e=1,2", "--metric", "load.power_mean"], 1, "unknown metric"),
    (["--grid", "c_e=1,2", "--dask", "local", "--scheduler", "tcp://x:1"], 2, "not both"),
])
def test_cli_sweep_errors_are_one_line(args, code, message):
    out = _cli("sweep", RIG, *args)
    assert out.returncode == code, out.stderr
    assert message in out.stderr and len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr


def test_ctrl_c_leaves_a_valid_file_and_a_rerun_finishes_it(tmp_path):
    out = tmp_path / "r.csv"
    cmd = [sys.executable, "-m", "regshock_net", "sweep", RIG, "--grid", "c_e=0.2:5:40", "--metric",
           "load.mean_power", "--workers", "1", "--out", str(out)]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while time.time() < deadline and (not out.exists() or out.read_text().count("\n") < 4):
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "interrupted" in err and "rerun" in err      # 128 + SIGINT
    partial = csv_rows(out.read_text())
    assert 3 <= len(partial) < 40 and all(r["status"] == "ok" for r in partial)
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    rows = csv_rows(out.read_text())
    values = [float(r["c_e"]) for r in rows]
    assert values == list(np.linspace(0.2, 5, 40)) and len(set(values)) == 40


# --- which analysis a point runs: one rule for simulate and sweep (AnalysisRequest.resolve) -----

LINEAR = str(ROOT / "models" / "clamped_rig_linear.yaml")      # declares a transient: t_end 60 s, window from 59 s


def _linear_power(t_end: float, average_from: float | None) -> float:
    nl = rn.load_netlist(LINEAR, {"c_e": "2"})
    return rn.simulate(nl.network, t_end, average_from=average_from).mean_power("electrical")


@pytest.mark.parametrize("flags, t_end, average_from", [
    (["--analysis", "transient"], 60.0, 59.0),      # the netlist's transient, window and all
    (["--average-from", "50"], 60.0, 50.0),         # its t_end with another window
    (["--t-end", "30", "--average-from", "29"], 30.0, 29.0),
])
def test_a_sweep_runs_the_analysis_simulate_runs(flags, t_end, average_from):
    """Before, --analysis transient (or --average-from alone) refused a netlist that declares
    its t_end ("a transient sweep needs t_end")."""
    out = _cli("sweep", LINEAR, "--grid", "c_e=2", "--metric", "electrical.mean_power", "--workers", "1", *flags)
    assert out.returncode == 0, out.stderr
    row = next(csv.DictReader(out.stdout.splitlines()))
    assert float(row["electrical.mean_power"]) == pytest.approx(_linear_power(t_end, average_from), rel=1e-12)
    sim = _cli("simulate", LINEAR, "--set", "c_e=2", "--json", *[f for f in flags if f != "--analysis" and f != "transient"])
    assert sim.returncode == 0, sim.stderr
    doc = json.loads(sim.stdout)
    assert doc["t_end"] == t_end and doc["window"] == [average_from, t_end]
    assert doc["elements"]["electrical"]["mean_power"] == pytest.approx(float(row["electrical.mean_power"]), rel=1e-12)


def test_the_python_sweep_takes_the_netlist_transient_and_refuses_a_window_without_one():
    table = _rows(sweep(LINEAR, grid={"c_e": [2.0]}, analysis="transient", metrics=["electrical.mean_power"],
                        executor="serial"))
    assert table[0]["electrical.mean_power"] == pytest.approx(_linear_power(60.0, 59.0), rel=1e-12)
    # t_end= without analysis= is a transient (it used to be dropped: the netlist's analysis ran)
    table = _rows(sweep(LINEAR, grid={"c_e": [2.0]}, t_end=30.0, average_from=29.0,
                        metrics=["electrical.mean_power"], executor="serial"))
    assert table[0]["electrical.mean_power"] == pytest.approx(_linear_power(30.0, 29.0), rel=1e-12)
    with pytest.raises(AnalysisError, match=r"mmr_rig_velocity.yaml:\d+: average_from .* applies to a transient"):
        sweep(RIG, grid={"c_e": [2.0]}, average_from=1.0, executor="serial")
    with pytest.raises(AnalysisError, match="must be before t_end"):
        sweep(LINEAR, grid={"c_e": [2.0]}, analysis="transient", t_end=5.0, average_from=6.0, executor="serial")
