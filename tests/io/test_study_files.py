"""A study's file knows what it holds (issue 20 items 1 and 5): the provenance of a sweep's CSV
(sidecar FILE.meta.json) and Parquet (schema metadata), the resume rule (the same study only;
never mix, never delete), --overwrite, the lock of a second writer, and the faults of writing a
CSV (file size limit, full disk, read-only file): one line, every complete row kept, a rerun
resumes. Small grids of the velocity rig (~10 ms a point)."""
from __future__ import annotations

import contextlib
import csv
import errno
import json
import os
import resource
import shutil
import subprocess
import sys
import time

import pytest

import regshock_net as rn
from regshock_net.analyses.sweep import Execution, StudyMetrics, StudyPoints
from regshock_net.cli import main
from regshock_net.io.study_files import read_header, read_sidecar
from regshock_net.io.sweep_study import models_for, resumable_study, sweep

from helpers import ROOT, csv_rows

RIG = str(ROOT / "models" / "mmr_rig_velocity.yaml")
SPEC = str(ROOT / "models" / "design_spec_ch7.yaml")
BASE = ["sweep", RIG, "--metric", "load.mean_power", "--workers", "1"]


def _sweep(capsys, *args) -> tuple[int, str]:
    code = main([*BASE, *map(str, args)])
    return code, capsys.readouterr().err.strip()


def _rows(path) -> list[dict]:
    return csv_rows(open(path, newline="").read())


def _values(path, column="c_e") -> list[float]:
    return [float(r[column]) for r in _rows(path)]


def _one_line(err: str) -> None:
    assert len(err.splitlines()) == 1 and "Traceback" not in err and "internal error" not in err, err


def _counted(out, values, **kw) -> tuple[list[dict], list[float]]:
    """resumable_study of c_e = values into `out`; the rows and the points it computed."""
    seen = []
    rows = resumable_study(models_for(RIG, **kw), StudyPoints([{"c_e": v} for v in values]),
                           StudyMetrics(["load.mean_power"]), Execution("serial", progress=seen.append), out=out)
    return rows, [r["c_e"] for r in seen]


# --- provenance -----------------------------------------------------------------------------------

def test_the_csv_sidecar_records_what_the_file_holds(tmp_path, capsys):
    out = tmp_path / "r.csv"
    code, err = _sweep(capsys, "--grid", "c_e=1,2", "--set", "J_g=5", "--out", out)
    assert code == 0, err
    meta = read_sidecar(out)
    assert meta["kind"] == "sweep" and meta["swept"] == ["c_e"] and meta["metrics"] == ["load.mean_power"]
    assert meta["analysis"] == {"type": "steady_state", "t_end": None, "average_from": None, "periods": 1,
                                "points": 2001}
    import hashlib
    assert meta["netlist"]["sha256"] == hashlib.sha256(open(RIG, "rb").read()).hexdigest()
    assert meta["parameters"] == {"W": 0.55, "f": 1.0, "J_g": 5.0}       # the swept c_e left out
    assert meta["overrides"] == {"J_g": "5"} and meta["engine"] == rn.__version__
    assert not (tmp_path / "r.csv.lock").exists()                        # released and removed


def test_the_files_a_netlist_reads_are_hashed(tmp_path):
    folder = tmp_path / "m"
    folder.mkdir()
    (folder / "wave.csv").write_text("t,v\n0,0\n1,1\n")
    net = folder / "n.yaml"
    net.write_text("regshock: 1\nparameters: {c: 1 N*s/m}\nelements:\n"
                   "  - {name: src, type: velocity_source, nodes: [a, ground], waveform: {shape: table, file: wave.csv}}\n"
                   "  - {name: d, type: damper, nodes: [a, ground], c: c}\n"
                   "analyses: [{type: transient, t_end: 1}]\n")
    out = tmp_path / "r.csv"
    sweep(net, grid={"c": [1.0]}, metrics=["d.mean_power"], executor="serial", out=out)
    assert list(read_sidecar(out)["netlist"]["files"]) == ["wave.csv"]
    (folder / "wave.csv").write_text("t,v\n0,0\n1,2\n")
    with pytest.raises(rn.RegshockError, match="another version of the file wave.csv"):
        sweep(net, grid={"c": [1.0]}, metrics=["d.mean_power"], executor="serial", out=out)


