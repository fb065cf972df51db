# A free mass under a sine force with an offset: no periodic steady state.
regshock: 1
name: ss-free-mass-offset
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 1, frequency: 1, offset: 0.5}}
  - {name: body, type: mass, nodes: [x], m: m0}
analyses:
  - {type: steady_state}
