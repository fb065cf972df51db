regshock: 1
name: bad-topology
elements:
  - {name: F, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}
  - {name: m, type: mass, nodes: [x], m: 1 kg}
  - {name: d, type: damper, nodes: [x, ground], c: 1 N*s/m}
  # an isolated spring: nodes p and q have no path to ground
  - {name: loose, type: spring, nodes: [p, q], k: 10 N/m}
