"""The YAML netlist of a designed shock absorber in its quarter car (DESIGN section 7).

Every design value is a named parameter (so `regshock sweep --grid R_L=...` works) and every
element is a library type: lead_screw, mmr, gear, inertia, dc_generator, resistor. The
`linear` twin replaces the MMR by a rigid 1:1 coupling (the thesis's non-switching case).

With ``RealContacts`` the netlist is the absorber with its real limits (issue 21): a bump and a
rebound ``end_stop`` at +-stroke between body and wheel (the stroke is the stops' travel), and
on a tyre the ``tyre_contact`` that can only push, its preload the static load (m_s + m_u) g_n.
Stop gaps count from the start of a run, so such a netlist runs a transient from the static
equilibrium (whole road periods, averaged over the last one), never a steady state, whose
displacements would count from a point of the orbit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .spec import Road, Vehicle

__all__ = ["AbsorberValues", "RealContacts", "netlist_text", "ROAD_NAME", "LOAD_NAME", "STOP_NAMES", "GRAVITY"]

ROAD_NAME = "road"
LOAD_NAME = "load"
STOP_NAMES = ("bump_stop", "rebound_stop")
GRAVITY = 9.81                  # m/s^2, for the tyre's static load


@dataclass(frozen=True)
class RealContacts:
    """The stops at +-stroke [m] (stiffness [N/m], damping [N s/m]) and the run: `periods` of
    a road sine from the static equilibrium, averaged over the last (an ISO road: its own
    transient)."""
    stroke: float
    stiffness: float
    damping: float
    periods: int = 20


@dataclass(frozen=True)
class AbsorberValues:
    """SI values of one design: screw lead [m], gear ratio, inertias [kg m^2], generator
    constant [N m/A], resistances [ohm], damping [N s/m; N m s/rad]."""
    lead: float
    gear_ratio: float
    j_screw: float             # screw + MMR gears, on the screw shaft
    j_generator: float
    j_flywheel: float
    k_e: float
    r_in: float
    r_load: float
    c_v: float
    c_m: float


def _g(x: float) -> str:
    return repr(float(x))


def _parameters(vehicle: Vehicle, road: Road, v: AbsorberValues,
                contacts: RealContacts | None = None) -> list[tuple[str, str, str]]:
    rows = [("m_s", f"{_g(vehicle.sprung_mass)} kg", "sprung mass"),
            ("k_s", f"{_g(vehicle.suspension_stiffness)} N/m", "suspension stiffness")]
    if not vehicle.wheel_follows_road:
        rows += [("m_u", f"{_g(vehicle.unsprung_mass)} kg", "unsprung mass"),
                 ("k_t", f"{_g(vehicle.tyre_stiffness)} N/m", "tyre stiffness")]
    if road.is_sine:
        rows += [("X", f"{_g(road.amplitude)} m", "road amplitude"), ("f", f"{_g(road.frequency)} Hz", "road frequency")]
    rows += [("lead", f"{_g(v.lead)} m", "screw lead"), ("r_g", _g(v.gear_ratio), "MMR gear ratio (generator/screw)"),
             ("J_s", f"{_g(v.j_screw)} kg*m^2", "screw and MMR gears, on the screw shaft"),
             ("J_g", f"{_g(v.j_generator)} kg*m^2", "generator rotor"),
             ("J_f", f"{_g(v.j_flywheel)} kg*m^2", "flywheel (0: none)"),
             ("k_e", f"{_g(v.k_e)} N*m/A", "generator constant"), ("R_in", f"{_g(v.r_in)} ohm", "winding"),
             ("R_L", f"{_g(v.r_load)} ohm", "load resistance"), ("c_v", f"{_g(v.c_v)} N*m*s/rad", "generator viscous loss"),
             ("c_m", f"{_g(v.c_m)} N*s/m", "mechanical damping of screw, nut and gears")]
    if contacts is not None:
        rows += [("stroke", f"{_g(contacts.stroke)} m", "travel of the bump and rebound stops from equilibrium"),
                 ("k_stop", f"{_g(contacts.stiffness)} N/m", "stiffness of each stop"),
                 ("c_stop", f"{_g(contacts.damping)} N*s/m", "damping of each stop")]
        if not vehicle.wheel_follows_road:
            rows += [("g_n", f"{_g(GRAVITY)} m/s^2", "gravity, for the static tyre load"),
                     ("W_t", "(m_s + m_u) * g_n", "static tyre load (the tyre_contact's preload)")]
    return rows


def _road_element(road: Road) -> str:
    if road.is_sine:
        wave = "{shape: sine, amplitude: X, frequency: f}"
    else:
        wave = (f"{{shape: iso8608, road_class: {road.iso_class}, speed: {_g(road.speed)} m/s, "
                f"length: {_g(road.length)} m, seed: {road.seed}}}")
    return f"  - {{name: {ROAD_NAME}, type: displacement_source, nodes: [r, ground], waveform: {wave}}}"


def _elements(vehicle: Vehicle, road: Road, v: AbsorberValues, linear: bool,
              contacts: RealContacts | None = None) -> list[str]:
    wheel = "r" if vehicle.wheel_follows_road else "wheel"
    rows = [_road_element(road)]
    if not vehicle.wheel_follows_road:
        rows += ["  - {name: tyre, type: tyre_contact, nodes: [r, wheel], k: k_t, preload: W_t}" if contacts else
                 "  - {name: tyre, type: spring, nodes: [r, wheel], k: k_t}",
                 "  - {name: unsprung, type: mass, nodes: [wheel], m: m_u}"]
    rows += [f"  - {{name: suspension, type: spring, nodes: [body, {wheel}], k: k_s}}"]
    if v.c_m > 0:
        rows.append(f"  - {{name: mechanical, type: damper, nodes: [body, {wheel}], c: c_m}}")
    rows.append(f"  - {{name: screw, type: lead_screw, nodes: [body, {wheel}, w_s, ground], l: lead}}")
    if v.j_screw > 0:
        rows.append("  - {name: screw_inertia, type: inertia, nodes: [w_s], J: J_s}")
    if linear:
        rows.append("  - {name: coupling, type: gear, nodes: [w_s, ground, w_m, ground], r: 1}")
    else:
        rows.append("  - {name: rectifier, type: mmr, nodes: [w_s, ground, w_m, ground]}")
    rows += ["  - {name: gearbox, type: gear, nodes: [w_m, ground, w_g, ground], r: r_g}",
             "  - {name: generator, type: dc_generator, nodes: [w_g, ground, t, ground], "
             "k: k_e, J: J_g, c_v: c_v, r_i: R_in}"]
    if v.j_flywheel > 0:
        rows.append("  - {name: flywheel, type: inertia, nodes: [w_g], J: J_f}")
    rows += [f"  - {{name: {LOAD_NAME}, type: resistor, nodes: [t, ground], R: R_L}}",
             "  - {name: sprung, type: mass, nodes: [body], m: m_s}"]
    if contacts is not None:
        bump, rebound = STOP_NAMES
        rows += [f"  - {{name: {bump}, type: end_stop, nodes: [{wheel}, body], gap: stroke, k: k_stop, c: c_stop}}",
                 f"  - {{name: {rebound}, type: end_stop, nodes: [body, {wheel}], gap: stroke, k: k_stop, c: c_stop}}"]
    return rows


def _analysis(road: Road, contacts: RealContacts | None = None) -> str:
    if road.is_sine and contacts is not None:
        n = contacts.periods
        return f"  - {{type: transient, t_end: {n}/f, average_from: {n - 1}/f}}"
    if road.is_sine:
        return "  - {type: steady_state}"
    t_end = road.length / road.speed
    return f"  - {{type: transient, t_end: {_g(t_end)} s, average_from: {_g(t_end / 5)} s}}"


def netlist_text(name: str, description: str, vehicle: Vehicle, road: Road, values: AbsorberValues,
                 linear: bool = False, contacts: RealContacts | None = None) -> str:
    """YAML netlist (format 1) of the quarter car with this absorber (with `contacts`: its
    stops and tyre contact, run as a transient from the static equilibrium)."""
    desc = "\n".join("  " + line for line in description.strip().splitlines())
    rows = _parameters(vehicle, road, values, contacts)
    width = max(len(f"{n}: {q}") for n, q, _ in rows)
    params = [f"  {f'{n}: {q}':<{width}}   # {c}" for n, q, c in rows]
    wheel = "r" if vehicle.wheel_follows_road else "wheel"
    outputs = f"outputs: [body, {wheel}, suspension.flow, sprung.flow, {LOAD_NAME}.power, generator.power]"
    lines = ["regshock: 1", f"name: {name}{'-linear' if linear else ''}", "description: >", desc,
             "parameters:", *params, "elements:", *_elements(vehicle, road, values, linear, contacts), outputs,
             "analyses:", _analysis(road, contacts), ""]
    return "\n".join(lines)


def translational_ratio(values: AbsorberValues) -> float:
    """Generator speed per unit relative velocity, 2 pi r_g / l [rad/m]."""
    return 2 * math.pi * values.gear_ratio / values.lead
