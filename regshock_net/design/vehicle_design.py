"""Thesis chapter 7's design procedure (Figure 7-1) for an MMR regenerative shock absorber in
a quarter car: vibration source -> stroke -> lead screw -> MMR gear module -> generator,
flywheel and load resistance (from the damping ratio), every constraint checked with its
equation, the best feasible catalogue combination chosen, its netlist written.

    from regshock_net.design import design
    d = design("models/design_spec_ch7.yaml", "models/catalogue_ch7.yaml")
    print(d.report()); d.write_netlist("design.yaml")

"Best" is the most power in the load predicted by the closed-form linear model (clutches
engaged, as the thesis's own checks assume); `verify=N` then simulates the N best exactly
(MMR, periodic steady state) and keeps the first that still meets every limit.
"""
from __future__ import annotations

import importlib.util
import itertools
import math
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

from ..core.errors import LimitError
from ..core.limits import MAX_COMBINATIONS, check_count
from . import equations as eq
from .constraints import Candidate, evaluate_candidate
from .contact_check import ContactOutcome, contact_check, contacts_of
from .netlist import netlist_text, translational_ratio
from .performance import Performance, road_components
from .spec import Catalogue, DesignError, DesignSpec, load_catalogue, load_spec

__all__ = ["design", "Design", "Step", "DEFAULT_CATALOGUE"]

def _shipped_models() -> Path:
    """The folder of the shipped netlists (``regshock_net.models``), installed or editable."""
    spec = importlib.util.find_spec("regshock_net.models")
    return Path(next(iter(spec.submodule_search_locations)))


DEFAULT_CATALOGUE = _shipped_models() / "catalogue_ch7.yaml"


@dataclass
class Step:
    """One box of the flow chart: its title and what it found."""
    title: str
    lines: list[str] = field(default_factory=list)


@dataclass
class Design:
    """The outcome: the chosen candidate, every candidate evaluated, the flow chart's steps,
    the constraint that limits the power (binding) and, if asked, the exact performance."""
    spec: DesignSpec
    catalogue: Catalogue
    chosen: Candidate
    candidates: list[Candidate]
    steps: list[Step]
    binding: str | None
    rejected_by: dict[str, int]
    exact: Candidate | None = None
    contacts: ContactOutcome | None = None

    @property
    def predicted(self) -> Performance:
        """Closed-form (linear) performance of the chosen design."""
        return self.chosen.performance

    @property
    def expected(self) -> Performance:
        """The exact MMR performance when verified, else the linear prediction."""
        return self.exact.performance if self.exact is not None else self.predicted

    def netlist(self, linear: bool = False) -> str:
        """The YAML netlist of the chosen design (linear: the MMR replaced by a rigid coupling).
        When the exact check needed the stops and tyre contact (they act), the netlist has them
        and runs the same transient from the static equilibrium."""
        real = self.contacts is not None and self.contacts.method == "transient"
        stops = contacts_of(self.spec, self.contacts.periods or 1) if real else None
        return netlist_text(_netlist_name(self.spec.name), self._description(), self.spec.vehicle, self.spec.road,
                            self.chosen.values, linear, stops)

    def write_netlist(self, path: str | Path, linear: bool = False, provenance: Mapping | None = None) -> None:
        """Write the netlist atomically (no partial file on failure); `provenance` (io.study_files)
        as its first line, a comment."""
        from ..io.files import atomic_output
        from ..io.study_files import header_line
        with atomic_output(path, suffix=".yaml") as tmp:
            Path(tmp).write_text((header_line(provenance) if provenance is not None else "") + self.netlist(linear))

    def _description(self) -> str:
        p = self.predicted
        text = (f"Designed by `regshock design` from {self.spec.path} (thesis chapter 7): {self.chosen.label}; "
                f"R_L chosen for damping ratio {self.spec.absorber.damping_ratio:g}. Expected (linear, clutches "
                f"engaged): {p.p_load:.4g} W in the load, efficiency {100 * p.efficiency:.3g} %, travel "
                f"{1e3 * p.stroke:.4g} mm.")
        if self.exact is not None:
            e = self.exact.performance
            text += (f" Exact MMR {self.exact_kind()}: {e.p_load:.4g} W, efficiency {100 * e.efficiency:.3g} %, "
                     f"travel {1e3 * e.stroke:.4g} mm.")
        if self.contacts is not None:
            text += " " + " ".join(self.contacts.lines())
        return text + (f" Binding constraint: {self.binding}." if self.binding else "")

    def exact_kind(self) -> str:
        """How the exact check ran: 'steady state', or a run with the stops (and the tyre)."""
        if self.contacts is not None and self.contacts.method == "transient":
            return "run with the bump and rebound stops" + ("" if self.spec.vehicle.wheel_follows_road else
                                                               " and the tyre contact")
        return "steady state"

    def to_json(self) -> dict:
        c = self.chosen
        return {"spec": self.spec.name, "chosen": {"screw": c.screw.name, "bearing": c.bearing.name,
                                                   "mmr": c.mmr.name, "generator": c.generator.name,
                                                   "flywheel": c.flywheel.name},
                "values": vars(c.values), "predicted": self.predicted.to_json(),
                "exact": self.exact.performance.to_json() if self.exact else None,
                "exact_constraints": [k.to_json() for k in self.exact.constraints] if self.exact else None,
                "contacts": self.contacts.to_json() if self.contacts else None,
                "constraints": [k.to_json() for k in c.constraints], "binding": self.binding,
                "rejected_by": self.rejected_by, "candidates": len(self.candidates),
                "feasible": sum(k.feasible for k in self.candidates),
                "steps": [{"title": s.title, "lines": s.lines} for s in self.steps]}

    def report(self) -> str:
        """The flow chart's steps with their numbers, then every constraint of the choice."""
        out = []
        for i, s in enumerate(self.steps, 1):
            out.append(f"{i}. {s.title}")
            out += [f"   {line}" for line in s.lines]
        return "\n".join(out)


