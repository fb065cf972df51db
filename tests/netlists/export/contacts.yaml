regshock: 1
name: contacts
description: >
  One of each elastic contact, each hit within the run (tests/io/test_export_spice.py,
  test_export_modelica.py): a driven mass between a damped bump stop and a rebound stop, a shaft
  driving a flywheel through rotational backlash, and a wheel on a tyre that lifts off a road
  whose acceleration exceeds g (in deviations from the static load, the preload).
parameters:
  f: 5 Hz
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 250, frequency: f}}
  - {name: body, type: mass, nodes: [x], m: 1}
  - {name: susp, type: spring, nodes: [x, ground], k: 2000}
  - {name: damp, type: damper, nodes: [x, ground], c: 5}
  - {name: bump, type: end_stop, nodes: [x, ground], gap: 2 cm, k: 1e5, c: 50}
  - {name: rebound, type: end_stop, nodes: [ground, x], gap: 3 cm, k: 5e4}
  - {name: shaft, type: angular_velocity_source, nodes: [s, ground], waveform: {shape: sine, amplitude: 3, frequency: f}}
  - {name: play, type: rotational_backlash, nodes: [s, r], play: 0.05 rad, k: 500, c: 0.5}
  - {name: flywheel, type: inertia, nodes: [r], J: 0.01}
  - {name: drag, type: rotational_damper, nodes: [r, ground], c: 0.05}
  - {name: road, type: displacement_source, nodes: [rd, ground], waveform: {shape: sine, amplitude: 2 cm, frequency: f}}
  - {name: tyre, type: tyre_contact, nodes: [rd, w], k: 2e5, c: 100, preload: 294 N}
  - {name: wheel, type: mass, nodes: [w], m: 30}
analyses: [{type: transient, t_end: 0.45, average_from: 0.15}]
