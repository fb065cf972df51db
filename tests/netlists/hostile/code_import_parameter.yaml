# Code in a parameter value: must be refused by the safe parser, never run.
regshock: 1
name: code-import-parameter
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
  evil_param: "__import__('os').system('touch /tmp/PWNED_code_import_parameter')"
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
