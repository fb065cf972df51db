regshock_design: 1
name: passenger-car-30mm-road
description: >
  A design that passes every check on the exact simulator: chapter 7's passenger car (Table 6-2:
  240 kg, 16 kN/m) on a 1 Hz +-30 mm road sine, +-50 mm stroke, damping ratio 0.25, c_m =
  500 N s/m, without touching its bump and rebound stops. The thesis's own case
  (design_spec_ch7.yaml, a +-100 mm road) would break the stroke once the clutches switch, so it
  rests on its stops each cycle: see docs/design_procedure.md.
  Run: regshock design models/design_spec_example.yaml --out design.yaml
vehicle:
  sprung_mass: 240 kg
  suspension_stiffness: 16 kN/m
  unsprung_mass: 36 kg
  tyre_stiffness: 160 kN/m
  wheel: follows_road
road:
  amplitude: 30 mm
  frequency: 1 Hz
absorber:
  stroke: 50 mm
  damping_ratio: 0.25
  mechanical_damping: 500 N*s/m
  lead_angle: {min: 10 deg, max: 30 deg}
  inertance_ratio_max: 10
  natural_frequency: {min: 0.3 rad/s, max: 100 rad/s}
  length_margin: 40 mm
  fitting_length: 60 mm
