"""symbolic: reduction of a mode to state equations, their symbolic view, and the exact
Laplace-domain nodal solver of the frequency domain. Imports core only."""
