"""Ideal two-ports (DESIGN section 3): nodes [a1, b1, a2, b2], u2 = n u1 and f1 = -n f2."""
from __future__ import annotations

from regshock_net.core.lazy_sympy import sympy as sp

from regshock_net.core.elements import (ELECTRICAL, ROTATIONAL, TRANSLATIONAL, Branch, Coupling, Element,
                                   Param, register)


class TwoPort(Element):
    """Ideal transformer between port 1 [a1, b1] and port 2 [a2, b2]; absorbs no power."""
    terminals = ("a1", "b1", "a2", "b2")
    ratio_param = ""

    def ratio(self) -> sp.Expr:
        return self.symbol(self.ratio_param)

    def branches(self, mode=None, numeric=None):
        a1, b1, a2, b2 = self.nodes
        p1, p2 = f"{self.name}.port1", f"{self.name}.port2"
        # ports carry no constitutive law of their own: the coupling is the law
        return ([Branch(p1, self.name, a1, b1, None), Branch(p2, self.name, a2, b2, None)],
                [Coupling(p1, p2, self.ratio())])


@register
class LeadScrew(TwoPort):
    """Lead screw, translational port 1 -> rotational port 2: w = (2 pi / l) v, F = (2 pi / l) T.
    l: lead [m] > 0."""
    type_name = "lead_screw"
    domains = (TRANSLATIONAL, TRANSLATIONAL, ROTATIONAL, ROTATIONAL)
    params = (Param("l", "m"),)
    ratio_param = "l"

    def ratio(self):
        return 2 * sp.pi / self.symbol("l")


@register
class Gear(TwoPort):
    """Gear pair, rotational -> rotational: w2 = r w1, T1 = r T2. r: ratio, nonzero (-1 reverses)."""
    type_name = "gear"
    domains = (ROTATIONAL,) * 4
    params = (Param("r", "1", "nonzero"),)
    ratio_param = "r"


@register
class DcMachine(TwoPort):
    """DC machine, rotational -> electrical: V = k w, T = k i. k [V s/rad = N m/A], nonzero."""
    type_name = "dc_machine"
    domains = (ROTATIONAL, ROTATIONAL, ELECTRICAL, ELECTRICAL)
    params = (Param("k", "V*s/rad", "nonzero"),)
    ratio_param = "k"


@register
class LinearMachine(TwoPort):
    """Linear electromagnetic machine, translational -> electrical: V = k v, F = k i. k [V s/m]."""
    type_name = "linear_machine"
    domains = (TRANSLATIONAL, TRANSLATIONAL, ELECTRICAL, ELECTRICAL)
    params = (Param("k", "V*s/m", "nonzero"),)
    ratio_param = "k"
