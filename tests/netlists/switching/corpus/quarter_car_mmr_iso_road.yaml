regshock: 1
name: qc-iso
elements:
  - {name: road, type: velocity_source, nodes: [r, ground], waveform: {shape: iso8608, road_class: C, speed: 20, n_frequencies: 20}}
  - {name: tyre, type: spring, nodes: [u, r], k: 200000}
  - {name: wheel, type: mass, nodes: [u], m: 40}
  - {name: susp, type: spring, nodes: [body, u], k: 16000}
  - {name: screw, type: lead_screw, nodes: [body, u, w, ground], l: 6.283185307179586}
  - {name: rect, type: mmr, nodes: [w, ground, w_g, ground]}
  - {name: gen, type: rotational_inerter, nodes: [w_g, ground], b: 10}
  - {name: load, type: rotational_damper, nodes: [w_g, ground], c: 800}
  - {name: mdamp, type: damper, nodes: [body, u], c: 200}
  - {name: sprung, type: mass, nodes: [body], m: 240}
analyses: [{type: transient, t_end: 3}]
