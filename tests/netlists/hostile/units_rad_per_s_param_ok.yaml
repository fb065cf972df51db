# MUST SUCCEED: frequency w0 is 1 Hz, so the steady-state period is 1 s.
regshock: 1
name: units-rad-per-s-param-ok
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
  w0: 6.283185307179586 rad/s
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: w0}}
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
analyses:
  - {type: steady_state}
