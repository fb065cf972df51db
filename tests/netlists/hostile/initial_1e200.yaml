# An initial velocity of 1e200 m/s (its energy overflows).
regshock: 1
name: initial-1e200
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
initial: {body: 1e200}
analyses:
  - {type: transient, t_end: 2 s}
