# A force source's amplitude in kg.
regshock: 1
name: units-kg-amplitude
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 3 kg, frequency: f0}}
analyses:
  - {type: transient, t_end: 2 s}
