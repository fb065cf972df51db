regshock: 1
name: mmr-rig-velocity
description: >
  Thesis section 3.2.2, Tables 3-3 and 3-4: MMR clamped rig under a prescribed velocity. The
  input shaft turns at W cos(2 pi f t) with W = 0.55 rad/s (Appendix A(i); see
  docs/thesis_cases.md), the MMR drives a generator of inertia J_g loaded by c_e; c_m = 0.
parameters:
  W: 0.55 rad/s
  f: 1 Hz
  J_g: 1.21 kg*m^2
  c_e: 1 N*m*s/rad
elements:
  - {name: shaft, type: angular_velocity_source, nodes: [w_in, ground],
     waveform: {shape: cosine, amplitude: W, frequency: f}}
  - {name: rectifier, type: mmr, nodes: [w_in, ground, w_g, ground]}
  - {name: generator, type: inertia, nodes: [w_g], J: J_g}
  - {name: load, type: rotational_damper, nodes: [w_g, ground], c: c_e}
analyses:
  - {type: steady_state}
