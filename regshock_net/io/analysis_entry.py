"""One entry of a netlist's ``analyses:`` (plain data, no sympy): shared by the YAML reader
(io.netlist) and the numeric snapshot a cached command reads back (io.netlist_snapshot)."""
from __future__ import annotations

from dataclasses import dataclass, fields


@dataclass
class Analysis:
    """One entry of ``analyses:`` with its times resolved to seconds."""
    type: str
    t_end: float | None = None
    average_from: float | None = None
    points: int | None = None
    periods: int | None = None
    line: int | None = None


FIELDS = tuple(f.name for f in fields(Analysis))
