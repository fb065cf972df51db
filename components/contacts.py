"""Unilateral contacts built from the switch protocol (``regshock_net.core.switch``).

- end_stop [a, b] (gap, k): a one-sided elastic stop. Open while x_a - x_b < gap (guard
  gap - (x_a - x_b) >= 0, displacements counted from the start of the run); closed it is a
  spring of stiffness k whose force f = k (x_a - x_b - gap) pushes the nodes apart (guard
  f >= 0), and it opens when that force reaches zero. A bump and a rebound stop are two
  end_stops with their nodes swapped.
- rotational_end_stop [a, b]: the same in rad and N m/rad.
"""
from __future__ import annotations

from regshock_net.core.elements import ROTATIONAL, TRANSLATIONAL, Kind, Param, register
from regshock_net.core.switch import Guard, LinearLaw, Open, Switch, SwitchState


class ElasticStop(Switch):
    """One-sided elastic stop [a, b]: open (gap - (x_a - x_b) >= 0) or closed (a spring k,
    force f >= 0)."""
    terminals = ("a", "b")
    level, rest = "gap", "open"
    states = (SwitchState("open", Open(), (Guard(gap=-1.0, level=1.0),), ("closed",)),
              SwitchState("closed", LinearLaw(Kind.FLOW_STORE, "k", coef=lambda k: 1 / k), (Guard(flow=1.0),),
                          ("open",), conducting=True))


@register
class EndStop(ElasticStop):
    """Elastic end stop [a, b]: gap [m] >= 0, stiffness k [N/m] > 0."""
    type_name = "end_stop"
    domains = (TRANSLATIONAL, TRANSLATIONAL)
    params = (Param("gap", "m", "nonnegative"), Param("k", "N/m"))


@register
class RotationalEndStop(ElasticStop):
    """Elastic rotational end stop [a, b]: gap [rad] >= 0, stiffness k [N m/rad] > 0."""
    type_name = "rotational_end_stop"
    domains = (ROTATIONAL, ROTATIONAL)
    params = (Param("gap", "rad", "nonnegative"), Param("k", "N*m/rad"))
