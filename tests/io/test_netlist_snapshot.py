"""io.netlist_snapshot: the numeric front end's entries in the disk cache. An entry is keyed by
the netlist's bytes and --set values; a changed included file, a corrupt or foreign entry reads
as absent and the next run rewrites it; a run that needs a mode the entry lacks falls back to the
symbolic path with the same output and leaves a fuller entry."""
from __future__ import annotations

import json
import shutil

import pytest

from regshock_net.cli import main
from regshock_net.core import disk_cache
from regshock_net.io import netlist_snapshot
from regshock_net.io.netlist_snapshot import cached, snapshot_key

from helpers import MODELS, NETLISTS


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(disk_cache.ENV_DIR, str(tmp_path / "c"))
    monkeypatch.delenv(disk_cache.ENV_OFF, raising=False)
    monkeypatch.setitem(disk_cache._state, "disabled", False)
    return tmp_path / "c"


def _entries(cache) -> list:
    return sorted((cache / netlist_snapshot.KIND).glob("*.json"))


def _out(capsys, argv) -> str:
    capsys.readouterr()
    assert main(argv) == 0
    return capsys.readouterr().out


def test_key_follows_bytes_and_overrides(tmp_path):
    path = tmp_path / "rig.yaml"
    shutil.copy(MODELS / "mmr_rig_torque.yaml", path)
    key = snapshot_key(str(path), {}, False)
    assert key == snapshot_key(str(path), {}, False) != snapshot_key(str(path), {"c_e": "2"}, False)
    path.write_text(path.read_text() + "# edited\n")
    assert snapshot_key(str(path), {}, False) != key
    assert snapshot_key(str(tmp_path / "absent.yaml"), {}, False) is None


def test_an_included_file_changed_reads_as_absent(cache, tmp_path, capsys):
    for name in ("mmr_velocity_include.yaml", "lib_mmr.yaml"):
        shutil.copy(NETLISTS / "switching" / name, tmp_path / name)
    path = str(tmp_path / "mmr_velocity_include.yaml")
    first = _out(capsys, ["check", path, "--json"])
    hit = cached(path, {})
    assert hit is not None and hit.files == (str(tmp_path / "lib_mmr.yaml"),)
    assert _out(capsys, ["check", path, "--json"]) == first
    (tmp_path / "lib_mmr.yaml").write_text((tmp_path / "lib_mmr.yaml").read_text() + "# edited\n")
    assert cached(path, {}) is None


def test_a_corrupt_or_foreign_entry_is_ignored_and_rewritten(cache, capsys):
    path = str(MODELS / "mmr_rig_torque.yaml")
    argv = ["simulate", path, "--t-end", "1", "--json"]
    first = _out(capsys, argv)
    (entry,) = _entries(cache)
    good = entry.read_text()
    doc = json.loads(good)
    doc["body"]["model"]["elements"][0]["type"] = "__import__('os').system"
    for bad in ("{not json", good[: len(good) // 2], json.dumps({**doc, "header": {**doc["header"], "engine": "x"}}),
                json.dumps(doc)):
        entry.write_text(bad)
        assert cached(path, {}) is None
        assert json.loads(_out(capsys, argv)) == json.loads(first)
        assert entry.read_text() == good                                    # rewritten whole


def test_a_mode_the_entry_lacks_falls_back_to_the_symbolic_path(cache, capsys):
    path = str(MODELS / "rectifier_bridge.yaml")
    argv = ["simulate", path, "--t-end", "0.05", "--json"]
    _out(capsys, ["check", path])                          # an entry of the initial mode alone
    few = len(cached(path, {}).model._frozen)
    full = _out(capsys, argv)                              # needs the modes check never reduced
    assert len(cached(path, {}).model._frozen) > few
    assert _out(capsys, ["--no-cache", *argv]) == full


def test_the_analyses_read_back_are_the_readers_own(cache, capsys):
    """The snapshot keeps the netlist's `analyses:` as io.netlist read them (one Analysis type,
    io.analysis_entry, shared by both readers)."""
    from regshock_net.io.analysis_entry import Analysis
    from regshock_net.io.netlist import load_netlist
    path = str(MODELS / "mmr_rig_torque.yaml")
    _out(capsys, ["check", path])
    entry = cached(path, {})
    assert entry is not None
    assert entry.analyses and entry.analyses == load_netlist(path).analyses
    assert all(type(a) is Analysis for a in entry.analyses)
