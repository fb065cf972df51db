"""Unilateral elastic contacts built from the switch protocol (``regshock_net.core.switch``).
Displacements count from the start of the run. Each contact follows the Kelvin-Voigt unilateral
law: with penetration p its force is max(0, k p + c p') while p > 0 and zero otherwise, so it
opens when that force reaches zero and closes again when the force would turn compressive
(from ``released``: p >= 0, no force) or when p rises through zero (from ``open``).

- end_stop [a, b] (gap, k, c = 0): a one-sided stop, p = x_a - x_b - gap. ``open`` (p < 0),
  ``closed`` (a spring k with rest at the gap, in parallel a damper c where c > 0; its force
  pushes the nodes apart, guard f >= 0) and ``released``. A bump and a rebound stop are two
  end_stops with their nodes swapped.
- rotational_end_stop [a, b]: the same in rad, N m/rad and N m s/rad.
- backlash [a, b] and rotational_backlash (play, k, c = 0): free play centred at the start, an
  elastic contact at x_a - x_b = +play/2 (``closed``, ``released``) and at -play/2
  (``closed_neg``, ``released_neg``, the force pulling a towards b); ``free`` between.
- tyre_contact [road, wheel] (k, c = 0, preload): a tyre that can only push, in deviations from
  the static equilibrium. In ``contact`` its load is preload + k (x_road - x_wheel) + c (v_road -
  v_wheel) (a spring k at rest at -preload/k, the damper, and a constant flow -preload: the
  deviation force is load - preload); it lifts off when the load would become negative; in
  ``flight`` the load is 0, a deviation force -preload; it lands when x_road - x_wheel returns to
  -preload/k.

Rigid contacts: an end stop or a backlash given ``restitution`` e in [0, 1] instead of k (and no
c) is rigid. Closed, it holds the terminals together (u = 0) while it pushes (f >= 0) and opens
when that force reaches zero; closing at a nonzero speed is an impact (``regshock_net.sim.impacts``):
the network's impulse balance decides the impulse, Newton's law the relative velocity after it
(reversed, times e). With e = 0, or once impacts accumulate, it stays closed while it pushes.
"""
from __future__ import annotations

from typing import Any, Mapping

from regshock_net.core.elements import ROTATIONAL, TRANSLATIONAL, Kind, Param, register
from regshock_net.core.errors import ParameterError
from regshock_net.core.switch import AcrossLaw, FlowLaw, Guard, LinearLaw, Open, Switch, SwitchState


def _spring(rest: tuple) -> LinearLaw:
    return LinearLaw(Kind.FLOW_STORE, "k", coef=lambda k: 1 / k, rest=rest)


_DAMPER = LinearLaw(Kind.CONDUCTANCE, "c", dissipative=True, optional=True)
_KV = (("gap", "k"), ("across", "c"), ("level", "k"))      # -(k p + c p'): coefficients k, c, k


class Elastic(Switch):
    """Base of the elastic contacts."""
    terminals = ("a", "b")


class ElasticStop(Elastic):
    """One-sided elastic stop [a, b]: open (gap - (x_a - x_b) >= 0), closed (a spring k at rest at
    the gap and a damper c; force f >= 0) or released (p >= 0, the force would pull)."""
    level, rest = "gap", "open"
    states = (SwitchState("open", Open(), (Guard(gap=-1.0, level=1.0),), ("closed",)),
              SwitchState("closed", (_spring(("gap", 1.0)), _DAMPER), (Guard(flow=1.0),), ("released",),
                          conducting=True),
              SwitchState("released", Open(), (Guard(gap=1.0, level=-1.0),
                                               Guard(gap=-1.0, across=-1.0, level=1.0, per=_KV)),
                          ("open", "closed")))


