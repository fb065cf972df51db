"""`regshock cache` and `--no-cache`: the folder the disk cache uses, its entries, --clear, and a
run under --no-cache that neither reads nor writes it."""
from __future__ import annotations

import json

import pytest

from regshock_net.cli import main
from regshock_net.core import disk_cache

from helpers import MODELS


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(disk_cache.ENV_DIR, str(tmp_path / "c"))
    monkeypatch.delenv(disk_cache.ENV_OFF, raising=False)
    monkeypatch.setitem(disk_cache._state, "disabled", False)
    return tmp_path / "c"


def _cache_json(capsys, *extra) -> dict:
    capsys.readouterr()
    assert main([*extra, "cache", "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_check_fills_the_cache_and_clear_empties_it(cache, capsys):
    assert _cache_json(capsys) == {"folder": str(cache), "enabled": True, "entries": 0, "bytes": 0, "removed": 0}
    assert main(["check", str(MODELS / "mmr_rig_torque.yaml")]) == 0
    filled = _cache_json(capsys)
    assert filled["entries"] >= 1 and filled["bytes"] > 0
    assert main(["cache", "--clear"]) == 0
    assert f"({filled['entries']} removed)" in capsys.readouterr().out
    assert _cache_json(capsys)["entries"] == 0


def test_no_cache_neither_reads_nor_writes(cache, capsys):
    assert main(["--no-cache", "check", str(MODELS / "mmr_rig_torque.yaml")]) == 0
    assert not cache.exists()
    assert _cache_json(capsys)["enabled"] is False          # disable() holds for the rest of the process
