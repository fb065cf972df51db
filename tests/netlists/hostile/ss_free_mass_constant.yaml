# A free mass under a constant force: its velocity grows without bound.
regshock: 1
name: ss-free-mass-constant
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: constant, value: 1}}
  - {name: body, type: mass, nodes: [x], m: m0}
analyses:
  - {type: steady_state}
