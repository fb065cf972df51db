regshock: 1
# A user-written mechanical motion rectifier, the same netlist as the shipped `mmr` macro
# (DESIGN section 3), loaded by `include:` from mmr_velocity_include.yaml.
subcircuits:
  user_mmr:
    ports: [in, ref, out, ref_out]
    elements:
      - {name: up, type: gear, nodes: [in, ref, f, ref_out], r: 1}
      - {name: fwd, type: sprag_clutch, nodes: [f, out]}
      - {name: down, type: gear, nodes: [in, ref, rv, ref_out], r: -1}
      - {name: bwd, type: sprag_clutch, nodes: [rv, out]}
