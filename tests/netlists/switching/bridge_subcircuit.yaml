regshock: 1
name: rectifier-bridge-subcircuit
description: >
  models/rectifier_bridge.yaml with the shipped bridge_rectifier replaced by a user macro of
  four diodes (DESIGN section 3 order: d1 [ac_p, dc_p], d2 [ac_n, dc_p], d3 [dc_n, ac_p],
  d4 [dc_n, ac_n]); v_f has a default.
parameters:
  f: 10 Hz
  k: 0.114*0.02*2*pi/0.025/10     # V s/rad, as models/rectifier_bridge.yaml
  R_L: 1 ohm
subcircuits:
  four_diodes:
    ports: [ac_p, ac_n, dc_p, dc_n]
    parameters: {v_f: 0.35 V}
    elements:
      - {name: d1, type: diode, nodes: [ac_p, dc_p], v_f: v_f}
      - {name: d2, type: diode, nodes: [ac_n, dc_p], v_f: v_f}
      - {name: d3, type: diode, nodes: [dc_n, ac_p], v_f: v_f}
      - {name: d4, type: diode, nodes: [dc_n, ac_n], v_f: v_f}
elements:
  - {name: shaft, type: angular_velocity_source, nodes: [w, ground],
     waveform: {shape: sine, amplitude: 2*pi*f, frequency: f}}
  - {name: generator, type: dc_generator, nodes: [w, ground, p, n], k: k}
  - {name: bridge, type: four_diodes, nodes: [p, n, dc, ground]}
  - {name: load, type: resistor, nodes: [dc, ground], R: R_L}
analyses:
  - {type: steady_state}
