"""The exact check of a design with its real stops and tyre (issue 21 item 5).

A real absorber ends its stroke on a bump and a rebound stop, and a real tyre can only push.
``contact_check`` verifies a candidate with both: the stroke is the stops' travel (two
``end_stop``s at +-stroke between body and wheel) and, on a tyre, the wheel stands on a
``tyre_contact`` whose preload is the static load (m_s + m_u) g.

1. The exact periodic steady state without them (as chapter 7 checks a design). If its travel
   stays within the stroke and its linear tyre never pulls (deviation force above -static
   load), the stops and the tyre contact never act on that orbit: it is the answer, exactly.
2. Otherwise the netlist with the stops and the tyre contact runs from the static equilibrium
   (stop gaps count from there) for whole road periods, averaged over the last one; the
   periods double (20 to 320) until the peak travel of the last period is within
   ``SETTLED`` of the one before. An ISO road runs its own transient with them.

The outcome says whether the design relies on the stops (closings in the window, the peak
force) and whether it lifts the wheel (lift-offs, flight fraction). Constraints of the exact
check: with stop contact ``allowed`` the stops bound the travel, so the stroke limit gives way
to the stop force limit (``absorber.end_stops.max_force``, when given); with ``forbidden`` the
travel must stay within the stroke. A lift-off fails the check unless ``vehicle.lift_off:
allowed``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .constraints import Candidate, Constraint, with_performance
from .netlist import GRAVITY, STOP_NAMES, RealContacts, netlist_text
from .performance import Performance, result_performance, run_netlist
from .spec import DesignSpec

__all__ = ["ContactOutcome", "contact_check", "contacts_of", "SETTLED", "MAX_PERIODS"]

SETTLED = 1e-4          # relative change of the peak travel between the last two periods
FIRST_PERIODS, MAX_PERIODS = 20, 320


@dataclass(frozen=True)
class ContactOutcome:
    """What the stops and the tyre did over the window: ``method`` 'steady_state' (they never
    act on the periodic orbit) or 'transient' (they were simulated); per stop its contacts,
    contact time [s] and peak force [N]; the tyre's lift-offs, flight fraction and DLC (None
    when the road drives the wheel); `periods` run and `settling` (relative change of the peak
    travel between the last two periods) of a sine-road transient."""
    method: str
    stops: dict = field(default_factory=dict)
    tyre: dict | None = None
    periods: int | None = None
    settling: float | None = None
    stroke: float = 0.0             # m, the stops' travel
    travel: float = 0.0             # m, the peak travel of the exact check

    @property
    def stop_contacts(self) -> int:
        return sum(int(m["contacts"]) for m in self.stops.values())

    @property
    def relies_on_stops(self) -> bool:
        return self.stop_contacts > 0

    @property
    def peak_stop_force(self) -> float:
        return max((m["peak_force"] for m in self.stops.values()), default=0.0)

    @property
    def lifts_wheel(self) -> bool:
        return bool(self.tyre) and self.tyre["lift_offs"] > 0

    def lines(self) -> list[str]:
        """The report's lines."""
        real = "the real stops" + ("" if self.tyre is None else " and tyre")
        if self.method == "steady_state":
            out = [f"with {real}: the periodic orbit stays within the stroke" +
                   ("" if self.tyre is None else " and the tyre never pulls") +
                   ", so none of them acts (the steady state is exact with them)"]
        else:
            run = (f"{self.periods} road periods from the static equilibrium, the last one averaged; peak travel "
                   f"settled to {self.settling:.1e}" if self.periods else "the road's transient")
            out = [f"with {real} ({run}):"]
        if self.relies_on_stops:
            per = ", ".join(f"{n} {m['contacts']:g} closing(s), peak force {m['peak_force']:.4g} N"
                            for n, m in self.stops.items() if m["contacts"])
            out.append(f"RELIES ON THE STOPS: {per}; travel {1e3 * self.travel:.4g} mm, "
                       f"{1e3 * (self.travel - self.stroke):.3g} mm into the stops at +-{1e3 * self.stroke:g} mm")
        elif self.method == "transient":
            out.append("the stops are not touched in the window")
        if self.lifts_wheel:
            out.append(f"LIFTS THE WHEEL: {self.tyre['lift_offs']:g} lift-off(s), in flight "
                       f"{100 * self.tyre['flight_fraction']:.3g} % of the window; DLC {self.tyre['dlc']:.3g}")
        elif self.tyre is not None:
            out.append(f"the wheel stays on the road (DLC {self.tyre['dlc']:.3g})")
        return out

    def to_json(self) -> dict:
        return {"method": self.method, "stops": self.stops, "tyre": self.tyre, "periods": self.periods,
                "settling": self.settling, "stroke": self.stroke, "travel": self.travel, "relies_on_stops": self.relies_on_stops,
                "stop_contacts": self.stop_contacts, "peak_stop_force": self.peak_stop_force,
                "lifts_wheel": self.lifts_wheel}


