"""core: the vocabulary. Elements and branch kinds, Network, waveforms, units, safe
expressions, quantity names, errors. Imports no other layer of regshock_net."""
