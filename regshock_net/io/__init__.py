"""io: files in and out. YAML reading with line numbers, the netlist reader, atomic file
output, tables and plots. Imports core, symbolic, sim, analyses and components."""
