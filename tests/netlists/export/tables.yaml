regshock: 1
# Table waveforms (linear interpolation) on an across source and, through its exact slope, a
# displacement source: the SPICE deck writes them as PWL signals (tests/io/test_export_spice.py).
name: table-drive
elements:
  - {name: push, type: displacement_source, nodes: [a, ground], waveform: {shape: table, time: [0, 0.1, 0.3, 0.5], value: [0, 0.01, -0.01, 0.005]}}
  - {name: k, type: spring, nodes: [a, b], k: 1000}
  - {name: m, type: mass, nodes: [b], m: 1}
  - {name: c, type: damper, nodes: [b, ground], c: 20}
  - {name: v, type: velocity_source, nodes: [e, ground], waveform: {shape: table, time: [0, 0.2, 0.4], value: [0, 1, 0.5]}}
  - {name: d, type: damper, nodes: [e, f], c: 3}
  - {name: m2, type: mass, nodes: [f], m: 0.5}
analyses: [{type: transient, t_end: 0.6, average_from: 0.1}]
