regshock: 1
name: clamped-rig-linear
description: >
  Thesis section 3.1 / 3.3.1: linear regenerative shock absorber on a clamped rig under a force
  input, at resonance. Inertance b (screw, gears, generator seen at the rod), spring k,
  electrical damping c_e and mechanical damping c_m. Energy per cycle (eq 3-7):
  E_e = pi c_e X^2 w with X = F / (w (c_e + c_m)) at resonance.
parameters:
  b: 10 kg
  k: 394 N/m
  c_e: 10 N*s/m
  c_m: 15 N*s/m
  F0: 1 N
  f: 1 Hz            # sqrt(k/b)/(2 pi) = 0.9991 Hz: the thesis rounds resonance to 1 Hz
elements:
  - {name: force, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f}}
  - {name: inertance, type: inerter, nodes: [x, ground], b: b}
  - {name: spring, type: spring, nodes: [x, ground], k: k}
  - {name: electrical, type: damper, nodes: [x, ground], c: c_e}
  - {name: mechanical, type: damper, nodes: [x, ground], c: c_m}
analyses:
  - {type: transient, t_end: 60/f, average_from: 59/f}
