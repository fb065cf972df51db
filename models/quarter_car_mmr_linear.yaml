regshock: 1
name: quarter-car-mmr-linear
description: >
  Linear counterpart of quarter_car_mmr.yaml: the generator side is geared rigidly (r = 1).

  Thesis sections 6.3-6.4, Figure 6-12, Table 6-3: the MMR regenerative shock absorber in a
  quarter car under a velocity-source road (the unsprung mass follows the road x_o). Between
  road and body: suspension spring k_s, mechanical damping c_m and the primary inertance b_1;
  through the MMR (a lead screw of lead 2 pi m, so the generator side's rotational values equal the
  translational b_2 and c_e)
  the generator-side inertance b_2 loaded by c_e (eqs 6-32 to 6-34). Sprung mass 240 kg
  (Table 6-2; see docs/thesis_cases.md).
parameters:
  m_s: 240 kg
  k_s: 16 kN/m
  c_m: 750 N*s/m
  c_e: 400 N*s/m
  b_1: 60 kg
  b_2: 70 kg
  X: 0.05 m
  f: 1 Hz
  lead: 6.283185307179586 m   # 2 pi m: one radian per metre, so J = b_2 and c = c_e numerically
elements:
  - {name: road, type: displacement_source, nodes: [r, ground], waveform: {shape: sine, amplitude: X, frequency: f}}
  - {name: suspension, type: spring, nodes: [body, r], k: k_s}
  - {name: mechanical, type: damper, nodes: [body, r], c: c_m}
  - {name: primary, type: inerter, nodes: [body, r], b: b_1}
  - {name: screw, type: lead_screw, nodes: [body, r, w, ground], l: lead}
  - {name: coupling, type: gear, nodes: [w, ground, w_g, ground], r: 1}
  - {name: generator, type: rotational_inerter, nodes: [w_g, ground], b: b_2*(lead/(2*pi))**2}
  - {name: electrical, type: rotational_damper, nodes: [w_g, ground], c: c_e*(lead/(2*pi))**2}
  - {name: sprung, type: mass, nodes: [body], m: m_s}
analyses:
  - {type: steady_state}
