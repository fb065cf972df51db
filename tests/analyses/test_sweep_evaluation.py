"""Parameter studies' analysis layer (analyses/sweep.py): which analysis a point runs
(AnalysisRequest.resolve, the rule written out by hand case by case), the row of one point
(evaluate_point) on a damped mass whose mean damper power is a closed form, error rows, and the
executors giving the same rows."""
from __future__ import annotations

import math
import os
from types import SimpleNamespace

import pytest
import sympy as sp

import regshock_net as rn
from regshock_net.analyses.sweep import (AnalysisRequest, AnalysisSpec, Execution, NetworkModels, StudyMetrics,
                                         StudyPoints, default_workers, evaluate_point, run_study)
from regshock_net.components import Damper, ForceSource, Mass
from regshock_net.core.errors import AnalysisError, ParameterError

F0, FREQ, M = 2.0, 1.5, 3.0
W = 2 * math.pi * FREQ


def declared(type_, t_end=None, average_from=None, periods=None, points=None):
    """A netlist's first analysis, as resolve reads it."""
    return SimpleNamespace(type=type_, t_end=t_end, average_from=average_from, periods=periods, points=points)


# --- which analysis: the rule, case by case ------------------------------------------------------

@pytest.mark.parametrize("request_, netlist, periodic, expected", [
    # nothing asked, nothing declared: a steady state for periodic inputs
    ({}, None, True, AnalysisSpec("steady_state", periods=1, points=2001)),
    # a t_end alone means a transient, without a window
    ({"t_end": 4.0}, None, True, AnalysisSpec("transient", 4.0, None)),
    ({"t_end": 4.0, "average_from": 3.0}, None, False, AnalysisSpec("transient", 4.0, 3.0)),
    # the netlist's transient, with its window and points
    ({}, declared("transient", 60.0, 59.0, points=501), True, AnalysisSpec("transient", 60.0, 59.0, points=501)),
    # a new t_end drops the declared window; a new window keeps the declared t_end
    ({"t_end": 30.0}, declared("transient", 60.0, 59.0), True, AnalysisSpec("transient", 30.0, None)),
    ({"average_from": 50.0}, declared("transient", 60.0, 59.0), True, AnalysisSpec("transient", 60.0, 50.0)),
    # the netlist's steady state with its periods; asked for explicitly over a declared transient
    ({}, declared("steady_state", periods=3), True, AnalysisSpec("steady_state", periods=3)),
    ({"type": "steady_state"}, declared("transient", 60.0, 59.0), True, AnalysisSpec("steady_state", periods=1)),
])
def test_resolve_follows_the_rule(request_, netlist, periodic, expected):
    assert AnalysisRequest(**request_).resolve(netlist, periodic) == expected


@pytest.mark.parametrize("request_, netlist, periodic, words", [
    ({}, None, False, ["--t-end", "not periodic"]),                      # a transient without an end
    ({"type": "transient"}, declared("steady_state"), True, ["--t-end"]),
    ({"t_end": 5.0, "type": "steady_state"}, None, True, ["t_end", "steady state"]),
    ({"average_from": 1.0, "type": "steady_state"}, None, True, ["average_from", "--t-end"]),
    ({"t_end": 5.0, "average_from": 5.0}, None, True, ["average_from 5 s", "before t_end 5 s"]),
    ({"type": "harmonic"}, None, True, ["steady_state, transient", "'harmonic'"]),
])
def test_resolve_refuses_what_cannot_run(request_, netlist, periodic, words):
    with pytest.raises(AnalysisError) as info:
        AnalysisRequest(**request_).resolve(netlist, periodic)
    for w in words:
        assert w in str(info.value)


def test_an_analysis_spec_checks_itself():
    with pytest.raises(AnalysisError, match="one of steady_state, transient"):
        AnalysisSpec("frequency")
    for t_end in (None, 0.0, -1.0):
        with pytest.raises(AnalysisError, match="t_end > 0"):
            AnalysisSpec("transient", t_end)


