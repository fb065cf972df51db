"""Linear one-port elements of the three domains (force-current analogy, DESIGN section 3).

Each is a declarative definition: YAML type, terminal domain, parameter with unit and range,
and the branch kind it stamps (see ``regshock_net.core.elements``).
"""
from __future__ import annotations

from regshock_net.core.elements import (ELECTRICAL, ROTATIONAL, TRANSLATIONAL, Kind, Param, Signal,
                                   two_terminal)

_A, _F, _G = Kind.ACROSS_STORE, Kind.FLOW_STORE, Kind.CONDUCTANCE
_inv = lambda x: 1 / x  # noqa: E731

# translational --------------------------------------------------------------------------------
Spring = two_terminal("spring", TRANSLATIONAL, _F, Param("k", "N/m"), _inv,
                      "Spring [a, b]: df/dt = k (v_a - v_b); k stiffness [N/m] > 0.")
Damper = two_terminal("damper", TRANSLATIONAL, _G, Param("c", "N*s/m"), None,
                      "Viscous damper [a, b]: f = c (v_a - v_b); c [N s/m] > 0.", dissipative=True)
Inerter = two_terminal("inerter", TRANSLATIONAL, _A, Param("b", "kg"), None,
                       "Inerter [a, b]: f = b d(v_a - v_b)/dt; inertance b [kg] > 0.")
Mass = two_terminal("mass", TRANSLATIONAL, _A, Param("m", "kg"), None,
                    "Mass [a]: an inerter from a to ground; m [kg] > 0.", terminals=("a",))
VelocitySource = two_terminal("velocity_source", TRANSLATIONAL, Kind.ACROSS_SOURCE, None, None,
                              "Velocity source [a, b]: v_a - v_b = s(t) [m/s].")
ForceSource = two_terminal("force_source", TRANSLATIONAL, Kind.FLOW_SOURCE, None, None,
                           "Force source [a, b]: pushes node a with +s(t) [N] and b with -s(t).")
DisplacementSource = two_terminal("displacement_source", TRANSLATIONAL, Kind.ACROSS_SOURCE, None, None,
                                  "Displacement source [a, b]: relative displacement s(t) [m]; "
                                  "velocity ds/dt, taken exactly from the waveform.")
DisplacementSource.source_signal = lambda self: Signal(self.name, 1, 1)

# rotational -----------------------------------------------------------------------------------
TorsionalSpring = two_terminal("torsional_spring", ROTATIONAL, _F, Param("k", "N*m/rad"), _inv,
                               "Torsional spring [a, b]: dT/dt = k (w_a - w_b); k [N m/rad] > 0.")
RotationalDamper = two_terminal("rotational_damper", ROTATIONAL, _G, Param("c", "N*m*s/rad"), None,
                                "Rotational damper [a, b]: T = c (w_a - w_b); c [N m s/rad] > 0.",
                                dissipative=True)
RotationalInerter = two_terminal("rotational_inerter", ROTATIONAL, _A, Param("b", "kg*m^2"), None,
                                 "Rotational inerter [a, b]: T = b d(w_a - w_b)/dt; b [kg m^2] > 0.")
Inertia = two_terminal("inertia", ROTATIONAL, _A, Param("J", "kg*m^2"), None,
                       "Inertia [a]: rotational inerter from a to ground; J [kg m^2] > 0.", terminals=("a",))
AngularVelocitySource = two_terminal("angular_velocity_source", ROTATIONAL, Kind.ACROSS_SOURCE, None, None,
                                     "Angular velocity source [a, b]: w_a - w_b = s(t) [rad/s].")
TorqueSource = two_terminal("torque_source", ROTATIONAL, Kind.FLOW_SOURCE, None, None,
                            "Torque source [a, b]: drives node a with +s(t) [N m], b with -s(t).")

# electrical -----------------------------------------------------------------------------------
Resistor = two_terminal("resistor", ELECTRICAL, _G, Param("R", "ohm"), _inv,
                        "Resistor [a, b]: i = (V_a - V_b) / R; R [ohm] > 0.", dissipative=True)
Capacitor = two_terminal("capacitor", ELECTRICAL, _A, Param("C", "F"), None,
                         "Capacitor [a, b]: i = C d(V_a - V_b)/dt; C [F] > 0.")
Inductor = two_terminal("inductor", ELECTRICAL, _F, Param("L", "H"), None,
                        "Inductor [a, b]: V_a - V_b = L di/dt; L [H] > 0.")
VoltageSource = two_terminal("voltage_source", ELECTRICAL, Kind.ACROSS_SOURCE, None, None,
                             "Voltage source [a, b]: V_a - V_b = s(t) [V].")
CurrentSource = two_terminal("current_source", ELECTRICAL, Kind.FLOW_SOURCE, None, None,
                             "Current source [a, b]: drives s(t) [A] into node a, out of b "
                             "(the reverse of SPICE's I n+ n-).")

# the unit of each source's waveform (amplitude, offset, level, table values), for YAML checks
for _cls, _unit in ((VelocitySource, "m/s"), (ForceSource, "N"), (DisplacementSource, "m"),
                    (AngularVelocitySource, "rad/s"), (TorqueSource, "N*m"), (VoltageSource, "V"),
                    (CurrentSource, "A")):
    _cls.waveform_unit = _unit
