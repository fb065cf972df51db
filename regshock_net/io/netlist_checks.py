"""Checks of a netlist made before anything is built (issue 20 items 3 and 4): names compared
as written (NFKC-stable, no two confusable), reserved column names, and the number of elements
after every subcircuit is expanded, counted from the YAML without expanding."""
from __future__ import annotations

from typing import Any, Mapping

from ..core.errors import LimitError, NetlistError, RegshockError
from ..core.limits import MAX_ELEMENTS, check_count
from ..core.names import check_distinct, check_identifier, check_label
from .netlist_context import Context, line_of

RESERVED_COLUMNS = ("status", "error")      # columns of every sweep's results (io.sweep_table)


def check_parameter_names(ctx: Context, params: Mapping) -> None:
    """Parameter names: not a results column, NFKC-stable, no two confusable."""
    for name in params:
        if str(name) in RESERVED_COLUMNS:
            raise ctx.error(NetlistError, f"'{name}' cannot be a parameter name: it is a column of every sweep's "
                            f"results ({', '.join(RESERVED_COLUMNS)}); choose another", params, name)
        _located(ctx, lambda: check_identifier(str(name), "parameter name"), params, name)
    _distinct(ctx, [(str(n), (params, n)) for n in params], "parameter")


def check_subcircuits(ctx: Context, subs: Mapping, params: Mapping) -> None:
    """Subcircuit names (printable, no two confusable) and their parameters' names (as the
    netlist's parameters, and not confusable with those)."""
    _distinct(ctx, [(str(n), (subs, n)) for n in subs], "subcircuit")
    for name, body in subs.items():
        _located(ctx, lambda: check_label(name, "subcircuit name"), subs, name)
        inner = (body or {}).get("parameters") if isinstance(body, dict) else None
        if isinstance(inner, dict):
            for p in inner:
                _located(ctx, lambda: check_identifier(str(p), f"subcircuit {name} parameter"), inner, p)
            _distinct(ctx, [(str(n), (params, n)) for n in params] + [(str(p), (inner, p)) for p in inner],
                      "parameter")


def check_size(ctx: Context, elements: list, parent: Any) -> int:
    """The number of elements once every subcircuit is expanded (a shipped macro counts as
    one), counted per subcircuit from its definition, never by expanding; LimitError over
    MAX_ELEMENTS. Subcircuit cycles are refused before (netlist._check_macro_cycles)."""
    sizes: dict[str, int] = {}

    def size(typ: str) -> int:
        if typ not in ctx.macros:
            return 1
        if typ not in sizes:
            sizes[typ] = 0          # a cycle (already refused) cannot recurse forever
            sizes[typ] = sum(size(str(e.get("type"))) if isinstance(e, dict) else 1 for e in ctx.macros[typ].elements)
        return sizes[typ]
    try:
        total = sum(size(str(e.get("type"))) if isinstance(e, dict) else 1 for e in elements)
        check_count(total, MAX_ELEMENTS, "the netlist's number of elements (subcircuits expanded)",
                    "the dense numerics grow with the cube of the states: split the network")
    except LimitError as exc:
        raise exc.located(ctx.path, line_of(parent, "elements")) from None
    except RecursionError:
        raise LimitError("subcircuits are nested too deeply (each uses the next)", file=ctx.path,
                         line=line_of(parent, "subcircuits")) from None
    return total


def _located(ctx: Context, check, obj: Any, key: Any) -> None:
    try:
        check()
    except RegshockError as exc:
        raise ctx.error(NetlistError, exc.message, obj, key) from None


def _distinct(ctx: Context, names: list, what: str) -> None:
    try:
        check_distinct(names, what)
    except RegshockError as exc:
        obj, key = exc.where
        raise ctx.error(NetlistError, exc.message, obj, key) from None