class ElasticBacklash(Elastic):
    """Backlash [a, b]: free while |x_a - x_b| < play/2, an elastic contact at either side."""
    level, rest = "play", "free"
    states = (SwitchState("free", Open(), (Guard(gap=-1.0, level=0.5), Guard(gap=1.0, level=0.5)),
                          ("closed", "closed_neg")),
              SwitchState("closed", (_spring(("play", 0.5)), _DAMPER), (Guard(flow=1.0),), ("released",),
                          conducting=True),
              SwitchState("released", Open(), (Guard(gap=1.0, level=-0.5),
                                               Guard(gap=-1.0, across=-1.0, level=0.5, per=_KV)),
                          ("free", "closed")),
              SwitchState("closed_neg", (_spring(("play", -0.5)), _DAMPER), (Guard(flow=-1.0),),
                          ("released_neg",), conducting=True),
              SwitchState("released_neg", Open(), (Guard(gap=-1.0, level=-0.5),
                                                   Guard(gap=1.0, across=1.0, level=0.5, per=_KV)),
                          ("free", "closed_neg")))


_PRE = (("gap", "k"),)


@register
class TyreContact(Elastic):
    """Tyre contact [road, wheel]: k [N/m] > 0, optional c [N s/m] >= 0 (0), preload [N] > 0 (the
    static load). Load preload + k (x_road - x_wheel) + c (v_road - v_wheel) in contact, 0 in
    flight (a deviation force -preload); lifts off at zero load, lands at x_road - x_wheel =
    -preload/k; states contact, released (c > 0), flight."""
    type_name = "tyre_contact"
    terminals = ("road", "wheel")
    domains = (TRANSLATIONAL, TRANSLATIONAL)
    params = (Param("k", "N/m"), Param("c", "N*s/m", "nonnegative", default=0.0), Param("preload", "N"))
    level, rest = "preload", "contact"
    states = (SwitchState("contact", (_spring(("preload", -1.0, "k")), _DAMPER, FlowLaw(-1.0)),
                          (Guard(flow=1.0, level=1.0),), ("released",), conducting=True),
              SwitchState("released", FlowLaw(-1.0), (Guard(gap=1.0, level=1.0, per=_PRE),
                                                      Guard(gap=-1.0, across=-1.0, level=-1.0,
                                                            per=(("gap", "k"), ("across", "c")))),
                          ("flight", "contact")),
              SwitchState("flight", FlowLaw(-1.0), (Guard(gap=-1.0, level=-1.0, per=_PRE),), ("contact",)))


class Rigid(Switch):
    """Base of the rigid contacts: closed holds u = 0 while the force pushes; Newton's
    coefficient `restitution` e in [0, 1] at an impact."""
    terminals = ("a", "b")

    def restitution(self, numeric: Mapping[str, float]) -> float | None:
        return float(numeric["restitution"])

    def validate(self, env) -> dict[str, float]:
        vals = super().validate(env)
        if not vals["restitution"] <= 1.0:
            raise ParameterError(f"parameter restitution = {vals['restitution']:g} is out of range; it must be in "
                                 "[0, 1]", element=self.name)
        return vals


_HOLD = AcrossLaw(level_scale=0.0)


class RigidStop(Rigid):
    """One-sided rigid stop [a, b]: open (gap - (x_a - x_b) >= 0) or closed (u = 0, f >= 0)."""
    level, rest = "gap", "open"
    states = (SwitchState("open", Open(), (Guard(gap=-1.0, level=1.0),), ("closed",)),
              SwitchState("closed", _HOLD, (Guard(flow=1.0),), ("open",), conducting=True))


class RigidBacklash(Rigid):
    """Rigid backlash [a, b]: free while |x_a - x_b| < play/2, a rigid contact at either side."""
    level, rest = "play", "free"
    states = (SwitchState("free", Open(), (Guard(gap=-1.0, level=0.5), Guard(gap=1.0, level=0.5)),
                          ("closed", "closed_neg")),
              SwitchState("closed", _HOLD, (Guard(flow=1.0),), ("free",), conducting=True),
              SwitchState("closed_neg", _HOLD, (Guard(flow=-1.0),), ("free",), conducting=True))


_E = Param("restitution", "1", "nonnegative", doc="Newton's coefficient of restitution e in [0, 1] (rigid)")


