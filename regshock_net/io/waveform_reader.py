"""Waveforms of a netlist's sources: each field read with its unit (the source's waveform
unit, Hz for frequencies, rad for phases), tables from lists or from CSV files."""
from __future__ import annotations

from typing import Any, Mapping

import sympy as sp

from ..core import waveforms as wf
from ..core.errors import NetlistError, RegshockError
from .files import is_number
from .netlist_context import Context, resolve_file, with_line
from .yaml_reader import read_text_file


def read_waveform(ctx: Context, spec: Any, element: str, syms: Mapping[str, sp.Expr] | None = None,
                  unit: str | None = None) -> wf.Waveform:
    """A waveform mapping {shape: sine, amplitude, frequency, phase, ...}; `unit` is the SI
    unit of the source's values (amplitude, offset, level, table values; a ramp's slope is
    per second), checked for quantities and for expressions of dimensioned parameters."""
    if not isinstance(spec, dict) or "shape" not in spec:
        raise ctx.error(NetlistError, "waveform must be a mapping with 'shape:' (sine, cosine, multisine, constant, "
                        "ramp, table, iso8608)", spec, element=element)
    shape = str(spec["shape"])
    allowed = {"sine": {"amplitude", "frequency", "phase", "offset"},
               "cosine": {"amplitude", "frequency", "phase", "offset"},
               "multisine": {"components", "offset"},
               "constant": {"value"}, "ramp": {"slope", "offset"},
               "table": {"time", "value", "file"},
               "iso8608": {"road_class", "speed", "length", "seed", "n_frequencies", "spacing", "band"}}
    if shape not in allowed:
        raise ctx.error(NetlistError, f"unknown waveform shape '{shape}'; use one of {', '.join(allowed)}",
                        spec, "shape", element=element)
    extra = sorted(set(spec) - allowed[shape] - {"shape"})
    if extra:
        raise ctx.error(NetlistError, f"waveform {shape} has no field '{extra[0]}' (fields: "
                        f"{', '.join(sorted(allowed[shape]))})", spec, extra[0], element=element)
    num = lambda key, default=None, unit=None: (  # noqa: E731
        ctx.numeric(spec[key], f"element '{element}' waveform {key}", unit, spec, key) if key in spec else default)
    try:
        if shape in ("sine", "cosine"):
            cls = wf.Sine if shape == "sine" else wf.Cosine
            return cls(amplitude=num("amplitude", 1.0, unit), frequency=num("frequency", 1.0, "Hz"),
                       phase=num("phase", 0.0, "rad"), offset=num("offset", 0.0, unit))
        if shape == "multisine":
            comps = spec.get("components")
            if not isinstance(comps, list) or not comps:
                raise ctx.error(NetlistError, "multisine needs 'components:' (a list of sine/cosine mappings)",
                                spec, "components", element=element)
            parts = []
            for c in comps:
                if isinstance(c, dict) and "shape" not in c:
                    c = with_line({**c, "shape": "sine"}, c)
                parts.append(read_waveform(ctx, c, element, syms, unit))
            return wf.Multisine(components=parts, offset=num("offset", 0.0, unit))
        if shape == "constant":
            return wf.Constant(level=num("value", 0.0, unit))
        if shape == "ramp":
            return wf.Ramp(slope=num("slope", 1.0, unit and f"({unit})/s"), offset=num("offset", 0.0, unit))
        if shape == "table":
            return _table(ctx, spec, element, unit)
        return _iso8608(ctx, spec, element, unit, num)
    except RegshockError as exc:
        if exc.file:
            raise
        raise ctx.error(type(exc), f"waveform {shape}: {exc.message}", spec, element=element) from None
    except (ValueError, TypeError, OverflowError) as exc:
        raise ctx.error(NetlistError, f"waveform {shape}: {exc}", spec, element=element) from None


def _iso8608(ctx: Context, spec: Any, element: str, unit: str | None, num) -> wf.RoadProfile:
    """An ISO 8608 road: its height on a displacement source, its vertical velocity (the exact
    derivative) on a velocity source. Spacing 'adaptive' (the default) is refined at the
    network's poles once the netlist is built (io.road_reader)."""
    if unit not in ("m", "m/s"):
        raise ctx.error(NetlistError, "iso8608 is a road profile: use it on a displacement_source (the road's "
                        "height) or a velocity_source (its vertical velocity)", spec, "shape", element=element)
    band = spec.get("band", list(wf.ISO8608_BAND))
    if not isinstance(band, list) or len(band) != 2:
        raise ctx.error(NetlistError, "iso8608 band must be a list [lo, hi] of spatial frequencies in cycles/m",
                        spec, "band", element=element)
    band = [ctx.numeric(b, f"element '{element}' waveform band", "1/m", spec, "band") for b in band]
    road = wf.iso8608(str(spec.get("road_class", "C")), speed=num("speed", 10.0, "m/s"),
                      length=num("length", 100.0, "m"), seed=whole_number(ctx, spec, "seed", 0, element, num),
                      n_frequencies=whole_number(ctx, spec, "n_frequencies", 200, element, num),
                      band=tuple(band), spacing=str(spec.get("spacing", "adaptive")))
    return road.velocity() if unit == "m/s" else road


def whole_number(ctx: Context, spec: Any, key: str, default: int, element: str | None, num) -> int:
    """A field that must be a whole number >= 0 (seed, n_frequencies)."""
    value = num(key, default)
    if value != int(value) or value < 0:
        raise ctx.error(NetlistError, f"{key} must be a whole number >= 0, got {value:g}", spec, key, element=element)
    return int(value)


def _table(ctx: Context, spec: Any, element: str, unit: str | None = None) -> wf.Table:
    if "file" in spec:
        import csv
        target = resolve_file(ctx, spec["file"], spec, "file", "table file", element)
        try:
            text = read_text_file(target, what="table file")
        except RegshockError as exc:
            raise ctx.error(NetlistError, exc.message, spec, "file", element=element) from None
        rows = [r for r in csv.reader(text.splitlines()) if r and not r[0].lstrip().startswith("#")]
        try:
            start = 0 if is_number(rows[0][0]) else 1
            times = [float(r[0]) for r in rows[start:]]
            values = [float(r[1]) for r in rows[start:]]
        except (ValueError, IndexError):
            raise ctx.error(NetlistError, f"table file '{target}' must have two numeric columns time,value",
                            spec, "file", element=element) from None
    else:
        t, v = spec.get("time"), spec.get("value")
        if not isinstance(t, list) or not isinstance(v, list):
            raise ctx.error(NetlistError, "table needs 'time:' and 'value:' lists (or 'file:')", spec,
                            element=element)
        times = [ctx.numeric(x, f"element '{element}' table time", "s", spec, "time") for x in t]
        values = [ctx.numeric(x, f"element '{element}' table value", unit, spec, "value") for x in v]
    return wf.Table(times=times, values=values)

