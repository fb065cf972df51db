"""What the exporters to other tools share (``export_spice``, ``export_modelica``): a netlist
flattened into primitive elements with their numeric values, the run window a foreign
transient reproduces, and the engine's consistent start.

Each exported element is one of a few shapes, read from the engine's own branches (so a new
linear element exports without a change here): a linear two-terminal branch (store,
conductance, source), an ideal two-port (a coupling of two port branches), or a switch, which
the exporters map by its type or refuse by name.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..core.elements import GROUND, Kind
from ..core.errors import AnalysisError, ParameterError, RegshockError
from ..core.waveforms import Table, Waveform
from ..sim.model import Model
from ..sim.switching import switching_logic
from ..sim.trajectory import initial_stores, run

SCALE_PERIODS = 2           # the engine run that measures the network's scales: this many periods
SCALE_SAMPLES = 401
SETTLE_FACTOR = 1e-7        # a steady-state export runs until the slowest transient has decayed this far
MAX_SETTLE_PERIODS = 400     # at most this many periods before the averaged one
ONE_WAY = ("diode", "sprag_clutch")                      # switches written as near-ideal diodes
FRICTION = ("coulomb_friction", "rotational_friction")   # stick/slip, written as a saturating diode
STOPS = ("end_stop", "rotational_end_stop")
BACKLASH = ("backlash", "rotational_backlash")
CONTACTS = STOPS + BACKLASH + ("tyre_contact",)           # Kelvin-Voigt unilateral contacts (elastic)


def rigid_refusal(p: "Part", tool: str) -> str | None:
    """Why a rigid contact (``restitution``, impacts) cannot be written for `tool`, or None."""
    if p.type_name in CONTACTS and "restitution" in p.params:
        return (f"{p.name} ({p.type_name}, rigid: restitution): an impact law has no {tool} counterpart here; "
                f"give it k (and c) for an elastic contact")
    return None


@dataclass
class Part:
    """One primitive element as a foreign tool needs it (SI values)."""
    name: str                      # the engine's (scoped) element name, as `simulate --json` names it
    type_name: str
    nodes: list[str]
    kind: Kind | None = None       # linear two-terminal branch kind; None for a two-port or switch
    value: float = 0.0             # C, L, G (conductance) or two-port ratio n
    waveform: Waveform | None = None
    order: int = 0                 # a source's signal is this derivative of its waveform
    scale: float = 1.0
    params: dict[str, float] = field(default_factory=dict)

    @property
    def two_port(self) -> bool:
        return len(self.nodes) == 4

    @property
    def switching(self) -> bool:
        return self.kind is None and not self.two_port


@dataclass
class Window:
    """The run a foreign transient makes: [0, t_end], powers averaged over [t0, t_end]."""
    t_end: float
    t0: float
    period: float | None          # the inputs' common period (None: not periodic)
    steady: bool                  # the window stands for the netlist's steady state


@dataclass
class Exported:
    """A netlist ready to write: its parts, macros, window and consistent start."""
    name: str
    parts: list[Part]
    macros: dict[str, list[str]]   # macro -> its primitive members (their total under its name)
    window: Window
    initial: dict[str, float]      # store branch -> across (across stores) or flow (flow stores)
    model: Model
    scales: "Scales"

    def nodes(self) -> list[str]:
        seen: dict[str, None] = {}
        for p in self.parts:
            seen.update({n: None for n in p.nodes if n != GROUND})
        return list(seen)

    def omega(self) -> float:
        """The highest angular frequency of the inputs [rad/s]; 2 pi / t_end for constants."""
        omegas = [s.omega for p in self.parts if p.waveform is not None and p.waveform.analytic
                  for s in p.waveform.terms()[0]]
        return max(omegas, default=0.0) or 2 * math.pi / self.window.t_end

    def natural(self) -> float:
        """The highest natural angular frequency [rad/s] of the network's modes (0 if none)."""
        return fastest_oscillation(self.model)