# --- one point: a damped mass under a sine force ---------------------------------------------------

def damped_mass() -> rn.Network:
    """F0 sin(w t) on a mass M with a damper c to ground: V = F0 / (c + j w M), so the damper's
    mean power is c |V|^2 / 2 = c F0^2 / (2 (c^2 + (w M)^2))."""
    return rn.Network("damped-mass").add(
        ForceSource("push", ["x", "ground"], waveform=rn.Sine(amplitude=F0, frequency=FREQ)),
        Mass("body", ["x"], m=M), Damper("drag", ["x", "ground"], c=sp.Symbol("c")))


def damper_power(c: float) -> float:
    return c * F0 ** 2 / (2 * (c ** 2 + (W * M) ** 2))


METRICS = StudyMetrics(("drag.mean_power", "push.mean_power"))


@pytest.fixture(scope="module")
def evaluator() -> NetworkModels:
    net = damped_mass()
    net.set_parameter("c", 1.0)
    return NetworkModels(net, AnalysisSpec("steady_state"))


def test_the_swept_parameter_and_unknown_names(evaluator):
    evaluator.check(["c"])
    with pytest.raises(AnalysisError) as info:
        evaluator.check(["k"])
    assert "'k'" in str(info.value) and "parameters: c" in str(info.value)


@pytest.mark.parametrize("c", [0.5, 4.0, 40.0])
def test_a_row_holds_the_point_and_its_closed_form_metrics(evaluator, c):
    row = evaluate_point(evaluator, METRICS, {"c": c})
    assert row["c"] == c and row["status"] == "ok" and row["error"] == ""
    assert row["drag.mean_power"] == pytest.approx(damper_power(c), rel=1e-10)
    assert row["push.mean_power"] == pytest.approx(-damper_power(c), rel=1e-10)     # the source gives it
    assert evaluate_point(evaluator, METRICS, {"c": c}) == row


class _Failing:
    """A model factory whose points fail with `exc`."""

    def __init__(self, exc: Exception):
        self.exc = exc

    def __call__(self, point):
        raise self.exc


FAILING_METRICS = StudyMetrics(("a.mean_power", "b.rms"))


def test_a_failing_point_gives_an_error_row_with_the_first_line():
    row = evaluate_point(_Failing(ParameterError("c must be positive\nsecond line")), FAILING_METRICS, {"c": -1.0})
    assert row["c"] == -1.0 and row["status"] == "error" and row["error"] == "c must be positive"
    assert math.isnan(row["a.mean_power"]) and math.isnan(row["b.rms"])


def test_an_engine_bug_is_an_error_row_too_not_the_end_of_the_study():
    row = evaluate_point(_Failing(ZeroDivisionError("boom")), FAILING_METRICS, {"c": 1.0})
    assert row["status"] == "error" and row["error"] == "internal error: ZeroDivisionError: boom"


# --- executors ---------------------------------------------------------------------------------

def test_local_worker_processes_give_the_serial_rows(evaluator):
    points = StudyPoints([{"c": c} for c in (0.5, 1.0, 2.0, 8.0, 20.0)])
    serial = run_study(evaluator, points, METRICS, Execution("serial"))
    assert [r["c"] for r in serial] == [p["c"] for p in points.points]     # in point order
    local = run_study(evaluator, points, METRICS, Execution("local", workers=2))
    assert local == serial                                                 # the same rows, in point order
    for r in serial:
        assert r["drag.mean_power"] == pytest.approx(damper_power(r["c"]), rel=1e-10)


def test_an_unknown_executor_is_refused():
    with pytest.raises(AnalysisError, match="serial, local or dask"):
        Execution("threads", workers=2)


def test_default_workers_are_the_cores_this_process_may_use():
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    assert default_workers() == max(1, cores)
