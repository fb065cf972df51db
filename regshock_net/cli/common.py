"""Helpers shared by the command modules: the usage error (exit 2), option parsers and
netlist loading. Imports nothing heavy at module level, so `regshock --help` stays fast."""
from __future__ import annotations

import argparse
from typing import Sequence

from ..core.errors import RegshockError


class UsageError(Exception):
    """A command-line usage error (exit 2)."""


def parse_overrides(pairs: Sequence[str] | None) -> dict[str, float]:
    """--set NAME=VALUE pairs -> {name: SI value}."""
    from ..core.units import to_si
    out = {}
    for pair in pairs or []:
        name, sep, value = pair.partition("=")
        if not sep or not name.strip():
            raise UsageError(f"--set expects name=value, got '{pair}'")
        try:
            out[name.strip()] = float(to_si(value.strip()))
        except RegshockError as exc:
            raise UsageError(f"--set {pair}: {exc.message}") from None
    return out


def parse_time(text: str | None, flag: str) -> float | None:
    """A time option ('10', '10 s', '200 ms') in seconds, or None."""
    if text is None:
        return None
    from ..core.units import to_si
    try:
        return float(to_si(text, "s"))
    except RegshockError as exc:
        raise UsageError(f"{flag} {text}: {exc.message}") from None


def parse_mode(text: str | None) -> dict[str, str] | None:
    """--mode NAME=state,... -> {name: state}, or None."""
    if not text:
        return None
    out = {}
    for part in text.split(","):
        name, sep, state = part.partition("=")
        if not sep:
            raise UsageError(f"--mode expects NAME=state,..., got '{part}'")
        out[name.strip()] = state.strip()
    return out


def load(args: argparse.Namespace):
    """The netlist named by args.file, with the --set overrides."""
    from ..io.netlist import load_netlist
    return load_netlist(args.file, parse_overrides(getattr(args, "set", None)))


def add_file_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments every command that reads a netlist takes."""
    p.add_argument("file", help="YAML netlist")
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="override a parameter")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