def export_view(netlist, t_end: float | None = None, average_from: float | None = None) -> Exported:
    """Flatten a loaded netlist (``io.netlist.Netlist``) for an exporter; `t_end` and
    `average_from` [s] override its analysis (``export_window``)."""
    model = Model(netlist.network)
    model.check()
    parts = [_part(model, el) for el in model.elements]
    window = export_window(model, netlist.analyses[0] if netlist.analyses else None, t_end, average_from)
    macros = {m: list(members) for m, members in model.macro_members.items()}
    return Exported(netlist.network.name, parts, macros, window, consistent_start(model), model,
                    engine_scales(model, window))


@dataclass
class Scales:
    """Magnitudes the engine's own run shows (its first SCALE_PERIODS periods, or the window):
    the largest node across, the largest element flow, and each switch's largest |across| and
    |flow|."""
    across: float
    flow: float
    switch_across: dict[str, float]
    switch_flow: dict[str, float]


def engine_scales(model: Model, window: "Window") -> Scales:
    span = min(window.t_end, SCALE_PERIODS * window.period) if window.period else window.t_end
    traj = run(model, span)
    times = np.linspace(0.0, span, SCALE_SAMPLES)
    singles = [el for el in model.elements if el.switching or len(model.default_branches(el)) == 1]
    names = list(model.nodes) + [f"{el.name}.flow" for el in singles] + [f"{el.name}.across" for el in singles]
    series = traj.series(names, times)

    def peak(name: str) -> float:
        v = np.abs(np.asarray(series[name], float))
        v = v[np.isfinite(v)]
        return float(v.max()) if v.size else 0.0
    across = max((peak(n) for n in model.nodes), default=0.0)
    flow = max((peak(f"{el.name}.flow") for el in singles), default=0.0)
    switch = [el.name for el in model.elements if el.switching]
    return Scales(across or 1.0, flow or 1.0, {n: peak(f"{n}.across") for n in switch},
                  {n: peak(f"{n}.flow") for n in switch})


def _part(model: Model, el) -> Part:
    values = model.numeric_params[el.name]
    if el.switching:
        return Part(el.name, el.type_name, list(el.nodes), params=dict(values))
    branches, couplings = el.branches(None, values)
    if couplings:
        return Part(el.name, el.type_name, list(el.nodes), value=model.coef(couplings[0].ratio),
                    params=dict(values))
    (b,) = branches
    nodes = [b.a, b.b]
    if b.kind in (Kind.ACROSS_SOURCE, Kind.FLOW_SOURCE):
        return Part(el.name, el.type_name, nodes, b.kind, waveform=el.waveform, order=b.signal.order,
                    scale=model.coef(b.signal.scale))
    if b.signal is not None:
        raise ParameterError(f"{el.type_name} has an offset signal, which the exporters cannot write",
                             element=el.name)
    return Part(el.name, el.type_name, nodes, b.kind, value=model.coef(b.coef), params=dict(values))


def export_window(model: Model, declared, t_end: float | None, average_from: float | None) -> Window:
    """The netlist's transient window, or for a steady state (periodic inputs) a run of whole
    periods long enough for the slowest transient of the network's modes to decay by
    SETTLE_FACTOR, averaged over its last period; `t_end` / `average_from` override."""
    period = model.exo.period()
    periodic = period not in (None, math.inf)
    if t_end is None and declared is not None and declared.type == "transient":
        t_end = declared.t_end
        average_from = declared.average_from if average_from is None else average_from
    if t_end is not None:
        t0 = 0.0 if average_from is None else float(average_from)
        if not 0 <= t0 < t_end:
            raise AnalysisError(f"the averaging window [{t0:g}, {t_end:g}] s is empty or starts before 0")
        return Window(float(t_end), t0, period if periodic else None, False)
    if not periodic:
        raise AnalysisError("the inputs are not periodic, so there is no steady state to export: give "
                            "--t-end (and --average-from)")
    rate = slowest_decay_rate(model)
    periods = 1 if rate <= 0 else min(          # nothing decays: no stores, or undamped ones
        MAX_SETTLE_PERIODS, max(1, math.ceil(-math.log(SETTLE_FACTOR) / rate / period)))
    return Window((periods + 1) * period, periods * period, period, True)


