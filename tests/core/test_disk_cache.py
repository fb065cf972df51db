"""core.disk_cache: where the cache lives, how it is turned off, and that what it reads back is
this engine's whole entry or nothing (a corrupt, truncated or foreign file reads as absent and is
overwritten; concurrent writers leave one whole file)."""
from __future__ import annotations

import json
import multiprocessing
import os
from pathlib import Path

import pytest

from regshock_net.core import disk_cache


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    monkeypatch.setenv(disk_cache.ENV_DIR, str(tmp_path / "c"))
    monkeypatch.delenv(disk_cache.ENV_OFF, raising=False)
    monkeypatch.setitem(disk_cache._state, "disabled", False)
    return tmp_path / "c"


def test_the_tests_never_use_the_users_cache(disk_cache_dir):
    assert disk_cache.cache_dir() == disk_cache_dir
    assert not str(disk_cache_dir).startswith(str(Path.home() / ".cache"))


def test_location_env_then_xdg_then_home(monkeypatch, tmp_path):
    monkeypatch.setitem(disk_cache._state, "disabled", False)
    monkeypatch.delenv(disk_cache.ENV_OFF, raising=False)
    monkeypatch.setenv(disk_cache.ENV_DIR, str(tmp_path / "mine"))
    assert disk_cache.cache_dir() == tmp_path / "mine"
    monkeypatch.delenv(disk_cache.ENV_DIR)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert disk_cache.cache_dir() == tmp_path / "xdg" / "regshock_net"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert disk_cache.cache_dir() == tmp_path / "home" / ".cache" / "regshock_net"


def test_turned_off_by_env_or_disable(cache, monkeypatch):
    monkeypatch.setenv(disk_cache.ENV_OFF, "1")
    assert disk_cache.cache_dir() is None
    assert not disk_cache.write("k", "key", {"a": 1}) and disk_cache.read("k", "key") is None
    monkeypatch.setenv(disk_cache.ENV_OFF, "0")
    assert disk_cache.cache_dir() == cache
    disk_cache.disable()
    assert disk_cache.cache_dir() is None and not cache.exists()


def test_round_trip_and_clear(cache):
    body = {"order": [["m", 0], ["j", None]], "x": [1.5, "s"]}
    assert disk_cache.write("kind", "the key", body)
    assert disk_cache.read("kind", "the key") == body
    assert disk_cache.read("kind", "another key") is None
    assert disk_cache.read("other", "the key") is None
    assert [p.suffix for p in (cache / "kind").iterdir()] == [".json"]      # no temporary file left
    assert disk_cache.clear() == 1 and disk_cache.read("kind", "the key") is None


def _only_file(cache: Path) -> Path:
    (path,) = (cache / "kind").iterdir()
    return path


@pytest.mark.parametrize("damage", ["truncated", "not json", "binary", "other engine", "other key", "no body",
                                    "a list", "deep"])
def test_a_damaged_or_foreign_file_reads_as_absent_and_is_rewritten(cache, damage):
    assert disk_cache.write("kind", "key", {"v": 1})
    path = _only_file(cache)
    text = path.read_text()
    doc = json.loads(text)
    if damage == "truncated":
        path.write_text(text[: len(text) // 2])
    elif damage == "not json":
        path.write_text("__import__('os').system('exit 3')")
    elif damage == "binary":
        path.write_bytes(b"\x80\x04\x95" + os.urandom(64))       # a pickle's opening bytes: never unpickled
    elif damage == "other engine":
        doc["header"]["engine"] = "0.0.1+0000"
        path.write_text(json.dumps(doc))
    elif damage == "other key":
        doc["header"]["key"] = "0" * 64
        path.write_text(json.dumps(doc))
    elif damage == "no body":
        del doc["body"]
        path.write_text(json.dumps(doc))
    elif damage == "a list":
        path.write_text(json.dumps([doc]))
    else:
        path.write_text("[" * 100000 + "]" * 100000)
    assert disk_cache.read("kind", "key") is None
    assert disk_cache.write("kind", "key", {"v": 2})
    assert disk_cache.read("kind", "key") == {"v": 2}


def test_an_unwritable_folder_only_loses_the_cache(cache):
    cache.parent.mkdir(exist_ok=True)
    cache.write_text("a file where the folder should be")
    assert not disk_cache.write("kind", "key", {"v": 1})
    assert disk_cache.read("kind", "key") is None


def _writer(args):
    folder, n = args
    os.environ[disk_cache.ENV_DIR] = folder
    seen = []
    for i in range(n):
        disk_cache.write("kind", "shared key", {"payload": list(range(2000)), "i": i})
        body = disk_cache.read("kind", "shared key")
        seen.append(body is not None and body["payload"] == list(range(2000)))
    return all(seen)


def test_concurrent_writers_leave_one_whole_file(cache):
    with multiprocessing.get_context("fork").Pool(2) as pool:
        assert all(pool.map(_writer, [(str(cache), 30)] * 2))
    assert len(list((cache / "kind").iterdir())) == 1
    assert disk_cache.read("kind", "shared key")["payload"] == list(range(2000))


def test_the_fingerprint_follows_the_engine_source():
    fingerprint = disk_cache.engine_fingerprint()
    import regshock_net
    assert fingerprint.startswith(regshock_net.__version__ + "+") and len(fingerprint.split("+")[1]) == 16
