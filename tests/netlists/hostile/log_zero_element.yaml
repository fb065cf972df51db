# log(a-b) with a = b in an element value.
regshock: 1
name: log-zero-element
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
  a: 2
  b: 2
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: drag, type: damper, nodes: [x, ground], c: log(a-b)}
analyses:
  - {type: transient, t_end: 2 s}
