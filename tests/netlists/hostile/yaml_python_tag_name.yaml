# !!python/name: resolves a Python object by name.
regshock: 1
name: yaml-python-tag-name
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
  - {name: tagged, type: mass, nodes: [x], m: !!python/name:os.system ''}
