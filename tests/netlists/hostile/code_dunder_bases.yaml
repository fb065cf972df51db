# The classic sandbox escape through ().__class__.__bases__ in an element value.
regshock: 1
name: code-dunder-bases
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
  - name: dunder_mass
    type: mass
    nodes: [x]
    m: "[k for k in ().__class__.__bases__[0].__subclasses__() if k.__name__ == 'catch_warnings'][0]()._module.__builtins__['__import__']('os').system('touch /tmp/PWNED_code_dunder_bases')"
