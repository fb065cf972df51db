"""Issue 19 item 3: the sweep takes a model factory. A study runs on ``model_for(point) ->
(Model, AnalysisSpec)`` with grouped arguments (StudyPoints, StudyMetrics, Execution); io's
netlist factory passes the point's values as numbers (never as text), shares one cache so each
mode is reduced once per process, and needs no probe of which parameters are element values."""
from __future__ import annotations

import math
import pickle
from dataclasses import dataclass, field

import pytest
import sympy as sp

import regshock_net as rn
from regshock_net.analyses.sweep import (AnalysisSpec, Execution, NetworkModels, StudyMetrics, StudyPoints,
                                         check_study, evaluate_point, run_study)
from regshock_net.components import Damper, ForceSource, Mass, Spring
from regshock_net.core.cache import NetworkCache
from regshock_net.core.errors import AnalysisError
from regshock_net.core.network import Network
from regshock_net.core.waveforms import Sine
from regshock_net.io import netlist as netlist_module
from regshock_net.io.sweep_study import NetlistModels, models_for
from regshock_net.sim.model import Model
from regshock_net.symbolic.reduction import ModeSystem

from helpers import ROOT  # noqa: E402
RIG = str(ROOT / "models" / "mmr_rig_velocity.yaml")          # W, f reach the waveform; J_g, c_e elements
LINEAR = str(ROOT / "models" / "clamped_rig_linear.yaml")     # no switch; t_end: 60/f
ODD = [0.1 + 0.2, 1 / 3, 1e-140 / 3]     # values a float printed short would not keep (elements: 1e-150 .. 1e150)
TINY = 1e-300                            # an amplitude far below any element value's range


def _oscillator(amplitude: float = 1.0) -> Network:
    net = Network("osc", {"m": 2.0, "k": 800.0, "c": 3.0})
    m, k, c = sp.symbols("m k c")
    net.add(Mass("mass", ["x"], m=m), Spring("spring", ["x", "ground"], k=k), Damper("damper", ["x", "ground"], c=c),
            ForceSource("drive", ["x", "ground"], waveform=Sine(amplitude, 3.0)))
    return net


@dataclass(frozen=True)
class DrivenOscillator:
    """A factory of one's own: the point's F is the drive's amplitude (a waveform, which
    NetworkModels cannot sweep: it builds the network anew), the others override element
    values; one cache shared by every point's Model (it pickles empty)."""
    cache: NetworkCache = field(default_factory=NetworkCache, compare=False)

    def __call__(self, point):
        values = dict(point)
        return Model(_oscillator(values.pop("F", 1.0)), values, cache=self.cache), AnalysisSpec()

    def check(self, names):
        for n in names:
            if n not in {"F", "m", "k", "c"}:
                raise AnalysisError(f"the oscillator has no parameter '{n}'")


def _plain(point):
    """A plain function is a factory too (no check of the names)."""
    return Model(_oscillator(), dict(point)), AnalysisSpec()


def _power(amplitude: float, c: float) -> float:
    return rn.steady_state(Model(_oscillator(amplitude), {"c": c})).mean_power("damper")


# --- the factory protocol -----------------------------------------------------------------------

@pytest.mark.parametrize("execution", [Execution("serial"), Execution("local", workers=2)])
def test_a_custom_factory_drives_a_study(execution):
    points = StudyPoints([{"F": F, "c": c} for F in (0.5, 2.0) for c in (1.0, 4.0)])
    metrics = StudyMetrics(["damper.mean_power", "x.rms"])
    rows = run_study(DrivenOscillator(), points, metrics, execution)
    assert [(r["F"], r["c"]) for r in rows] == [(p["F"], p["c"]) for p in points.points]     # point order
    for r in rows:
        assert r["status"] == "ok" and r["error"] == ""
        assert r["damper.mean_power"] == _power(r["F"], r["c"])
    assert rows[2]["damper.mean_power"] == pytest.approx(16 * rows[0]["damper.mean_power"], rel=1e-9)  # F^2


