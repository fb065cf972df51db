regshock: 1
name: bad-expression
parameters:
  m0: 2 kg
elements:
  - {name: F, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}
  - {name: d, type: damper, nodes: [x, ground], c: 1 N*s/m}
  - name: hidden
    type: mass
    nodes: [x]
    m: "__import__('os').system('echo this must never run')"
