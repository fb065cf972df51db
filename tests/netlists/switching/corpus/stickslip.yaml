regshock: 1
name: stick-slip-belt
elements:
  - {name: belt, type: velocity_source, nodes: [b, ground], waveform: {shape: constant, value: 0.1}}
  - {name: fric, type: coulomb_friction, nodes: [b, x], f_c: 2}
  - {name: block, type: mass, nodes: [x], m: 1}
  - {name: k, type: spring, nodes: [x, ground], k: 100}
  - {name: c, type: damper, nodes: [x, ground], c: 0.5}
analyses: [{type: transient, t_end: 5}]