class Contact(Switch):
    """A registered contact type: elastic (k, optional c) or rigid (restitution), chosen by the
    parameters given; ``params`` lists both kinds' for the readers, each variant its own."""
    terminals = ("a", "b")
    variants: tuple[type[Switch], ...] | None = None      # (elastic, rigid); None on the variants

    def __new__(cls, *args: Any, **values: Any):
        if getattr(cls, "variants", None) is None:      # a variant (or an unpickling): itself
            return super().__new__(cls)
        name = args[0] if args else values.get("name", "?")
        rigid, k, c = (values.get(p) is not None for p in ("restitution", "k", "c"))
        if rigid and (k or c):
            raise ParameterError(f"{cls.type_name}: give k (and c) for an elastic contact or restitution for a "
                                 "rigid one, not both", element=str(name))
        if not rigid and not k:
            raise ParameterError(f"{cls.type_name} needs k [{cls.param_unit('k')}] (an elastic contact) or "
                                 "restitution (a rigid one)", element=str(name))
        variant = cls.variants[1 if rigid else 0]
        return super().__new__(variant)

    @classmethod
    def param_unit(cls, name: str) -> str:
        return next(p.unit for p in cls.params if p.name == name)


def _variants(cls: type[Contact], elastic: type[Switch], rigid: type[Switch]) -> type[Contact]:
    """Register `cls` with its elastic and rigid variants (subclasses carrying their own params)."""
    level = cls.params[0]
    kinds = {"elastic": (elastic, (level,) + cls.params[1:3]), "rigid": (rigid, (level, _E))}
    made = []
    for word, (base, params) in kinds.items():
        name = f"{word.capitalize()}{cls.__name__}"
        made.append(type(name, (cls, base), {"params": params, "variants": None, "__doc__": cls.__doc__,
                                             "__module__": cls.__module__, "__qualname__": name}))
        globals()[name] = made[-1]                 # importable by name: variants pickle
    cls.variants = tuple(made)
    cls.params = cls.params[:3] + (_E,)
    return register(cls)


def _params(k: str, c: str, level: Param) -> tuple[Param, ...]:
    return (level, Param("k", k), Param("c", c, "nonnegative", default=0.0))


class EndStop(Contact):
    """End stop [a, b]: gap [m] >= 0. Elastic: stiffness k [N/m] > 0, damping c [N s/m] >= 0 (0),
    Kelvin-Voigt unilateral: force max(0, k p + c p') while p = x_a - x_b - gap > 0, else 0; states
    open, closed, released. Rigid: restitution e in [0, 1] (no k, no c); states open, closed,
    impacts by Newton's law."""
    type_name = "end_stop"
    domains = (TRANSLATIONAL, TRANSLATIONAL)
    params = _params("N/m", "N*s/m", Param("gap", "m", "nonnegative"))


class RotationalEndStop(Contact):
    """Rotational end stop [a, b]: gap [rad] >= 0; elastic k [N m/rad] > 0, damping c [N m s/rad]
    >= 0 (0), or rigid restitution e in [0, 1]; as end_stop in rad."""
    type_name = "rotational_end_stop"
    domains = (ROTATIONAL, ROTATIONAL)
    params = _params("N*m/rad", "N*m*s/rad", Param("gap", "rad", "nonnegative"))


class Backlash(Contact):
    """Backlash [a, b]: free play play [m] > 0 centred at the start; at x_a - x_b = +-play/2 an
    elastic (Kelvin-Voigt) contact k [N/m] > 0, damping c [N s/m] >= 0 (0), states free, closed,
    released, closed_neg, released_neg; or a rigid one, restitution e in [0, 1], states free,
    closed, closed_neg."""
    type_name = "backlash"
    domains = (TRANSLATIONAL, TRANSLATIONAL)
    params = _params("N/m", "N*s/m", Param("play", "m"))


class RotationalBacklash(Contact):
    """Rotational backlash [a, b]: play [rad] > 0 centred at the start; elastic k [N m/rad] > 0,
    damping c [N m s/rad] >= 0 (0), or rigid restitution e in [0, 1]; at +-play/2."""
    type_name = "rotational_backlash"
    domains = (ROTATIONAL, ROTATIONAL)
    params = _params("N*m/rad", "N*m*s/rad", Param("play", "rad"))


for _cls, _elastic, _rigid in ((EndStop, ElasticStop, RigidStop), (RotationalEndStop, ElasticStop, RigidStop),
                               (Backlash, ElasticBacklash, RigidBacklash),
                               (RotationalBacklash, ElasticBacklash, RigidBacklash)):
    _variants(_cls, _elastic, _rigid)