def test_parquet_metadata_round_trip_and_refusal(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    out = tmp_path / "r.parquet"
    sweep(RIG, grid={"c_e": [1.0, 2.0]}, metrics=["load.mean_power"], executor="serial", out=out)
    meta = json.loads(pq.read_schema(out).metadata[b"regshock_study"])
    assert meta == {**meta, "kind": "sweep", "swept": ["c_e"], "engine": rn.__version__}
    assert not (tmp_path / "r.parquet.meta.json").exists()
    before = pq.read_table(out).to_pylist()
    with pytest.raises(rn.RegshockError, match="J_g = 1.21, not 5"):
        sweep(RIG, grid={"c_e": [1.0, 2.0]}, metrics=["load.mean_power"], executor="serial", out=out,
              overrides={"J_g": 5.0})
    assert pq.read_table(out).to_pylist() == before
    both = sweep(RIG, grid={"c_e": [1.0, 2.0, 3.0]}, metrics=["load.mean_power"], executor="serial", out=out)
    assert pq.read_table(out).to_pylist() == both.to_dict("records")
    assert json.loads(pq.read_schema(out).metadata[b"regshock_study"]) == meta


# --- the resume rule ------------------------------------------------------------------------------

def test_a_changed_set_is_refused_and_the_rows_are_intact(tmp_path, capsys):
    out = tmp_path / "r.csv"
    assert _sweep(capsys, "--grid", "c_e=1,2,3", "--out", out)[0] == 0
    before = out.read_bytes()
    code, err = _sweep(capsys, "--grid", "c_e=1,2,3", "--set", "J_g=5", "--out", out)
    assert code == 1 and "r.csv holds a study with J_g = 1.21, not 5 (--set J_g=5)" in err
    assert "--overwrite" in err and "another --out" in err
    _one_line(err)
    assert out.read_bytes() == before


@pytest.mark.parametrize("flags, says", [
    (["--analysis", "transient", "--t-end", "5"], "another analysis: steady_state, not transient t_end 5 s"),
    (["--metric", "w_g.rms"], "holds the metrics load.mean_power, not load.mean_power, w_g.rms"),
])
def test_a_changed_analysis_or_metric_is_refused(tmp_path, capsys, flags, says):
    out = tmp_path / "r.csv"
    assert _sweep(capsys, "--grid", "c_e=1,2", "--out", out)[0] == 0
    before = out.read_bytes()
    code, err = _sweep(capsys, "--grid", "c_e=1,2", *flags, "--out", out)
    assert code == 1 and says in err, err
    _one_line(err)
    assert out.read_bytes() == before


def test_a_transient_study_refuses_another_t_end(tmp_path, capsys):
    out = tmp_path / "r.csv"
    assert _sweep(capsys, "--grid", "c_e=1", "--t-end", "2", "--out", out)[0] == 0
    code, err = _sweep(capsys, "--grid", "c_e=1", "--t-end", "3", "--out", out)
    assert code == 1 and "transient t_end 2 s, not transient t_end 3 s" in err


def test_a_changed_netlist_is_refused(tmp_path):
    net = tmp_path / "rig.yaml"
    shutil.copy(RIG, net)
    out = tmp_path / "r.csv"
    sweep(net, grid={"c_e": [1.0]}, metrics=["load.mean_power"], executor="serial", out=out)
    net.write_text(net.read_text().replace("J_g: 1.21", "J_g: 1.5"))
    with pytest.raises(rn.RegshockError, match="another version of the netlist"):
        sweep(net, grid={"c_e": [1.0]}, metrics=["load.mean_power"], executor="serial", out=out)


def test_a_smaller_grid_keeps_every_row(tmp_path, capsys):
    out = tmp_path / "r.csv"
    assert _sweep(capsys, "--grid", "c_e=0.5:5:20", "--out", out)[0] == 0
    before = {r["c_e"]: r for r in _rows(out)}
    code, err = _sweep(capsys, "--grid", "c_e=0.5:5:2", "--out", out)
    assert code == 0 and "2 points: 2 ok" in err and "18 rows of other points" in err
    after = _rows(out)
    assert len(after) == 20 and {r["c_e"]: r for r in after} == before
    assert [r["c_e"] for r in after[:2]] == ["0.5", "5.0"]       # this study's points first, then the rest


def test_a_bigger_grid_computes_only_the_missing_points(tmp_path):
    out = tmp_path / "r.csv"
    _, computed = _counted(out, [1.0, 2.0])
    assert computed == [1.0, 2.0]
    rows, computed = _counted(out, [0.5, 1.0, 1.5, 2.0])
    assert computed == [0.5, 1.5]
    assert [r["c_e"] for r in rows] == [0.5, 1.0, 1.5, 2.0] == _values(out)
    _, computed = _counted(out, [0.5, 1.0, 1.5, 2.0])
    assert computed == []


def test_two_different_grids_into_one_file_lose_no_row(tmp_path, capsys):
    out = tmp_path / "r.csv"
    assert _sweep(capsys, "--grid", "c_e=0.5:5:6", "--out", out)[0] == 0
    assert _sweep(capsys, "--grid", "c_e=6:9:4", "--out", out)[0] == 0
    assert sorted(_values(out)) == sorted([0.5 + 0.9 * i for i in range(6)] + [6.0, 7.0, 8.0, 9.0])
    code, err = _sweep(capsys, "--grid", "W=0.5,1", "--out", out)          # another swept parameter
    assert code == 1 and "holds a study over c_e, not W" in err and len(_rows(out)) == 10


def test_a_file_without_provenance_is_refused(tmp_path, capsys):
    out = tmp_path / "r.csv"
    assert _sweep(capsys, "--grid", "c_e=1,2", "--out", out)[0] == 0
    os.unlink(f"{out}.meta.json")
    before = out.read_bytes()
    code, err = _sweep(capsys, "--grid", "c_e=1,2,3", "--out", out)
    assert code == 1 and "no provenance record" in err and "r.csv.meta.json is missing" in err
    assert out.read_bytes() == before


def test_overwrite_replaces_the_file_when_the_new_study_completes(tmp_path, capsys):
    out = tmp_path / "r.csv"
    assert _sweep(capsys, "--grid", "c_e=1,2,3", "--out", out)[0] == 0
    old = _rows(out)
    code, err = _sweep(capsys, "--grid", "c_e=1,2", "--set", "J_g=5", "--out", out, "--overwrite")
    assert code == 0, err
    new = _rows(out)
    assert [r["c_e"] for r in new] == ["1.0", "2.0"] and new[0]["load.mean_power"] != old[0]["load.mean_power"]
    assert read_sidecar(out)["parameters"]["J_g"] == 5.0
    assert sorted(os.listdir(tmp_path)) == ["r.csv", "r.csv.meta.json"]         # no temporary file left
    # the same again resumes: nothing computed
    _, computed = _counted(out, [1.0, 2.0], overrides={"J_g": "5"})
    assert computed == []


def test_an_interrupted_overwrite_leaves_the_old_file(tmp_path):
    out = tmp_path / "r.csv"
    _counted(out, [1.0, 2.0])
    before, meta = out.read_bytes(), read_sidecar(out)

    def stop(row):
        raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        sweep(RIG, grid={"c_e": [1.0, 2.0]}, metrics=["load.mean_power"], executor="serial", out=out,
              overrides={"J_g": 5.0}, overwrite=True, progress=stop)
    assert out.read_bytes() == before and read_sidecar(out) == meta


def test_a_valid_first_run_is_unchanged_bit_for_bit(tmp_path, capsys):
    out = tmp_path / "r.csv"
    assert _sweep(capsys, "--grid", "c_e=1,2,3", "--out", out)[0] == 0
    assert out.read_bytes() == (b"c_e [N m s/rad],load.mean_power [W],status,error\r\n1.0,0.2339402263113461,ok,\r\n"
                                  b"2.0,0.404102437145187,ok,\r\n3.0,0.5526126576658855,ok,\r\n")   # as before, with units


# --- the lock -------------------------------------------------------------------------------------

def test_a_second_writer_is_refused_and_a_dead_ones_lock_does_not_block(tmp_path, capsys):
    out = tmp_path / "r.csv"
    code = (f"import sys, time\nfrom regshock_net.io.sweep_study import sweep\n"
            f"def slow(row):\n    print('row', flush=True)\n    time.sleep(60)\n"
            f"sweep({RIG!r}, grid={{'c_e': [1.0, 2.0]}}, metrics=['load.mean_power'], executor='serial', "
            f"out={str(out)!r}, progress=slow)\n")
    first = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    try:
        assert first.stdout.readline().strip() == "row"           # it holds the lock, one row written
        code_, err = _sweep(capsys, "--grid", "c_e=1,2", "--out", out)
        assert code_ == 1 and f"{out} is being written by another sweep (process {first.pid})" in err
        _one_line(err)
        assert len(_rows(out)) == 1
    finally:
        first.kill()
        first.wait()
    assert (tmp_path / "r.csv.lock").exists()                     # left by the killed run
    code_, err = _sweep(capsys, "--grid", "c_e=1,2", "--out", out)
    assert code_ == 0 and _values(out) == [1.0, 2.0]
    assert not (tmp_path / "r.csv.lock").exists()


def test_the_lock_is_released_on_an_error(tmp_path):
    out = tmp_path / "r.csv"
    _counted(out, [1.0])
    with pytest.raises(rn.RegshockError):
        _counted(out, [1.0], overrides={"J_g": "5"})
    assert not (tmp_path / "r.csv.lock").exists()
    _counted(out, [1.0, 2.0])


# --- faults while writing -------------------------------------------------------------------------

def _cli(*args, fsize: int | None = None):
    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))
    return subprocess.run([sys.executable, "-m", "regshock_net", *map(str, args)], cwd=ROOT, capture_output=True,
                          text=True, timeout=300, preexec_fn=limit if fsize else None)


