regshock: 1
name: mmr-rig-velocity-subcircuit
description: >
  models/mmr_rig_velocity.yaml with rectifier, generator and load wrapped in one inline user
  macro (which itself uses the shipped `mmr` macro), parameters passed in and defaulted.
parameters:
  W: 0.55 rad/s
  f: 1 Hz
  J_g: 1.21 kg*m^2
  c_e: 1 N*m*s/rad
subcircuits:
  rectified_generator:
    ports: [in, ref]
    parameters:
      J: 2 kg*m^2                 # overridden by the use below
      c: 1 N*m*s/rad              # default kept unless given
    elements:
      - {name: rect, type: mmr, nodes: [in, ref, w, ground]}
      - {name: rotor, type: inertia, nodes: [w], J: J}
      - {name: load, type: rotational_damper, nodes: [w, ground], c: c}
elements:
  - {name: shaft, type: angular_velocity_source, nodes: [w_in, ground],
     waveform: {shape: cosine, amplitude: W, frequency: f}}
  - {name: unit, type: rectified_generator, nodes: [w_in, ground], J: J_g, c: c_e}
analyses:
  - {type: steady_state}
