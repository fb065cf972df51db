# An undamped mass-spring driven at its resonance: no periodic steady state.
regshock: 1
name: ss-undamped-resonance
parameters:
  m0: 1 kg
  k0: 4*pi**2
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: coil, type: spring, nodes: [x, ground], k: k0}
analyses:
  - {type: steady_state}
