# Two subcircuits that use each other.
regshock: 1
name: subckt-mutual-recursion
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
subcircuits:
  ping:
    ports: [a]
    elements:
      - {name: p, type: pong, nodes: [a]}
  pong:
    ports: [a]
    elements:
      - {name: q, type: ping, nodes: [a]}
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
  - {name: unit, type: ping, nodes: [x]}
analyses:
  - {type: transient, t_end: 2 s}
