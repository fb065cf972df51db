# Code in the default of a subcircuit parameter (read only when the subcircuit is used).
regshock: 1
name: code-subckt-default
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
subcircuits:
  padded:
    ports: [a]
    parameters:
      evil_default: "__import__('os').system('touch /tmp/PWNED_code_subckt_default')"
    elements:
      - {name: pad, type: mass, nodes: [a], m: evil_default}
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
  - {name: unit, type: padded, nodes: [x]}
