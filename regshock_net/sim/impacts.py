"""Impacts at rigid contacts, and the passage through an accumulation of impacts (Zeno).

A switch whose ``restitution`` is a number (a rigid end stop, a rigid backlash) may close at a
nonzero relative speed. At that event, located on the exact solution like any other:

1. the impulse-level LCP (the one a start solves, ``SwitchingLogic._impulse_mode``) decides
   which of the closing contacts take an impulse and how the other switches pass it on: the
   closed ones must take a forward impulse, the open ones must not be left closing. Its jump is
   the plastic one (e = 0), the least-squares solution of the network's impulse balance;
2. Newton's law fixes only the relative velocity: with one coefficient e for the contacts that
   took the impulse, the impulse is (1 + e) times the plastic one, so every store ends at
   s- + (1 + e) (s0 - s-) and each contact's closing speed comes out reversed times e.
   Contacts striking at once with different e are grouped by the stores their own plastic jumps
   move: each group keeps its e; two that move a common store must share one (else refused);
3. the run continues in the mode consistent with the stores after it (separating for e > 0,
   closed where e = 0 and the contact is pushed);
4. the energy each element takes in the impulse, P (u- + u+) / 2 with u its across before and
   after (the velocity is affine in the impulse accumulated), is recorded: a contact's is what
   it absorbs, an across source's what it delivers (negative); so is each store's change.

An accumulation: a contact that bounces with e > 0 under a pull back toward it (a ball on a
floor) rebounds with speed w and closing acceleration a, so its next flight is 2 w / a, the
flights shrink geometrically by e and the impacts accumulate after the tail 2 w / (a (1 - e)).
Once the tail is below ACCUMULATION_TAIL max(1, t) or the next rebound's height w^2 / (2 a)
below ACCUMULATION_HEIGHT of the contact's displacement scale (where no event location could
resolve it), the remaining impacts are passed through: the impact is made plastic, the contact
stays closed, and the energy the skipped impacts would have dissipated (the kinetic energy of
the rebound) is absorbed by it at once. The limit instant t + tail is recorded with it; for a
constant pull (gravity) it is exact.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..core.elements import GROUND
from ..core.errors import SimulationError
from .mode_selection import ZERO, with_rests
from .model import ModeKey

if TYPE_CHECKING:
    from .switching import SwitchingLogic

ACCUMULATION_TAIL = 1e-9      # relative remaining time [s / max(1, t)] under which impacts are passed through
ACCUMULATION_HEIGHT = 1e-13   # relative height of the next rebound under which they are passed through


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
    accumulations passed through, and per contact its current bounce sequence (count of
    impacts, largest rebound height [m or rad])."""
    energies: list[tuple[float, str, float, str]] = field(default_factory=list)
    accumulations: list[Accumulation] = field(default_factory=list)
    bounces: dict[str, tuple[int, float]] = field(default_factory=dict)


def closing_contacts(logic: "SwitchingLogic", key: ModeKey, z: np.ndarray, boundary: set[str]
                     ) -> dict[str, int]:
    """{contact: guard number} of the impact-capable switches at `boundary` whose gap guard is
    at zero and closing at a rate beyond rounding (an impact, not a grazing touch)."""
    model = logic.model
    gs = logic.guards(key)
    kern = logic.locator.kernel(key, model.augmented(key), gs.G)
    out: dict[str, int] = {}
    for name in sorted(boundary):
        el = model.element_of[name]
        if el.restitution(model.numeric_params[name]) is None or el.holds_across(dict(key)[name]):
            continue
        for i, (owners, number) in enumerate(zip(gs.owners, gs.numbers)):
            if owners != {name} or number is None:
                continue
            value, rate = float(kern.G[i] @ z), float(kern.GM[i] @ z)
            size = float(kern.absG[i] @ np.abs(z))
            if abs(value) <= 1e-7 * size + 1e-300 and rate < -ZERO * float(np.abs(kern.GM[i]) @ np.abs(z)) - 1e-300:
                out[name] = number
                break
    return out


