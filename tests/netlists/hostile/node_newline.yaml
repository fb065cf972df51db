# A node name with a newline.
regshock: 1
name: node-newline
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: push, type: force_source, nodes: ["x\ny", ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: body, type: mass, nodes: ["x\ny"], m: m0}
  - {name: drag, type: damper, nodes: ["x\ny", ground], c: c0}
analyses:
  - {type: transient, t_end: 2 s}
