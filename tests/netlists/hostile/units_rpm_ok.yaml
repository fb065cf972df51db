# MUST SUCCEED: frequency 60 rpm is 1 Hz, so the steady-state period is 1 s.
regshock: 1
name: units-rpm-ok
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: 60 rpm}}
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
analyses:
  - {type: steady_state}
