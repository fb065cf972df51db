"""Thesis Tables 7-3 and 7-4 recomputed under the reading of reference/thesis_cases.md item 6.

Table 7-3 converts the generator to translational units with two different ratios: its
inertia with 2 pi / (10 mm) = 628.3 rad/m (so b = 30.01 kg + J_g (200 pi)^2, the lead of
Table 7-2), its damping with 1000 rad/m (k_e in mNm/A squared; c_m + c_v = 500 + 1000 x the
printed c_v). Its c_e column is 2 zeta sqrt(k_s (m_s + b)) - c_m: the generator's c_v is left
out of the damping budget, which is why c_e + c_m + c_v overshoots 2 zeta sqrt(k_s (m_s + b))
by 1 to 5 %. R_L then follows from c_e = (1000 k_e)^2 / (R_L + R_in). No physical screw has
both ratios; `regshock design` uses one (2 pi r_g / l) for everything.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from . import equations as eq
from .spec import Generator

__all__ = ["INERTANCE_RATIO", "DAMPING_RATIO_FACTOR", "TABLE_7_3", "TABLE_7_4", "Table73Row", "table_7_3_row",
           "table_7_4_netlist", "table_7_4_row"]

INERTANCE_RATIO = 2 * math.pi / 0.010     # rad/m: Table 7-2's and 7-3's inertance conversion
DAMPING_RATIO_FACTOR = 1000.0              # rad/m: Table 7-3's conversion of k_e and c_v
M_S, K_S, C_M, B_PRIMARY, ZETA = 240.0, 16000.0, 500.0, 30.01, 0.25    # section 7.3, Table 7-2
ROAD_AMPLITUDE, ROAD_FREQUENCY = 0.1, 1.0                              # m, Hz (section 7.2.1)

# model: (w_n rad/s, b kg, R_L ohm, c_e N s/m, c_m + c_v N s/m), as printed in Table 7-3
TABLE_7_3 = {"a": (7.6, 36.13, 1.0, 549.0, 513.6), "b": (7.54, 41.15, 3.27, 559.0, 517.6),
             "c": (7.5, 44.5, 15.76, 566.0, 522.6), "d": (7.45, 48.12, 24.2, 573.0, 532.6),
             "e": (7.406, 51.7, 75.23, 580.0, 537.1), "f": (7.35, 56.39, 112.6, 589.0, 553.6)}
# model: (P_eL W, P_m W, eta_e %, eta_e-m %) of the MMR (switching) case, as printed in Table 7-4
TABLE_7_4 = {"a": (13.15, 20.47, 60.98, 23.85), "b": (16.55, 21.0, 73.15, 32.2), "c": (18.35, 21.2, 80.16, 37.12),
             "d": (19.48, 21.17, 84.9, 40.72), "e": (21.38, 21.44, 92.16, 47.6), "f": (22.88, 21.9, 91.4, 46.94)}


@dataclass(frozen=True)
class Table73Row:
    """One row of Table 7-3 recomputed: w_n [rad/s], b [kg], R_L [ohm], c_e and c_m + c_v [N s/m],
    and the damping ratio the row really has, (c_e + c_m + c_v) / (2 sqrt(k_s (m_s + b)))."""
    model: str
    natural_frequency: float
    inertance: float
    r_load: float
    c_e: float
    c_m_plus_c_v: float
    damping_ratio: float


def table_7_3_row(generator: Generator, zeta: float = ZETA) -> Table73Row:
    """Table 7-3's row for a catalogue generator (SI values), under the thesis's reading."""
    b = B_PRIMARY + generator.inertia * INERTANCE_RATIO ** 2
    c_e = eq.damping_for_ratio(zeta, K_S, M_S, b) - C_M
    c_mv = C_M + generator.c_v * DAMPING_RATIO_FACTOR ** 2
    r_load = (DAMPING_RATIO_FACTOR * generator.k_e) ** 2 / c_e - generator.r_in
    return Table73Row(generator.name, eq.natural_frequency(K_S, M_S, b), b, r_load, c_e, c_mv,
                      eq.damping_ratio(c_e + c_mv, K_S, M_S, b))


def table_7_4_netlist(generator: Generator, zeta: float = ZETA, linear: bool = False, printed: bool = True) -> str:
    """Table 7-4's quarter car for one generator (thesis_cases item 6: b_1 = 30.01 kg and
    c_m + c_v before the MMR, b_2 = J_g (200 pi)^2 and c_e after it, road 0.1 sin(2 pi t)),
    in translational units (a lead of 2 pi m makes the rotational values equal them). With
    `printed`, c_e and c_m + c_v are Table 7-3's printed values, else recomputed."""
    row = _row(generator, zeta, printed)
    b_2 = generator.inertia * INERTANCE_RATIO ** 2
    coupling = ("{name: coupling, type: gear, nodes: [w, ground, w_g, ground], r: 1}" if linear else
                "{name: rectifier, type: mmr, nodes: [w, ground, w_g, ground]}")
    return "\n".join([
        "regshock: 1", f"name: table-7-4-{generator.name}{'-linear' if linear else ''}",
        "parameters:", f"  m_s: {M_S} kg", f"  k_s: {K_S} N/m", f"  c_mv: {row.c_m_plus_c_v!r} N*s/m",
        f"  c_e: {row.c_e!r} N*m*s/rad   # = c_e in N s/m through a lead of 2 pi m",
        f"  b_1: {B_PRIMARY} kg", f"  b_2: {b_2!r} kg*m^2   # = b_2 in kg likewise",
        f"  X: {ROAD_AMPLITUDE} m", f"  f: {ROAD_FREQUENCY} Hz", "elements:",
        "  - {name: road, type: displacement_source, nodes: [r, ground], waveform: {shape: sine, amplitude: X, frequency: f}}",
        "  - {name: suspension, type: spring, nodes: [body, r], k: k_s}",
        "  - {name: mechanical, type: damper, nodes: [body, r], c: c_mv}",
        "  - {name: primary, type: inerter, nodes: [body, r], b: b_1}",
        "  - {name: screw, type: lead_screw, nodes: [body, r, w, ground], l: 2*pi}",
        f"  - {coupling}",
        "  - {name: generator, type: rotational_inerter, nodes: [w_g, ground], b: b_2}",
        "  - {name: electrical, type: rotational_damper, nodes: [w_g, ground], c: c_e}",
        "  - {name: sprung, type: mass, nodes: [body], m: m_s}",
        "analyses:", "  - {type: steady_state}", ""])


