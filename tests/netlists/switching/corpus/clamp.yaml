regshock: 1
name: cap-across-diode
elements:
  - {name: src, type: current_source, nodes: [a, ground], waveform: {shape: sine, amplitude: 0.01, frequency: 50}}
  - {name: d, type: diode, nodes: [a, ground], v_f: 0.7}
  - {name: cap, type: capacitor, nodes: [a, ground], C: 10 uF}
  - {name: r, type: resistor, nodes: [a, ground], R: 1 kohm}
analyses: [{type: transient, t_end: 0.1}]
