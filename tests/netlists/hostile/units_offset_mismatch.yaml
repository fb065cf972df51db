# A force source's offset in m while its amplitude is in N.
regshock: 1
name: units-offset-mismatch
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 1 N, frequency: f0, offset: 1 m}}
analyses:
  - {type: transient, t_end: 2 s}