def test_the_factory_checks_names_and_gives_the_default_metrics():
    with pytest.raises(AnalysisError, match="no parameter 'zz'"):
        run_study(DrivenOscillator(), StudyPoints([{"zz": 1.0}]), StudyMetrics(), Execution("serial"))
    metrics = check_study(DrivenOscillator(), StudyPoints([{"F": 1.0}]), StudyMetrics())
    assert set(metrics.names) == {"mass.mean_power", "spring.mean_power", "damper.mean_power", "drive.mean_power"}
    row = evaluate_point(_plain, metrics, {"c": -1.0})                    # a failing point: an error row
    assert row["status"] == "error" and "\n" not in row["error"] and math.isnan(row["damper.mean_power"])
    rows = run_study(_plain, StudyPoints([{"c": 2.0}]), StudyMetrics(["damper.mean_power"]), Execution("serial"))
    assert rows[0]["damper.mean_power"] == _power(1.0, 2.0)


def test_the_network_factory_overrides_parameters_and_refuses_dask():
    net = _oscillator()
    models = NetworkModels.of(net)
    model, analysis = models({"c": 5.0})
    assert model.network is net and model.env[sp.Symbol("c")] == 5.0 and analysis.type == "steady_state"
    with pytest.raises(AnalysisError, match="no parameter 'F' to sweep"):
        models.check(["F"])
    with pytest.raises(AnalysisError, match="cannot be sent to Dask"):
        run_study(models, StudyPoints([{"c": 1.0}]), StudyMetrics(), Execution("dask"))


def test_the_netlist_factory_pickles_as_its_text_and_gives_the_same_rows():
    models = models_for(RIG)
    metrics = StudyMetrics(["load.mean_power"])
    here = evaluate_point(models, metrics, {"W": 0.7})
    assert models.base[0].network.cache is models.cache
    copy = pickle.loads(pickle.dumps(models))
    assert isinstance(copy, NetlistModels) and copy._base is None and copy._document is None
    assert copy.cache is not models.cache and not copy.cache.mode_systems
    assert evaluate_point(copy, metrics, {"W": 0.7}) == here


# --- the values arrive as numbers -----------------------------------------------------------------

@pytest.mark.parametrize("value", ODD)
def test_a_point_value_arrives_in_the_model_bit_exact(value):
    """Through each path: bound on the loaded network, or the netlist built with the value."""
    models = models_for(RIG)
    element, _ = models({"J_g": value})                     # an element value: bound on the loaded network
    assert element.env[sp.Symbol("J_g")] == value and element.network is models.base[0].network
    waveform, _ = models({"W": value, "c_e": value})        # a waveform field: the netlist built anew
    assert waveform.network is not models.base[0].network
    assert waveform.network.elements["shaft"].waveform.amplitude == value
    assert waveform.env[sp.Symbol("W")] == value and waveform.env[sp.Symbol("c_e")] == value
    if value > 1e-3:                                        # an analysis time, t_end: 60/f (at most 1e9 s)
        _, timed = models_for(LINEAR)({"f": value})
        assert timed.t_end == 60 / value
    tiny, _ = models({"W": TINY})
    assert tiny.network.elements["shaft"].waveform.amplitude == TINY


def test_no_value_goes_through_text(monkeypatch):
    """The netlist reader is handed the sweep's values as floats (--set text stays text)."""
    given = []
    read = netlist_module._override

    def spy(ctx, name, value):
        given.append((name, value))
        return read(ctx, name, value)
    monkeypatch.setattr(netlist_module, "_override", spy)
    table = rn.sweep(RIG, grid={"W": [ODD[0], TINY], "c_e": [ODD[1]]}, overrides={"J_g": ODD[0]},
                     metrics=["load.mean_power"], executor="serial")
    assert list(table["status"]) == ["ok", "ok"] and list(table["W"]) == [ODD[0], TINY]
    swept = [(n, v) for n, v in given if n in ("W", "c_e", "J_g")]
    assert swept and all(type(v) is float for _, v in swept)
    assert {("W", ODD[0]), ("W", TINY), ("c_e", ODD[1]), ("J_g", ODD[0])} <= set(swept)
    given.clear()
    models_for(RIG, overrides={"J_g": "2 kg*m^2"}).base
    assert given == [("J_g", "2 kg*m^2")]


# --- one reduction per mode and process ------------------------------------------------------------

