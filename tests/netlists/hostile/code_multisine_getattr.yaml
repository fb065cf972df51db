# getattr/exec in a multisine component.
regshock: 1
name: code-multisine-getattr
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
  - name: push
    type: force_source
    nodes: [x, ground]
    waveform:
      shape: multisine
      components:
        - {amplitude: 1, frequency: 1}
        - {amplitude: "getattr(__builtins__, 'exec')('import os; os.system(\"touch /tmp/PWNED_code_multisine_getattr\")')", frequency: 2}
