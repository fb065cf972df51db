"""Transient simulation: exact within each mode, events located on the exact solution.

A run is a list of segments (t0, t1, mode, z0); every output, power and window integral is
computed from the segments afterwards, exactly (matrix exponentials and Van Loan integrals).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial
from typing import Callable, Mapping, Sequence

import numpy as np

from ..core.elements import GROUND
from ..core.laws import energy_coefficient, fixes, store_quantity, stored
from ..core.limits import MAX_T_END
from ..core.errors import SimulationError
from ..core.quantities import BRANCH_WHATS, ENERGY_WHATS, split_quantity_name
from .mode_selection import rested
from .model import AugmentedMode, Model, ModeKey
from .propagator import state_support
from . import kernels
from .impacts import Accumulation, ImpactLog
from .mode_moments import ModeMoments
from .sine_products import SinePairs, SineProducts, window_sums
from .switching import SwitchingLogic, switching_logic
from .compiled_loop import Stepper
from .segments import Event, Segment
from .threads import small_matrices
from .unsplit_pieces import MOMENT_RHO


WINDOW_SAMPLES = 65     # times in a window where the stored energy is sampled (its peak scales the balance)


@dataclass
class Trajectory:
    """Everything a run produced; outputs are evaluated on demand, exactly."""
    model: Model
    segments: list[Segment]
    events: list[Event]
    initial_modes: dict[str, str]
    initial_jump_energy: float
    t_end: float
    breakpoint_jumps: list[tuple[float, float]] = field(default_factory=list)   # (t, stored energy gained) at table breakpoints
    # (t, switch, energy [J] its own stores lost at an event): a contact spring released while
    # compressed (Kelvin-Voigt), which that switch absorbed
    event_losses: list[tuple[float, str, float]] = field(default_factory=list)
    # (t, element, energy [J] it took in an impact, role: "absorbed" by a rigid contact, "source"
    # for an across source's (delivered: negative), "stored" a store's change) and the
    # accumulations of impacts passed through
    impact_energies: list[tuple[float, str, float, str]] = field(default_factory=list)
    accumulations: list[Accumulation] = field(default_factory=list)
    _store_samples: tuple | None = field(default=None, init=False, repr=False, compare=False)  # ``store_samples``

    # --- sampling ----------------------------------------------------------------------------
    def states_at(self, times: np.ndarray) -> list[tuple[np.ndarray, AugmentedMode, np.ndarray]]:
        """Per segment: (indices into times, mode, z at those times as columns)."""
        times = np.asarray(times, dtype=float)
        out = []
        for sel, seg, aug in _segment_samples(self, times):
            out.append((sel, aug, _sample(aug, seg.z0, times[sel] - seg.t0)))
        return out

    def series(self, names: Sequence[str], times: np.ndarray) -> dict[str, np.ndarray]:
        """Time series of quantities (see ``quantity_names``) at the given times."""
        times = np.asarray(times, dtype=float)
        res = {n: np.full(times.size, np.nan) for n in names}
        for sel, aug, Z in self.states_at(times):
            for n in names:
                res[n][sel] = self._evaluate(aug, n, Z)
        return res

    def _evaluate(self, aug: AugmentedMode, name: str, Z: np.ndarray) -> np.ndarray:
        base, what = split_quantity_name(name, ENERGY_WHATS, self.model.node_index)
        if what is not None:
            if base not in self.model.element_of and base not in self.model.macro_members:
                raise KeyError(f"no element '{base}' (quantity '{name}')")
            branches = self._branches_of(aug, base)
            total = np.zeros(Z.shape[1])
            for b in branches:
                if what == "power":
                    total += (np.nan_to_num(aug.output(f"{b.name}.flow")) @ Z) * \
                        (np.nan_to_num(aug.output(f"{b.name}.across")) @ Z)
                elif stored(b):
                    total += 0.5 * self.model.coef(energy_coefficient(b)) * (aug.output(store_quantity(b)) @ Z) ** 2
            return total
        return self._linear_row(aug, name) @ Z

    def _branches_of(self, aug: AugmentedMode, element: str):
        prefix = element + "."
        return [b for b in aug.system.branches if b.element == element or b.element.startswith(prefix)]

    def quantity_names(self) -> list[str]:
        """Every reportable quantity: NODE, NODE.x, ELEMENT.flow/.across/.power/.stored."""
        names = []
        for n in self.model.nodes:
            names += [n, f"{n}.x"]
        for el in self.model.elements:
            br = self.model.default_branches(el)
            if len(br) == 1 or el.switching:
                names += [f"{el.name}.flow", f"{el.name}.across"]
            else:
                for b in br:
                    names += [f"{b.name}.flow", f"{b.name}.across"]
            names.append(f"{el.name}.power")
            if el.name in self.model.store_branches:
                names.append(f"{el.name}.stored")
        return names

    # --- window integrals ---------------------------------------------------------------------
    @small_matrices
    def window(self, t0: float, t1: float) -> "WindowReport":
        """Exact per-element energies over [t0, t1] and the energy balance.

        Per segment, p = f u integrates to f^T P u with P = int z z^T dt taken (Van Loan) over
        only the states the flows and acrosses depend on: the node displacements feed nothing,
        so they are left out of the exponential (an invariant subsystem, exact); the sines'
        products are summed per mode (``_moment_terms``)."""
        energy: dict[str, float] = {el.name: 0.0 for el in self.model.elements}
        sources = dissipated = 0.0
        for rows, (flow, across), pairs in _moment_terms(self, t0, t1, _power_plan):
            e = pairs(flow, across)
            for name, v in zip(rows.elements, e.tolist()):
                energy[name] += v
            dissipated += float(np.sum(e[rows.dissipative]))
            sources += float(np.sum(e[rows.source]))
        stored = self.stored_totals(np.linspace(t0, t1, WINDOW_SAMPLES))
        stored_start, stored_end = stored[0], stored[-1]
        # a jump at an input table's breakpoint (a velocity step through an inerter) is impulsive:
        # its energy is in the stored change but in no element's power, so the balance sets it apart
        jumps = sum(e for tb, e in self.breakpoint_jumps if t0 < tb <= t1)
        # a contact released while compressed: its spring's energy leaves the stored total; the
        # switch's own energy (work done on it) already has it, the balance counts it dissipated
        dissipated += sum(lost for te, _, lost in self.event_losses if t0 < te <= t1)
        for te, name, taken, role in self.impact_energies:     # impulsive: in no segment's integral
            if t0 < te <= t1:
                energy[name] += taken
                dissipated += taken if role == "absorbed" else 0.0
                sources += taken if role == "source" else 0.0
        e_in = -sources
        residual = abs(e_in - dissipated - (stored_end - stored_start - jumps))
        # relative to the energy that moved: dissipated, delivered, or the peak stored
        scale = max(abs(dissipated), abs(e_in), float(np.max(np.abs(stored))), 1e-300)
        return WindowReport(t0, t1, energy, e_in, dissipated, stored_end - stored_start, residual / scale)

    @small_matrices
    def window_moments(self, names: Sequence[str], t0: float, t1: float) -> dict[str, tuple[float, float]]:
        """Exact mean and mean square over [t0, t1] of linear quantities (NODE, NODE.x,
        BRANCH.flow, BRANCH.across)."""
        sums = {n: [0.0, 0.0] for n in names}

        def plan(aug: AugmentedMode):
            one = np.zeros(aug.dim)
            one[aug.xis] = self.model.exo.one_row()
            rows = {n: self._linear_row(aug, n) for n in names}
            finite = [n for n, g in rows.items() if not np.any(np.isnan(g))]
            keep = state_support(aug.M, np.vstack([rows[n] for n in finite] + [one]))
            G = np.array([rows[n][keep] for n in finite]).reshape(len(finite), keep.size)
            return ([n for n in names if n not in finite], finite), keep, (G, one[keep][None, :])
        for (floating, finite), (G, one), pairs in _moment_terms(self, t0, t1, plan):
            for n in floating:                    # floats in this mode: undefined
                sums[n] = [np.nan, np.nan]
            means, squares = pairs(np.broadcast_to(one, G.shape), G), pairs(G, G)
            for n, m, q in zip(finite, means.tolist(), squares.tolist()):
                sums[n][0] += m
                sums[n][1] += q
        T = t1 - t0
        return {n: (s[0] / T, s[1] / T) for n, s in sums.items()}

    def _linear_row(self, aug: AugmentedMode, name: str) -> np.ndarray:
        """Row over z of a linear quantity; an open switch has zero flow and its terminals'
        across difference."""
        base, what = split_quantity_name(name, BRANCH_WHATS, self.model.node_index)
        if what is not None and base in self.model.element_of and base not in aug.system.by_name:
            el = self.model.element_of[base]
            if not el.switching:
                raise KeyError(f"'{name}' names no quantity: a two-port has '{base}.port1.{what}' and "
                               f"'{base}.port2.{what}'")
            if what == "flow":                    # the sum of its branches (parallel laws)
                return sum((aug.output(f"{b.name}.flow") for b in aug.system.branches if b.element == base),
                           np.zeros(aug.dim))
            a, b = (aug.output(n) if n != GROUND else np.zeros(aug.dim) for n in el.nodes)
            return a - b
        return aug.output(name)

    def stored_totals(self, times: np.ndarray) -> np.ndarray:
        """Total stored energy [J] at the given times (an element whose stored energy is not
        defined in a mode, a floating store, counts 0 there)."""
        times = np.asarray(times, dtype=float)
        out = np.zeros(times.size)
        if not self.model.store_branches:
            return out
        for sel, aug, V in store_samples(self, times):
            rows = _stored_rows(aug, self.model)
            if not rows.element.size:
                continue
            terms = rows.half_coef[:, None] * V[rows.store] ** 2
            if np.all(np.isfinite(terms)):
                out[sel] = np.sum(terms, axis=0)
                continue
            per_element = np.zeros((rows.n_elements, V.shape[1]))
            np.add.at(per_element, rows.element, terms)
            out[sel] = np.sum(np.nan_to_num(per_element), axis=0)
        return out


# --- sampling -------------------------------------------------------------------------------------

def _pieces(traj: Trajectory, t0: float, t1: float):
    """(segment, mode, a, b) for each piece [a, b] of a segment inside [t0, t1]."""
    for seg in traj.segments:
        a, b = max(seg.t0, t0), min(seg.t1, t1)
        if b > a:
            yield seg, traj.model.augmented(seg.key), a, b


def _moment_terms(traj: Trajectory, t0: float, t1: float, plan):
    """(info, rows, pairs) whose pairs(rows[i], rows[j]) (rowwise products through a moment P)
    sum to int (rows[i] z)(rows[j] z) dt over [t0, t1], where plan(mode) = (info, keep, rows
    over z restricted to the states keep): one term per piece taken unsplit, then per mode one
    for its split pieces' core and core-sine blocks summed (``ModeMoments``: the core-sine
    solves and the forms once per mode, not per piece) and one with the sine products of all its
    pieces (``SineProducts``: a many-sine road costs O(K^2) per mode, not per piece). The rows
    come in the split's coordinates (``Propagator.moment_parts``), and P is taken in its blocks
    (``moment_blocks``): a piece costs O(n_core K), not a dense (n_core + 2K)-square product."""
    sines: dict[ModeKey, tuple] = {}
    in_basis: dict[ModeKey, tuple] = {}
    first = last = None                  # the sines' amplitudes at the window's start and end
    complete, count = True, 0            # ... if every piece has them (``window_totals``)
    for seg, aug, a, b in _pieces(traj, t0, t1):
        info, keep, rows = plan(aug)
        za = aug.propagate(a - seg.t0, seg.z0) if a > seg.t0 else seg.z0
        parts = aug.propagator.moment_parts(za, b - a, keep, cross=False)
        if parts.basis is None:              # not split, or a piece taken unsplit (``unsplit_pieces``)
            yield info, rows, parts.pairs
            count += 1
            complete = False                 # the window's sine amplitudes are not all at hand
            continue
        if seg.key not in in_basis:
            in_basis[seg.key] = tuple(parts.in_basis(r) for r in rows)
        count += 1
        acc = sines.setdefault(seg.key, (info, parts.n_core, SineProducts(parts.omega), ModeMoments()))
        acc[2].add(parts.start, parts.end, b - a)
        acc[3].add(parts)
        first, last = parts.start if count == 1 else first, parts.end
    for key, (info, _, _, mode) in sines.items():
        yield info, in_basis[key], mode.pairs
    products = list(sines.values())
    sums = window_sums([acc for _, _, acc, _ in products], *((first, last) if complete else (None, None)),
                       upper=True)
    sums.reverse()                       # taken one by one: each mode's SinePairs their only owner
    for key, (info, nc, acc, _) in zip(sines, products):
        yield info, in_basis[key], partial(_sine_pairs, SinePairs(acc, sums.pop(), owned=True, upper=True), nc)


def _sine_pairs(sines: SinePairs, n_core: int, left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """left_i P right_i over a mode's summed sine block (the rows' parts past n_core)."""
    return sines(left[:, n_core:], right[:, n_core:])


def _segment_samples(traj: Trajectory, times: np.ndarray):
    """(indices into times, segment, mode) of the times each segment holds: [t0, t1), the
    last segment [t0, t1 + 1e-12]."""
    last = len(traj.segments) - 1
    if not times.size:
        return
    lo, hi = float(times.min()), float(times.max())
    for k, seg in enumerate(traj.segments):
        if seg.t0 > hi or seg.t1 <= lo and k != last:    # holds none of the times: no test needed
            continue
        sel = np.nonzero((times >= seg.t0) & ((times < seg.t1) | ((k == last) & (times <= seg.t1 + 1e-12))))[0]
        if sel.size:
            yield sel, seg, traj.model.augmented(seg.key)


def _sample(prop, z0: np.ndarray, dts: np.ndarray) -> np.ndarray:
    """Columns z(dt) = expm(M dt) z0 for increasing dts >= 0, `prop` a mode or a propagator
    (its propagate and steps); a uniform grid by repeated steps of one exponential; compiled
    where that is exact (``kernels.sample``)."""
    if (compiled := kernels.sample(prop, z0, dts, MOMENT_RHO)) is not None:
        return compiled
    Z = np.empty((z0.size, dts.size))
    steps = np.diff(dts) if dts.size > 2 else None
    uniform = steps is not None and float(np.max(np.abs(steps - steps[0]))) <= 1e-9 * abs(steps[0])
    z = prop.propagate(float(dts[0]), z0) if dts[0] > 0 else z0.copy()
    if uniform:                              # exact where the split form cancels (``unsplit_pieces``)
        Z[:, 0] = z
        Z[:, 1:] = getattr(prop, "propagator", prop).sampled_steps(float(steps[0]), dts.size - 1, z).T
    else:
        first = 0
        if dts[0] > 0:                      # z is already the first column (the same propagation)
            Z[:, 0], first = z, 1
        for i in range(first, dts.size):
            Z[:, i] = prop.propagate(float(dts[i]), z0)
    return Z


def store_samples(traj: Trajectory, times: np.ndarray) -> list[tuple[np.ndarray, AugmentedMode, np.ndarray]]:
    """Per segment: (indices into times, mode, values of the mode's store rows (``store_rows``:
    across of across stores, flow of flow stores) at those times as columns). The last call is
    remembered, so the steady-state residual and the window's stored energies share one
    sampling."""
    times = np.asarray(times, dtype=float)
    key = times.tobytes()
    memo = traj._store_samples
    if memo is not None and memo[0] == key:
        return memo[1]
    out = []
    for sel, seg, aug in _segment_samples(traj, times):
        rows, dts = aug.store_rows[1], times[sel] - seg.t0
        if not rows.size:
            out.append((sel, aug, np.zeros((0, sel.size))))
            continue
        values = kernels.store_sample(aug, rows, seg.z0, dts, MOMENT_RHO)     # compiled, without the full states
        out.append((sel, aug, values if values is not None else rows @ _sample(aug, seg.z0, dts)))
    traj._store_samples = (key, out)
    return out


# --- per-mode rows for the window integrals (cached on the mode) ------------------------------

@dataclass
class _PowerRows:
    support: np.ndarray          # states the flows and acrosses depend on (closed under M)
    flow: np.ndarray             # (branches, support): flow rows, 0 where floating
    across: np.ndarray           # (branches, support): across rows, 0 where floating
    elements: list[str]          # owning element per branch
    dissipative: np.ndarray      # mask over branches
    source: np.ndarray           # mask over branches: sources that are not dissipative


@dataclass
class _StoredRows:
    store: np.ndarray            # (terms,): index into the mode's store_rows
    half_coef: np.ndarray        # (terms,): C / 2
    element: np.ndarray          # (terms,): index of the element whose stored energy it is
    n_elements: int


def _mode_cache(aug: AugmentedMode) -> dict:
    return aug.window_rows


def _lifted(aug: AugmentedMode, R: np.ndarray, floating: float) -> np.ndarray:
    """Rows over the mode's knowns -> rows over z (``AugmentedMode.lift_checked``); a row that
    depends on a floating potential (or is NaN) becomes `floating` throughout."""
    if R.shape[0] == 0:
        return np.zeros((0, aug.dim))
    out, bad = aug.lift_checked(R)
    out[bad] = floating
    return out


def _power_plan(aug: AugmentedMode) -> tuple[_PowerRows, np.ndarray, tuple[np.ndarray, np.ndarray]]:
    rows = _power_rows(aug)
    return rows, rows.support, (rows.flow, rows.across)


def _power_rows(aug: AugmentedMode) -> _PowerRows:
    cache = _mode_cache(aug)
    if "power" not in cache:
        brs, num = aug.system.branches, aug.num
        width = len(aug.system.known_labels)
        flows = np.array([num.quantity_row(f"{b.name}.flow") for b in brs]).reshape(len(brs), width)
        acrosses = np.array([num.quantity_row(f"{b.name}.across") for b in brs]).reshape(len(brs), width)
        F, U = _lifted(aug, flows, 0.0), _lifted(aug, acrosses, 0.0)     # floating: no power
        keep = state_support(aug.M, np.vstack([F, U]))
        cache["power"] = _PowerRows(
            keep, F[:, keep], U[:, keep], [b.element for b in brs],
            np.array([b.dissipative for b in brs], dtype=bool),
            np.array([not b.dissipative and fixes(b) is not None for b in brs],
                     dtype=bool))
    return cache["power"]


def _stored_rows(aug: AugmentedMode, model: Model) -> _StoredRows:
    cache = _mode_cache(aug)
    if "stored" not in cache:
        names, _ = aug.store_rows
        index = {n: i for i, n in enumerate(names)}
        pick, half, group = [], [], []
        for g, element in enumerate(model.store_branches):
            prefix = element + "."
            for b in aug.system.branches:
                if stored(b) and (b.element == element or b.element.startswith(prefix)):
                    pick.append(index[b.name])
                    half.append(0.5 * model.coef(energy_coefficient(b)))
                    group.append(g)
        cache["stored"] = _StoredRows(np.array(pick, dtype=int), np.array(half, dtype=float),
                                      np.array(group, dtype=int), len(model.store_branches))
    return cache["stored"]


@dataclass
class WindowReport:
    t0: float
    t1: float
    energy: dict[str, float]
    energy_in: float
    dissipated: float
    stored_change: float
    energy_balance_residual: float

    def mean_power(self, element: str) -> float:
        return self.energy[element] / (self.t1 - self.t0)


# --- the run -------------------------------------------------------------------------------------

def initial_stores(model: Model) -> dict[str, float]:
    """Store values before t = 0: rest, or the network's ``initial`` values."""
    stores = {}
    for name, value in model.network.initial.items():
        if name not in model.element_of:
            raise SimulationError(f"initial value for unknown element '{name}'")
        st = model.store_branches.get(name, [])
        if len(st) != 1:
            raise SimulationError("an initial value can only be given to an energy store "
                                  "(inerter, mass, inertia, capacitor, spring, inductor)", element=name)
        stores[st[0].name] = float(value)
    return stores