def test_a_file_size_limit_keeps_the_complete_rows_and_a_rerun_resumes(tmp_path):
    out = tmp_path / "r.csv"
    args = ("sweep", RIG, "--grid", "c_e=0.1:5:60", "--metric", "load.mean_power", "--workers", "1", "--out", out)
    failed = _cli(*args, fsize=1500)
    assert failed.returncode == 1 and "cannot write" in failed.stderr and "file-size limit (ulimit -f)" in failed.stderr
    assert "complete rows are kept" in failed.stderr and "rerun" in failed.stderr
    _one_line(failed.stderr.strip())
    assert out.read_bytes().endswith(b"\n")
    kept = _rows(out)
    assert 10 < len(kept) < 60 and all(r["status"] == "ok" for r in kept)
    assert f"its {len(kept)} complete rows" in failed.stderr
    done = _cli(*args)
    assert done.returncode == 0, done.stderr
    rows = _rows(out)
    assert len(rows) == 60 and rows[:len(kept)] == kept


def test_a_full_disk_is_one_line_and_keeps_the_rows(tmp_path, monkeypatch, capsys):
    out = tmp_path / "r.csv"
    _counted(out, [1.0, 2.0])
    real_write, writes = os.write, []

    def write(fd, data):                     # the disk fills up halfway through the 2nd new row
        if os.fstat(fd).st_ino == os.stat(out).st_ino:
            writes.append(len(data))
            if len(writes) == 2:
                real_write(fd, bytes(data)[:5])
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real_write(fd, data)
    monkeypatch.setattr(os, "write", write)
    code, err = _sweep(capsys, "--grid", "c_e=1,2,3,4,5", "--out", out)
    monkeypatch.undo()
    assert code == 1 and "no space left on the device" in err and "its 3 complete rows are kept" in err
    assert "free some space" in err
    _one_line(err)
    assert _values(out) == [1.0, 2.0, 3.0]
    _, computed = _counted(out, [1.0, 2.0, 3.0, 4.0, 5.0])
    assert computed == [4.0, 5.0]


