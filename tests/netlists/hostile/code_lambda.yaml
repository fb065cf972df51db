# A lambda called in an element value.
regshock: 1
name: code-lambda
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
  - {name: lam_mass, type: mass, nodes: [x], m: "(lambda: __import__('os').system('touch /tmp/PWNED_code_lambda'))()"}
