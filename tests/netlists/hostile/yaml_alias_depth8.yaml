# Aliases nested 8 levels deep (10**8 leaves) as a table's times.
regshock: 1
description:
  l0: &l0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]
  l1: &l1 [*l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0]
  l2: &l2 [*l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1]
  l3: &l3 [*l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2]
  l4: &l4 [*l3, *l3, *l3, *l3, *l3, *l3, *l3, *l3, *l3, *l3]
  l5: &l5 [*l4, *l4, *l4, *l4, *l4, *l4, *l4, *l4, *l4, *l4]
  l6: &l6 [*l5, *l5, *l5, *l5, *l5, *l5, *l5, *l5, *l5, *l5]
  l7: &l7 [*l6, *l6, *l6, *l6, *l6, *l6, *l6, *l6, *l6, *l6]
  l8: &l8 [*l7, *l7, *l7, *l7, *l7, *l7, *l7, *l7, *l7, *l7]
name: yaml-alias-depth8
parameters:
  m0: 2 kg
  c0: 1 N*s/m
  F0: 1 N
  f0: 1 Hz
elements:
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
  - name: push
    type: force_source
    nodes: [x, ground]
    waveform: {shape: table, time: *l8, value: [0, 1]}
