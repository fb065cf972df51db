regshock: 1
name: voltage-doubler
elements:
  - {name: src, type: voltage_source, nodes: [a, ground], waveform: {shape: sine, amplitude: 10, frequency: 50}}
  - {name: c1, type: capacitor, nodes: [a, m], C: 100 uF}
  - {name: d1, type: diode, nodes: [ground, m], v_f: 0.6}
  - {name: d2, type: diode, nodes: [m, out], v_f: 0.6}
  - {name: c2, type: capacitor, nodes: [out, ground], C: 100 uF}
  - {name: load, type: resistor, nodes: [out, ground], R: 1 kohm}
analyses: [{type: transient, t_end: 0.2}]
