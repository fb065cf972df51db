regshock: 1
name: mmr-rig-torque
description: >
  Thesis section 3.2.3, Tables 3-5 and 3-6: MMR clamped rig under a prescribed torque
  T0 sin(2 pi f t) on the primary inertia J_2 = J_ls + J_s + J_l = 0.105 kg m^2 with
  mechanical damping c_m = 15 N m s/rad on it; the MMR drives the generator J_g loaded by c_e.
  Averages in periodic steady state (see docs/thesis_cases.md).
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
  - {name: rectifier, type: mmr, nodes: [w_in, ground, w_g, ground]}
  - {name: generator, type: inertia, nodes: [w_g], J: J_g}
  - {name: electrical, type: rotational_damper, nodes: [w_g, ground], c: c_e}
analyses:
  - {type: steady_state}
