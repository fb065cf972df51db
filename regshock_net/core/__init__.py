"""core: the vocabulary. Elements and branch kinds, Network (and the NetworkCache its Models
share), waveforms, units, safe expressions, errors. Imports no other layer of regshock_net."""
