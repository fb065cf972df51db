regshock: 1
name: bad-python-tag
elements:
  - {name: F, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}
  - name: evil
    type: mass
    nodes: [x]
    m: !!python/object/apply:os.system ["echo this must never run"]
