# An element 'rect.forward' next to an mmr 'rect' (whose inner clutch it is).
regshock: 1
name: element-scoped-clash
elements:
  - {name: shaft, type: angular_velocity_source, nodes: [w_in, ground], waveform: {shape: cosine, amplitude: 1, frequency: 1}}
  - {name: rect, type: mmr, nodes: [w_in, ground, w_g, ground]}
  - {name: rotor, type: inertia, nodes: [w_g], J: 1}
  - {name: load, type: rotational_damper, nodes: [w_g, ground], c: 1}
  - {name: rect.forward, type: rotational_damper, nodes: [w_g, ground], c: 1}
analyses:
  - {type: transient, t_end: 1}
