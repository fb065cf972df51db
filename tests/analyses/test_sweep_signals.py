"""Signals and faults of a sweep (issue 20 item 5, and the scheduler handshake of item 4): each
case runs `regshock sweep` in a subprocess with a time cap.

- SIGTERM and SIGINT end it the same way: workers stopped, the finished rows kept in --out,
  one line, exit 143 / 130, and the same command again completes the file byte for byte.
- SIGKILL of the main process: its workers die with it (parent-death signal).
- A scheduler that accepts and never answers, or that is killed mid-study: one line, exit 1.
- --scheduler '' or a malformed address: a usage error (exit 2).

Workers are found by their parent's pid in /proc (Linux); a zombie is a dead process (PID 1 of
a container may not reap it).
"""
from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from helpers import ROOT

RIG = str(ROOT / "models" / "mmr_rig_velocity.yaml")
POINTS = 600                    # ~3 s of work on two workers: long enough to be stopped midway
linux = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="finds workers through /proc")


def _command(out: Path, *extra: str, points: int = POINTS) -> list[str]:
    return [sys.executable, "-m", "regshock_net", "sweep", RIG, "--grid", f"c_e=0.2:5:{points}",
            "--metric", "load.mean_power", "--out", str(out), *extra]


def _stat(pid: int) -> tuple[str, int] | None:
    """(state, parent pid) of a process, None when it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    state, ppid = text[text.rindex(")") + 2:].split()[:2]
    return state, int(ppid)


def _children(pid: int) -> list[int]:
    kids = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            st = _stat(int(entry))
            if st is not None and st[1] == pid and st[0] != "Z":
                kids.append(int(entry))
    return kids


def _alive(pid: int) -> bool:
    st = _stat(pid)
    return st is not None and st[0] != "Z"


def _gone_within(pids, seconds: float) -> list[int]:
    """The pids still alive after up to `seconds`."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and any(_alive(p) for p in pids):
        time.sleep(0.05)
    return [p for p in pids if _alive(p)]


def _rows_in(path: Path) -> int:
    try:
        return max(0, path.read_bytes().count(b"\n") - 1)
    except OSError:
        return 0


def _wait_for_rows(proc: subprocess.Popen, out: Path, rows: int = 1, seconds: float = 60) -> None:
    deadline = time.monotonic() + seconds
    while _rows_in(out) < rows:
        assert proc.poll() is None, f"the sweep ended before writing {rows} rows: {proc.communicate()}"
        assert time.monotonic() < deadline, "no row in time"
        time.sleep(0.02)