@pytest.fixture
def reductions(monkeypatch) -> list:
    """Every ModeSystem built from now on (its mode)."""
    made = []
    init = ModeSystem.__init__

    def counting(self, branches, couplings, nodes, mode=None, selection=None):
        made.append(tuple(sorted((mode or {}).items())))
        init(self, branches, couplings, nodes, mode, selection)
    monkeypatch.setattr(ModeSystem, "__init__", counting)
    return made


@pytest.mark.parametrize("path, grid", [
    (RIG, {"W": [0.3, 0.55, 0.9], "f": [0.8, 1.25]}),              # waveforms: each point builds its netlist
    (LINEAR, {"f": [0.9, 1.0, 1.1], "F0": [1.0, 2.0]}),           # a waveform and t_end (the reader reduces too)
])
def test_a_waveform_sweep_reduces_each_mode_once(reductions, path, grid):
    table = rn.sweep(path, grid=grid, executor="serial")
    assert set(table["status"]) == {"ok"}
    assert reductions and len(reductions) == len(set(reductions))    # no mode reduced twice


def test_every_model_of_a_study_uses_its_one_cache():
    models = models_for(RIG)
    points = [{"W": 0.4}, {"f": 2.0}, {"c_e": 3.0}, {}]
    caches = {id(models(p)[0].cache) for p in points}
    assert caches == {id(models.cache)}
    assert models.base[0].element_only == {"J_g", "c_e"}             # the reader's record, not a probe


def test_an_element_only_point_fails_as_a_reload_would():
    """Bound on the loaded network, the point is checked as loading the netlist with it would
    (the error located at the element's line)."""
    row = evaluate_point(models_for(RIG), StudyMetrics(["load.mean_power"]), {"c_e": -1.0})
    with pytest.raises(rn.RegshockError) as reload:
        rn.load_netlist(RIG, {"c_e": -1.0})
    assert row["status"] == "error" and row["error"] == str(reload.value).splitlines()[0]
    assert "mmr_rig_velocity.yaml:" in row["error"]


# --- the grouped arguments refuse bad input --------------------------------------------------------

@pytest.mark.parametrize("make, message", [
    (lambda: StudyPoints("c_e=1"), "list of"),
    (lambda: StudyPoints({"c_e": 1.0}), "list of"),
    (lambda: StudyPoints([{"c_e": "1"}]), "'c_e' must be a finite number"),
    (lambda: StudyPoints([{"c_e": math.nan}]), "'c_e' must be a finite number"),
    (lambda: StudyPoints([{"c_e": True}]), "'c_e' must be a finite number"),
    (lambda: StudyPoints([["c_e", 1.0]]), "a point is a mapping"),
    (lambda: StudyPoints([{"c_e": 1.0}, {"J_g": 1.0}]), "same parameters"),
    (lambda: StudyMetrics("load.mean_power"), "list of names"),
    (lambda: StudyMetrics(["load.mean_power", ""]), "a metric is a name"),
    (lambda: StudyMetrics([3]), "a metric is a name"),
    (lambda: Execution("threads"), "serial, local or dask"),
    (lambda: Execution(workers=0), "workers must be"),
    (lambda: Execution(workers=1.5), "workers must be"),
    (lambda: Execution(scheduler="tcp://x:1"), "executor='dask'"),
    (lambda: Execution(progress="bar"), "progress must be"),
])
def test_the_grouped_arguments_refuse_bad_input(make, message):
    with pytest.raises(AnalysisError, match=message):
        make()


def test_rn_sweep_reports_bad_arguments_as_analysis_errors():
    with pytest.raises(AnalysisError, match="same parameters"):
        rn.sweep(RIG, points=[{"c_e": 1.0}, {"J_g": 2.0}], executor="serial")
    with pytest.raises(AnalysisError, match="serial, local or dask"):
        rn.sweep(RIG, grid={"c_e": [1.0]}, executor="threads")
    good = StudyPoints([{"c_e": 1, "J_g": 2}])                      # ints are numbers: kept as floats
    assert good.points == ({"c_e": 1.0, "J_g": 2.0},) and good.names == ["c_e", "J_g"] and len(good) == 1
