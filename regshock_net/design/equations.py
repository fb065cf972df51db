"""Chapter 7's design equations in SI units (thesis section 7.1-7.2), one function each.

Angles are radians, speeds rad/s, lengths m. Where the thesis states a formula in workshop
units (eq 7-3: rpm with inches; eq 7-4: rpm with mm) the conversion is written out here once.
The quarter-car functions give the linear (clutches always engaged) steady-state response
to one road sine in closed form; sums of sines superpose.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["END_FIXITY", "CRITICAL_SPEED_MARGIN", "lead_angle", "lead_for_angle", "screw_speed",
           "critical_speed", "allowable_screw_speed", "bearing_speed_limit", "natural_frequency",
           "damping_ratio", "inertance_ratio", "damping_for_ratio", "machine_damping",
           "load_for_damping", "QuarterCar", "Response", "sine_response"]

INCH = 0.0254                       # m
RPM = 2 * math.pi / 60              # rad/s per rpm

# eq (7-3)'s end-fixity factor C (screw-jack makers' tables: both ends fixed is the largest)
END_FIXITY = {"fixed-free": 0.36, "supported-supported": 1.00, "fixed-supported": 1.47,
              "fixed-fixed": 2.23}
CRITICAL_SPEED_MARGIN = 0.8         # run below 80 % of the critical speed (thesis 7.2.3)
EQ_7_3_CONSTANT = 4.76e6            # rpm * inch (d and l_b in inches in the thesis's eq 7-3)


def lead_angle(lead: float, mean_diameter: float) -> float:
    """Eq (7-1): lead angle lambda = arctan(l / (2 pi r_m)) [rad]; lead l and mean thread
    diameter 2 r_m in m."""
    return math.atan(lead / (math.pi * mean_diameter))


def lead_for_angle(angle: float, mean_diameter: float) -> float:
    """Eq (7-1) solved for the lead [m] that gives lead angle `angle` [rad]."""
    return math.pi * mean_diameter * math.tan(angle)


def screw_speed(lead: float, relative_velocity: float) -> float:
    """Eq (7-2): screw angular velocity 2 pi z' / l [rad/s] for relative velocity z' [m/s].
    The thesis writes the pitch p; the advance per turn is the lead l = p x starts."""
    return 2 * math.pi * relative_velocity / lead


def critical_speed(minor_diameter: float, unsupported_length: float, end_fixity: str) -> float:
    """Eq (7-3): critical speed N_1 = 4.76e6 d C / l_b^2 [rad/s], d the thread's minor
    diameter and l_b the unsupported length [m]. The constant is the first bending
    frequency of a pinned steel shaft in rpm with d and l_b in inches, so in SI
    N_1 = 4.76e6 * 0.0254 * d C / l_b^2 rpm."""
    if end_fixity not in END_FIXITY:
        raise ValueError(f"end fixity must be one of {', '.join(END_FIXITY)}, got {end_fixity!r}")
    rpm = EQ_7_3_CONSTANT * (minor_diameter / INCH) * END_FIXITY[end_fixity] / (unsupported_length / INCH) ** 2
    return rpm * RPM


def allowable_screw_speed(minor_diameter: float, unsupported_length: float, end_fixity: str) -> float:
    """80 % of the critical speed of eq (7-3) [rad/s]: the screw's speed limit."""
    return CRITICAL_SPEED_MARGIN * critical_speed(minor_diameter, unsupported_length, end_fixity)


def bearing_speed_limit(speed_factor: float, pitch_diameter: float) -> float:
    """Eq (7-4): N_2 = C_r / D_m [rad/s]; C_r the bearing's speed factor (its limiting
    d_m*n value, e.g. 500000 mm*rpm = 52.36 m*rad/s) and D_m its pitch diameter [m]."""
    return speed_factor / pitch_diameter


def natural_frequency(k_s: float, m_s: float, b: float) -> float:
    """Body-bounce natural frequency sqrt(k_s / (m_s + b)) [rad/s] (thesis 7.1)."""
    return math.sqrt(k_s / (m_s + b))


def damping_ratio(c: float, k_s: float, m_s: float, b: float) -> float:
    """Damping ratio c / (2 sqrt(k_s (m_s + b))) (thesis 7.1)."""
    return c / (2 * math.sqrt(k_s * (m_s + b)))


def damping_for_ratio(zeta: float, k_s: float, m_s: float, b: float) -> float:
    """Total damping [N s/m] that gives damping ratio zeta."""
    return 2 * zeta * math.sqrt(k_s * (m_s + b))


def inertance_ratio(b: float, m_s: float) -> float:
    """Inertance-to-mass ratio beta = b / m_s (thesis 7.1)."""
    return b / m_s


def machine_damping(k_e: float, r_in: float, r_load: float) -> float:
    """Rotational damping of a DC machine into a resistive load, k_e^2 / (R_in + R_L)
    [N m s/rad] (thesis eq 3-24)."""
    return k_e ** 2 / (r_in + r_load)


def load_for_damping(c_rot: float, k_e: float, r_in: float) -> float:
    """Load resistance [ohm] for which the machine's damping is c_rot [N m s/rad]; negative
    when c_rot exceeds the short-circuit damping k_e^2 / R_in (then no load can give it)."""
    return k_e ** 2 / c_rot - r_in


@dataclass(frozen=True)
class QuarterCar:
    """The linearised quarter car: body m_s on the absorber (spring k_s, damping c, inertance
    b) over a wheel that follows the road (m_u = k_t = None) or a wheel m_u on a tyre k_t."""
    m_s: float
    k_s: float
    c: float
    b: float
    m_u: float | None = None
    k_t: float | None = None


@dataclass(frozen=True)
class Response:
    """Complex amplitudes per metre of road amplitude at one angular frequency."""
    body: complex            # body displacement X_s / X_r
    wheel: complex           # wheel displacement X_u / X_r (1 when the wheel follows the road)

    @property
    def relative(self) -> complex:
        """Suspension deflection (X_s - X_u) / X_r: the stroke the screw travels."""
        return self.body - self.wheel


def sine_response(car: QuarterCar, omega: float) -> Response:
    """Steady-state response of the linear quarter car to a road x_r = sin(omega t)."""
    absorber = car.k_s + 1j * omega * car.c - car.b * omega ** 2
    if car.m_u is None:
        body = absorber / (absorber - car.m_s * omega ** 2)
        return Response(body, 1.0 + 0j)
    a11, a12 = absorber - car.m_s * omega ** 2, -absorber
    a21, a22 = -absorber, absorber + car.k_t - car.m_u * omega ** 2
    det = a11 * a22 - a12 * a21
    return Response(-a12 * car.k_t / det, a11 * car.k_t / det)
