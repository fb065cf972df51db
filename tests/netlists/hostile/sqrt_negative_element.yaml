# sqrt(a-b) with a < b in an element value.
regshock: 1
name: sqrt-negative-element
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
  a: 1
  b: 2
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
  - {name: body, type: mass, nodes: [x], m: sqrt(a-b)}
analyses:
  - {type: transient, t_end: 2 s}
