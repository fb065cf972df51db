"""Time-domain analyses: transient and periodic steady state, with power accounting."""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np

from ..core.errors import AnalysisError, SimulationError
from ..core.network import Network, as_network
from ..sim.model import Model
from ..sim.element_energies import PendingWindow
from ..sim.shooting import periodic_orbit
from ..core.limits import time_window_problem
from ..sim.trajectory import Trajectory, WindowReport, run


@dataclass
class Result:
    """Outcome of a transient or steady-state analysis."""
    trajectory: Trajectory
    window: WindowReport
    analysis: str = "transient"
    period: float | None = None
    steady_state_residual: float | None = None
    points: int = 2001
    event_rows: bool = False        # add every event instant to the output grid (``times``)
    _series: dict | None = field(default=None, repr=False)
    _signal_cache: object | None = field(default=None, init=False, repr=False, compare=False)  # exact_signals.signal_cache

    # --- quantities ------------------------------------------------------------------------
    @property
    def model(self) -> Model:
        return self.trajectory.model

    @property
    def t_end(self) -> float:
        return self.trajectory.t_end

    @property
    def times(self) -> np.ndarray:
        """Output grid: `points` uniform samples over [0, t_end] (for an FFT), plus every event
        instant when ``event_rows``."""
        base = np.linspace(0.0, self.t_end, self.points)
        extra = [e.t for e in self.trajectory.events] if self.event_rows else []
        return np.unique(np.concatenate([base, extra])) if extra else base

    def __repr__(self) -> str:
        sw = ", ".join(f"{k} {v['events']} events" for k, v in self.switch_summary().items()) if self.model.switches \
            else "no switches"
        return (f"<Result {self.analysis} of '{self.model.network.name}': t_end {self.t_end:g} s, window "
                f"[{self.window.t0:g}, {self.window.t1:g}] s, {len(self.trajectory.events)} events; {sw}>")

    def _repr_html_(self) -> str:
        """The run as a table of the elements that carry power (notebooks)."""
        import html
        T = self.window.t1 - self.window.t0
        energies = self.element_energies()
        rows = "".join(f"<tr><td>{html.escape(n)}</td><td>{energies[n] / T:.6g}</td><td>{energies[n]:.6g}</td></tr>"
                       for n in self.power_carriers())
        return (f"<p>{html.escape(repr(self))}</p><table><tr><th>element</th><th>mean power [W]</th>"
                f"<th>energy [J]</th></tr>{rows}</table>")

    def _repr_latex_(self) -> str:
        """The mean powers of the elements that carry power, as a LaTeX array (notebooks)."""
        T = self.window.t1 - self.window.t0
        energies = self.element_energies()
        rows = r" \\ ".join(r"\text{" + n.replace("_", r"\_") + "} & " + f"{energies[n] / T:.6g}"
                             for n in self.power_carriers())
        return (r"$$\begin{array}{lr}\text{element} & \bar{P}\ [\mathrm{W}] \\ \hline " + rows
                + r"\end{array}$$")

    def _known(self, names: Sequence[str]) -> None:
        """AnalysisError naming the quantities that do not exist (with what is wrong with
        them), and those that do."""
        known = set(self.trajectory.quantity_names()) | {f"{n}.{w}" for n in self.model.nodes for w in ("x", "a")}
        bad = [n for n in names if n not in known and self._acceleration_of(n) is None]
        if not bad:
            return
        try:
            self.trajectory.series(bad, np.zeros(1))
            return                                   # quantities the listing does not spell out
        except KeyError as exc:
            why = str(exc.args[0]) if exc.args else f"no quantity {bad[0]!r}"
        listing = sorted(known)
        shown = ", ".join(listing[:40]) + (", ..." if len(listing) > 40 else "")
        raise AnalysisError(f"{why}; available: {shown}")

    def _acceleration_of(self, name: str) -> str | None:
        """The node of an acceleration name NODE.a (analyses.accelerations), else None."""
        from .accelerations import acceleration_node
        return acceleration_node(name, self.model.node_index)

    def series(self, names: Sequence[str] | None = None, times: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Time series {'t': times, name: values}; every quantity when names is None (a node's
        acceleration ``NODE.a`` only when named)."""
        from .accelerations import trajectory_series
        times = self.times if times is None else np.asarray(times, dtype=float)
        if isinstance(names, str):
            names = [names]
        names = list(names) if names is not None else self.trajectory.quantity_names()
        self._known(names)
        return {"t": times, **trajectory_series(self.trajectory, names, times)}

    def to_pandas(self, names: Sequence[str] | None = None):
        """The time series as a pandas DataFrame indexed by t [s] (needs pandas)."""
        try:
            import pandas as pd
        except ImportError:
            raise AnalysisError("to_pandas needs pandas: pip install pandas") from None
        data = self.series(names)
        return pd.DataFrame({k: v for k, v in data.items() if k != "t"}, index=pd.Index(data["t"], name="t"))

    def mean_power(self, element: str) -> float:
        """Mean absorbed power [W] over the window (sum over a macro's members)."""
        return self.energy(element) / (self.window.t1 - self.window.t0)

    def energy(self, element: str) -> float:
        """Absorbed energy [J] over the window."""
        return self.energies([element])[element]

    def energies(self, elements: Sequence[str]) -> dict[str, float]:
        """{element or macro: absorbed energy [J] over the window} (a macro's: the sum over its
        members), of these elements' rows alone while the window is pending (``PendingWindow``)."""
        model = self.model
        bad = next((n for n in elements if n not in model.element_of and n not in model.macro_members), None)
        if bad is not None:
            raise AnalysisError(f"no element '{bad}'; elements: {', '.join(self.element_energies())}")
        primitive = list(dict.fromkeys(m for n in elements for m in model.macro_members.get(n, [n])
                                       if m in model.element_of))
        w = self.window
        known = w.energies(primitive) if isinstance(w, PendingWindow) else {m: w.energy[m] for m in primitive}
        return {n: known[n] if n in model.element_of else sum(known.get(m, 0.0) for m in model.macro_members[n])
                for n in elements}

    def element_energies(self) -> dict[str, float]:
        """Window energy of every primitive element and, under its own name, every macro."""
        out = dict(self.window.energy)
        for macro, members in self.model.macro_members.items():
            out[macro] = sum(self.window.energy.get(m, 0.0) for m in members)
        return out

    def power_carriers(self) -> list[str]:
        """The names of ``element_energies`` whose power is not identically zero: its largest
        |p| at the output points or |energy| above 1e-12 of the largest (ideal gears, screws,
        machines and clutches, whose p = 0 by construction, are left out)."""
        energies = self.element_energies()
        data = self.trajectory.series([f"{n}.power" for n in energies], self.times)
        peak = {n: float(np.nanmax(np.abs(data[f"{n}.power"]), initial=0.0)) for n in energies}
        top_p = max(peak.values(), default=0.0)
        top_e = max((abs(e) for e in energies.values()), default=0.0)
        return [n for n in energies if peak[n] > 1e-12 * top_p or abs(energies[n]) > 1e-12 * top_e]

    def _moments(self, quantity: str) -> tuple[float, float]:
        """(mean, mean square) over the window of a linear quantity; an AnalysisError (never a
        KeyError) for one that is not linear (a power, a stored energy) or does not exist."""
        from ..core.quantities import canonical_quantity
        self._known([quantity])
        quantity = canonical_quantity(quantity, self.model.node_index)
        node = self._acceleration_of(quantity)
        if node is not None:
            from .accelerations import acceleration_moments
            return acceleration_moments(self, node)
        try:
            return self.trajectory.window_moments([quantity], self.window.t0, self.window.t1)[quantity]
        except KeyError:
            raise AnalysisError(f"'{quantity}' is not a linear quantity: mean and rms take NODE, NODE.x, NODE.a, "
                                f"ELEMENT.flow or ELEMENT.across; for a power use mean_power('ELEMENT') or "
                                f"energy('ELEMENT')") from None

    def mean(self, quantity: str) -> float:
        """Exact mean over the window of a linear quantity (NODE or NODE.v, NODE.x, NODE.a,
        ELEMENT.flow, ELEMENT.across) [its SI unit]."""
        return float(self._moments(quantity)[0])

    def rms(self, quantity: str) -> float:
        """Exact RMS over the window of a linear quantity [its SI unit]."""
        return float(np.sqrt(max(self._moments(quantity)[1], 0.0)))

    def peak(self, quantity: str) -> float:
        """Largest magnitude of a quantity (any of ``series``: a power too) at the result's
        `points` uniform samples of the window [its SI unit]; the sweep metric QUANTITY.peak."""
        w = self.window
        values = self.series([quantity], np.linspace(w.t0, w.t1, self.points))[quantity]
        return float(np.max(np.abs(values)))

    def switching_instants(self, switch: str) -> list[tuple[float, float]]:
        """(t_off, t_on) pairs: each time `switch` stops conducting and the next time it
        conducts again (t_on = nan if it does not within the run). For an MMR macro name the
        generator counts as engaged while any of its clutches is."""
        members = [s.name for s in self.model.switches
                   if s.name == switch or s.name.startswith(switch + ".")]
        if not members:
            raise AnalysisError(f"no switch '{switch}'; switches: "
                                f"{', '.join(s.name for s in self.model.switches) or 'none'}")
        conducting = lambda key: any(dict(key)[m] in self.model.element_of[m].conducting_states()  # noqa
                                     for m in members)
        pairs, off_at = [], None
        segs = self.trajectory.segments
        for prev, seg in zip(segs, segs[1:]):
            was, now = conducting(prev.key), conducting(seg.key)
            if was and not now:
                off_at = seg.t0
            elif now and not was and off_at is not None:
                pairs.append((off_at, seg.t0))
                off_at = None
        if off_at is not None:
            pairs.append((off_at, float("nan")))
        return pairs

    @property
    def energy_balance_residual(self) -> float:
        return self.window.energy_balance_residual

    @property
    def initial_jump_energy(self) -> float:
        return self.trajectory.initial_jump_energy

    @property
    def events(self):
        return self.trajectory.events

    def node_summary(self) -> dict[str, dict]:
        """Exact window mean and RMS of every node's across variable (None where it floats)."""
        names = list(self.model.nodes)
        moments = self.trajectory.window_moments(names, self.window.t0, self.window.t1)
        clean = lambda v: None if not np.isfinite(v) else float(v)  # noqa: E731
        return {n: {"mean": clean(m), "rms": clean(np.sqrt(max(ms, 0.0)))} for n, (m, ms) in moments.items()}

    def switch_summary(self) -> dict[str, dict]:
        """Per switch: number of events in the run and on-fraction over the window."""
        out = {}
        a, b = self.window.t0, self.window.t1
        for sw in self.model.switches:
            on = 0.0
            for seg in self.trajectory.segments:
                lo, hi = max(seg.t0, a), min(seg.t1, b)
                if hi > lo and dict(seg.key).get(sw.name) in sw.conducting_states():
                    on += hi - lo
            n = sum(1 for e in self.trajectory.events if e.element == sw.name)
            out[sw.name] = {"events": n, "on_fraction": on / (b - a)}
        return out

    # --- output -------------------------------------------------------------------------------
    def to_json(self) -> dict:
        """The object `regshock simulate --json` prints (DESIGN section 8)."""
        energies = self.element_energies()
        T = self.window.t1 - self.window.t0
        doc = {"model": self.model.network.name, "analysis": self.analysis, "t_end": self.t_end,
               "window": [self.window.t0, self.window.t1],
               "elements": {k: {"mean_power": v / T, "energy": v} for k, v in energies.items()},
               "switches": self.switch_summary(),
               "initial_modes": dict(self.trajectory.initial_modes),
               "nodes": self.node_summary(),
               "energy_balance_residual": self.energy_balance_residual,
               "initial_jump_energy": self.initial_jump_energy,
               "events": [{"t": e.t, "element": e.element, "state": e.state} for e in self.trajectory.events]}
        if self.trajectory.accumulations:
            doc["accumulations"] = [{"element": a.element, "t": a.t, "t_limit": a.t_limit, "skipped_energy": a.skipped}
                                    for a in self.trajectory.accumulations]
        if self.analysis == "steady_state":
            doc["period"] = self.period
            doc["steady_state_residual"] = self.steady_state_residual
        return doc


def simulate(network: Network | Model, t_end: float, *, average_from: float | None = None,
             points: int = 2001, overrides: Mapping[str, float] | None = None,
             progress: Callable[[float], None] | None = None) -> Result:
    """Transient from rest (or the network's initial values) to t_end [s]; powers and energies
    are averaged over [average_from, t_end] (default: the whole run). `progress(t)` is called
    as the run advances (a progress bar)."""
    model = network if isinstance(network, Model) else Model(as_network(network), overrides)
    model.network.check_parameters()            # a misspelt set_parameter name is an error, not ignored
    if isinstance(points, bool) or not isinstance(points, int) or not 2 <= points <= 10_000_000:
        raise AnalysisError(f"points must be a whole number from 2 to 10000000, got {points!r}")
    if isinstance(t_end, bool) or not isinstance(t_end, numbers.Real):
        raise SimulationError(f"t_end must be a time in s, got {t_end!r}")
    t0 = 0.0 if average_from is None else float(average_from)
    problem = time_window_problem(float(t_end), t0)
    if problem:
        raise SimulationError(problem)
    traj = run(model, float(t_end), progress=progress)
    return Result(traj, traj.window(t0, float(t_end)), "transient", points=points)


def _checked_period(model, period) -> float:
    """A period [s] given to steady_state: positive and finite, of inputs without tables or
    ramps, and a whole number of periods of every sine (within 1e-9): else the run would not be
    periodic and its averages would be wrong."""
    if isinstance(period, bool) or not isinstance(period, numbers.Real) or not (math.isfinite(period) and period > 0):
        raise AnalysisError(f"period must be a positive time in s, got {period!r}")
    if model.exo.drifts():
        raise SimulationError("steady_state needs periodic inputs: a table or a ramp input has no period; "
                              "use a transient")
    for w in model.exo.omegas.tolist():
        cycles = w * period / (2 * math.pi)
        if abs(cycles - round(cycles)) > 1e-9 * max(1.0, cycles) or round(cycles) < 1:
            raise AnalysisError(f"period {period:g} s holds {cycles:.6g} periods of the input at "
                                f"{w / (2 * math.pi):g} Hz, not a whole number: the run would not be periodic")
    return float(period)


def steady_state(network: Network | Model, *, period: float | None = None, periods: int = 1,
                 points: int = 2001, overrides: Mapping[str, float] | None = None) -> Result:
    """Periodic orbit under periodic input, found directly (shooting on the exact period map
    over the periodic states); averages over the last of `periods` periods."""
    model = network if isinstance(network, Model) else Model(as_network(network), overrides)
    model.network.check_parameters()            # a misspelt set_parameter name is an error, not ignored
    if isinstance(points, bool) or not isinstance(points, int) or not 2 <= points <= 10_000_000:
        raise AnalysisError(f"points must be a whole number from 2 to 10000000, got {points!r}")
    if isinstance(periods, bool) or not isinstance(periods, numbers.Integral) or not 1 <= periods <= 100_000:
        raise AnalysisError(f"periods must be a whole number from 1 to 100000, got {periods!r}")
    T = model.exo.period() if period is None else _checked_period(model, period)
    if T == math.inf:                # constant inputs only: the orbit is the equilibrium, any period
        T = 1.0
    if T is None or not math.isfinite(T) or T <= 0:
        raise SimulationError("steady_state needs periodic inputs (commensurate sines, constants); these "
                              "have no common period: use a transient (simulate --t-end T), or steady_state("
                              "period=T) with a T that holds a whole number of every sine's periods")
    traj, residual = periodic_orbit(model, T, periods)
    # computed when read: a study asking for one element's mean power integrates that element only
    return Result(traj, PendingWindow(traj, (periods - 1) * T, periods * T), "steady_state", period=T,
                  steady_state_residual=residual, points=points)
