# open(...) in an initial value (opening for writing would create the marker).
regshock: 1
name: code-open-initial
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
initial:
  body: "open('/tmp/PWNED_code_open_initial', 'w')"
analyses:
  - {type: transient, t_end: 2 s}
