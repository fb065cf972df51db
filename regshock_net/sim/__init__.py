"""sim: per-mode numeric models, the input exosystem, switching logic and event location, the
event-exact trajectory and shooting. Imports core and symbolic."""
