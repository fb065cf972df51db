"""Switching elements with exact complementarity semantics (DESIGN section 4), each declared
through the switch protocol (``regshock_net.core.switch``):

- diode [anode, cathode] (v_f, r_on): on -> u = v_f + r_on i, guard i >= 0; off -> open,
  guard v_f - u >= 0.
- sprag_clutch [driving, driven]: the rotational one-way clutch, a diode with v_f = r_on = 0:
  engaged (slip 0, torque T >= 0 from driving to driven) or overrunning (T = 0, the driven
  side turns faster: slip w_driven - w_driving >= 0).
- coulomb_friction / rotational_friction [a, b] (f_c): stick -> u = 0, |f| <= f_c; slip ->
  f = +-f_c with sign(u).
"""
from __future__ import annotations

from regshock_net.core.elements import ELECTRICAL, ROTATIONAL, TRANSLATIONAL, Param, register
from regshock_net.core.switch import AcrossLaw, FlowLaw, Guard, Open, Switch, SwitchState


class OneWaySwitch(Switch):
    """Ideal one-way element between a (anode / driving) and b (cathode / driven): the
    complementary pair flow >= 0 (on) and level - u >= 0 (off)."""
    terminals = ("a", "b")
    level, rest = "v_f", "off"
    states = (SwitchState("on", AcrossLaw(resistance="r_on"), (Guard(flow=1.0),), ("off",), conducting=True),
              SwitchState("off", Open(), (Guard(across=-1.0, level=1.0),), ("on",)))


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


class Friction(Switch):
    """Coulomb friction [a, b] with level f_c: stick (u = 0, |f| <= f_c) or slip (f = f_c sgn u);
    a stick whose f <= f_c breaks slips forward, one whose f >= -f_c breaks slips back."""
    terminals = ("a", "b")
    level, rest = "f_c", "stick"
    states = (SwitchState("stick", AcrossLaw(level_scale=0.0), (Guard(flow=-1.0, level=1.0), Guard(flow=1.0, level=1.0)),
                          ("slip+", "slip-"), conducting=True),
              SwitchState("slip+", FlowLaw(+1.0), (Guard(across=1.0),), ("stick",), label="slip"),
              SwitchState("slip-", FlowLaw(-1.0), (Guard(across=-1.0),), ("stick",), label="slip"))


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