@small_matrices
def run(model: Model, t_end: float, switching: SwitchingLogic | None = None,
        stores: Mapping[str, float] | None = None,
        progress: Callable[[float], None] | None = None, mode: ModeKey | None = None) -> Trajectory:
    """Simulate from t = 0 to t_end, starting from store values `stores` (default: rest or
    the network's initial values), made consistent by the jump a real network would make;
    with `mode`, a run that goes on from a state in that mode (a period after the last),
    which starts in it where the stores are consistent with it. `progress(t)` is called as
    the run advances."""
    if not (0 < t_end <= MAX_T_END):
        raise SimulationError(f"t_end must be a positive time of at most {MAX_T_END:g} s, got {t_end}")
    logic = switching or switching_logic(model)
    step = Stepper(logic)                       # compiled where it runs (``compiled_loop``), else the logic's own
    xi = model.exo.state_at(0.0)
    before = initial_stores(model) if stores is None else dict(stores)
    key, z = logic.start(before, xi, continuing=mode)
    after = model.store_values(key, z)          # a contact spring's value at rest is no jump
    fixed = {n: after[n] for n in rested(model, key)}
    jump = model.stored_energy(after) - model.stored_energy({**before, **fixed})
    initial_modes = dict(key)
    segments: list[Segment] = []
    events: list[Event] = []
    breakpoint_jumps: list[tuple[float, float]] = []
    event_losses: list[tuple[float, str, float]] = []
    impacts = ImpactLog()
    t = 0.0
    breakpoints = model.exo.breakpoints(0.0, t_end) + [t_end]
    switch_stores = any(model.element_of[n].switching for n in model.store_branches)
    t_stop = -np.inf
    while t < t_end:
        if t >= t_stop:                        # else the first breakpoint after t is still t_stop
            t_stop = next(b for b in breakpoints if b > t)
        key, z, t = step.replay(key, z, t, t_stop, segments, events, progress)    # compiled stretches of replayed events
        hit = step.next_event(key, z, t, t_stop)
        if hit is None:
            segments.append(Segment(t, t_stop, key, z))
            z = model.augmented(key).propagate(t_stop - t, z)
            t = t_stop
            if progress is not None:
                progress(t)
            if not np.all(np.isfinite(z)):
                raise SimulationError(f"the state is no longer finite at t = {t:.6g} s (inputs or initial values "
                                      f"too large, or a network that grows without bound)")
            if t < t_end:                      # a table breakpoint: slopes change, the network may jump
                before_jump = model.stored_energy(model.store_values(key, z))
                key, z, changed = _rejump(model, logic, key, z, t)
                events += [Event(t, name, state) for name, state in changed]
                breakpoint_jumps.append((t, model.stored_energy(model.store_values(key, z)) - before_jump))
            continue
        t_e, z_e = hit
        if not np.isfinite(z_e).all():
            raise SimulationError(f"the state is no longer finite at t = {t_e:.6g} s (inputs or initial values "
                                  f"too large, or a network that grows without bound)")
        segments.append(Segment(t, t_e, key, z))
        held = _switch_stored(model, key, z_e) if switch_stores else {}
        key, z, changed = step.transition(key, z_e, t_e, impacts)
        if held:
            now = _switch_stored(model, key, z)
            event_losses += [(t_e, n, e - now[n]) for n, e in held.items() if e != now[n]]
        events += [Event(t_e, name, state) for name, state in changed]
        logic.budget(events, t_e)
        t = t_e
        if progress is not None:
            progress(t)
    return Trajectory(model, segments, events, initial_modes, jump, t_end, breakpoint_jumps, event_losses,
                      impacts.energies, impacts.accumulations)


def _switch_stored(model: Model, key: ModeKey, z: np.ndarray) -> dict[str, float]:
    """Energy [J] of each switch's own stores (a contact spring) in mode `key` at z."""
    names = [n for n in model.store_branches if model.element_of[n].switching]
    if not names:
        return {}
    values = model.store_values(key, z)
    return {n: sum(0.5 * model.coef(b.coef) * values.get(b.name, 0.0) ** 2 for b in model.store_branches[n])
            for n in names}


def _rejump(model: Model, logic: SwitchingLogic, key: ModeKey, z: np.ndarray, t: float):
    """(mode, state, switches changed) after a table breakpoint: the inputs' slopes are reset
    and the network jumps as at a start, from its stores and node positions, into the mode
    consistent with them (a clutch whose input stops there overruns and lets the flywheel
    coast; one whose input reverses hands over to the other clutch)."""
    aug = model.augmented(key)
    stores = model.store_values(key, z)
    xi = model.exo.reset(z[aug.xis].copy(), t)
    new_key, z_new = logic.start(stores, xi, continuing=key, q=z[aug.qs].copy(), t=t)
    old = dict(key)
    changed = [(n, model.element_of[n].event_label(s)) for n, s in new_key if old.get(n) != s]
    return new_key, z_new, changed
