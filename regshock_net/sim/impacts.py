"""Impacts at rigid contacts, and the passage through an accumulation of impacts (Zeno).

A switch whose ``restitution`` is a number (a rigid end stop, a rigid backlash) may close at a
nonzero relative speed. At that event, located on the exact solution like any other:

1. the impulse-level LCP (the one a start solves, ``SwitchingLogic._impulse_mode``) decides
   which of the closing contacts take an impulse and how the other switches pass it on: the
   closed ones must take a forward impulse, the open ones must not be left closing. Its jump is
   the plastic one (e = 0), the least-squares solution of the network's impulse balance;
2. Newton's law fixes only the relative velocity: the same impulse balance is solved with each
   struck contact's law u+ = 0 replaced by u+ = -e u- (its own e), so the network's momentum
   and charge balances decide the impulses; a contact whose impulse that turns backwards is
   left open (Newton's LCP, least index first);
3. the run continues in the mode consistent with the stores after it (separating for e > 0,
   closed where e = 0 and the contact is pushed);
4. the energy each element takes in the impulse, P (u- + u+) / 2 with u its across before and
   after (the velocity is affine in the impulse accumulated), is recorded: a contact's is what
   it absorbs, an across source's what it delivers (negative); so is each store's change.

An accumulation: a contact that bounces with e > 0 under a pull back toward it (a ball on a
floor) rebounds with speed w and closing acceleration a, so its next flight is 2 w / a, the
flights shrink geometrically by e and the impacts accumulate after the tail 2 w / (a (1 - e)).
Once the tail is below ACCUMULATION_TAIL max(1, t) or the next rebound's height w^2 / (2 a)
below ACCUMULATION_HEIGHT of the contact's displacement scale or STATE_NOISE of the largest
state (where no event location could resolve the flight), the remaining impacts are passed
through: the impact is made plastic, the contact
stays closed, and the energy the skipped impacts would have dissipated (the kinetic energy of
the rebound) is absorbed by it at once. The limit instant t + tail is recorded with it; for a
constant pull (gravity) it is exact.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import numpy as np

from ..core.elements import GROUND
from ..core.laws import stored
from .mode_selection import ZERO, with_rests
from .model import ModeKey

ACCUMULATION_TAIL = 1e-9      # relative remaining time [s / max(1, t)] under which impacts are passed through
ACCUMULATION_HEIGHT = 1e-13   # relative height of the next rebound under which they are passed through
STATE_NOISE = 2e-13           # ... or below this of the largest state (1000 eps: rounding of a propagation)


@dataclass
class Accumulation:
    """Impacts of `element` accumulating: detected at t [s], limit t_limit [s], with `skipped`
    [J] the energy the passed-over impacts dissipate (absorbed at t)."""
    element: str
    t: float
    t_limit: float
    skipped: float


@dataclass
class ImpactLog:
    """A run's impacts: (t, element, energy [J] the element takes in the impulse, its role:
    "absorbed" by a contact, "source" for an across source, "stored" a store's change), the
    accumulations passed through, and per contact the largest rebound height [m or rad] of its
    current bounce sequence."""
    energies: list[tuple[float, str, float, str]] = field(default_factory=list)
    accumulations: list[Accumulation] = field(default_factory=list)
    bounces: dict[str, float] = field(default_factory=dict)


def closing_contacts(logic: "SwitchingLogic", key: ModeKey, z: np.ndarray, boundary: set[str]
                     ) -> tuple[dict[str, int], dict[str, int]]:
    """({contact: guard number} of the impact-capable switches at `boundary` whose gap guard is
    at zero and closing, {the same} of those touching: gap at zero, opening or at rest). A
    closing one makes an impact (one at a rounding-level speed rebounds at that speed, and its
    repetition is passed as an accumulation); the touching ones (gap zero to mode selection's
    ZERO) join it, since an impulse through a struck body can press them too: the impact's LCP
    decides which take one. The touching ones are empty where nothing closes."""
    model = logic.model
    gs = logic.guards(key)
    kern = logic.locator.kernel(key, model.augmented(key), gs.G)
    closing: dict[str, int] = {}
    touching: dict[str, int] = {}
    absz = np.abs(z)
    for name in sorted(boundary):
        el = model.element_of[name]
        if el.restitution(model.numeric_params[name]) is None or el.holds_across(dict(key)[name]):
            continue
        for i, (owners, number) in enumerate(zip(gs.owners, gs.numbers)):
            if owners != {name} or number is None:
                continue
            value, size = abs(float(kern.G[i] @ z)), float(kern.absG[i] @ absz)
            if value > 1e-7 * size + 1e-300:
                continue
            if float(kern.GM[i] @ z) < 0.0:
                closing[name] = number
                touching.pop(name, None)
                break
            if value <= ZERO * size + 1e-300:         # in contact to rounding, as mode selection reads a gap
                touching.setdefault(name, number)
    return closing, (touching if closing else {})


def impact(logic: "SwitchingLogic", key: ModeKey, z: np.ndarray, t: float, closing: dict[str, int],
           log: ImpactLog, touching: dict[str, int] | None = None
           ) -> tuple[ModeKey, np.ndarray, list[tuple[str, str]]] | None:
    """(mode, state, switches changed) after the impact of the `closing` contacts at t from
    state z in mode `key` (with the `touching` ones that the impulse presses), recorded in
    `log`; None if no contact takes an impulse."""
    touching = touching or {}
    model = logic.model
    aug = model.augmented(key)
    before = model.store_values(key, z)
    q, xi = z[aug.qs].copy(), z[aug.xis].copy()
    jump_key = logic.impulse_mode(key, {**touching, **closing}, before, xi, q)
    hit = [n for n in {**touching, **closing} if model.element_of[n].holds_across(dict(jump_key)[n])]
    if not hit:
        return None
    e = {n: model.element_of[n].restitution(model.numeric_params[n]) for n in hit}
    u_minus = {n: _across(aug, model.element_of[n].nodes, z) for n in hit}
    # Newton's law u+ = -e u- for a closing contact; a touching one the impulse presses is held, u+ = 0
    target = {n: 0.0 if n in touching else -e[n] * u_minus[n] for n in hit}
    jump_key, hit, jump = _newton(logic, key, jump_key, hit, target, before, xi, q)
    # the run goes on, where the stores allow: the struck contacts that rebound open as before, the
    # plastic ones closed (at a degenerate touch, where open would hold too, it stays closed)
    old = dict(key)
    going_on = model.mode_key({**dict(jump_key), **{n: old[n] for n in hit if e[n] > 0}})
    new_key, z_new = logic.start(jump.stores, xi, continuing=going_on, q=q, t=t, cause="the impact")
    if len(hit) == 1 and e[hit[0]] > 0:
        passed = _accumulation(logic, log, hit[0], e[hit[0]], new_key, z_new, q, t)
        if passed is not None:                     # the rest of the bounce sequence: plastic, now
            plastic = _Jump.of(model, jump_key, before, xi, q, {})
            new_key, z_new = logic.start(plastic.stores, xi, continuing=jump_key, q=q, t=t, cause="the impact")
            skipped = model.stored_energy(jump.stores) - model.stored_energy(plastic.stores)
            log.accumulations.append(Accumulation(hit[0], t, t + passed, skipped))
            log.bounces.pop(hit[0], None)
            jump = plastic
    _record(model, log, t, aug, z, jump_key, jump, before, model.store_values(new_key, z_new))
    new = dict(new_key)
    changed = [(n, model.element_of[n].event_label(new[n])) for n in new if new[n] != old.get(n)]
    changed += [(n, "impact") for n in hit if new[n] == old[n]]
    return new_key, z_new, changed


@dataclass
class _Jump:
    """An impact's jump in mode `key`: store values, impulses and node potentials after it."""
    stores: dict[str, float]
    impulses: dict[str, float]
    potentials: np.ndarray

    @classmethod
    def of(cls, model, key: ModeKey, before, xi, q, across: dict[str, float]) -> "_Jump":
        """The jump with the contacts' relative velocities after it fixed by `across` (Newton's
        law: u+ = -e u-; absent: plastic, u+ = 0)."""
        x, impulses, potentials = model.consistent_jump(key, before, xi, across)
        stores = model.store_values(key, with_rests(model, key, np.concatenate([x, q, xi])))
        for branches in model.store_branches.values():     # across stores: from the potentials (a
            for b in branches:                             # mass a struck contact holds is no state
                if stored(b) == "across":                  # of the jump's mode, yet it moves: u+)
                    stores[b.name] = _across_of(model, (b.a, b.b), potentials)
        return cls(stores, impulses, potentials)