def contacts_of(spec: DesignSpec, periods: int = FIRST_PERIODS) -> RealContacts:
    """The stops of the spec's absorber at +-stroke."""
    a = spec.absorber
    return RealContacts(a.stroke, a.stop_stiffness, a.stop_damping, periods)


def static_load(spec: DesignSpec) -> float:
    """The tyre's static load (m_s + m_u) g [N]."""
    v = spec.vehicle
    return (v.sprung_mass + v.unsprung_mass) * GRAVITY


def contact_check(spec: DesignSpec, cand: Candidate, points: int = 801) -> tuple[Candidate, ContactOutcome]:
    """The candidate with its exact performance and constraints under the real stops and tyre,
    and what they did."""
    v = spec.vehicle
    if spec.road.is_sine:
        text = netlist_text("verify", "exact check", v, spec.road, cand.values)
        result = run_netlist(text, points)
        perf = result_performance(result, v)
        if not _contacts_act(spec, result, perf):
            outcome = ContactOutcome("steady_state", {n: _idle() for n in STOP_NAMES},
                                     None if v.wheel_follows_road else _grounded(result, spec),
                                     stroke=spec.absorber.stroke, travel=perf.stroke)
            return _checked(spec, cand, perf, outcome), outcome
    result, periods, settling = _settled_run(spec, cand, points)
    perf = result_performance(result, v)
    outcome = ContactOutcome("transient", _stop_values(result), _tyre_values(result, v), periods, settling,
                             spec.absorber.stroke, perf.stroke)
    return _checked(spec, cand, perf, outcome), outcome


def _idle() -> dict:
    return {"contacts": 0, "contact_time": 0.0, "peak_force": 0.0}


def _contacts_act(spec: DesignSpec, result, perf: Performance) -> bool:
    """Whether a stop or the tyre contact would act on the orbit of the model without them."""
    if perf.stroke > spec.absorber.stroke:
        return True
    if spec.vehicle.wheel_follows_road:
        return False
    from ..analyses.contact_metrics import linear_tyre_pull
    return linear_tyre_pull(result, "tyre", static_load(spec))[1] is not None


def _grounded(result, spec: DesignSpec) -> dict:
    """The tyre values of an orbit on which it never lifts off: its DLC from the linear tyre."""
    from ..analyses.comfort import load_rms
    return {"lift_offs": 0, "flight_fraction": 0.0, "flight_time": 0.0,
            "dlc": load_rms(result, "tyre") / static_load(spec)}


def _settled_run(spec: DesignSpec, cand: Candidate, points: int):
    """(Result with the stops and tyre, periods, settling): the periods doubled until settled."""
    periods = FIRST_PERIODS
    while True:
        text = netlist_text("verify", "exact check with stops", spec.vehicle, spec.road, cand.values,
                            contacts=contacts_of(spec, periods))
        result = run_netlist(text, points)
        if not spec.road.is_sine:
            return result, None, None
        settling = _settling(result, spec)
        if settling <= SETTLED or periods >= MAX_PERIODS:
            return result, periods, settling
        periods *= 2


def _settling(result, spec: DesignSpec) -> float:
    """Relative change of the peak travel between the last period and the one before."""
    period = 1.0 / spec.road.frequency
    t1 = result.window.t1
    k_s = spec.vehicle.suspension_stiffness

    def peak(a: float, b: float) -> float:
        t = np.union1d(np.linspace(a, b, result.points), [e.t for e in result.events if a <= e.t <= b])
        return float(np.max(np.abs(result.series(["suspension.flow"], t)["suspension.flow"]))) / k_s
    last, before = peak(t1 - period, t1), peak(t1 - 2 * period, t1 - period)
    return abs(last - before) / max(last, 1e-300)


def _stop_values(result) -> dict:
    from ..analyses.contact_metrics import STOP_METRICS
    return {n: {k: f(result, n) for k, f in STOP_METRICS.items()} for n in STOP_NAMES}


def _tyre_values(result, vehicle) -> dict | None:
    if vehicle.wheel_follows_road:
        return None
    from ..analyses.contact_metrics import TYRE_METRICS
    return {k: f(result, "tyre") for k, f in TYRE_METRICS.items()}


def _checked(spec: DesignSpec, cand: Candidate, perf: Performance, outcome: ContactOutcome) -> Candidate:
    """The exact candidate, its stroke constraint as the stops' policy says, and the contacts'."""
    out = with_performance(spec, cand, perf)
    a = spec.absorber
    if a.stop_contact == "allowed" and outcome.method == "transient":
        out.constraints = [k for k in out.constraints if k.key != "stroke"]
        if a.stop_force_max is not None:
            out.constraints.append(Constraint("stop_force", "peak end-stop force <= end_stops max_force",
                                              outcome.peak_stop_force, a.stop_force_max, "<=", "N"))
    if outcome.tyre is not None and spec.vehicle.lift_off == "forbidden":
        out.constraints.append(Constraint("lift_off", "wheel lift-offs in the window (vehicle lift_off: forbidden)",
                                          float(outcome.tyre["lift_offs"]), 0.0, "<="))
    return out
