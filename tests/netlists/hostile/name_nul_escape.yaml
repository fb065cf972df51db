# An element name with a NUL (YAML escape \0).
regshock: 1
name: name-nul-escape
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
  - {name: "bo\0dy", type: mass, nodes: [x], m: m0}
analyses:
  - {type: transient, t_end: 2 s}
