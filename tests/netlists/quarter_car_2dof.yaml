regshock: 1
name: quarter-car-2dof-table-6-1
# Thesis Table 6-1 (passenger car), road displacement under the tyre (test fixture).
parameters:
  m_s: 240 kg
  m_us: 36 kg
  k_s: 16 kN/m
  k_t: 160 kN/m
  c: 980 N*s/m
  f0: 1 Hz
elements:
  - name: road
    type: displacement_source
    nodes: [r, ground]
    waveform:
      shape: multisine
      components:
        - {amplitude: 10 mm, frequency: f0}
        - {amplitude: 4 mm, frequency: 1.5*f0, phase: 0.7}
        - {amplitude: 1e-3, frequency: 10*f0, phase: -0.4}
  - {name: tyre, type: spring, nodes: [r, wheel], k: k_t}
  - {name: unsprung, type: mass, nodes: [wheel], m: m_us}
  - {name: suspension, type: spring, nodes: [wheel, body], k: k_s}
  - {name: damper, type: damper, nodes: [wheel, body], c: c}
  - {name: sprung, type: mass, nodes: [body], m: m_s}
analyses:
  - {type: steady_state}