def _netlist_name(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_" else "-" for ch in name) + "-design"


def design(spec: DesignSpec | str | Path | Mapping, catalogue: Catalogue | str | Path | Mapping | None = None, *,
           verify: int = 1) -> Design:
    """Run the chapter 7 procedure. Every catalogue combination is screened with the closed-form
    linear model (as the thesis does); the `verify` best are then simulated exactly (MMR,
    periodic steady state) in order of predicted power, and the first whose exact travel and
    speeds also meet the limits is chosen (verify=0: the linear screening alone). DesignError,
    naming the constraint and by how much, when nothing passes."""
    spec = spec if isinstance(spec, DesignSpec) else load_spec(spec)
    catalogue = catalogue if isinstance(catalogue, Catalogue) else load_catalogue(catalogue or DEFAULT_CATALOGUE)
    if isinstance(verify, bool) or not isinstance(verify, int) or verify < 0:
        raise DesignError(f"verify must be a whole number >= 0 (designs to simulate exactly), got {verify!r}")
    steps = [_source_step(spec), _stroke_step(spec)]
    screws, screw_step = _screw_step(spec, catalogue)
    steps += [screw_step, _mmr_step(catalogue)]
    n_all = math.prod(map(len, (screws, catalogue.mmr_modules, catalogue.generators, catalogue.flywheels)))
    try:
        check_count(n_all, MAX_COMBINATIONS, "the catalogue's combinations of screw, module, generator and flywheel",
                    "give fewer parts per kind")
    except LimitError as exc:
        raise exc.located(catalogue.path) from None
    candidates = [evaluate_candidate(spec, s, catalogue.bearings[s.bearing], m, g, f)
                  for s, m, g, f in itertools.product(screws, catalogue.mmr_modules, catalogue.generators,
                                                      catalogue.flywheels)]
    ranked = sorted((c for c in candidates if c.feasible), key=lambda c: (-c.performance.p_load, c.values.j_flywheel))
    if not ranked:
        raise _infeasible(candidates, spec)
    chosen, exact, outcome = ranked[0], None, None
    if verify:
        chosen, exact, outcome = _verified(spec, ranked[:verify])
    better = [c for c in candidates if c.performance.p_load > chosen.performance.p_load * (1 + 1e-12)]
    rejected = Counter(k.key for c in better for k in c.constraints if not k.holds)
    result = Design(spec, catalogue, chosen, candidates, steps, _binding(chosen, rejected), dict(rejected), exact,
                    outcome)
    steps += [_generator_step(spec, chosen, len(candidates), len(ranked)), _check_step(result)]
    return result


def _verified(spec: DesignSpec, ranked: list[Candidate]) -> tuple[Candidate, Candidate, ContactOutcome]:
    """The first candidate whose exact simulation, with the real stops and tyre
    (``contact_check``), meets every constraint; its exact twin and what the contacts did."""
    tried = []
    for cand in ranked:
        checked, outcome = contact_check(spec, cand)
        if checked.feasible:
            return cand, checked, outcome
        tried.append((checked, outcome))
    best, outcome = min(tried, key=lambda c: c[0].worst.utilisation)
    reason = "; ".join(outcome.lines()[1:]) or "the stops and tyre do not act"
    raise DesignError(f"infeasible under the exact MMR simulation with the real stops and tyre: the {len(tried)} best "
                      f"linear design(s) break a limit once the clutches switch; the closest ({best.label}) misses "
                      f"{best.worst.describe()} ({reason}). Relax the limit, add parts, or pass verify=0 "
                      f"(--verify 0) to keep the linear check alone", file=spec.path)


def _source_step(spec: DesignSpec) -> Step:
    r = spec.road
    if r.is_sine:
        lines = [f"road sine: amplitude {1e3 * r.amplitude:g} mm at {r.frequency:g} Hz "
                 f"(peak road velocity {2 * math.pi * r.frequency * r.amplitude:.4g} m/s)"]
    else:
        comps = road_components(r)
        rms = math.sqrt(sum(a * a / 2 for a, _ in comps))
        lines = [f"ISO 8608 class {r.iso_class} road at {r.speed:g} m/s: {len(comps)} sines from "
                 f"{comps[0][1] / (2 * math.pi):.3g} to {comps[-1][1] / (2 * math.pi):.3g} Hz, RMS {1e3 * rms:.3g} mm; "
                 f"peaks taken as 3 x RMS"]
    v = spec.vehicle
    lines.append(f"quarter car: m_s {v.sprung_mass:g} kg, k_s {v.suspension_stiffness:g} N/m, "
                 + ("wheel follows the road" if v.wheel_follows_road else
                    f"wheel {v.unsprung_mass:g} kg on a {v.tyre_stiffness:g} N/m tyre"))
    return Step("Vibration source (7.2.1)", lines)


def _stroke_step(spec: DesignSpec) -> Step:
    a = spec.absorber
    need = 2 * a.stroke + a.length_margin + a.fitting_length
    return Step("Stroke (7.2.2)", [f"allowed travel +-{1e3 * a.stroke:g} mm; screw length needed 2 x "
                                   f"{1e3 * a.stroke:g} + {1e3 * a.length_margin:g} margin + {1e3 * a.fitting_length:g} "
                                   f"nut and coupling = {1e3 * need:g} mm"])


def _screw_step(spec: DesignSpec, catalogue: Catalogue) -> tuple[list, Step]:
    a, lines, kept = spec.absorber, [], []
    for s in catalogue.lead_screws:
        angle = eq.lead_angle(s.lead, s.mean_diameter)
        n1 = eq.critical_speed(s.minor_diameter, s.length, s.end_fixity)
        brg = catalogue.bearings[s.bearing]
        n2 = eq.bearing_speed_limit(brg.speed_factor, brg.pitch_diameter)
        ok = a.lead_angle_min <= angle <= a.lead_angle_max and s.length >= 2 * a.stroke + a.length_margin + a.fitting_length
        kept += [s] if ok else []
        lines.append(f"{s.name}: lead {1e3 * s.lead:g} mm on d_m {1e3 * s.mean_diameter:g} mm -> lead angle "
                     f"{math.degrees(angle):.3g} deg (eq 7-1); N_1 {n1 * 60 / (2 * math.pi):.4g} rpm (eq 7-3, "
                     f"{s.end_fixity}), 80 % = {0.8 * n1 * 60 / (2 * math.pi):.4g} rpm; bearing {brg.name} N_2 "
                     f"{n2 * 60 / (2 * math.pi):.4g} rpm (eq 7-4){'' if ok else '  -> rejected (lead angle or length)'}")
    if not kept:
        raise DesignError("no lead screw in the catalogue has a lead angle within "
                          f"{math.degrees(a.lead_angle_min):g}-{math.degrees(a.lead_angle_max):g} deg and the length "
                          f"{1e3 * (2 * a.stroke + a.length_margin + a.fitting_length):g} mm the stroke needs; "
                          "add screws or widen absorber lead_angle", file=catalogue.path)
    return kept, Step("Lead screw (7.2.3)", lines)


def _mmr_step(catalogue: Catalogue) -> Step:
    return Step("MMR gear module (7.2.4)", [f"{m.name}: gear ratio {m.gear_ratio:g}:1, inertia {m.inertia:.3g} kg m^2"
                                            for m in catalogue.mmr_modules])


def _generator_step(spec: DesignSpec, c: Candidate, n_all: int, n_ok: int) -> Step:
    v, n = c.values, translational_ratio(c.values)
    b = v.j_screw * (2 * math.pi / v.lead) ** 2 + (v.j_generator + v.j_flywheel) * n ** 2
    c_e = n ** 2 * v.k_e ** 2 / (v.r_in + v.r_load)
    p = c.performance
    lines = [f"{n_all} combinations of screw, module, generator and flywheel; {n_ok} meet every constraint",
             f"chosen: {c.label} (most load power)",
             f"2 pi r_g / l = {n:.4g} rad/m; inertance b = {b:.4g} kg (beta {b / spec.vehicle.sprung_mass:.3g}); "
             f"w_n = {eq.natural_frequency(spec.vehicle.suspension_stiffness, spec.vehicle.sprung_mass, b):.4g} rad/s",
             f"R_L = {v.r_load:.4g} ohm for damping ratio {spec.absorber.damping_ratio:g}: c_e = {c_e:.4g} N s/m, "
             f"c_m + c_v = {v.c_m + n ** 2 * v.c_v:.4g} N s/m",
             f"expected (linear): load {p.p_load:.4g} W, winding {p.p_winding:.4g} W, losses "
             f"{p.p_generator_loss + p.p_mechanical:.4g} W; efficiency {100 * p.efficiency:.3g} %; travel "
             f"{1e3 * p.stroke:.4g} mm; body acceleration {p.body_acceleration_rms:.3g} m/s^2 RMS "
             f"({p.weighted_acceleration_rms:.3g} W_k-weighted)"]
    return Step("Generator, flywheel and load resistance (7.2.5)", lines)


def _check_step(d: Design) -> Step:
    lines = [("* " if k.key == d.binding else "  ") + k.describe() for k in d.chosen.constraints]
    if d.binding:
        lines.append(f"* binding: {d.binding} (it rejects {d.rejected_by[d.binding]} combination(s) that would "
                     f"harvest more)")
    else:
        lines.append("no constraint binds: no combination in the catalogue would harvest more")
    if d.exact is not None:
        e = d.exact.performance
        lines.append(f"exact MMR {d.exact_kind()}: load {e.p_load:.4g} W "
                     f"({100 * (e.p_load / d.predicted.p_load - 1):+.1f} % on the linear prediction), efficiency "
                     f"{100 * e.efficiency:.3g} %, travel {1e3 * e.stroke:.4g} mm; its limits:")
        dynamic = ("critical_speed", "bearing_speed", "rated_speed", "stroke", "stop_force", "lift_off")
        lines += ["  " + k.describe() for k in d.exact.constraints if k.key in dynamic]
        if d.contacts is not None:
            lines += d.contacts.lines()
    else:
        lines.append("not verified by the exact MMR simulation (verify=0): the linear model alone")
    return Step("Constraints of the chosen design", lines)


def _binding(chosen: Candidate, rejected: Counter) -> str | None:
    """The constraint that rejects most of the combinations that would harvest more."""
    if not rejected:
        return None
    top = max(rejected.values())
    tied = [k for k, n in rejected.items() if n == top]
    return max(tied, key=lambda k: chosen.constraint(k).utilisation)


def _infeasible(candidates: list[Candidate], spec: DesignSpec) -> DesignError:
    closest = min(candidates, key=lambda c: c.worst.utilisation)
    failing = [k for k in closest.constraints if not k.holds]
    counts = Counter(k.key for c in candidates for k in c.constraints if not k.holds)
    worst = max(failing, key=lambda k: k.utilisation)
    others = "; also " + "; ".join(k.describe() for k in failing if k is not worst) if len(failing) > 1 else ""
    return DesignError(f"infeasible: no catalogue combination meets every constraint. The closest ({closest.label}) "
                       f"misses {worst.describe()}{others}. {worst.key} fails in {counts[worst.key]} of "
                       f"{len(candidates)} combinations", file=spec.path)
