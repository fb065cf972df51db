regshock: 1
name: half-car-mmr
description: >
  A pitch-plane half car with an MMR regenerative shock absorber at each axle (docs/vehicles.md).
  The body (mass m_b at the centre of mass, node body; pitch inertia I_p, node pitch, nose up
  positive) carries its corners through lever arms written as lead screws of lead 2 pi a
  (front, a ahead of the centre) and 2 pi b (rear, b behind): v_body_f = v_body + a w_pitch,
  v_body_r = v_body - b w_pitch. Each corner is the chapter 6 quarter car's suspension (Table
  6-1 spring, tyre and wheel; the MMR absorber of Tables 6-3 / 6-4, as in
  models/quarter_car_2dof_mmr.yaml) with elastic bump and rebound stops and a tyre that can lift
  off, its static load from gravity. The body mass is two of the quarter car's 240 kg and I_p =
  m_b a b (dynamic index 1), so each axle carries m_b b / L resp. m_b a / L as an uncoupled
  quarter car would. The rear wheel runs on the front's road, wheelbase / V later.
gravity: 9.81 m/s^2
parameters:
  m_b: 480 kg          # body: two quarter-car sprung masses (Table 6-1, 240 kg each)
  a: 1.2 m             # centre of mass to front axle (assumed)
  b: 1.5 m             # centre of mass to rear axle (assumed)
  DI: 1.0              # dynamic index I_p / (m_b a b): 1 decouples the axles (assumed)
  I_p: DI*m_b*a*b      # pitch inertia
  m_us: 36 kg
  k_s: 16 kN/m
  k_t: 160 kN/m
  c_m: 750 N*s/m
  c_e: 400 N*s/m
  b_1: 60 kg
  b_2: 70 kg
  lead: 6.283185307179586 m   # 2 pi m: the generator side's values equal b_2 and c_e
  stroke: 50 mm        # suspension travel to each stop from the static position (thesis 7.2.2)
  k_stop: 200 kN/m     # elastic bump / rebound stops (assumed)
  c_stop: 500 N*s/m
  V: 20 m/s
road: {class: C, speed: V, seed: 1, n_frequencies: 100, sources: {road_f: 0 m, road_r: a + b}}
elements:
  - {name: body_mass, type: mass, nodes: [body], m: m_b}
  - {name: pitch_inertia, type: inertia, nodes: [pitch], J: I_p}
  # --- front corner ---
  - {name: lever_f, type: lead_screw, nodes: [body_f, body, pitch, ground], l: 2*pi*a}
  - {name: road_f, type: displacement_source, nodes: [r_f, ground]}
  - {name: tyre_f, type: tyre_contact, nodes: [r_f, wheel_f], k: k_t}
  - {name: unsprung_f, type: mass, nodes: [wheel_f], m: m_us}
  - {name: suspension_f, type: spring, nodes: [body_f, wheel_f], k: k_s}
  - {name: mechanical_f, type: damper, nodes: [body_f, wheel_f], c: c_m}
  - {name: primary_f, type: inerter, nodes: [body_f, wheel_f], b: b_1}
  - {name: screw_f, type: lead_screw, nodes: [body_f, wheel_f, w_f, ground], l: lead}
  - {name: rectifier_f, type: mmr, nodes: [w_f, ground, wg_f, ground]}
  - {name: generator_f, type: rotational_inerter, nodes: [wg_f, ground], b: b_2*(lead/(2*pi))**2}
  - {name: electrical_f, type: rotational_damper, nodes: [wg_f, ground], c: c_e*(lead/(2*pi))**2}
  - {name: bump_f, type: end_stop, nodes: [wheel_f, body_f], gap: stroke, k: k_stop, c: c_stop}
  - {name: rebound_f, type: end_stop, nodes: [body_f, wheel_f], gap: stroke, k: k_stop, c: c_stop}
  # --- rear corner ---
  - {name: lever_r, type: lead_screw, nodes: [body_r, body, ground, pitch], l: 2*pi*b}
  - {name: road_r, type: displacement_source, nodes: [r_r, ground]}
  - {name: tyre_r, type: tyre_contact, nodes: [r_r, wheel_r], k: k_t}
  - {name: unsprung_r, type: mass, nodes: [wheel_r], m: m_us}
  - {name: suspension_r, type: spring, nodes: [body_r, wheel_r], k: k_s}
  - {name: mechanical_r, type: damper, nodes: [body_r, wheel_r], c: c_m}
  - {name: primary_r, type: inerter, nodes: [body_r, wheel_r], b: b_1}
  - {name: screw_r, type: lead_screw, nodes: [body_r, wheel_r, w_r, ground], l: lead}
  - {name: rectifier_r, type: mmr, nodes: [w_r, ground, wg_r, ground]}
  - {name: generator_r, type: rotational_inerter, nodes: [wg_r, ground], b: b_2*(lead/(2*pi))**2}
  - {name: electrical_r, type: rotational_damper, nodes: [wg_r, ground], c: c_e*(lead/(2*pi))**2}
  - {name: bump_r, type: end_stop, nodes: [wheel_r, body_r], gap: stroke, k: k_stop, c: c_stop}
  - {name: rebound_r, type: end_stop, nodes: [body_r, wheel_r], gap: stroke, k: k_stop, c: c_stop}
outputs: [body, pitch, body_f.x, body_r.x, wheel_f.x, wheel_r.x, electrical_f.power, electrical_r.power]
analyses:
  - {type: transient, t_end: 6 s, average_from: 2 s}
