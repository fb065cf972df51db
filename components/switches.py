"""Switching elements with exact complementarity semantics (DESIGN section 4).

In each state a switch stamps linear branches; its guards say how long the state holds:
- diode [anode, cathode] (v_f, r_on): on -> u = v_f + r_on i, guard i >= 0; off -> open,
  guard v_f - u >= 0.
- sprag_clutch [driving, driven]: the rotational one-way clutch, a diode with v_f = r_on = 0:
  engaged (slip 0, torque T >= 0 from driving to driven) or overrunning (T = 0, the driven
  side turns faster: slip w_driven - w_driving >= 0).
- coulomb_friction / rotational_friction [a, b] (f_c): stick -> u = 0, |f| <= f_c; slip ->
  f = +-f_c with sign(u).
"""
from __future__ import annotations

from regshock_net.core.elements import (ELECTRICAL, ROTATIONAL, TRANSLATIONAL, Branch, Element, Guard, Kind,
                                   Param, Signal, constant_channel, register)


class OneWaySwitch(Element):
    """Ideal one-way element between a (anode / driving) and b (cathode / driven)."""
    terminals = ("a", "b")
    switching = True

    def modes(self):
        return ("on", "off")

    def conducting_states(self):
        return {"on"}

    def rest_state(self):
        return "off"

    def pivot(self, state, guard):
        return "off" if state == "on" else "on"

    def _drop(self, numeric) -> tuple[float, float]:
        return numeric.get("v_f", 0.0), numeric.get("r_on", 0.0)

    def _has_drop(self) -> bool:
        return any(p.name == "v_f" for p in self.params)

    def constant_inputs(self, numeric):
        return {constant_channel(self.name, "v_f"): self._drop(numeric)[0]}

    def branches(self, mode=None, numeric=None):
        mode = mode or "on"
        if mode not in self.modes():
            raise ValueError(f"{self.type_name} {self.name} has no state {mode!r}")
        if mode == "off":
            return [], []
        a, b = self.nodes
        v_f, r_on = self._drop(numeric or {})
        # the drop as an input of its own; an element without one (a sprag clutch) stamps a
        # structural zero, so its modes' equations carry no input that is always 0
        drop = Signal(constant_channel(self.name, "v_f"), 0, 1 if self._has_drop() else 0)
        if r_on > 0:
            return [Branch(self.name, self.name, a, b, Kind.CONDUCTANCE, coef=1 / self.symbol("r_on"),
                           signal=drop, dissipative=True)], []
        return [Branch(self.name, self.name, a, b, Kind.ACROSS_SOURCE, signal=drop, dissipative=True)], []

    def guards(self, state, numeric):
        if state == "on":
            return [Guard(flow=1.0)]
        return [Guard(across=-1.0, const=self._drop(numeric)[0])]


@register
class Diode(OneWaySwitch):
    """Ideal diode [anode, cathode]: i >= 0, v_f + r_on i - u >= 0, complementary.
    v_f forward drop [V] >= 0 (default 0), r_on on-resistance [ohm] >= 0 (default 0)."""
    type_name = "diode"
    domains = (ELECTRICAL, ELECTRICAL)
    params = (Param("v_f", "V", "nonnegative", 0), Param("r_on", "ohm", "nonnegative", 0))


@register
class SpragClutch(OneWaySwitch):
    """One-way (sprag) clutch [driving, driven]: engaged transmits torque T >= 0 at zero slip;
    overrunning carries no torque while the driven side turns faster."""
    type_name = "sprag_clutch"
    domains = (ROTATIONAL, ROTATIONAL)
    params = ()


class Friction(Element):
    """Coulomb friction [a, b] with level f_c: stick (u = 0, |f| <= f_c) or slip (f = f_c sgn u)."""
    terminals = ("a", "b")
    switching = True
    level = "f_c"

    def modes(self):
        return ("stick", "slip+", "slip-")

    def conducting_states(self):
        return {"stick"}

    def rest_state(self):
        return "stick"

    def pivot(self, state, guard):
        if state != "stick":
            return "stick"
        return "slip-" if guard == 1 else "slip+"   # guard 0: f <= f_c broken; 1: f >= -f_c

    def event_label(self, state):
        return "stick" if state == "stick" else "slip"

    def constant_inputs(self, numeric):
        return {constant_channel(self.name, self.level): numeric[self.level]}

    def branches(self, mode=None, numeric=None):
        mode = mode or "stick"
        a, b = self.nodes
        ch = constant_channel(self.name, self.level)
        if mode == "stick":
            return [Branch(self.name, self.name, a, b, Kind.ACROSS_SOURCE, signal=Signal(ch, 0, 0),
                           dissipative=True)], []
        scale = -1 if mode == "slip+" else 1          # flow source: f = -signal
        return [Branch(self.name, self.name, a, b, Kind.FLOW_SOURCE, signal=Signal(ch, 0, scale),
                       dissipative=True)], []

    def guards(self, state, numeric):
        fc = numeric[self.level]
        if state == "stick":
            return [Guard(flow=-1.0, const=fc), Guard(flow=1.0, const=fc)]
        return [Guard(across=1.0 if state == "slip+" else -1.0)]


@register
class CoulombFriction(Friction):
    """Translational Coulomb friction [a, b]; f_c friction force [N] > 0."""
    type_name = "coulomb_friction"
    domains = (TRANSLATIONAL, TRANSLATIONAL)
    params = (Param("f_c", "N"),)


@register
class RotationalFriction(Friction):
    """Rotational Coulomb friction [a, b]; t_c friction torque [N m] > 0."""
    type_name = "rotational_friction"
    domains = (ROTATIONAL, ROTATIONAL)
    params = (Param("t_c", "N*m"),)
    level = "t_c"
