regshock: 1
name: every-element
description: >
  One of every primitive element kind (contacts aside), in six small driven networks, for the
  exporters' structural tests (tests/io/test_export_modelica.py, test_export_spice.py).
parameters:
  f: 2 Hz
elements:
  # translational: velocity source, damper, mass, spring, friction, inerter
  - {name: vs, type: velocity_source, nodes: [v1, ground], waveform: {shape: sine, amplitude: 0.1, frequency: f}}
  - {name: d1, type: damper, nodes: [v1, m1], c: 50}
  - {name: m1, type: mass, nodes: [m1], m: 2}
  - {name: k1, type: spring, nodes: [m1, ground], k: 2000}
  - {name: fr, type: coulomb_friction, nodes: [m1, ground], f_c: 0.5}
  - {name: b1, type: inerter, nodes: [m1, m2], b: 1}
  - {name: m2, type: mass, nodes: [m2], m: 1}
  - {name: d2, type: damper, nodes: [m2, ground], c: 20}
  # force source into a mass and a linear machine feeding R || C
  - {name: fs, type: force_source, nodes: [x2, ground], waveform: {shape: cosine, amplitude: 5, frequency: f}}
  - {name: mx, type: mass, nodes: [x2], m: 3}
  - {name: dx, type: damper, nodes: [x2, ground], c: 30}
  - {name: lm, type: linear_machine, nodes: [x2, ground, e1, ground], k: 10}
  - {name: r1, type: resistor, nodes: [e1, ground], R: 5}
  - {name: c1, type: capacitor, nodes: [e1, ground], C: 1 mF}
  # displacement source, lead screw, gear, torsional spring, rotational inerter and friction
  - {name: ds, type: displacement_source, nodes: [x3, ground], waveform: {shape: sine, amplitude: 5 mm, frequency: f}}
  - {name: k3, type: spring, nodes: [x3, x4], k: 5000}
  - {name: m4, type: mass, nodes: [x4], m: 1}
  - {name: screw, type: lead_screw, nodes: [x4, ground, w1, ground], l: 10 mm}
  - {name: j1, type: inertia, nodes: [w1], J: 1e-4}
  - {name: c_w1, type: rotational_damper, nodes: [w1, ground], c: 0.01}
  - {name: g, type: gear, nodes: [w1, ground, w2, ground], r: 2}
  - {name: kt, type: torsional_spring, nodes: [w2, w3], k: 50}
  - {name: j3, type: inertia, nodes: [w3], J: 1e-3}
  - {name: bi, type: rotational_inerter, nodes: [w3, ground], b: 1e-3}
  - {name: rf, type: rotational_friction, nodes: [w3, ground], t_c: 0.001}
  - {name: c_w3, type: rotational_damper, nodes: [w3, ground], c: 0.05}
  # angular velocity source, one-way clutch, DC machine, diode
  - {name: avs, type: angular_velocity_source, nodes: [w4, ground], waveform: {shape: sine, amplitude: 20, frequency: f}}
  - {name: clutch, type: sprag_clutch, nodes: [w4, w5]}
  - {name: j5, type: inertia, nodes: [w5], J: 0.01}
  - {name: c_w5, type: rotational_damper, nodes: [w5, ground], c: 0.01}
  - {name: dcm, type: dc_machine, nodes: [w5, ground, e2, ground], k: 0.1}
  - {name: rd, type: diode, nodes: [e2, e3], v_f: 0.3, r_on: 0.1}
  - {name: c3, type: capacitor, nodes: [e3, ground], C: 10 mF}
  - {name: r3, type: resistor, nodes: [e3, ground], R: 10}
  # torque source on an inertia
  - {name: ts, type: torque_source, nodes: [w6, ground], waveform: {shape: sine, amplitude: 1, frequency: f}}
  - {name: j6, type: inertia, nodes: [w6], J: 0.1}
  - {name: c_w6, type: rotational_damper, nodes: [w6, ground], c: 1}
  # voltage source into L-R, current source into R || C
  - {name: v, type: voltage_source, nodes: [e4, ground], waveform: {shape: sine, amplitude: 1, frequency: f}}
  - {name: l4, type: inductor, nodes: [e4, e5], L: 0.1}
  - {name: r5, type: resistor, nodes: [e5, ground], R: 2}
  - {name: i, type: current_source, nodes: [e6, ground], waveform: {shape: sine, amplitude: 0.1, frequency: f}}
  - {name: r6, type: resistor, nodes: [e6, ground], R: 10}
  - {name: c6, type: capacitor, nodes: [e6, ground], C: 10 mF}
analyses: [{type: transient, t_end: 1.5, average_from: 1}]