def impact(logic: "SwitchingLogic", key: ModeKey, z: np.ndarray, t: float, closing: dict[str, int],
           log: ImpactLog) -> tuple[ModeKey, np.ndarray, list[tuple[str, str]]] | None:
    """(mode, state, switches changed) after the impact of the `closing` contacts at t from
    state z in mode `key`, recorded in `log`; None if no contact takes an impulse."""
    model = logic.model
    aug = model.augmented(key)
    before = model.store_values(key, z)
    q, xi = z[aug.qs].copy(), z[aug.xis].copy()
    jump_key = logic.impulse_mode(key, closing, before, xi, q)
    state = dict(jump_key)
    hit = [n for n in closing if model.element_of[n].holds_across(state[n])]
    if not hit:
        return None
    e = _restitution(logic, hit)                               # {contact: e}
    x0, impulses, potentials = model.consistent_jump(jump_key, before, xi)
    plastic = model.store_values(jump_key, with_rests(model, jump_key, np.concatenate([x0, q, xi])))
    plastic_by = _struck(logic, key, jump_key, hit, e, before, plastic, xi, q)
    branch = {b.name: b for b in model.system(jump_key).branches}
    u_before = {n: _across(aug, (branch[n].a, branch[n].b), z) for n in impulses}
    u_plastic = {n: _across_of(model, (branch[n].a, branch[n].b), potentials) for n in impulses}
    scale = _scales(e, plastic_by)
    new_key, z_new = _after(logic, key, before, plastic, scale, xi, q, t)
    if len(hit) == 1 and e[hit[0]] > 0:
        passed = _accumulation(logic, log, hit[0], e[hit[0]], new_key, z_new, q, t)
        if passed is not None:
            newton = _stores(before, plastic, scale)
            e = {n: 0.0 for n in e}
            scale = _scales(e, plastic_by)
            new_key, z_new = _after(logic, key, before, plastic, scale, xi, q, t)
            skipped = model.stored_energy(newton) - model.stored_energy(_stores(before, plastic, scale))
            log.accumulations.append(Accumulation(hit[0], t, t + passed, skipped))
            log.bounces.pop(hit[0], None)
    for name, p in impulses.items():                 # a contact's own e, else the largest (one, mostly)
        k = 1.0 + e.get(branch[name].element, max(e.values()))
        u_after = u_before[name] + k * (u_plastic[name] - u_before[name])
        taken = k * p * (u_before[name] + u_after) / 2
        element = branch[name].element
        if taken and np.isfinite(taken):
            log.energies.append((t, element, float(taken), "absorbed" if model.element_of[element].switching
                                 else "source"))
    after = model.store_values(new_key, z_new)
    for element, stores in model.store_branches.items():
        gained = sum(0.5 * model.coef(b.coef) * (after.get(b.name, 0.0) ** 2 - before.get(b.name, 0.0) ** 2)
                     for b in stores)
        if gained:
            log.energies.append((t, element, float(gained), "stored"))
    old, new = dict(key), dict(new_key)
    changed = [(n, model.element_of[n].event_label(new[n])) for n in new if new[n] != old.get(n)]
    changed += [(n, "impact") for n in hit if new[n] == old[n]]
    return new_key, z_new, changed


def _restitution(logic: "SwitchingLogic", hit: list[str]) -> dict[str, float]:
    """{contact: its coefficient e} of the contacts that take the impulse."""
    model = logic.model
    return {n: model.element_of[n].restitution(model.numeric_params[n]) for n in hit}


def _struck(logic, key, jump_key, hit, e, before, plastic, xi, q) -> dict[str, str | None]:
    """{store: the contact whose impulse moves it} where the contacts' coefficients differ
    (None: one coefficient serves all). Each contact's own plastic jump (the others left as
    before) shows the stores it moves; contacts that move a common store strike together and
    must share e (else SimulationError, naming them)."""
    if max(e.values()) - min(e.values()) <= 1e-12:
        return {n: None for n in set(before) | set(plastic)}
    model, old = logic.model, dict(key)
    moved: dict[str, set[str]] = {}
    for n in hit:
        alone = model.mode_key({**dict(jump_key), **{m: old[m] for m in hit if m != n}})
        x, _, _ = model.consistent_jump(alone, before, xi)
        after = model.store_values(alone, with_rests(model, alone, np.concatenate([x, q, xi])))
        moved[n] = {s for s, v in after.items() if abs(v - before.get(s, 0.0)) > 1e-12 * (abs(v) + abs(before.get(s, 0.0)))}
    owner: dict[str, str | None] = {}
    for n in hit:
        for s in moved[n]:
            other = owner.get(s)
            if other is not None and abs(e[other] - e[n]) > 1e-12:
                raise SimulationError(f"impact: {other} (e = {e[other]:g}), {n} (e = {e[n]:g}) strike together with "
                                      f"different restitution coefficients, whose joint impulse Newton's law leaves "
                                      f"undetermined; give contacts that can strike together one restitution",
                                      element=other)
            owner[s] = n
    return {s: owner.get(s) for s in set(before) | set(plastic)}


def _scales(e: dict[str, float], struck: dict[str, str | None]) -> dict[str, float]:
    """Impulse scale 1 + e per store (of the contact that moves it; any where one e serves)."""
    common = 1.0 + max(e.values())
    return {s: (1.0 + e[c]) if c is not None else common for s, c in struck.items()}


def _stores(before, plastic, scale: dict[str, float]) -> dict[str, float]:
    """Newton's map: s- + (1 + e)(s0 - s-) per store."""
    return {n: before.get(n, 0.0) + scale[n] * (plastic.get(n, 0.0) - before.get(n, 0.0))
            for n in set(before) | set(plastic)}


def _after(logic, key, before, plastic, scale, xi, q, t):
    """Mode and state after Newton's map (``_stores``), the run going on where it can."""
    return logic.start(_stores(before, plastic, scale), xi, continuing=key, q=q, t=t)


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
    count, largest = log.bounces.get(name, (0, 0.0))
    log.bounces[name] = (count + 1, max(largest, height))
    nodes = [model.node_index[n] for n in el.nodes if n != GROUND]
    scale = max([largest, height, el.level_value(model.numeric_params[name])] + [abs(q[i]) for i in nodes])
    tail = 2 * rate / (-pull) / (1 - e)
    if count >= 1 and (tail <= ACCUMULATION_TAIL * max(1.0, t) or height <= ACCUMULATION_HEIGHT * scale):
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