def test_dev_full_is_one_line(tmp_path, capsys):
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    out = tmp_path / "r.csv"
    out.symlink_to("/dev/full")
    code, err = _sweep(capsys, "--grid", "c_e=1,2", "--out", out)
    assert code == 2 and "is not a regular file" in err           # refused before anything runs
    _one_line(err)


@contextlib.contextmanager
def _read_only(path):
    """`path` made read-only for this process: chmod, or for root the immutable attribute."""
    if os.geteuid() != 0:
        os.chmod(path, 0o444)
        yield
        os.chmod(path, 0o644)
        return
    if shutil.which("chattr") is None or subprocess.run(["chattr", "+i", str(path)]).returncode != 0:
        pytest.skip("root, and no immutable attribute here")
    try:
        yield
    finally:
        subprocess.run(["chattr", "-i", str(path)])


def test_a_read_only_results_file_is_one_line_before_computing(tmp_path, capsys):
    out = tmp_path / "r.csv"
    _counted(out, [1.0, 2.0])
    before = out.read_bytes()
    with _read_only(out):
        code, err = _sweep(capsys, "--grid", "c_e=1,2,3", "--out", out)
        assert code == 1 and "cannot add rows to" in err and "its 2 rows are unchanged" in err
        _one_line(err)
        code, err = _sweep(capsys, "--grid", "c_e=2,1", "--out", out)       # nothing to add: it is read
        assert code == 0 and "2 points: 2 ok" in err
    assert out.read_bytes() == before


