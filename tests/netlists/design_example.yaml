regshock: 1
name: clamped-rig-velocity
parameters:
  lead: 25 mm
  X: 10 mm
  f: 1 Hz
  J_g: 1.21 kg*m^2
  c_e: 10 N*m*s/rad
elements:
  - {name: actuator, type: displacement_source, nodes: [x, ground],
     waveform: {shape: sine, amplitude: X, frequency: f}}
  - {name: screw, type: lead_screw, nodes: [x, ground, w_in, ground], l: lead}
  - {name: rectifier, type: mmr, nodes: [w_in, ground, w_g, ground]}
  - {name: generator, type: inertia, nodes: [w_g], J: J_g}
  - {name: load, type: rotational_damper, nodes: [w_g, ground], c: c_e}
analyses:
  - {type: transient, t_end: 10 s, average_from: 9 s}
