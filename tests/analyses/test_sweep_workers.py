"""Sweep workers (analyses/sweep_workers.py): a velocity-rig sweep's rows equal each point's own
steady_state, serial and on two worker processes; the guided chunks cover every point once in
order; progress counts every point once when rows come back a task at a time; and a worker is
set up once, with BLAS held to one thread and the hooks run."""
from __future__ import annotations

import gc
import math
import os
from pathlib import Path

import pytest

import regshock_net as rn
from regshock_net.analyses import sweep_workers
from regshock_net.analyses.sweep_workers import CHUNK, chunks, prepare_worker

RIG = str(Path(__file__).resolve().parents[2] / "models" / "mmr_rig_velocity.yaml")
GRID = {"c_e": [0.5, 3.0, 12.0], "J_g": [0.2, 1.21, 4.0]}


@pytest.fixture(scope="module")
def alone() -> dict[tuple[float, float], float]:
    """load.mean_power of each grid point by its own steady_state on a freshly loaded netlist."""
    out = {}
    for c_e in GRID["c_e"]:
        for J_g in GRID["J_g"]:
            nl = rn.load_netlist(RIG, {"c_e": c_e, "J_g": J_g})
            out[c_e, J_g] = rn.steady_state(nl.network).mean_power("load")
    return out


@pytest.mark.parametrize("executor", ["serial", "local"])
def test_a_sweep_gives_each_points_own_steady_state(alone, executor):
    table = rn.sweep(RIG, grid=GRID, metrics=["load.mean_power"], executor=executor, workers=2)
    rows = table.to_dict("records") if hasattr(table, "to_dict") else \
        [dict(zip(table, vals)) for vals in zip(*table.values())]
    assert [(r["c_e"], r["J_g"]) for r in rows] == list(alone)              # point order kept
    for r in rows:
        expected = alone[r["c_e"], r["J_g"]]
        assert r["status"] == "ok", r["error"]
        assert math.isclose(r["load.mean_power"], expected, rel_tol=1e-12, abs_tol=0.0), (r, expected)


@pytest.mark.parametrize("n, workers", [(1, 2), (7, 2), (200, 2), (10_000, 2), (333, 3)])
def test_chunks_cover_every_point_once_in_order_and_shrink_at_the_end(n, workers):
    points = [{"i": float(i)} for i in range(n)]
    tasks = chunks(points, workers)
    assert [p for t in tasks for p in t] == points
    sizes = [len(t) for t in tasks]
    assert all(1 <= s <= CHUNK for s in sizes)
    assert sizes == sorted(sizes, reverse=True)              # guided: never larger later
    if n >= 4 * CHUNK * workers:
        assert sizes[0] == CHUNK and sizes[-1] == 1          # long studies: full tasks, a small tail
        assert sum(sizes[-workers:]) <= CHUNK                # the last tasks finish together


def test_progress_counts_every_point_once_with_rows_coming_a_task_at_a_time():
    seen = []
    grid = {"c_e": [0.5 + 0.25 * k for k in range(40)]}        # 40 points: tasks of several points
    assert max(len(t) for t in chunks([{}] * 40, 2)) > 1
    table = rn.sweep(RIG, grid=grid, metrics=["load.mean_power"], executor="local", workers=2,
                     progress=seen.append)
    assert sorted(r["c_e"] for r in seen) == grid["c_e"]
    assert list(table["c_e"]) == grid["c_e"]


def test_a_worker_is_set_up_once_blas_single_threaded_and_hooks_run(monkeypatch):
    threadpoolctl = pytest.importorskip("threadpoolctl")
    calls = []
    monkeypatch.setattr(sweep_workers, "_WORKER", {})
    monkeypatch.setattr(sweep_workers, "WORKER_HOOKS", [lambda: calls.append(1)])
    for name in sweep_workers.BLAS_VARIABLES:
        monkeypatch.setenv(name, "4")
    try:
        prepare_worker()
        prepare_worker()
        assert calls == [1]
        blas = [lib for lib in threadpoolctl.threadpool_info() if lib["user_api"] == "blas"]
        assert blas and all(lib["num_threads"] == 1 for lib in blas)
        assert all(os.environ[name] == "1" for name in sweep_workers.BLAS_VARIABLES)
        assert gc.get_freeze_count() > 0
    finally:
        sweep_workers._WORKER["blas"].close()               # this test process gets its BLAS back
        gc.unfreeze()
