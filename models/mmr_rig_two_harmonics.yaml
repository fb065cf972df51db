regshock: 1
name: mmr-rig-two-harmonics
description: >
  Thesis section 3.4: the velocity-source MMR rig under two in-phase harmonics,
  1.1 cos(2 pi t) + 1.1 cos(4 pi t) rad/s at the shaft, J_g = 1.21, c_e = 10. Compare with
  mmr_rig_two_harmonics_linear.yaml (P_e = c_e (W1^2 + W2^2) / 2).
parameters:
  W1: 1.1 rad/s
  W2: 1.1 rad/s
  J_g: 1.21 kg*m^2
  c_e: 10 N*m*s/rad
elements:
  - {name: shaft, type: angular_velocity_source, nodes: [w_in, ground],
     waveform: {shape: multisine, components: [{shape: cosine, amplitude: W1, frequency: 1 Hz},
                                                {shape: cosine, amplitude: W2, frequency: 2 Hz}]}}
  - {name: rectifier, type: mmr, nodes: [w_in, ground, w_g, ground]}
  - {name: generator, type: inertia, nodes: [w_g], J: J_g}
  - {name: load, type: rotational_damper, nodes: [w_g, ground], c: c_e}
analyses:
  - {type: steady_state}
