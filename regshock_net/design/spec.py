"""The inputs of the chapter 7 design: a design spec (vehicle, road, absorber limits) and a
component catalogue (lead screws, bearings, MMR gear modules, generators, flywheels), read
from YAML with units. Every value is SI after reading; every error names the file, the line
and the field, and says what to write instead.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from ..core.errors import RegshockError
from ..core.limits import check_road_size
from ..core.names import check_label
from ..core.units import angle_units, quantity_dimension, registry
from ..io.netlist_context import Context, line_of
from ..io.yaml_reader import load_yaml, load_yaml_file

from .equations import END_FIXITY

POLICIES = ("allowed", "forbidden")     # of a stop contact or a lift-off in the exact check
ROAD_SINES = 200          # sines of a design's ISO 8608 road (performance.road_components: iso8608's default)

__all__ = ["DesignError", "Vehicle", "Road", "Absorber", "DesignSpec", "LeadScrew", "Bearing",
           "MMRModule", "Generator", "Flywheel", "Catalogue", "load_spec", "load_catalogue",
           "spec_from_mapping", "catalogue_from_mapping"]


class DesignError(RegshockError):
    """A design spec or catalogue that is malformed, or a design no catalogue part can meet."""


# --- the spec ------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Vehicle:
    """Quarter car [kg, N/m]; with wheel_follows_road the road drives the wheel (thesis ch 6-7)."""
    sprung_mass: float
    suspension_stiffness: float
    unsprung_mass: float | None = None
    tyre_stiffness: float | None = None
    wheel_follows_road: bool = True
    lift_off: str = "forbidden"         # on_tyre: "forbidden" (a lift-off fails the exact check) or "allowed"


@dataclass(frozen=True)
class Road:
    """A road sine (amplitude [m], frequency [Hz]) or an ISO 8608 road (class, speed [m/s])."""
    amplitude: float | None = None
    frequency: float | None = None
    iso_class: str | None = None
    speed: float | None = None
    length: float = 100.0
    seed: int = 0

    @property
    def is_sine(self) -> bool:
        return self.iso_class is None


@dataclass(frozen=True)
class Absorber:
    """Limits and targets of the shock absorber (thesis sections 7.1, 7.2.2-7.2.5)."""
    stroke: float                                  # m, the +- travel allowed from equilibrium
    damping_ratio: float
    mechanical_damping: float = 0.0                # N s/m, c_m of the screw, nut and gears
    lead_angle_min: float = math.radians(10.0)     # rad
    lead_angle_max: float = math.radians(30.0)     # rad (thesis: above 30 deg rarely made)
    inertance_ratio_max: float = 10.0              # beta = b / m_s (thesis 7.1)
    natural_frequency_min: float = 0.3             # rad/s (thesis 7.1)
    natural_frequency_max: float = 100.0           # rad/s
    length_margin: float = 0.040                   # m of screw beyond the travel (7.2.3)
    fitting_length: float = 0.060                  # m for the nut and coupling (7.2.3)
    stop_stiffness: float = 2.0e5                  # N/m of the bump and rebound stops at +-stroke (assumed)
    stop_damping: float = 0.0                      # N s/m of each stop
    stop_force_max: float | None = None            # N: the largest force a stop may take (None: no limit)
    stop_contact: str = "allowed"                  # "allowed" (reported) or "forbidden" (travel <= stroke)


@dataclass(frozen=True)
class DesignSpec:
    name: str
    vehicle: Vehicle
    road: Road
    absorber: Absorber
    path: str = "<spec>"


# --- the catalogue -------------------------------------------------------------------------------

@dataclass(frozen=True)
class LeadScrew:
    name: str
    lead: float                 # m per turn
    diameter: float             # m, nominal
    minor_diameter: float       # m, eq 7-3's d
    mean_diameter: float        # m, eq 7-1's 2 r_m
    length: float               # m, unsupported length l_b
    end_fixity: str
    inertia: float              # kg m^2
    bearing: str
    starts: int = 1


@dataclass(frozen=True)
class Bearing:
    name: str
    pitch_diameter: float       # m, D_m of eq 7-4
    speed_factor: float         # m rad/s, C_r of eq 7-4 (dm*n limit)


@dataclass(frozen=True)
class MMRModule:
    name: str
    gear_ratio: float           # generator turns per screw turn
    inertia: float              # kg m^2 of the gears, clutches and shafts, at the screw shaft


@dataclass(frozen=True)
class Generator:
    name: str
    k_e: float                  # N m/A = V s/rad
    r_in: float                 # ohm
    c_v: float                  # N m s/rad
    inertia: float              # kg m^2
    rated_speed: float          # rad/s


@dataclass(frozen=True)
class Flywheel:
    name: str
    inertia: float              # kg m^2 (0: none)


@dataclass(frozen=True)
class Catalogue:
    lead_screws: tuple[LeadScrew, ...]
    bearings: Mapping[str, Bearing]
    mmr_modules: tuple[MMRModule, ...]
    generators: tuple[Generator, ...]
    flywheels: tuple[Flywheel, ...]
    path: str = "<catalogue>"


# --- reading -------------------------------------------------------------------------------------

@dataclass
class _Reader:
    """Reads fields of YAML mappings with units, naming file:line and field on error."""
    ctx: Context
    where: list[str] = field(default_factory=list)

    def error(self, message: str, obj: Any = None, key: str | None = None) -> DesignError:
        return DesignError(message, file=self.ctx.path, line=line_of(obj, key))

    def mapping(self, data: Any, key: str, what: str, required: bool = True) -> Mapping:
        value = data.get(key) if isinstance(data, Mapping) else None
        if value is None and not required:
            return {}
        if not isinstance(value, Mapping):
            got = "nothing" if value is None else type(value).__name__
            raise self.error(f"{what}: '{key}:' must be a mapping of fields, got {got}", data, key)
        return value

    def keys(self, data: Mapping, allowed: set[str], what: str) -> None:
        extra = sorted(set(map(str, data)) - allowed)
        if extra:
            raise self.error(f"{what}: unknown field '{extra[0]}'; allowed: {', '.join(sorted(allowed))}",
                             data, extra[0])

    def number(self, data: Mapping, key: str, unit: str, what: str, default: float | None = None,
               required: bool = True, positive: bool = True) -> float | None:
        if key not in data:
            if default is not None or not required:
                return default
            raise self.error(f"{what}: missing '{key}' (a quantity in {unit}, e.g. '{key}: 1 {unit}')", data)
        raw = data[key]
        if unit == "rad/s":
            _check_angular(self, raw, data, key, what)
        if unit == "rad" and not angle_units(raw):
            raise self.error(f"{what} {key}: give an angle with its unit, e.g. '20 deg', got {raw!r}", data, key)
        value = self.ctx.numeric(raw, f"{what} {key}", unit, data, key)
        if positive and value <= 0:
            raise self.error(f"{what} {key}: must be > 0, got {raw!r}", data, key)
        if not positive and value < 0:
            raise self.error(f"{what} {key}: must be >= 0, got {raw!r}", data, key)
        return value

    def text(self, data: Mapping, key: str, what: str, choices: Any = None, default: str | None = None) -> str:
        if key not in data:
            if default is not None:
                return default
            raise self.error(f"{what}: missing '{key}'", data)
        value = str(data[key])
        if choices is not None and value not in choices:
            raise self.error(f"{what} {key}: '{value}' is not one of {', '.join(choices)}", data, key)
        return value


def _check_angular(reader: _Reader, raw: Any, data: Mapping, key: str, what: str) -> None:
    """An angular speed must say rad/s or rpm: '50 Hz' would be ambiguous by 2 pi."""
    dims = quantity_dimension(raw)
    if dims is not None and dims == registry().Quantity(1, "1/s").dimensionality and not angle_units(raw):
        raise reader.error(f"{what} {key}: '{raw}' is a frequency; give an angular speed in rpm or rad/s",
                           data, key)


def _label(r: _Reader, data: Mapping, what: str) -> None:
    """The name of a spec or catalogue follows the rules of names (core.names.check_label)."""
    if data.get("name") is not None:
        try:
            check_label(data["name"], f"{what} name")
        except RegshockError as exc:
            raise r.error(exc.message, data, "name") from None


def _reader(path: str) -> _Reader:
    return _Reader(Context(path, {}))


def _load(source: str | Path | Mapping, what: str) -> tuple[Any, str]:
    if isinstance(source, Mapping):
        return source, f"<{what}>"
    path = str(source)
    if "\n" in path:
        return load_yaml(path, f"<{what}>"), f"<{what}>"
    return load_yaml_file(path), path


def load_spec(source: str | Path | Mapping) -> DesignSpec:
    """A DesignSpec from a YAML file path, YAML text or a mapping."""
    data, path = _load(source, "spec")
    return spec_from_mapping(data, path)


def spec_from_mapping(data: Any, path: str = "<spec>") -> DesignSpec:
    r = _reader(path)
    if not isinstance(data, Mapping) or data.get("regshock_design") != 1:
        raise r.error("a design spec is a YAML mapping that starts with 'regshock_design: 1'", data)
    r.keys(data, {"regshock_design", "name", "description", "vehicle", "road", "absorber"}, "spec")
    _label(r, data, "spec")
    return DesignSpec(str(data.get("name") or Path(path).stem), _vehicle(r, data), _road(r, data),
                      _absorber(r, data), path)


def _vehicle(r: _Reader, data: Mapping) -> Vehicle:
    v = r.mapping(data, "vehicle", "spec")
    r.keys(v, {"sprung_mass", "unsprung_mass", "suspension_stiffness", "tyre_stiffness", "wheel", "lift_off"},
           "vehicle")
    wheel = r.text(v, "wheel", "vehicle", ("follows_road", "on_tyre"), "follows_road")
    on_tyre = wheel == "on_tyre"
    return Vehicle(r.number(v, "sprung_mass", "kg", "vehicle"), r.number(v, "suspension_stiffness", "N/m", "vehicle"),
                   r.number(v, "unsprung_mass", "kg", "vehicle", required=on_tyre),
                   r.number(v, "tyre_stiffness", "N/m", "vehicle", required=on_tyre), not on_tyre,
                   r.text(v, "lift_off", "vehicle", POLICIES, "forbidden"))


def _road(r: _Reader, data: Mapping) -> Road:
    road = r.mapping(data, "road", "spec")
    if "iso8608" in road:
        r.keys(road, {"iso8608"}, "road")
        iso = r.mapping(road, "iso8608", "road")
        r.keys(iso, {"class", "speed", "length", "seed"}, "road iso8608")
        cls = r.text(iso, "class", "road iso8608", tuple("ABCDEFGH"))
        seed = iso.get("seed", 0)
        if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
            raise r.error(f"road iso8608 seed: must be a whole number >= 0, got {seed!r}", iso, "seed")
        length = r.number(iso, "length", "m", "road iso8608", default=100.0)
        try:
            check_road_size(length, ROAD_SINES)
        except RegshockError as exc:
            raise r.error(exc.message, iso, "length") from None
        return Road(iso_class=cls, speed=r.number(iso, "speed", "m/s", "road iso8608"), length=length, seed=seed)
    r.keys(road, {"amplitude", "frequency"}, "road (a sine: amplitude and frequency, or iso8608: {...})")
    return Road(amplitude=r.number(road, "amplitude", "m", "road"), frequency=r.number(road, "frequency", "Hz", "road"))


def _absorber(r: _Reader, data: Mapping) -> Absorber:
    a = r.mapping(data, "absorber", "spec")
    r.keys(a, {"stroke", "damping_ratio", "mechanical_damping", "lead_angle", "inertance_ratio_max",
               "natural_frequency", "length_margin", "fitting_length", "end_stops"}, "absorber")
    d = Absorber(stroke=0.0, damping_ratio=0.0)
    angle = r.mapping(a, "lead_angle", "absorber", required=False)
    r.keys(angle, {"min", "max"}, "absorber lead_angle")
    wn = r.mapping(a, "natural_frequency", "absorber", required=False)
    r.keys(wn, {"min", "max"}, "absorber natural_frequency")
    stops = r.mapping(a, "end_stops", "absorber", required=False)
    r.keys(stops, {"stiffness", "damping", "max_force", "contact"}, "absorber end_stops")
    zeta = r.number(a, "damping_ratio", "1", "absorber")
    if not 0.01 <= zeta <= 10:
        raise r.error(f"absorber damping_ratio: {zeta:g} lies outside the thesis's range 0.01 to 10", a, "damping_ratio")
    out = Absorber(
        stroke=r.number(a, "stroke", "m", "absorber"), damping_ratio=zeta,
        mechanical_damping=r.number(a, "mechanical_damping", "N*s/m", "absorber", 0.0, positive=False),
        lead_angle_min=r.number(angle, "min", "rad", "absorber lead_angle", d.lead_angle_min),
        lead_angle_max=r.number(angle, "max", "rad", "absorber lead_angle", d.lead_angle_max),
        inertance_ratio_max=r.number(a, "inertance_ratio_max", "1", "absorber", d.inertance_ratio_max),
        natural_frequency_min=r.number(wn, "min", "rad/s", "absorber natural_frequency", d.natural_frequency_min),
        natural_frequency_max=r.number(wn, "max", "rad/s", "absorber natural_frequency", d.natural_frequency_max),
        length_margin=r.number(a, "length_margin", "m", "absorber", d.length_margin, positive=False),
        fitting_length=r.number(a, "fitting_length", "m", "absorber", d.fitting_length, positive=False),
        stop_stiffness=r.number(stops, "stiffness", "N/m", "absorber end_stops", d.stop_stiffness),
        stop_damping=r.number(stops, "damping", "N*s/m", "absorber end_stops", d.stop_damping, positive=False),
        stop_force_max=r.number(stops, "max_force", "N", "absorber end_stops", required=False),
        stop_contact=r.text(stops, "contact", "absorber end_stops", POLICIES, "allowed"))
    if out.lead_angle_min >= out.lead_angle_max:
        raise r.error("absorber lead_angle: min must be below max", a, "lead_angle")
    return out


def load_catalogue(source: str | Path | Mapping) -> Catalogue:
    """A Catalogue from a YAML file path, YAML text or a mapping."""
    data, path = _load(source, "catalogue")
    return catalogue_from_mapping(data, path)


_SECTIONS = ("lead_screws", "bearings", "mmr_modules", "generators", "flywheels")


def catalogue_from_mapping(data: Any, path: str = "<catalogue>") -> Catalogue:
    r = _reader(path)
    if not isinstance(data, Mapping) or data.get("regshock_catalogue") != 1:
        raise r.error("a catalogue is a YAML mapping that starts with 'regshock_catalogue: 1'", data)
    r.keys(data, {"regshock_catalogue", "name", "description", *_SECTIONS}, "catalogue")
    _label(r, data, "catalogue")
    items = {s: _entries(r, data, s) for s in _SECTIONS}
    bearings = {b.name: b for b in (_bearing(r, e) for e in items["bearings"])}
    screws = tuple(_screw(r, e, bearings) for e in items["lead_screws"])
    return Catalogue(screws, bearings, tuple(_mmr(r, e) for e in items["mmr_modules"]),
                     tuple(_generator(r, e) for e in items["generators"]),
                     tuple(_flywheel(r, e) for e in items["flywheels"]), path)


def _entries(r: _Reader, data: Mapping, section: str) -> list[Mapping]:
    entries = data.get(section)
    if not isinstance(entries, list) or not entries:
        raise r.error(f"catalogue: '{section}:' must be a non-empty list of entries", data, section if section in data else None)
    names = set()
    for e in entries:
        if not isinstance(e, Mapping) or not isinstance(e.get("name"), (str, int)):
            raise r.error(f"catalogue {section}: every entry is a mapping with a 'name:'", e if isinstance(e, Mapping) else data, section)
        try:
            check_label(e["name"], f"catalogue {section} name")
        except RegshockError as exc:
            raise r.error(exc.message, e, "name") from None
        if str(e["name"]) in names:
            raise r.error(f"catalogue {section}: the name '{e['name']}' is used twice", e, "name")
        names.add(str(e["name"]))
    return entries


def _screw(r: _Reader, e: Mapping, bearings: Mapping[str, Bearing]) -> LeadScrew:
    what = f"lead screw '{e['name']}'"
    r.keys(e, {"name", "lead", "starts", "diameter", "minor_diameter", "mean_diameter", "length", "end_fixity",
               "inertia", "bearing", "note"}, what)
    starts = e.get("starts", 1)
    if not isinstance(starts, int) or isinstance(starts, bool) or starts < 1:
        raise r.error(f"{what} starts: a whole number >= 1, got {starts!r}", e, "starts")
    bearing = r.text(e, "bearing", what)
    if bearing not in bearings:
        raise r.error(f"{what} bearing: no bearing named '{bearing}' in the catalogue's bearings", e, "bearing")
    diameter, minor = r.number(e, "diameter", "m", what), r.number(e, "minor_diameter", "m", what)
    if minor > diameter:
        raise r.error(f"{what}: minor_diameter {minor:g} m exceeds diameter {diameter:g} m", e, "minor_diameter")
    mean = r.number(e, "mean_diameter", "m", what, default=(diameter + minor) / 2)
    return LeadScrew(str(e["name"]), r.number(e, "lead", "m", what), diameter, minor, mean,
                     r.number(e, "length", "m", what), r.text(e, "end_fixity", what, tuple(END_FIXITY)),
                     r.number(e, "inertia", "kg*m^2", what), bearing, starts)


def _bearing(r: _Reader, e: Mapping) -> Bearing:
    what = f"bearing '{e['name']}'"
    r.keys(e, {"name", "pitch_diameter", "speed_factor", "bore", "note"}, what)
    return Bearing(str(e["name"]), r.number(e, "pitch_diameter", "m", what),
                   r.number(e, "speed_factor", "m/s", what))


def _mmr(r: _Reader, e: Mapping) -> MMRModule:
    what = f"mmr module '{e['name']}'"
    r.keys(e, {"name", "gear_ratio", "inertia", "note"}, what)
    return MMRModule(str(e["name"]), r.number(e, "gear_ratio", "1", what),
                     r.number(e, "inertia", "kg*m^2", what, positive=False))


def _generator(r: _Reader, e: Mapping) -> Generator:
    what = f"generator '{e['name']}'"
    r.keys(e, {"name", "k_e", "R_in", "c_v", "J", "rated_speed", "diameter", "length", "note"}, what)
    return Generator(str(e["name"]), r.number(e, "k_e", "N*m/A", what), r.number(e, "R_in", "ohm", what),
                     r.number(e, "c_v", "N*m*s", what, positive=False), r.number(e, "J", "kg*m^2", what),
                     r.number(e, "rated_speed", "rad/s", what))


def _flywheel(r: _Reader, e: Mapping) -> Flywheel:
    what = f"flywheel '{e['name']}'"
    r.keys(e, {"name", "J", "note"}, what)
    return Flywheel(str(e["name"]), r.number(e, "J", "kg*m^2", what, positive=False))