def slowest_decay_rate(model: Model) -> float:
    """The least decay rate [1/s] (-Re lambda) among the decaying eigenvalues of the modes a
    run visits most (its first mode, every switch in each of its states): 0 if none decays."""
    rates = [-x for lam in mode_eigenvalues(model) for x in np.real(lam)
             if x < -1e-12 * max(1.0, float(np.abs(lam).max()))]
    return min(rates, default=0.0)


def fastest_oscillation(model: Model) -> float:
    """The highest natural angular frequency [rad/s] (|Im lambda|) of those modes; 0 if none."""
    return max((float(np.abs(np.imag(lam)).max()) for lam in mode_eigenvalues(model) if lam.size), default=0.0)


def mode_eigenvalues(model: Model) -> list[np.ndarray]:
    """The eigenvalues of the modes a run visits most: its first mode and every switch in
    each of its states (modes the network cannot be in are left out)."""
    logic = switching_logic(model)
    first, _ = logic.start(initial_stores(model), model.exo.state_at(0.0))
    keys = {tuple(first)}
    for i in range(max((len(s.modes()) for s in model.switches), default=0)):
        keys.add(tuple((s.name, s.modes()[min(i, len(s.modes()) - 1)]) for s in model.switches))
    out = []
    for key in keys:
        try:
            out.append(np.asarray(model.augmented(tuple(sorted(key))).eigenvalues))
        except RegshockError:          # a mode the network cannot be in (a loop of sources)
            continue
    return out


def consistent_start(model: Model) -> dict[str, float]:
    """Every store's value just after t = 0: rest or the netlist's `initial:` values, made
    consistent by the engine's start jump (DESIGN section 4)."""
    logic = switching_logic(model)
    key, z = logic.start(initial_stores(model), model.exo.state_at(0.0))
    return {name: float(v) for name, v in model.store_values(key, z).items()}


def waveform_terms(wave: Waveform, order: int, scale: float) -> tuple[list[tuple[float, float, float]], list[float]]:
    """`scale` times the `order`-th derivative of an analytic waveform, as sines
    (amplitude, omega [rad/s], phase [rad]) and polynomial coefficients (t**0, t**1, ...)."""
    sines, poly = wave.terms()
    out = [(scale * s.amplitude * s.omega ** order, s.omega, s.phase + order * math.pi / 2) for s in sines]
    coeffs = list(poly.coefficients)
    for _ in range(order):
        coeffs = [k * c for k, c in enumerate(coeffs)][1:]
    return [x for x in out if x[0] != 0.0], [scale * c for c in coeffs]


def table_points(wave: Table, order: int, scale: float, t_end: float) -> list[tuple[float, float]]:
    """`scale` times a table (order 0) or its piecewise-constant slope (order 1, as steps
    1e-9 of the shortest sample interval wide) as (time, value) corners."""
    times, values = np.asarray(wave.times, float), np.asarray(wave.values, float)
    if order == 0:
        pts = list(zip(times.tolist(), (scale * values).tolist()))
    elif order == 1:
        slopes = (scale * np.diff(values) / np.diff(times)).tolist()
        width = 1e-9 * float(np.diff(times).min())
        pts = [(float(times[0]), 0.0)]
        for k, s in enumerate(slopes):
            pts += [(float(times[k]) + width, s), (float(times[k + 1]), s)]
        pts.append((float(times[-1]) + width, 0.0))
    else:
        raise ParameterError("a table waveform has no derivative beyond the first")
    return [p for p in pts if 0.0 <= p[0] <= t_end] or [(0.0, pts[-1][1])]
