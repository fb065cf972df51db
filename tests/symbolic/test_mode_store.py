"""symbolic.mode_store: a mode reduced with its store selection read back from the disk cache is
the mode reduced from scratch (the same stores, states, M and K, exactly), on every mode that short
runs of the shipped switching models visit; a run reading the cache gives the same numbers, to the
bit, as one without it; an entry that does not fit its structure is ignored and rewritten, and
nothing read is ever executed."""
from __future__ import annotations

import json

import pytest
import sympy as sp

import regshock_net as rn
from regshock_net.core import disk_cache
from regshock_net.core.cache import NetworkCache
from regshock_net.symbolic import mode_store, reduction
from regshock_net.symbolic.reduction import ModeSystem, mode_system

from helpers import MODELS

SWITCHING = ["mmr_rig_torque.yaml", "mmr_rig_velocity.yaml", "quarter_car_mmr.yaml", "rectifier_bridge.yaml",
             "mmr_rig_two_harmonics.yaml"]


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(disk_cache.ENV_DIR, str(tmp_path / "c"))
    monkeypatch.delenv(disk_cache.ENV_OFF, raising=False)
    monkeypatch.setitem(disk_cache._state, "disabled", False)
    return tmp_path / "c"


def _visited(name: str) -> tuple[list[ModeSystem], rn.Result]:
    net = rn.load_netlist(MODELS / name).network
    result = rn.simulate(net, 0.3, points=11)
    return list(net.cache.mode_systems.values()), result


def _same(a: ModeSystem, b: ModeSystem) -> None:
    assert [(s.branch.name, s.state) for s in a.stores] == [(s.branch.name, s.state) for s in b.stores]
    assert [s.value.terms if s.value else None for s in a.stores] == [s.value.terms if s.value else None
                                                                      for s in b.stores]
    assert a.known_labels == b.known_labels and a.unknown_labels == b.unknown_labels
    assert a.M == b.M and a.K == b.K


@pytest.mark.parametrize("name", SWITCHING)
def test_a_selection_read_back_reduces_to_the_same_mode(name, cache):
    systems, _ = _visited(name)
    assert systems
    for fresh in systems:
        body = json.loads(json.dumps(mode_store.to_body(fresh.store_selection())))
        selection = mode_store.from_body(body, fresh.branches, fresh.couplings)
        _same(fresh, ModeSystem(fresh.branches, fresh.couplings, fresh.all_nodes, fresh.mode, selection))


def test_a_run_reading_the_cache_equals_one_without_it(cache, monkeypatch):
    _, first = _visited("mmr_rig_torque.yaml")
    written = sorted(p.name for p in (cache / mode_store.KIND).iterdir())
    assert written

    def not_again(self):
        raise AssertionError("a mode the disk cache holds was reduced again")

    monkeypatch.setattr(ModeSystem, "_select_stores", not_again)
    _, second = _visited("mmr_rig_torque.yaml")
    monkeypatch.undo()
    monkeypatch.setenv(disk_cache.ENV_OFF, "1")
    _, off = _visited("mmr_rig_torque.yaml")
    for other in (second, off):
        assert json.dumps(other.to_json(), default=float) == json.dumps(first.to_json(), default=float)
    assert sorted(p.name for p in (cache / mode_store.KIND).iterdir()) == written


def _one_entry(cache):
    (path,) = (cache / mode_store.KIND).iterdir()
    return path, json.loads(path.read_text())


def _reduce_velocity_rig_mode(monkeypatch):
    """A function reducing, afresh and through the disk cache, a mode of the velocity rig that has
    a dependent store with a nonzero value (found by a short run with the cache off)."""
    with monkeypatch.context() as off:
        off.setenv(disk_cache.ENV_OFF, "1")
        systems, _ = _visited("mmr_rig_velocity.yaml")
    found = next(m for m in systems if any(s.value and s.value.terms for s in m.stores))
    return lambda: mode_system(NetworkCache(), found.branches, found.couplings, found.mode, found.all_nodes)


@pytest.mark.parametrize("tamper", ["state order", "unknown symbol", "unknown channel", "unknown store",
                                    "code", "wrong shape"])
def test_an_entry_that_does_not_fit_is_ignored_and_rewritten(cache, tamper, tmp_path, monkeypatch):
    reduce_mode = _reduce_velocity_rig_mode(monkeypatch)
    fresh = reduce_mode()
    path, doc = _one_entry(cache)
    body = doc["body"]
    marker = tmp_path / "executed"
    if tamper == "state order":
        body["order"] = [[n, None if s is None else s + 1] for n, s in body["order"]]
    elif tamper == "unknown symbol":
        body["values"] = {n: [[lab, ["S", "k_{nowhere}"]] for lab, _ in terms] for n, terms in body["values"].items()}
    elif tamper == "unknown channel":
        body["values"] = {n: [[["w", "nowhere", 0], tree] for _, tree in terms] for n, terms in body["values"].items()}
    elif tamper == "unknown store":
        body["order"].append(["no_such_branch", None])
    elif tamper == "code":
        body["values"] = {n: [[lab, ["S", f"__import__('pathlib').Path({str(marker)!r}).touch()"]]
                              for lab, _ in terms] for n, terms in body["values"].items()}
    else:
        body["order"] = {"not": "a list"}
    assert body["values"] or tamper not in ("unknown symbol", "unknown channel", "code")
    path.write_text(json.dumps(doc))
    again = reduce_mode()
    _same(fresh, again)
    assert not marker.exists()
    assert json.loads(path.read_text())["body"] == mode_store.to_body(fresh.store_selection())


def test_expression_trees_round_trip_and_refuse_what_they_lack():
    x, y = sp.Symbol("r_{screw}", positive=True), sp.Symbol("n_{gear}")
    table = {s.name: s for s in (x, y)}
    for e in [sp.Rational(-3, 7), sp.Integer(5), sp.Float(0.1), 2 * sp.pi / x, -y / (1 + x ** 2), x ** sp.Rational(1, 2),
              sp.Float(1e-300) * x * y]:
        tree = mode_store.encode(e)
        assert mode_store.decode(json.loads(json.dumps(tree)), table) == e
    assert mode_store.decode(mode_store.encode(3), table) == 3 and type(mode_store.decode(["n", "3"], table)) is int
    for bad in (sp.sin(x), sp.Float("0.1", 30), 0.5, "x", True):
        with pytest.raises(mode_store.Unencodable):
            mode_store.encode(bad)
    for bad in (["S", "q"], ["exec", "1"], ["+", ["I", "1"]], "1", [], ["Q", 1, 2]):
        with pytest.raises(ValueError):
            mode_store.decode(bad, table)


def test_the_reduction_writes_nothing_when_the_cache_is_off(cache, monkeypatch):
    reduce_mode = _reduce_velocity_rig_mode(monkeypatch)
    monkeypatch.setenv(disk_cache.ENV_OFF, "yes")
    reduce_mode()
    assert not cache.exists()
    assert reduction.mode_store is mode_store
