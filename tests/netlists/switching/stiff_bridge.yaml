regshock: 1
name: stiff-bridge
parameters: {f: 50 Hz}
elements:
  - {name: src, type: voltage_source, nodes: [p, n], waveform: {shape: sine, amplitude: 10, frequency: f}}
  - {name: rg, type: resistor, nodes: [n, ground], R: 1e6}
  - {name: bridge, type: bridge_rectifier, nodes: [p, n, dc, ground], v_f: 0.7, r_on: 0.01}
  - {name: cap, type: capacitor, nodes: [dc, ground], C: 10e-6}
  - {name: load, type: resistor, nodes: [dc, ground], R: 100}
analyses:
  - {type: transient, t_end: 0.1, average_from: 0.08}
