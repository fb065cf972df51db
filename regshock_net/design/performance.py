"""Harvested power, efficiency, stroke and ride of one design: in closed form for the linear
(clutches always engaged) quarter car, or from the exact hybrid simulation of its netlist.

Closed form: each road sine of amplitude A at angular frequency w gives the suspension
deflection Z = H(w) A (design_equations.sine_response) and a damper c absorbs c w^2 |Z|^2 / 2
on average; distinct frequencies add. Peaks are amplitudes for a sine road and 3 x RMS for a
random (ISO 8608) road.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .equations import QuarterCar, sine_response
from .netlist import LOAD_NAME, AbsorberValues, translational_ratio
from .spec import Road, Vehicle

__all__ = ["Performance", "road_components", "equivalent_car", "linear_performance", "exact_performance",
           "run_netlist", "result_performance", "wk_gain", "PEAK_FACTOR_RANDOM"]

PEAK_FACTOR_RANDOM = 3.0          # peak / RMS taken for a Gaussian random road


@dataclass(frozen=True)
class Performance:
    """Mean powers [W], efficiency (load / absorbed), peaks of the suspension deflection [m]
    and relative velocity [m/s], body acceleration RMS and ISO 2631-1 W_k-weighted RMS [m/s^2]."""
    p_load: float
    p_winding: float
    p_generator_loss: float
    p_mechanical: float
    stroke: float
    relative_velocity: float
    body_acceleration_rms: float
    weighted_acceleration_rms: float | None
    method: str = "linear"

    @property
    def p_absorbed(self) -> float:
        """Mean power the absorber takes from the road [W]."""
        return self.p_load + self.p_winding + self.p_generator_loss + self.p_mechanical

    @property
    def efficiency(self) -> float:
        """Load power over absorbed power (mechanical to electrical conversion)."""
        return self.p_load / self.p_absorbed if self.p_absorbed > 0 else 0.0

    def to_json(self) -> dict:
        return {**asdict(self), "p_absorbed": self.p_absorbed, "efficiency": self.efficiency}


def road_components(road: Road) -> list[tuple[float, float]]:
    """(amplitude [m], angular frequency [rad/s]) of each road sine."""
    if road.is_sine:
        return [(road.amplitude, 2 * math.pi * road.frequency)]
    from ..core.waveforms import iso8608
    wave = iso8608(road.iso_class, road.speed, road.length, road.seed)
    return [(c.amplitude, 2 * math.pi * c.frequency) for c in wave.components]


def equivalent_car(vehicle: Vehicle, values: AbsorberValues) -> tuple[QuarterCar, dict[str, float]]:
    """The linear quarter car of a design and its translational dampers [N s/m]: c_m, the
    generator's viscous loss n^2 c_v and its electrical damping n^2 k_e^2 / (R_in + R_L)."""
    n_screw, n = 2 * math.pi / values.lead, translational_ratio(values)
    dampers = {"mechanical": values.c_m, "generator_loss": n ** 2 * values.c_v,
               "electrical": n ** 2 * values.k_e ** 2 / (values.r_in + values.r_load)}
    b = values.j_screw * n_screw ** 2 + (values.j_generator + values.j_flywheel) * n ** 2
    car = QuarterCar(vehicle.sprung_mass, vehicle.suspension_stiffness, sum(dampers.values()), b,
                     None if vehicle.wheel_follows_road else vehicle.unsprung_mass,
                     None if vehicle.wheel_follows_road else vehicle.tyre_stiffness)
    return car, dampers


