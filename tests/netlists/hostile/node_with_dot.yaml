# A node name containing '.' (the scope separator; 'hub.x' would be ambiguous).
regshock: 1
name: node-with-dot
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: push, type: force_source, nodes: [hub.left, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: body, type: mass, nodes: [hub.left], m: m0}
  - {name: drag, type: damper, nodes: [hub.left, ground], c: c0}
analyses:
  - {type: transient, t_end: 2 s}
