# A node name with ANSI escape sequences (clear screen).
regshock: 1
name: name-ansi-node
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: push, type: force_source, nodes: ["\e[2J\e[Hx", ground], waveform: {shape: sine, amplitude: F0, frequency: f0}}
  - {name: body, type: mass, nodes: ["\e[2J\e[Hx"], m: m0}
  - {name: drag, type: damper, nodes: ["\e[2J\e[Hx", ground], c: c0}
analyses:
  - {type: transient, t_end: 2 s}