def _newton(logic, key, jump_key, hit, across, before, xi, q):
    """(jump mode, contacts struck, jump) of Newton's law per contact, u+ = -e u-: the jump mode
    of the plastic LCP, with a struck contact whose impulse Newton's law turns backwards left
    open (Newton's LCP, least index first)."""
    model = logic.model
    while True:
        jump = _Jump.of(model, jump_key, before, xi, q, {n: across[n] for n in hit})
        scale = ZERO * (max((abs(p) for p in jump.impulses.values()), default=0.0)) + 1e-300
        back = [n for n in hit if model.element_of[n].impulse_guard(dict(jump_key)[n], jump.impulses.get(n, 0.0),
                                                                     scale) is not None]
        if not back or len(hit) == 1:
            return jump_key, hit, jump
        hit = [n for n in hit if n != back[0]]
        jump_key = model.mode_key({**dict(jump_key), back[0]: dict(key)[back[0]]})


def _record(model, log: ImpactLog, t: float, aug, z: np.ndarray, jump_key: ModeKey, jump: _Jump,
            before: dict[str, float], after: dict[str, float]) -> None:
    """Each element's energy in the impulse: P (u- + u+) / 2 for every branch that takes one
    (a contact absorbs, an across source delivers), and every store's change."""
    branch = {b.name: b for b in model.system(jump_key).branches}
    for name, p in jump.impulses.items():
        nodes = (branch[name].a, branch[name].b)
        taken = p * (_across(aug, nodes, z) + _across_of(model, nodes, jump.potentials)) / 2
        element = branch[name].element
        if taken and np.isfinite(taken):
            log.energies.append((t, element, float(taken), "absorbed" if model.element_of[element].switching
                                 else "source"))
    for element, stores in model.store_branches.items():
        gained = sum(0.5 * model.coef(b.coef) * (after.get(b.name, 0.0) ** 2 - before.get(b.name, 0.0) ** 2)
                     for b in stores)
        if gained:
            log.energies.append((t, element, float(gained), "stored"))


