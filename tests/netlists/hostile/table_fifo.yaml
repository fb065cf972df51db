# A table file that is a named pipe (made by the test) nobody writes.
regshock: 1
name: table-fifo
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
    waveform: {shape: table, file: table_pipe.csv}
analyses:
  - {type: transient, t_end: 2 s}