def linear_performance(vehicle: Vehicle, road: Road, values: AbsorberValues) -> Performance:
    """Closed-form steady-state performance of the linearised design."""
    car, dampers = equivalent_car(vehicle, values)
    z2 = v2 = a2 = aw2 = 0.0                      # mean squares (sum of amplitude^2 / 2)
    for amp, w in road_components(road):
        resp = sine_response(car, w)
        z = abs(resp.relative) * amp
        acc = w ** 2 * abs(resp.body) * amp
        z2, v2 = z2 + z ** 2 / 2, v2 + (w * z) ** 2 / 2
        a2, aw2 = a2 + acc ** 2 / 2, aw2 + (wk_gain(w / (2 * math.pi)) * acc) ** 2 / 2
    p = {k: c * v2 for k, c in dampers.items()}
    share = values.r_load / (values.r_in + values.r_load)
    peak = math.sqrt(2) if road.is_sine else PEAK_FACTOR_RANDOM     # peak / RMS
    return Performance(p["electrical"] * share, p["electrical"] * (1 - share), p["generator_loss"], p["mechanical"],
                       peak * math.sqrt(z2), peak * math.sqrt(v2), math.sqrt(a2), math.sqrt(aw2), "linear")


def exact_performance(netlist: str, vehicle: Vehicle, points: int = 801, comfort: bool = False) -> Performance:
    """Performance from the exact simulation of a design netlist (its first analysis:
    periodic steady state for a sine road, a transient for an ISO road). With `comfort`, the
    weighted acceleration comes from analyses.comfort when that module exists (else None).
    The travel's peak is exact (the extremes of the solution, analyses.comfort.travel_peak);
    the relative velocity's is the largest of `points` samples per window (plus the switching
    instants): for this smooth velocity within (pi / points)^2 / 2 = 8e-6 of the true peak at
    the default 801."""
    return result_performance(run_netlist(netlist, points), vehicle, comfort)


def run_netlist(netlist: str, points: int = 801):
    """The Result of a design netlist's first analysis."""
    from ..analyses.results import simulate, steady_state
    from ..io.netlist import loads_netlist
    nl = loads_netlist(netlist, path="<design>")
    a = nl.analyses[0]
    return steady_state(nl.network, points=points) if a.type == "steady_state" else \
        simulate(nl.network, a.t_end, average_from=a.average_from, points=points)


def result_performance(result, vehicle: Vehicle, comfort: bool = False) -> Performance:
    """Performance over the window of a design netlist's Result (exact_performance)."""
    w0, w1 = result.window.t0, result.window.t1
    times = None
    if result.analysis == "transient":          # the window's own samples and its events
        times = np.union1d(np.linspace(w0, w1, result.points), [e.t for e in result.events if w0 <= e.t <= w1])
    s = result.series(["body", "r" if vehicle.wheel_follows_road else "wheel"], times)
    inside = (s["t"] >= w0) & (s["t"] <= w1)
    wheel = s["r" if vehicle.wheel_follows_road else "wheel"]
    from ..analyses.comfort import travel_peak
    stroke = travel_peak(result, "suspension")          # the spring's deflection: exact extremes
    rel_v = float(abs(s["body"][inside] - wheel[inside]).max())
    power = result.mean_power
    return Performance(power(LOAD_NAME), power("generator.winding"), power("generator.loss"),
                       power("mechanical") if "mechanical" in result.element_energies() else 0.0,
                       stroke, rel_v, result.rms("sprung.flow") / vehicle.sprung_mass,
                       comfort_metric(result) if comfort else None, "exact")


def comfort_metric(result, name: str = "wk_rms") -> float | None:
    """COMFORT_METRICS[name](result, 'body') of regshock_net.analyses.comfort, if that module
    and metric exist (it is optional here: None otherwise)."""
    try:
        from ..analyses.comfort import COMFORT_METRICS
    except ImportError:
        return None
    metric = COMFORT_METRICS.get(name)
    return None if metric is None else float(metric(result, "body"))


# ISO 2631-1:1997 Annex A, weighting W_k (vertical, seated): corner frequencies [Hz] and Q.
def wk_gain(f: float) -> float:
    """|W_k(f)| of ISO 2631-1, f in Hz (analyses.weighting)."""
    from ..analyses.weighting import weighting_response
    return float(abs(weighting_response("Wk", f)))
