# A subcircuit whose two ports have the same name.
regshock: 1
name: subckt-duplicate-ports
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
subcircuits:
  twin_port:
    ports: [a, a]
    elements:
      - {name: d1, type: damper, nodes: [a, ground], c: 1}
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
  - {name: unit, type: twin_port, nodes: [x, y]}
  - {name: tie, type: damper, nodes: [y, ground], c: 1}
analyses:
  - {type: transient, t_end: 2 s}
