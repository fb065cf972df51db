regshock: 1
name: quarter-car-2dof
description: >
  Thesis Table 6-1 passenger car as a 2-DOF mobility network: road displacement input through
  the tyre spring k_t to the unsprung mass m_us; suspension spring k_s, damper c and inerter b
  between wheel and body; sprung mass m_s. Set b to 0 with care: an inerter needs b > 0, so
  the inerter is a separate element here (remove it for the plain car).
parameters:
  m_s: 240 kg
  m_us: 36 kg
  k_s: 16 kN/m
  k_t: 160 kN/m
  c: 980 N*s/m
  b: 500 kg
  X: 10 mm
  f: 1 Hz
elements:
  - {name: road, type: displacement_source, nodes: [r, ground], waveform: {shape: sine, amplitude: X, frequency: f}}
  - {name: tyre, type: spring, nodes: [r, wheel], k: k_t}
  - {name: unsprung, type: mass, nodes: [wheel], m: m_us}
  - {name: suspension, type: spring, nodes: [wheel, body], k: k_s}
  - {name: damper, type: damper, nodes: [wheel, body], c: c}
  - {name: inerter, type: inerter, nodes: [wheel, body], b: b}
  - {name: sprung, type: mass, nodes: [body], m: m_s}
outputs: [r, wheel, body, body.x, wheel.x, damper.power, road.power]
analyses:
  - {type: steady_state}
