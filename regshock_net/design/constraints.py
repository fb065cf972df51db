"""One candidate design (catalogue parts plus lead, gear ratio, flywheel and load) and every
chapter 7 constraint on it, each with its equation, value, limit and margin."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from . import equations as eq
from .netlist import AbsorberValues, translational_ratio
from .performance import Performance, equivalent_car, linear_performance
from .spec import Bearing, DesignSpec, Flywheel, Generator, LeadScrew, MMRModule

__all__ = ["Constraint", "Candidate", "evaluate_candidate", "with_performance", "OPEN_CIRCUIT"]

OPEN_CIRCUIT = 1e9          # ohm: the load of a candidate whose losses alone exceed the damping
DISPLAY = {"m": ("mm", 1e3), "rad": ("deg", 180 / math.pi), "rad/s": ("rpm", 60 / (2 * math.pi)),
           "1/s": ("rad/s", 1.0), "1": ("", 1.0)}


@dataclass(frozen=True)
class Constraint:
    """value <= limit (sense '<=') or value >= limit ('>='), SI values with their unit."""
    key: str
    name: str
    value: float
    limit: float
    sense: str
    unit: str = "1"

    @property
    def holds(self) -> bool:
        tol = 1e-9 * abs(self.limit)
        return self.value <= self.limit + tol if self.sense == "<=" else self.value >= self.limit - tol

    @property
    def utilisation(self) -> float:
        """value / limit ('<=') or limit / value ('>='): above 1 the constraint fails."""
        num, den = (self.value, self.limit) if self.sense == "<=" else (self.limit, self.value)
        if den > 0:
            return num / den
        return 0.0 if num <= 0 else math.inf        # a limit of zero (no lift-off): met or not

    @property
    def shortfall(self) -> float:
        """By how much [SI] the value misses its limit (<= 0 when it holds)."""
        return self.value - self.limit if self.sense == "<=" else self.limit - self.value

    def shown(self, x: float) -> str:
        unit, scale = DISPLAY.get(self.unit, (self.unit, 1.0))
        return f"{x * scale:.4g}{' ' + unit if unit else ''}"

    def describe(self) -> str:
        verdict = "ok" if self.holds else f"FAILS by {self.shown(self.shortfall)}"
        return f"{self.name}: {self.shown(self.value)} {self.sense} {self.shown(self.limit)} ({verdict})"

    def to_json(self) -> dict:
        return {"key": self.key, "name": self.name, "value": self.value, "limit": self.limit, "sense": self.sense,
                "unit": self.unit, "holds": self.holds, "utilisation": self.utilisation}


@dataclass
class Candidate:
    """Catalogue parts with the design values they give, their performance and constraints."""
    screw: LeadScrew
    bearing: Bearing
    mmr: MMRModule
    generator: Generator
    flywheel: Flywheel
    values: AbsorberValues
    performance: Performance
    constraints: list[Constraint] = field(default_factory=list)

    @property
    def feasible(self) -> bool:
        return all(c.holds for c in self.constraints)

    @property
    def worst(self) -> Constraint:
        """The constraint closest to (or furthest past) its limit."""
        return max(self.constraints, key=lambda c: c.utilisation)

    @property
    def label(self) -> str:
        return (f"screw {self.screw.name}, {self.mmr.name} (r_g {self.values.gear_ratio:g}), generator "
                f"{self.generator.name}, flywheel {self.flywheel.name}")

    def constraint(self, key: str) -> Constraint:
        return next(c for c in self.constraints if c.key == key)


def _damping(spec: DesignSpec, values: AbsorberValues) -> tuple[float, float, float, float]:
    """(b, zeta with the generator open, shorted, and with the load) of a design."""
    car, dampers = equivalent_car(spec.vehicle, values)
    n = translational_ratio(values)
    fixed = dampers["mechanical"] + dampers["generator_loss"]
    short = fixed + n ** 2 * values.k_e ** 2 / values.r_in
    v = spec.vehicle

    def zeta(c: float) -> float:
        return eq.damping_ratio(c, v.suspension_stiffness, v.sprung_mass, car.b)
    return car.b, zeta(fixed), zeta(short), zeta(car.c)


def _load_for_target(spec: DesignSpec, values: AbsorberValues) -> float:
    """R_L that gives the target damping ratio; OPEN_CIRCUIT or 0 where none can."""
    b, z_open, z_short, _ = _damping(spec, values)
    target = spec.absorber.damping_ratio
    if z_open >= target:
        return OPEN_CIRCUIT
    if z_short <= target:
        return 0.0
    v, n = spec.vehicle, translational_ratio(values)
    c_needed = eq.damping_for_ratio(target, v.suspension_stiffness, v.sprung_mass, b)
    c_electric = c_needed - values.c_m - n ** 2 * values.c_v
    return eq.load_for_damping(c_electric / n ** 2, values.k_e, values.r_in)


def evaluate_candidate(spec: DesignSpec, screw: LeadScrew, bearing: Bearing, mmr: MMRModule, generator: Generator,
                       flywheel: Flywheel, *, lead: float | None = None, gear_ratio: float | None = None,
                       j_flywheel: float | None = None, r_load: float | None = None,
                       damping_tolerance: float = 0.0) -> Candidate:
    """A candidate with its load from the target damping ratio (or the given r_load, then the
    damping ratio must lie within damping_tolerance of the target) and all its constraints."""
    values = AbsorberValues(lead or screw.lead, gear_ratio or mmr.gear_ratio, screw.inertia + mmr.inertia,
                            generator.inertia, flywheel.inertia if j_flywheel is None else j_flywheel,
                            generator.k_e, generator.r_in, 1.0, generator.c_v, spec.absorber.mechanical_damping)
    if r_load is None:
        values = _replace_load(values, _load_for_target(spec, values))
    else:
        values = _replace_load(values, r_load)
    perf = linear_performance(spec.vehicle, spec.road, values)
    cand = Candidate(screw, bearing, mmr, generator, flywheel, values, perf)
    cand.constraints = _constraints(spec, cand, r_load is not None, damping_tolerance)
    return cand


def with_performance(spec: DesignSpec, cand: Candidate, performance: Performance, load_given: bool = False,
                     damping_tolerance: float = 0.0) -> Candidate:
    """The candidate with another performance (e.g. the exact one) and its constraints anew."""
    out = Candidate(cand.screw, cand.bearing, cand.mmr, cand.generator, cand.flywheel, cand.values, performance)
    out.constraints = _constraints(spec, out, load_given, damping_tolerance)
    return out


def _replace_load(values: AbsorberValues, r_load: float) -> AbsorberValues:
    from dataclasses import replace
    return replace(values, r_load=r_load)


def _constraints(spec: DesignSpec, cand: Candidate, load_given: bool, tolerance: float) -> list[Constraint]:
    a, v, s, val, perf = spec.absorber, spec.vehicle, cand.screw, cand.values, cand.performance
    angle = eq.lead_angle(val.lead, s.mean_diameter)
    screw_speed = eq.screw_speed(val.lead, perf.relative_velocity)
    b, z_open, z_short, z_now = _damping(spec, val)
    wn = eq.natural_frequency(v.suspension_stiffness, v.sprung_mass, b)
    out = [Constraint("lead_angle_min", "lead angle, eq 7-1", angle, a.lead_angle_min, ">=", "rad"),
           Constraint("lead_angle_max", "lead angle, eq 7-1", angle, a.lead_angle_max, "<=", "rad"),
           Constraint("screw_length", "screw length >= 2 x stroke + margin + fittings (7.2.3)", s.length,
                      2 * a.stroke + a.length_margin + a.fitting_length, ">=", "m"),
           Constraint("critical_speed", "screw speed <= 80 % critical speed, eqs 7-2, 7-3", screw_speed,
                      eq.allowable_screw_speed(s.minor_diameter, s.length, s.end_fixity), "<=", "rad/s"),
           Constraint("bearing_speed", f"screw speed <= bearing {cand.bearing.name} limit, eq 7-4", screw_speed,
                      eq.bearing_speed_limit(cand.bearing.speed_factor, cand.bearing.pitch_diameter), "<=", "rad/s"),
           Constraint("rated_speed", "generator speed <= rated speed", translational_ratio(val) * perf.relative_velocity,
                      cand.generator.rated_speed, "<=", "rad/s"),
           Constraint("stroke", "suspension travel <= stroke limit (7.2.2)", perf.stroke, a.stroke, "<=", "m"),
           Constraint("inertance_ratio", "inertance-to-mass ratio b / m_s (7.1)", eq.inertance_ratio(b, v.sprung_mass),
                      a.inertance_ratio_max, "<=", "1"),
           Constraint("natural_frequency_min", "natural frequency (7.1)", wn, a.natural_frequency_min, ">=", "1/s"),
           Constraint("natural_frequency_max", "natural frequency (7.1)", wn, a.natural_frequency_max, "<=", "1/s")]
    target = a.damping_ratio
    if load_given:
        out += [Constraint("damping_ratio_min", "damping ratio (7.1, 7.2.5)", z_now, target * (1 - tolerance), ">="),
                Constraint("damping_ratio_max", "damping ratio (7.1, 7.2.5)", z_now, target * (1 + tolerance), "<=")]
    else:
        out += [Constraint("damping_open", "damping ratio of the losses alone (generator open) <= target",
                           z_open, target, "<="),
                Constraint("damping_short", "damping ratio with the generator shorted >= target", z_short, target, ">=")]
    return out
