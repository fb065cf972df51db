"""The netlist-level `gravity:` entry: ``gravity: 9.81 m/s^2``.

Each top-level ``tyre_contact`` without a ``preload`` then takes the static load it carries in
the static equilibrium of the network under its weights (``analyses.static_load``); a given
``preload`` is kept. Without `gravity:`, a tyre_contact must give its preload.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..core.errors import NetlistError, RegshockError
from ..core.network import Network
from .netlist_context import Context, line_of, with_line

COMPUTED = ("tyre_contact",)       # element types whose preload gravity computes


@dataclass(frozen=True)
class GravitySpec:
    """`gravity:` [m/s^2] and the contacts whose preload it computes."""
    gravity: float | None
    elements: tuple[str, ...]
    line: int | None


def prepare_gravity(ctx: Context, data: dict, elements: list) -> tuple[GravitySpec, list]:
    """Read `gravity:` and return the element list with a placeholder preload on each contact
    whose preload it computes; NetlistError for a contact without preload and no gravity."""
    line = line_of(data, "gravity")
    gravity = None
    if "gravity" in data:
        gravity = ctx.numeric(data["gravity"], "gravity", "m/s^2", data, "gravity")
        if not gravity > 0:
            raise ctx.error(NetlistError, f"gravity must be > 0 (it points down, towards ground), got "
                            f"{gravity:g} m/s^2", data, "gravity")
    computed, out = [], []
    for item in elements:
        if isinstance(item, dict) and str(item.get("type")) in COMPUTED and "preload" not in item:
            name = str(item.get("name"))
            if gravity is None:
                raise ctx.error(NetlistError, f"{item.get('type')} has no 'preload' (its static load [N]); give "
                                f"it, or add 'gravity: 9.81 m/s^2' to the netlist to compute it from the masses",
                                item, element=name)
            computed.append(name)
            item = with_line({**item, "preload": 1}, item)
        out.append(item)
    return GravitySpec(gravity, tuple(computed), line), out


def apply_gravity(ctx: Context, spec: GravitySpec, net: Network) -> None:
    """Make the computed preloads derived parameters of the network (checked once here)."""
    if spec.gravity is None or not spec.elements:
        return
    from ..analyses.static_load import use_gravity     # here: netlists without gravity skip its import
    use_gravity(net, spec.gravity, spec.elements)
    try:
        net.environment()
    except RegshockError as exc:
        el = net.elements.get(exc.element or "")
        raise exc.located(ctx.path, el.line if el is not None else spec.line) from None
