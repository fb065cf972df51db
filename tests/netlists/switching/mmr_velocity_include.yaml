regshock: 1
name: mmr-rig-velocity-include
description: >
  models/mmr_rig_velocity.yaml with the rectifier replaced by the user macro of lib_mmr.yaml.
include: [lib_mmr.yaml]
parameters:
  W: 0.55 rad/s
  f: 1 Hz
  J_g: 1.21 kg*m^2
  c_e: 1 N*m*s/rad
elements:
  - {name: shaft, type: angular_velocity_source, nodes: [w_in, ground],
     waveform: {shape: cosine, amplitude: W, frequency: f}}
  - {name: rectifier, type: user_mmr, nodes: [w_in, ground, w_g, ground]}
  - {name: generator, type: inertia, nodes: [w_g], J: J_g}
  - {name: load, type: rotational_damper, nodes: [w_g, ground], c: c_e}
analyses:
  - {type: steady_state}
