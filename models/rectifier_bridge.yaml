regshock: 1
name: rectifier-bridge
description: >
  Thesis section 4.2, Table 4-2: a DC generator (k, no winding resistance or inductance)
  feeding a full-wave diode bridge and a load R_L. The shaft swings one radian at frequency f,
  so the EMF amplitude is V_max = 2 pi f k = 0.360043 f volts, the value that reproduces
  Table 4-2 (Table 4-1 implies ten times more; see docs/thesis_cases.md). Each conducting
  diode drops v_f = 0.35 V (whole-bridge drop V_D = 0.7 V, eq 4-7).
parameters:
  f: 10 Hz
  k: 0.360043/(2*pi)     # V s/rad
  v_f: 0.35 V
  R_L: 1 ohm
elements:
  - {name: shaft, type: angular_velocity_source, nodes: [w, ground],
     waveform: {shape: sine, amplitude: 2*pi*f, frequency: f}}
  - {name: generator, type: dc_generator, nodes: [w, ground, p, n], k: k}
  - {name: bridge, type: bridge_rectifier, nodes: [p, n, dc, ground], v_f: v_f}
  - {name: load, type: resistor, nodes: [dc, ground], R: R_L}
outputs: [p, n, dc, load.power, shaft.power]
analyses:
  - {type: steady_state}