def _accumulation(logic, log: ImpactLog, name: str, e: float, key: ModeKey, z: np.ndarray, q: np.ndarray,
                  t: float) -> float | None:
    """The remaining time [s] of the bounce sequence of `name` if it is to be passed through
    now (see the module), else None; the sequence is counted in `log`."""
    model = logic.model
    state = dict(key)[name]
    el = model.element_of[name]
    if el.holds_across(state):
        return None
    gs = logic.guards(key)
    kern = logic.locator.kernel(key, model.augmented(key), gs.G)
    rows = [i for i, o in enumerate(gs.owners) if o == {name} and abs(float(kern.G[i] @ z)) <=
            1e-7 * float(kern.absG[i] @ np.abs(z)) + 1e-300]
    if not rows:
        return None
    rate, pull = float(kern.GM[rows[0]] @ z), float(kern.GMM[rows[0]] @ z)
    if not (rate > 0 and pull < 0):
        log.bounces.pop(name, None)
        return None
    height = rate * rate / (2 * -pull)
    largest = log.bounces.get(name, 0.0)
    log.bounces[name] = max(largest, height)
    nodes = [model.node_index[n] for n in el.nodes if n != GROUND]
    scale = max([largest, height, el.level_value(model.numeric_params[name])] + [abs(q[i]) for i in nodes])
    tail = 2 * rate / (-pull) / (1 - e) if e < 1 else float("inf")
    noise = STATE_NOISE * float(np.max(np.abs(z), initial=0.0))      # what locating a crossing resolves
    if e < 1 and (tail <= ACCUMULATION_TAIL * max(1.0, t) or height <= max(ACCUMULATION_HEIGHT * scale, noise)):
        return tail
    return None


def _across(aug, nodes, z: np.ndarray) -> float:
    """v_a - v_b of two nodes in a mode's state z (NaN where a potential floats)."""
    def v(node):
        if node == GROUND:
            return 0.0
        try:
            return float(aug.output(node) @ z)
        except KeyError:
            return float("nan")
    return v(nodes[0]) - v(nodes[1])


def _across_of(model, nodes, potentials: np.ndarray) -> float:
    """v_a - v_b from the node potentials of a jump."""
    v = [0.0 if n == GROUND else float(potentials[model.node_index[n]]) for n in nodes[:2]]
    return v[0] - v[1]
