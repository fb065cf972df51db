# A subcircuit parameter J_rotor passed 3 m where it is an inertia.
regshock: 1
name: units-subckt-param-dim
subcircuits:
  spinner:
    ports: [a]
    parameters: {J_rotor: 1 kg*m^2}
    elements:
      - {name: rotor, type: inertia, nodes: [a], J: J_rotor}
      - {name: loss, type: rotational_damper, nodes: [a, ground], c: 1}
elements:
  - {name: drive, type: torque_source, nodes: [w, ground], waveform: {shape: sine}}
  - {name: unit, type: spinner, nodes: [w], J_rotor: 3 m}
analyses:
  - {type: transient, t_end: 1}
