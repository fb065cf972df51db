# A subcircuit default c_load of 1 kg used as a rotational damping.
regshock: 1
name: units-subckt-default-dim
subcircuits:
  spinner:
    ports: [a]
    parameters: {c_load: 1 kg}
    elements:
      - {name: rotor, type: inertia, nodes: [a], J: 1}
      - {name: loss, type: rotational_damper, nodes: [a, ground], c: c_load}
elements:
  - {name: drive, type: torque_source, nodes: [w, ground], waveform: {shape: sine}}
  - {name: unit, type: spinner, nodes: [w]}
analyses:
  - {type: transient, t_end: 1}