def _start(cmd, **kw) -> subprocess.Popen:
    return subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory) -> bytes:
    """The file of the same study run to the end without a stop."""
    out = tmp_path_factory.mktemp("whole") / "r.csv"
    done = subprocess.run(_command(out, "--workers", "2"), cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return out.read_bytes()


@linux
@pytest.mark.parametrize("signum, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_stops_the_workers_keeps_the_rows_and_a_rerun_completes_the_file(tmp_path, uninterrupted,
                                                                                    signum, code):
    out = tmp_path / "r.csv"
    cmd = _command(out, "--workers", "2")
    proc = _start(cmd)
    try:
        _wait_for_rows(proc, out)
        workers = _children(proc.pid)
        assert len(workers) == 2, workers
        proc.send_signal(signum)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == code, err
    line = _one_line(err)
    name = signal.Signals(signum).name
    assert f"interrupted by {name}" in line and "rerun the same command to resume" in line, line
    assert _gone_within(workers, 5) == []
    text = out.read_text()
    rows = text.splitlines()[1:]
    assert 1 <= len(rows) < POINTS and text.endswith("\n")
    assert all(r.endswith(",ok,") for r in rows), rows[-1]           # every kept row whole
    saved = int(line.split(f"interrupted by {name}; ")[1].split(" of ")[0])
    assert saved in (len(rows), len(rows) - 1), (saved, len(rows))   # the last one may land as it stops
    again = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert again.returncode == 0, again.stderr
    assert out.read_bytes() == uninterrupted


@linux
def test_workers_die_with_a_killed_main_process(tmp_path):
    out = tmp_path / "r.csv"
    proc = _start(_command(out, "--workers", "2"))
    try:
        _wait_for_rows(proc, out)
        workers = _children(proc.pid)
        assert len(workers) == 2, workers
        proc.kill()                                   # SIGKILL: no clean-up in the main process
        proc.communicate(timeout=10)
        assert _gone_within(workers, 5) == [], "workers outlived their parent"
    finally:
        proc.kill()
    assert _rows_in(out) >= 1


class _SilentScheduler:
    """A listening socket that accepts every connection and never answers."""

    def __init__(self):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(16)
        self.address = f"tcp://127.0.0.1:{self.sock.getsockname()[1]}"
        self.held: list[socket.socket] = []
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.held.append(conn)                    # holds it open, says nothing

    def close(self):
        for c in self.held:
            c.close()
        self.sock.close()


@pytest.mark.parametrize("timeout, flags", [pytest.param(2.0, ["--scheduler-timeout", "2"], id="2 s"),
                                            pytest.param(10.0, [], id="default 10 s", marks=pytest.mark.slow)])
def test_a_scheduler_that_never_answers_is_one_line_within_the_timeout(tmp_path, timeout, flags):
    pytest.importorskip("dask.distributed")
    silent = _SilentScheduler()
    try:
        start = time.monotonic()
        done = subprocess.run(_command(tmp_path / "r.csv", "--scheduler", silent.address, *flags, points=4),
                              cwd=ROOT, capture_output=True, text=True, timeout=timeout + 30)
        elapsed = time.monotonic() - start
    finally:
        silent.close()
    assert done.returncode == 1, done.stderr
    line = _one_line(done.stderr)
    assert f"the Dask scheduler at {silent.address} did not answer within {timeout:g} s" in line, line
    assert silent.held, "the sweep never connected"
    assert timeout <= elapsed < timeout + 15, elapsed
    assert not (tmp_path / "r.csv").exists()


@pytest.mark.parametrize("address", ["", "  ", "localhost", "tcp://", "tcp://host:0", "tcp://host:99999",
                                     "http://host:8786", "tcp://a b:1"])
def test_an_empty_or_malformed_scheduler_is_a_usage_error(tmp_path, address):
    done = subprocess.run(_command(tmp_path / "r.csv", "--scheduler", address, points=2), cwd=ROOT,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2, done.stderr
    assert "--scheduler" in _one_line(done.stderr) and "tcp://HOST:PORT" in done.stderr
    assert not (tmp_path / "r.csv").exists()


def test_the_scheduler_address_and_timeout_are_checked_in_python():
    from regshock_net.analyses.sweep import Execution, check_scheduler_address
    from regshock_net.core.errors import AnalysisError
    assert check_scheduler_address("tcp://10.0.0.2:8786") == "tcp://10.0.0.2:8786"
    assert check_scheduler_address("[::1]:8786") == "[::1]:8786"
    assert Execution("dask", scheduler="tcp://h:1").timeout == 10.0
    for bad in ("", "h", "tcp://h:0"):
        with pytest.raises(AnalysisError, match="tcp://HOST:PORT"):
            Execution("dask", scheduler=bad)
    for bad in (0, -1, float("nan"), float("inf"), 1e9, "10"):
        with pytest.raises(AnalysisError, match="scheduler timeout"):
            Execution("dask", scheduler="tcp://h:1", timeout=bad)


# --- a real scheduler killed mid-study ------------------------------------------------------

def _wait_for(predicate, seconds: float, what: str):
    deadline = time.monotonic() + seconds
    while not predicate():
        assert time.monotonic() < deadline, f"{what} did not start in {seconds} s"
        time.sleep(0.05)


@linux
@pytest.mark.slow                 # 8-11 s: a scheduler, a worker and the sweep start
def test_a_killed_dask_scheduler_is_one_line_and_the_rows_are_kept(tmp_path, uninterrupted):
    pytest.importorskip("dask.distributed")
    file, worker_log = tmp_path / "scheduler.json", tmp_path / "worker.log"
    scheduler = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                                  "--port", "0", "--no-dashboard", "--scheduler-file", str(file)],
                                 cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                 start_new_session=True)
    worker = sweep = None
    try:
        _wait_for(lambda: file.exists() and file.stat().st_size > 0, 30, "the scheduler")
        address = json.loads(file.read_text())["address"]
        with open(worker_log, "w") as log:
            worker = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads",
                                       "1", "--nworkers", "1", "--no-dashboard", "--death-timeout", "5"],
                                      cwd=ROOT, stdout=log, stderr=log, start_new_session=True)
        _wait_for(lambda: "Registered to" in worker_log.read_text(), 30, "the worker")
        out = tmp_path / "r.csv"
        sweep = _start(_command(out, "--scheduler", address, "--scheduler-timeout", "3"))
        _wait_for_rows(sweep, out)
        os.killpg(scheduler.pid, signal.SIGKILL)
        killed = time.monotonic()
        _, err = sweep.communicate(timeout=30)
        elapsed = time.monotonic() - killed
    finally:
        for p in (sweep, worker, scheduler):
            if p is not None and p.poll() is None:
                with_group = p is not sweep
                os.killpg(p.pid, signal.SIGKILL) if with_group else p.kill()
                p.wait(timeout=10)
    assert sweep.returncode == 1, err
    line = _one_line(err)
    assert f"the Dask scheduler at {address} stopped answering" in line, line
    assert "rows saved in" in line and "rerun the same command to resume" in line, line
    assert elapsed < 3 + 10, elapsed
    rows = out.read_text().splitlines()[1:]
    assert 1 <= len(rows) < POINTS and all(r.endswith(",ok,") for r in rows)
    again = subprocess.run(_command(out, "--workers", "2"), cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert again.returncode == 0, again.stderr
    assert out.read_bytes() == uninterrupted
