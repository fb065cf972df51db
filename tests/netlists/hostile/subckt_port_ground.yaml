# A subcircuit port named 'ground'.
regshock: 1
name: subckt-port-ground
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
subcircuits:
  grounded_pad:
    ports: [ground, a]
    elements:
      - {name: d1, type: damper, nodes: [a, ground], c: 1}
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: pad, type: grounded_pad, nodes: [x, y]}
  - {name: tie, type: damper, nodes: [y, ground], c: 1}
analyses:
  - {type: transient, t_end: 2 s}
