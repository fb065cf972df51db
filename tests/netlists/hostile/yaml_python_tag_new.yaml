# !!python/object/new: as a whole element.
regshock: 1
name: yaml-python-tag-new
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
  - !!python/object/new:subprocess.Popen [[touch, /tmp/PWNED_yaml_python_tag_new]]
