"""analyses: what users ask for. Transient and steady-state results, state equations of a
mode, frequency responses and source equivalents, the source-isolator-receiver toolkit.
Imports core, symbolic and sim."""
