regshock: 1
name: mmr-rig-velocity-linear
description: >
  Linear counterpart of mmr_rig_velocity.yaml (thesis 3.2.2): the generator is driven
  directly by the shaft, no rectifier. P_e = c_e W^2 / 2.
parameters:
  W: 0.55 rad/s
  f: 1 Hz
  J_g: 1.21 kg*m^2
  c_e: 1 N*m*s/rad
elements:
  - {name: shaft, type: angular_velocity_source, nodes: [w_g, ground],
     waveform: {shape: cosine, amplitude: W, frequency: f}}
  - {name: generator, type: inertia, nodes: [w_g], J: J_g}
  - {name: load, type: rotational_damper, nodes: [w_g, ground], c: c_e}
analyses:
  - {type: steady_state}
