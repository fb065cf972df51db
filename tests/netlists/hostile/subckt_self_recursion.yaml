# A subcircuit that uses itself.
regshock: 1
name: subckt-self-recursion
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
subcircuits:
  loop_self:
    ports: [a]
    elements:
      - {name: inner, type: loop_self, nodes: [a]}
      - {name: d1, type: damper, nodes: [a, ground], c: 1}
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: unit, type: loop_self, nodes: [x]}
analyses:
  - {type: transient, t_end: 2 s}
