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

Rigid contacts (``restitution``) are not yet available: a netlist that gives one is refused.
"""
from __future__ import annotations

from regshock_net.core.elements import ROTATIONAL, TRANSLATIONAL, Kind, Param, register
from regshock_net.core.switch import FlowLaw, Guard, LinearLaw, Open, Switch, SwitchState


def _spring(rest: tuple) -> LinearLaw:
    return LinearLaw(Kind.FLOW_STORE, "k", coef=lambda k: 1 / k, rest=rest)


_DAMPER = LinearLaw(Kind.CONDUCTANCE, "c", dissipative=True, optional=True)
_KV = (("gap", "k"), ("across", "c"), ("level", "k"))      # -(k p + c p'): coefficients k, c, k


class Elastic(Switch):
    """Base of the elastic contacts: refuses a rigid contact's `restitution` by name."""
    terminals = ("a", "b")

    @classmethod
    def refused_parameter(cls, name: str) -> str | None:
        if name == "restitution":
            return (f"{cls.type_name}: rigid contacts (restitution) are not yet available; give an elastic "
                    "contact's stiffness k (and damping c)")
        return None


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


def _params(k: str, c: str, level: Param) -> tuple[Param, ...]:
    return (level, Param("k", k), Param("c", c, "nonnegative", default=0.0))


@register
class EndStop(ElasticStop):
    """Elastic end stop [a, b]: gap [m] >= 0, stiffness k [N/m] > 0, damping c [N s/m] >= 0 (0).
    Kelvin-Voigt unilateral: force max(0, k p + c p') while p = x_a - x_b - gap > 0, else 0;
    states open, closed, released (rigid stops, `restitution`, are not yet available)."""
    type_name = "end_stop"
    domains = (TRANSLATIONAL, TRANSLATIONAL)
    params = _params("N/m", "N*s/m", Param("gap", "m", "nonnegative"))


@register
class RotationalEndStop(ElasticStop):
    """Elastic rotational end stop [a, b]: gap [rad] >= 0, stiffness k [N m/rad] > 0, damping c
    [N m s/rad] >= 0 (0); as end_stop in rad."""
    type_name = "rotational_end_stop"
    domains = (ROTATIONAL, ROTATIONAL)
    params = _params("N*m/rad", "N*m*s/rad", Param("gap", "rad", "nonnegative"))


@register
class Backlash(ElasticBacklash):
    """Backlash [a, b]: free play play [m] > 0 centred at the start, elastic (Kelvin-Voigt)
    contacts k [N/m] > 0, damping c [N s/m] >= 0 (0) at x_a - x_b = +-play/2; states free, closed,
    released, closed_neg, released_neg."""
    type_name = "backlash"
    domains = (TRANSLATIONAL, TRANSLATIONAL)
    params = _params("N/m", "N*s/m", Param("play", "m"))


@register
class RotationalBacklash(ElasticBacklash):
    """Rotational backlash [a, b]: play [rad] > 0 centred at the start, k [N m/rad] > 0, damping c
    [N m s/rad] >= 0 (0) at +-play/2."""
    type_name = "rotational_backlash"
    domains = (ROTATIONAL, ROTATIONAL)
    params = _params("N*m/rad", "N*m*s/rad", Param("play", "rad"))
