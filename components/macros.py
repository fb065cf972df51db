"""Macro components (DESIGN section 3), written as netlists of primitives with scoped names."""
from __future__ import annotations

from regshock_net.core.elements import ELECTRICAL, ROTATIONAL, Param, register
from regshock_net.core.network import Macro

from .linear import Inductor, Resistor, RotationalDamper, RotationalInerter
from .switches import Diode, SpragClutch
from .transducers import DcMachine, Gear


def _present(macro: Macro, param: str, env) -> bool:
    """An optional value of 0 leaves its element out."""
    return macro.numeric(param, env or {}) != 0


@register
class Mmr(Macro):
    """Mechanical motion rectifier [in, ref, out, ref_out]: the output turns one way whatever
    the input does; engaged, w_out - w_ref_out = |w_in - w_ref|. J_in [kg m^2] >= 0: inertia on
    the input side (0 = none). Inner: direct gear r = +1 [in, ref, f, ref_out] + forward clutch
    [f, out]; reverser gear r = -1 [in, ref, rv, ref_out] + backward clutch [rv, out];
    inertia_in rotational inerter [in, ref]."""
    type_name = "mmr"
    domains = (ROTATIONAL,) * 4
    terminals = ("in", "ref", "out", "ref_out")
    params = (Param("J_in", "kg*m^2", "nonnegative", 0),)

    def expand(self, env=None):
        els = [self.inner(Gear, "direct", ["in", "ref", "f", "ref_out"], r=1),
               self.inner(SpragClutch, "forward", ["f", "out"]),
               self.inner(Gear, "reverser", ["in", "ref", "rv", "ref_out"], r=-1),
               self.inner(SpragClutch, "backward", ["rv", "out"])]
        if _present(self, "J_in", env):
            els.append(self.inner(RotationalInerter, "inertia_in", ["in", "ref"], b=self.values["J_in"]))
        return els


@register
class BridgeRectifier(Macro):
    """Full-wave diode bridge [ac_p, ac_n, dc_p, dc_n]; v_f [V] and r_on [ohm] per diode.
    Inner: d1 [ac_p, dc_p], d2 [ac_n, dc_p], d3 [dc_n, ac_p], d4 [dc_n, ac_n]."""
    type_name = "bridge_rectifier"
    domains = (ELECTRICAL,) * 4
    terminals = ("ac_p", "ac_n", "dc_p", "dc_n")
    params = (Param("v_f", "V", "nonnegative", 0), Param("r_on", "ohm", "nonnegative", 0))

    def expand(self, env=None):
        pairs = {"d1": ["ac_p", "dc_p"], "d2": ["ac_n", "dc_p"], "d3": ["dc_n", "ac_p"], "d4": ["dc_n", "ac_n"]}
        return [self.inner(Diode, n, nodes, v_f=self.values["v_f"], r_on=self.values["r_on"])
                for n, nodes in pairs.items()]


@register
class DcGenerator(Macro):
    """DC generator [a, b, p, n]: machine constant k [V s/rad], rotor inertia J [kg m^2] >= 0,
    viscous loss c_v [N m s/rad] >= 0, winding resistance r_i [ohm] >= 0 and inductance l_i [H]
    >= 0 (0 leaves each out). Inner: machine dc_machine [a, b, e, n], winding resistor [e, m],
    coil inductor [m, p], rotor rotational_inerter [a, b], loss rotational_damper [a, b]."""
    type_name = "dc_generator"
    domains = (ROTATIONAL, ROTATIONAL, ELECTRICAL, ELECTRICAL)
    terminals = ("a", "b", "p", "n")
    params = (Param("k", "V*s/rad", "nonzero"), Param("J", "kg*m^2", "nonnegative", 0),
              Param("c_v", "N*m*s/rad", "nonnegative", 0), Param("r_i", "ohm", "nonnegative", 0),
              Param("l_i", "H", "nonnegative", 0))

    def expand(self, env=None):
        has_r, has_l = _present(self, "r_i", env), _present(self, "l_i", env)
        m = "m" if has_l else "p"             # l_i = 0 joins m to p
        e = "e" if has_r else m               # r_i = 0 joins e to m
        els = [self.inner(DcMachine, "machine", ["a", "b", e, "n"], k=self.values["k"])]
        if has_r:
            els.append(self.inner(Resistor, "winding", [e, m], R=self.values["r_i"]))
        if has_l:
            els.append(self.inner(Inductor, "coil", [m, "p"], L=self.values["l_i"]))
        if _present(self, "J", env):
            els.append(self.inner(RotationalInerter, "rotor", ["a", "b"], b=self.values["J"]))
        if _present(self, "c_v", env):
            els.append(self.inner(RotationalDamper, "loss", ["a", "b"], c=self.values["c_v"]))
        return els
