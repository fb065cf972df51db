# include: of /dev/zero (an endless read).
regshock: 1
include: [/dev/zero]
name: include-dev-zero
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: shaft, type: angular_velocity_source, nodes: [w_in, ground], waveform: {shape: cosine, amplitude: 1, frequency: 1}}
  - {name: rect, type: user_mmr, nodes: [w_in, ground, w_g, ground]}
  - {name: rotor, type: inertia, nodes: [w_g], J: 1}
  - {name: load, type: rotational_damper, nodes: [w_g, ground], c: 1}
