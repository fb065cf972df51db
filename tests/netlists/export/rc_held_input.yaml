regshock: 1
name: rc-held-input
description: >
  A current source into R || C (the FMU export's held-input test, tests/io/test_export_fmu.py):
  with the source an FMU input held over each step h, C dv/dt = i_k - v/R has the closed form
  v(t_k + h) = v(t_k) e^(-h/RC) + R i_k (1 - e^(-h/RC)).
parameters:
  R: 2 ohm
  C: 50 mF
elements:
  - {name: drive, type: current_source, nodes: [a, ground],
     waveform: {shape: sine, amplitude: 1.5, frequency: 2}}
  - {name: load, type: resistor, nodes: [a, ground], R: R}
  - {name: cap, type: capacitor, nodes: [a, ground], C: C}
outputs: [a, load.power]
