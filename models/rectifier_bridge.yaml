regshock: 1
name: rectifier-bridge
description: >
  Thesis section 4.2, Table 4-2: a DC generator (no winding resistance or inductance) feeding a
  full-wave diode bridge and a load R_L. Table 4-1's prototype (k_e = 0.114 V s/rad, stroke
  X = 20 mm, lead 25 mm) gives an EMF amplitude V_max = k_e (2 pi / lead) X 2 pi f = 3.60 f
  volts, but Table 4-2 follows from one tenth of it, 0.360043 f volts, with a whole-bridge drop
  of 0.7 V and R_L = 1 ohm (see docs/thesis_cases.md). Here the shaft swings one radian at f
  and the generator constant k carries that factor, so V_max = 2 pi f k. Each conducting diode
  drops v_f = 0.35 V (eq 4-7).
parameters:
  f: 10 Hz
  k_e: 0.114 V*s/rad
  X: 20 mm
  lead: 25 mm
  k: k_e*X*2*pi/lead/10     # 0.0573027 V s/rad: Table 4-2's EMF per shaft speed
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
