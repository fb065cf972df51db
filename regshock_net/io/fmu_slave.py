"""The co-simulation slave inside an exported FMU (``export_fmu``): each doStep runs the exact
engine (``sim.stepping.Stepper``) over the step.

The FMU's resources hold the netlist (and the files it reads) and ``regshock_fmu.json`` (its
outputs and sources). Variables, all SI:
- parameters: the netlist's parameters as exported (with the export's ``--set`` values; fixed:
  set before initialization; a changed one reloads the netlist with it, as ``--set`` does) and per source ``SOURCE.from_input`` (Boolean, false);
- inputs: per source (not displacement sources) ``SOURCE``, its value; it drives the source only
  where ``SOURCE.from_input`` is true, held over each step (the value set before doStep(t, h)
  acts on [t, t + h]); otherwise the source follows the waveform written in the netlist;
- outputs: the netlist's ``outputs:`` (default every node's across and every element's power).
Time starts at 0 with the network at rest (or its ``initial:`` values); a later start time is
run to during initialization. Needs pythonfmu (the ``fmu`` extra) where the FMU is built; the
importing tool's Python needs regshock_net and its dependencies (pythonfmu travels in the FMU).
"""
from __future__ import annotations

import json
import os

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

SPEC_FILE = "regshock_fmu.json"
NETLIST_FOLDER = "regshock_netlist"


class RegshockSlave(Fmi2Slave):
    """A netlist as an FMI 2.0 co-simulation slave."""

    author = "regshock_net"
    description = "regshock_net netlist; doStep runs the exact hybrid engine"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        with open(os.path.join(self.resources, SPEC_FILE), encoding="utf-8") as fh:
            self.spec = json.load(fh)
        self.modelName = self.spec["model_identifier"]
        self.parameters = dict(self.spec["parameters"])
        self.from_input = {s: False for s in self.spec["inputs"]}
        self.inputs = dict(self.spec["inputs"])           # source -> its value at t = 0 [SI]
        self.outputs = {o: 0.0 for o in self.spec["outputs"]}
        self.stepper = None
        self.start_time = 0.0
        for name in self.parameters:
            self.register_variable(Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                                        getter=self._getter(self.parameters, name),
                                        setter=self._setter(self.parameters, name)), nested=False)
        for name in self.inputs:
            self.register_variable(Boolean(f"{name}.from_input", causality=Fmi2Causality.parameter,
                                           variability=Fmi2Variability.fixed,
                                           getter=self._getter(self.from_input, name),
                                           setter=self._setter(self.from_input, name)), nested=False)
            self.register_variable(Real(name, causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                                        getter=self._getter(self.inputs, name), setter=self._set_input(name)),
                                   nested=False)
        for name in self.outputs:
            self.register_variable(Real(name, causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                                        getter=self._getter(self.outputs, name)), nested=False)

    @staticmethod
    def _getter(table: dict, name: str):
        return lambda: table[name]

    @staticmethod
    def _setter(table: dict, name: str):
        def set_value(value):
            table[name] = value
        return set_value

    def _set_input(self, name: str):
        def set_value(value):
            self.inputs[name] = float(value)
        return set_value

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.start_time = float(start_time or 0.0)

    def exit_initialization_mode(self):
        from ..sim.model import Model
        from ..sim.stepping import Stepper, hold_inputs
        from .netlist import load_netlist
        changed = {n: float(v) for n, v in self.parameters.items() if float(v) != self.spec["parameters"][n]}
        path = os.path.join(self.resources, NETLIST_FOLDER, self.spec["netlist"])
        nl = load_netlist(path, {**self.spec.get("overrides", {}), **changed}, allow_outside=False)
        model = Model(nl.network)
        held = {s: self.inputs[s] for s, on in self.from_input.items() if on}
        hold_inputs(model, held)
        self.stepper = Stepper(model, held=list(held))
        if self.start_time > 0:
            self.stepper.advance(self.start_time)
        self._read_outputs()

    def do_step(self, current_time, step_size):
        for s, on in self.from_input.items():
            if on:
                self.stepper.set_level(s, self.inputs[s])
        self.stepper.advance(float(current_time) + float(step_size))
        self._read_outputs()
        return True

    def _read_outputs(self) -> None:
        self.outputs.update(self.stepper.values(list(self.outputs)))
