regshock: 1
name: mmr-rig-torque-linear
description: >
  Linear counterpart of mmr_rig_torque.yaml (thesis 3.2.3): the generator is geared rigidly
  (ratio 1) to the primary inertia, so both inertias and both dampers move together.
parameters:
  T0: 1 N*m
  f: 10 Hz
  J_2: 0.105 kg*m^2
  c_m: 15 N*m*s/rad
  J_g: 0.221 kg*m^2
  c_e: 1 N*m*s/rad
elements:
  - {name: torque, type: torque_source, nodes: [w_in, ground], waveform: {shape: sine, amplitude: T0, frequency: f}}
  - {name: primary, type: inertia, nodes: [w_in], J: J_2}
  - {name: mechanical, type: rotational_damper, nodes: [w_in, ground], c: c_m}
  - {name: coupling, type: gear, nodes: [w_in, ground, w_g, ground], r: 1}
  - {name: generator, type: inertia, nodes: [w_g], J: J_g}
  - {name: electrical, type: rotational_damper, nodes: [w_g, ground], c: c_e}
analyses:
  - {type: steady_state}
