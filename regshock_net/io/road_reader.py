"""The `road:` shorthand of a netlist: an ISO 8608 road on the tyre's source.

    road: {class: C, speed: 20 m/s, seed: 1, source: road, n_frequencies: 200,
           length: 100 m, spacing: adaptive, band: [0.011, 2.83]}

sets the waveform of the named displacement source (its height) or velocity source (its
vertical velocity) to the road; `source` may be left out when the netlist has one such source.
Spacing 'adaptive' (the default) packs the sines at the network's poles, so that every mode
of the car is resolved; the same refinement is applied to any `shape: iso8608` waveform.

Several wheels on one road (``core.road_tracks``):

    road: {class: C, speed: V, sources: {road_f: 0 m, road_r: wheelbase}}
    road: {class: C, speed: V, track_width: 1.5 m, coherence: isotropic,
           left: {road_fl: 0 m, road_rl: wheelbase}, right: {road_fr: 0 m, road_rr: wheelbase}}

map each source to its distance [m] behind the leading axle (its road is the leading one's,
delayed exactly by distance / speed); `left:` and `right:` are the two wheel paths, the right
one correlated with the left through the coherence model.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..core import road_tracks as rt
from ..core import waveforms as wf
from ..core.errors import NetlistError, RegshockError
from ..core.network import Network
from .netlist_context import Context, line_of, with_line
from .waveform_reader import whole_number

ROAD_SOURCES = wf.ROAD_SOURCES

ROAD_KEYS = ("class", "speed", "source", "seed", "n_frequencies", "length", "spacing", "band", "sources", "left",
             "right", "track_width", "coherence")
TRACKS = ("sources", "left", "right")         # the mappings source -> distance behind, per track


@dataclass
class RoadSpec:
    """A `road:` entry, its values in SI."""
    road_class: str
    speed: float                  # [m/s]
    source: str
    seed: int = 0
    n_frequencies: int = 200
    length: float = 100.0         # [m]
    spacing: str = "adaptive"
    band: tuple[float, float] = wf.ISO8608_BAND   # [cycles/m]
    line: int | None = None
    placements: tuple[tuple[str, int, float], ...] = ()   # (source, track 0 left / 1 right, distance [m])
    track_width: float = 0.0      # [m] between the wheel paths
    coherence: str = "isotropic"

    @property
    def sources(self) -> tuple[str, ...]:
        """Every source the road drives."""
        return tuple(p[0] for p in self.placements) or (self.source,)


def prepare_road(ctx: Context, data: dict, elements: list) -> tuple[RoadSpec | None, list]:
    """Read `road:` (None if absent) and return the element list with a placeholder waveform on
    the road's source (the road itself is set by ``apply_road`` once the network is built)."""
    spec = data.get("road")
    if spec is None:
        return None, elements
    if not isinstance(spec, dict):
        raise ctx.error(NetlistError, "'road:' must be a mapping {class, speed, source, seed, n_frequencies, ...}",
                        data, "road")
    extra = sorted(set(map(str, spec)) - set(ROAD_KEYS))
    if extra:
        raise ctx.error(NetlistError, f"road: no field '{extra[0]}' (fields: {', '.join(ROAD_KEYS)})", spec, extra[0])
    road = _read_spec(ctx, spec, elements)
    out = []
    for item in elements:
        if isinstance(item, dict) and str(item.get("name")) in road.sources:
            name = str(item.get("name"))
            if "waveform" in item:
                raise ctx.error(NetlistError, f"element '{name}' has a waveform and 'road:' drives it too; "
                                f"remove one of them", item, "waveform", element=name)
            item = with_line({**item, "waveform": {"shape": "constant", "value": 0}}, item)
        out.append(item)
    return road, out


def _read_spec(ctx: Context, spec: dict, elements: list) -> RoadSpec:
    if "class" not in spec or "speed" not in spec:
        raise ctx.error(NetlistError, "road: needs 'class:' (A-H) and 'speed:' (e.g. 20 m/s)", spec)
    road_class = str(spec["class"])
    try:
        wf.iso8608_roughness(road_class)
    except RegshockError as exc:
        raise ctx.error(NetlistError, f"road: {exc.message}", spec, "class") from None
    speed = ctx.numeric(spec["speed"], "road speed", "m/s", spec, "speed")
    if speed <= 0:
        raise ctx.error(NetlistError, f"road speed must be > 0, got {speed:g} m/s", spec, "speed")
    num = lambda key, default=None, unit=None: (  # noqa: E731
        ctx.numeric(spec[key], f"road {key}", unit, spec, key) if key in spec else default)
    band = spec.get("band", list(wf.ISO8608_BAND))
    if not isinstance(band, list) or len(band) != 2:
        raise ctx.error(NetlistError, "road band must be a list [lo, hi] in cycles/m", spec, "band")
    spacing = str(spec.get("spacing", "adaptive"))
    if spacing not in wf.ROAD_SPACINGS:
        raise ctx.error(NetlistError, f"road spacing must be one of {', '.join(wf.ROAD_SPACINGS)}, got '{spacing}'",
                        spec, "spacing")
    placements = _placements(ctx, spec, elements)
    return RoadSpec(road_class.upper(), speed, placements[0][0] if placements else _source(ctx, spec, elements),
                    whole_number(ctx, spec, "seed", 0, None, num),
                    whole_number(ctx, spec, "n_frequencies", 200, None, num), num("length", 100.0, "m"), spacing,
                    tuple(ctx.numeric(b, "road band", "1/m", spec, "band") for b in band), line_of(spec),
                    placements, *_tracks(ctx, spec, placements))


