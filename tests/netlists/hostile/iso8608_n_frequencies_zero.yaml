# An iso8608 road with n_frequencies: 0.
regshock: 1
name: iso8608-n-frequencies-zero
elements:
  - name: road
    type: displacement_source
    nodes: [r, ground]
    waveform: {shape: iso8608, road_class: C, speed: 10, n_frequencies: 0}
  - {name: tyre, type: spring, nodes: [r, wheel], k: 160000}
  - {name: wheel_mass, type: mass, nodes: [wheel], m: 36}
  - {name: shock, type: damper, nodes: [wheel, ground], c: 1000}
analyses:
  - {type: transient, t_end: 1}
