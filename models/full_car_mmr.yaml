regshock: 1
name: full-car-mmr
description: >
  A full car (heave, pitch and roll of the body; four wheels) with an MMR regenerative shock
  absorber at every corner (8 sprag clutches), elastic bump and rebound stops and tyres that can
  lift off, their static loads from gravity (docs/vehicles.md). The body's centre of mass
  (node body, mass m_b) carries two axle points through pitch levers (lead screws of lead
  2 pi a and 2 pi b: v_axle_f = v_body + a w_pitch, v_axle_r = v_body - b w_pitch), and each
  axle point its two corners through roll levers of lead 2 pi w_t/2 (left up for positive roll:
  v_body_fl = v_axle_f + w_t/2 w_roll, v_body_fr = v_axle_f - w_t/2 w_roll). Each corner is the
  chapter 6 quarter car's suspension and MMR absorber (Tables 6-1, 6-3, 6-4; as
  models/quarter_car_2dof_mmr.yaml). The road is a two-track ISO 8608 class C road at V: the
  rear wheels run a wheelbase behind the front ones, and the right track is correlated with
  the left through the isotropic coherence model (Robson) for a track width w_t.
gravity: 9.81 m/s^2
parameters:
  m_b: 960 kg          # body: four quarter-car sprung masses (Table 6-1, 240 kg each)
  a: 1.2 m             # centre of mass to front axle (assumed)
  b: 1.5 m             # centre of mass to rear axle (assumed)
  w_t: 1.5 m           # track width, front and rear (assumed)
  I_p: m_b*a*b         # pitch inertia, dynamic index 1 (assumed)
  I_r: m_b*(w_t/2)**2    # roll inertia (assumed)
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
road: {class: C, speed: V, seed: 1, n_frequencies: 60, track_width: w_t, coherence: isotropic,
       left: {road_fl: 0 m, road_rl: a + b}, right: {road_fr: 0 m, road_rr: a + b}}
