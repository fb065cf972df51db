"""cli/common.py, the helpers every command shares: --set pairs, times with units, --mode,
output file names and the whole-number argparse types; each malformed input is a UsageError
(exit 2 from cli.main) naming the flag."""
from __future__ import annotations

import argparse

import pytest

from regshock_net.cli.common import (UsageError, absent, add_file_arguments, output_path, parse_mode,
                                     parse_overrides, parse_time, positive_int, sample_count)


def test_parse_overrides_reads_name_value_pairs_and_refuses_the_rest():
    assert parse_overrides(None) == {}
    assert parse_overrides(["k = 2000 N/m", "c=30"]) == {"k": "2000 N/m", "c": "30"}
    assert parse_overrides(["expr=a=b"]) == {"expr": "a=b"}          # the first '=' splits
    for bad in ("k", "=3", "k=", " =1"):
        with pytest.raises(UsageError, match=f"--set expects name=value, got '{bad}'"):
            parse_overrides([bad])


def test_parse_time_converts_units_and_checks_the_range():
    assert parse_time(None, "--t-end") is None
    assert parse_time("10", "--t-end") == 10.0
    assert parse_time("200 ms", "--average-from") == pytest.approx(0.2, rel=1e-15)
    assert parse_time("0", "--average-from") == 0.0
    with pytest.raises(UsageError, match="--t-end 0: the run must last at least 1e-09 s"):
        parse_time("0", "--t-end")
    with pytest.raises(UsageError, match="a time must be from 0 to 1e9 s"):
        parse_time("-1", "--average-from")
    with pytest.raises(UsageError, match=r"^--t-end 3 kg: "):
        parse_time("3 kg", "--t-end")


def test_parse_mode():
    assert parse_mode(None) is None
    assert parse_mode("rect.forward=on, rect.backward=off") == {"rect.forward": "on", "rect.backward": "off"}
    with pytest.raises(UsageError, match="^--mode: "):
        parse_mode("rect.forward")


def test_output_path_refuses_an_empty_name_a_folder_and_the_input(tmp_path):
    netlist = tmp_path / "n.yaml"
    netlist.write_text("x")
    args = argparse.Namespace(file=str(netlist))
    assert output_path(None, "--out", args) is None
    assert output_path(str(tmp_path / "r.csv"), "--out", args) == str(tmp_path / "r.csv")
    with pytest.raises(UsageError, match="--out: empty file name"):
        output_path(" ", "--out", args)
    with pytest.raises(UsageError, match="is a folder"):
        output_path(str(tmp_path), "--plot", args)
    with pytest.raises(UsageError, match="is the input netlist"):
        output_path(str(netlist), "--out", args)


def test_whole_number_types():
    assert positive_int("1") == 1 and positive_int("10000000") == 10_000_000
    assert sample_count("2") == 2
    for f, bad, words in ((positive_int, "0", "from 1 to"), (positive_int, "1.5", "whole number"),
                          (sample_count, "1", "from 2 to")):
        with pytest.raises(argparse.ArgumentTypeError, match=words):
            f(bad)


def test_file_arguments_and_absent():
    p = argparse.ArgumentParser()
    add_file_arguments(p)
    a = p.parse_args(["net.yaml", "--set", "k=1", "--set", "c=2", "--allow-outside"])
    assert (a.file, a.set, a.allow_outside, hasattr(a, "debug")) == ("net.yaml", ["k=1", "c=2"], True, False)
    import sys
    name = "regshock_test_never_imported"
    with absent(name):
        with pytest.raises(ImportError):
            __import__(name)
    assert name not in sys.modules
