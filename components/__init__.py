"""Element and macro library. Importing it registers every element type by its YAML name."""
from .linear import (AngularVelocitySource, Capacitor, CurrentSource, Damper, DisplacementSource,
                     ForceSource, Inductor, Inertia, Inerter, Mass, Resistor, RotationalDamper,
                     RotationalInerter, Spring, TorqueSource, TorsionalSpring, VelocitySource,
                     VoltageSource)
from .transducers import DcMachine, Gear, LeadScrew, LinearMachine, TwoPort
from .switches import CoulombFriction, Diode, RotationalFriction, SpragClutch
from .macros import BridgeRectifier, DcGenerator, Mmr
from .contacts import Backlash, EndStop, RotationalBacklash, RotationalEndStop, TyreContact

__all__ = ["AngularVelocitySource", "Capacitor", "CurrentSource", "Damper", "DisplacementSource",
           "ForceSource", "Inductor", "Inertia", "Inerter", "Mass", "Resistor", "RotationalDamper",
           "RotationalInerter", "Spring", "TorqueSource", "TorsionalSpring", "VelocitySource",
           "VoltageSource", "DcMachine", "Gear", "LeadScrew", "LinearMachine", "TwoPort",
           "CoulombFriction", "Diode", "RotationalFriction", "SpragClutch", "BridgeRectifier",
           "DcGenerator", "Mmr", "EndStop", "RotationalEndStop", "Backlash", "RotationalBacklash",
           "TyreContact"]
