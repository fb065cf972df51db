# A parallel LC driven by a current source at resonance: no periodic steady state.
regshock: 1
name: ss-lc-resonance
parameters:
  L0: 1 H
  C0: 1/(4*pi**2)
elements:
  - {name: feed, type: current_source, nodes: [v, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}
  - {name: coil, type: inductor, nodes: [v, ground], L: L0}
  - {name: cap, type: capacitor, nodes: [v, ground], C: C0}
analyses:
  - {type: steady_state}
