# MUST SUCCEED: frequency 6.283185307179586 rad/s is 1 Hz, so the steady-state period is 1 s.
regshock: 1
name: units-rad-per-s-ok
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: 6.283185307179586 rad/s}}
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
analyses:
  - {type: steady_state}