# --- fit and design -------------------------------------------------------------------------------

def test_design_records_its_inputs_and_refuses_another_design_file(tmp_path, capsys):
    out = tmp_path / "d.yaml"
    assert main(["design", SPEC, "--verify", "0", "--out", str(out)]) == 0
    meta = read_header(out)
    assert meta["kind"] == "design" and meta["verify"] == 0 and meta["engine"] == rn.__version__
    assert rn.load_netlist(out).network.name == "thesis-ch7-passenger-car-design"
    assert main(["design", SPEC, "--verify", "0", "--out", str(out)]) == 0        # the same design again
    capsys.readouterr()
    before = out.read_bytes()
    assert main(["design", SPEC, "--verify", "1", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "d.yaml holds a design with verify 0, not 1" in err and "--overwrite" in err
    assert out.read_bytes() == before
    mine = tmp_path / "mine.yaml"
    shutil.copy(RIG, mine)
    assert main(["design", SPEC, "--verify", "0", "--out", str(mine)]) == 1
    assert "no provenance record" in capsys.readouterr().err and mine.read_text() == open(RIG).read()
    assert main(["design", SPEC, "--verify", "0", "--out", str(mine), "--overwrite"]) == 0
    assert read_header(mine)["kind"] == "design"


def test_fit_json_carries_its_provenance(tmp_path, capsys):
    record = tmp_path / "rec.csv"
    r = rn.steady_state(rn.load_netlist(RIG).network)
    with open(record, "w") as fh:
        fh.write("t,w_g\n")
        for t, w in zip(r.times[::40], r.series(["w_g"])["w_g"][::40]):
            fh.write(f"{float(t)!r},{float(w)!r}\n")
    assert main(["fit", RIG, "--data", str(record), "--params", "c_e", "--steady-state", "--json",
                 "--max-evaluations", "30"]) in (0, 1)
    doc = json.loads(capsys.readouterr().out)
    p = doc["provenance"]
    assert p["kind"] == "fit" and p["params"] == ["c_e"] and p["engine"] == rn.__version__
    import hashlib
    assert p["record"]["sha256"] == hashlib.sha256(record.read_bytes()).hexdigest()
