# Code in an element value.
regshock: 1
name: code-import-element
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
  - {name: hidden_mass, type: mass, nodes: [x], m: "__import__('os').system('touch /tmp/PWNED_code_import_element')"}