def _placements(ctx: Context, spec: dict, elements: list) -> tuple[tuple[str, int, float], ...]:
    """(source, track, distance behind [m]) from `sources:` (one track) or `left:` and `right:`."""
    given = [k for k in TRACKS if k in spec]
    if not given:
        return ()
    if "source" in spec:
        raise ctx.error(NetlistError, "road: give 'source:' (one wheel) or 'sources:' / 'left:' and 'right:' "
                        "(several), not both", spec, "source")
    if given != ["sources"] and given != ["left", "right"]:
        raise ctx.error(NetlistError, "road: give 'sources:' (one track) or both 'left:' and 'right:' (two "
                        "tracks)", spec, given[0])
    out = []
    for track, key in enumerate(given):
        entry = spec[key]
        if not isinstance(entry, dict) or not entry:
            raise ctx.error(NetlistError, f"road {key}: map each source to its distance behind the leading axle, "
                            f"e.g. {{road_f: 0 m, road_r: 2.7 m}}", spec, key)
        for name, distance in entry.items():
            source = _source(ctx, {"source": name}, elements, line_of(spec, key))
            if any(p[0] == source for p in out):
                raise ctx.error(NetlistError, f"road: source '{source}' is placed twice", spec, key, element=source)
            out.append((source, track, ctx.numeric(distance, f"road distance of {source}", "m", entry, name)))
    return tuple(out)


def _tracks(ctx: Context, spec: dict, placements: tuple) -> tuple[float, str]:
    """(track width [m], coherence model) of a two-track road; refused on one track."""
    two = any(p[1] == 1 for p in placements)
    for key in ("track_width", "coherence"):
        if key in spec and not two:
            raise ctx.error(NetlistError, f"road {key}: applies to a two-track road (left: and right:)", spec, key)
    if not two:
        return 0.0, "isotropic"
    coherence = str(spec.get("coherence", "isotropic"))
    if coherence not in rt.COHERENCE_MODELS:
        raise ctx.error(NetlistError, f"road coherence must be one of {', '.join(rt.COHERENCE_MODELS)}, got "
                        f"'{coherence}'", spec, "coherence")
    if "track_width" not in spec and coherence == "isotropic":
        raise ctx.error(NetlistError, "road: a two-track road needs 'track_width:' (the distance between the "
                        "wheel paths, e.g. 1.5 m)", spec)
    width = ctx.numeric(spec.get("track_width", 0.0), "road track_width", "m", spec, "track_width")
    if coherence == "isotropic" and not width > 0:
        raise ctx.error(NetlistError, f"road track_width must be > 0, got {width:g} m", spec, "track_width")
    return width, coherence


def _source(ctx: Context, spec: dict, elements: list, line: int | None = None) -> str:
    """The road's source: the one named (a displacement or velocity source at the top level),
    else the netlist's only such source."""
    items = {str(e.get("name")): e for e in elements if isinstance(e, dict)}
    roads = [n for n, e in items.items() if str(e.get("type")) in ROAD_SOURCES]
    if "source" not in spec:
        if len(roads) != 1:
            raise ctx.error(NetlistError, f"road: name the source it drives ('source:'); road sources: "
                            f"{', '.join(roads) or 'none (add a displacement_source at the tyre)'}", spec)
        return roads[0]
    name = str(spec["source"])
    where = dict(file=ctx.path, line=line if line is not None else line_of(spec, "source"))
    if name not in items:
        raise NetlistError(f"road: source '{name}' is not an element of the netlist; road sources: "
                           f"{', '.join(roads) or 'none (add a displacement_source at the tyre)'}", **where)
    typ = str(items[name].get("type"))
    if typ not in ROAD_SOURCES:
        raise NetlistError(f"road: source '{name}' is a {typ}; the road drives a displacement_source "
                           f"(the tyre's contact point) or a velocity_source", element=name, **where)
    return name


def apply_road(ctx: Context, road: RoadSpec | None, net: Network) -> None:
    """Put the road on its source, and refine every adaptive ISO 8608 waveform at the
    network's poles (computed once)."""
    targets = [e for e in net.elements.values() if isinstance(getattr(e, "waveform", None), wf.RoadProfile)
               and e.waveform.spacing == "adaptive" and not e.waveform.peaks]
    if road is None and not targets:
        return
    from ..analyses.random_response import road_peaks      # only for netlists with a road
    try:
        peaks = road_peaks(net)
    except RegshockError as exc:
        raise exc.located(ctx.path, road.line if road else None) from None
    for el in targets:
        w = el.waveform
        refined = wf.iso8608(w.road_class, w.speed, w.length, w.seed, w.n_frequencies, w.band, w.spacing, peaks)
        el.waveform = refined.velocity() if w.derivative else refined
    if road is not None:
        try:
            profile = wf.iso8608(road.road_class, road.speed, road.length, road.seed, road.n_frequencies, road.band,
                                 road.spacing, peaks if road.spacing == "adaptive" else ())
            tracks = (profile, rt.parallel_track(profile, road.track_width, road.coherence)
                      if any(p[1] for p in road.placements) else None)
            placed = [(name, rt.delayed(tracks[track], d)) for name, track, d in road.placements] or \
                [(road.source, profile)]
        except RegshockError as exc:
            raise NetlistError(f"road: {exc.message}", file=ctx.path, line=road.line) from None
        for name, height in placed:
            el = net.elements[name]
            el.waveform = height.velocity() if ROAD_SOURCES[el.type_name] else height