def _row(generator: Generator, zeta: float, printed: bool) -> Table73Row:
    row = table_7_3_row(generator, zeta)
    if not printed:
        return row
    w_n, b, r_load, c_e, c_mv = TABLE_7_3[generator.name]
    return Table73Row(generator.name, w_n, b, r_load, c_e, c_mv, eq.damping_ratio(c_e + c_mv, K_S, M_S, b))


def table_7_4_row(generator: Generator, zeta: float = ZETA, linear: bool = False,
                  printed: bool = True) -> dict[str, float]:
    """Exact periodic steady state of Table 7-4's case [W]: P_e in c_e, P_eL = eta_e P_e in the
    load (eta_e = R_L / (R_L + R_in)), P_m in c_m + c_v, and the thesis's eta_e-m =
    eta_e P_eL / (P_eL + P_m) (the formula that reproduces its column, thesis_cases item 6)."""
    from ..analyses.results import steady_state
    from ..io.netlist import loads_netlist
    row = _row(generator, zeta, printed)
    result = steady_state(loads_netlist(table_7_4_netlist(generator, zeta, linear, printed)).network)
    p_e, p_m = result.mean_power("electrical"), result.mean_power("mechanical")
    eta_e = row.r_load / (row.r_load + generator.r_in)
    p_load = eta_e * p_e
    return {"P_e": p_e, "P_eL": p_load, "P_m": p_m, "eta_e": eta_e, "eta_em": eta_e * p_load / (p_load + p_m)}
