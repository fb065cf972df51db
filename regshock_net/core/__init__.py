"""core: the vocabulary. Elements and branch kinds with their laws, the switch protocol, Network
(and the NetworkCache its Models share), waveforms, units, safe expressions, quantity names,
errors. Imports no other layer of regshock_net."""