elements:
  - {name: body_mass, type: mass, nodes: [body], m: m_b}
  - {name: pitch_inertia, type: inertia, nodes: [pitch], J: I_p}
  - {name: roll_inertia, type: inertia, nodes: [roll], J: I_r}
  - {name: pitch_f, type: lead_screw, nodes: [axle_f, body, pitch, ground], l: 2*pi*a}
  - {name: pitch_r, type: lead_screw, nodes: [axle_r, body, ground, pitch], l: 2*pi*b}
  - {name: roll_fl, type: lead_screw, nodes: [body_fl, axle_f, roll, ground], l: pi*w_t}
  - {name: roll_fr, type: lead_screw, nodes: [body_fr, axle_f, ground, roll], l: pi*w_t}
  - {name: roll_rl, type: lead_screw, nodes: [body_rl, axle_r, roll, ground], l: pi*w_t}
  - {name: roll_rr, type: lead_screw, nodes: [body_rr, axle_r, ground, roll], l: pi*w_t}
  # --- corner fl ---
  - {name: road_fl, type: displacement_source, nodes: [r_fl, ground]}
  - {name: tyre_fl, type: tyre_contact, nodes: [r_fl, wheel_fl], k: k_t}
  - {name: unsprung_fl, type: mass, nodes: [wheel_fl], m: m_us}
  - {name: suspension_fl, type: spring, nodes: [body_fl, wheel_fl], k: k_s}
  - {name: mechanical_fl, type: damper, nodes: [body_fl, wheel_fl], c: c_m}
  - {name: primary_fl, type: inerter, nodes: [body_fl, wheel_fl], b: b_1}
  - {name: screw_fl, type: lead_screw, nodes: [body_fl, wheel_fl, w_fl, ground], l: lead}
  - {name: rectifier_fl, type: mmr, nodes: [w_fl, ground, wg_fl, ground]}
  - {name: generator_fl, type: rotational_inerter, nodes: [wg_fl, ground], b: b_2*(lead/(2*pi))**2}
  - {name: electrical_fl, type: rotational_damper, nodes: [wg_fl, ground], c: c_e*(lead/(2*pi))**2}
  - {name: bump_fl, type: end_stop, nodes: [wheel_fl, body_fl], gap: stroke, k: k_stop, c: c_stop}
  - {name: rebound_fl, type: end_stop, nodes: [body_fl, wheel_fl], gap: stroke, k: k_stop, c: c_stop}
  # --- corner fr ---
  - {name: road_fr, type: displacement_source, nodes: [r_fr, ground]}
  - {name: tyre_fr, type: tyre_contact, nodes: [r_fr, wheel_fr], k: k_t}
  - {name: unsprung_fr, type: mass, nodes: [wheel_fr], m: m_us}
  - {name: suspension_fr, type: spring, nodes: [body_fr, wheel_fr], k: k_s}
  - {name: mechanical_fr, type: damper, nodes: [body_fr, wheel_fr], c: c_m}
  - {name: primary_fr, type: inerter, nodes: [body_fr, wheel_fr], b: b_1}
  - {name: screw_fr, type: lead_screw, nodes: [body_fr, wheel_fr, w_fr, ground], l: lead}
  - {name: rectifier_fr, type: mmr, nodes: [w_fr, ground, wg_fr, ground]}
  - {name: generator_fr, type: rotational_inerter, nodes: [wg_fr, ground], b: b_2*(lead/(2*pi))**2}
  - {name: electrical_fr, type: rotational_damper, nodes: [wg_fr, ground], c: c_e*(lead/(2*pi))**2}
  - {name: bump_fr, type: end_stop, nodes: [wheel_fr, body_fr], gap: stroke, k: k_stop, c: c_stop}
  - {name: rebound_fr, type: end_stop, nodes: [body_fr, wheel_fr], gap: stroke, k: k_stop, c: c_stop}
  # --- corner rl ---
  - {name: road_rl, type: displacement_source, nodes: [r_rl, ground]}
  - {name: tyre_rl, type: tyre_contact, nodes: [r_rl, wheel_rl], k: k_t}
  - {name: unsprung_rl, type: mass, nodes: [wheel_rl], m: m_us}
  - {name: suspension_rl, type: spring, nodes: [body_rl, wheel_rl], k: k_s}
  - {name: mechanical_rl, type: damper, nodes: [body_rl, wheel_rl], c: c_m}
  - {name: primary_rl, type: inerter, nodes: [body_rl, wheel_rl], b: b_1}
  - {name: screw_rl, type: lead_screw, nodes: [body_rl, wheel_rl, w_rl, ground], l: lead}
  - {name: rectifier_rl, type: mmr, nodes: [w_rl, ground, wg_rl, ground]}
  - {name: generator_rl, type: rotational_inerter, nodes: [wg_rl, ground], b: b_2*(lead/(2*pi))**2}
  - {name: electrical_rl, type: rotational_damper, nodes: [wg_rl, ground], c: c_e*(lead/(2*pi))**2}
  - {name: bump_rl, type: end_stop, nodes: [wheel_rl, body_rl], gap: stroke, k: k_stop, c: c_stop}
  - {name: rebound_rl, type: end_stop, nodes: [body_rl, wheel_rl], gap: stroke, k: k_stop, c: c_stop}
  # --- corner rr ---
  - {name: road_rr, type: displacement_source, nodes: [r_rr, ground]}
  - {name: tyre_rr, type: tyre_contact, nodes: [r_rr, wheel_rr], k: k_t}
  - {name: unsprung_rr, type: mass, nodes: [wheel_rr], m: m_us}
  - {name: suspension_rr, type: spring, nodes: [body_rr, wheel_rr], k: k_s}
  - {name: mechanical_rr, type: damper, nodes: [body_rr, wheel_rr], c: c_m}
  - {name: primary_rr, type: inerter, nodes: [body_rr, wheel_rr], b: b_1}
  - {name: screw_rr, type: lead_screw, nodes: [body_rr, wheel_rr, w_rr, ground], l: lead}
  - {name: rectifier_rr, type: mmr, nodes: [w_rr, ground, wg_rr, ground]}
  - {name: generator_rr, type: rotational_inerter, nodes: [wg_rr, ground], b: b_2*(lead/(2*pi))**2}
  - {name: electrical_rr, type: rotational_damper, nodes: [wg_rr, ground], c: c_e*(lead/(2*pi))**2}
  - {name: bump_rr, type: end_stop, nodes: [wheel_rr, body_rr], gap: stroke, k: k_stop, c: c_stop}
  - {name: rebound_rr, type: end_stop, nodes: [body_rr, wheel_rr], gap: stroke, k: k_stop, c: c_stop}
outputs: [body, pitch, roll, body_fl, body_fl.x, wheel_fl.x, electrical_fl.power]
analyses:
  - {type: transient, t_end: 2 s, average_from: 1 s}
