"""NetworkCache: what the Models of one network share, declared in one place.

Every ``Network`` holds one (``Network.cache``, made in ``Network.__init__``) and every
``Model(network)`` uses it, so two Models of one network, or the points of a sweep over
element values, reduce each mode once and share what does not depend on the values. A cache
can also be passed explicitly, ``Model(network, cache=c)``, to share it between networks built
apart from one text (a sweep that builds each point's network anew): its keys are structural
(names, kinds, nodes, coefficient expressions) or the numbers themselves (a mode's matrix to
the bit), so a network that differs gets its own entries, never a wrong one.

The core defines the cache and never looks inside it: the entries are symbolic and sim objects
(``ModeSystem``, ``Exosystem``, ``Propagator``, the switch clusters), typed ``object`` here so
that the core imports no other layer. A cache pickles (and copies) as an empty one: a worker
process rebuilds what it uses (a mode's generated evaluator does not pickle).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar, Hashable


@dataclass(eq=False)
class NetworkCache:
    """Caches shared by the Models of one network (or of the networks given the same cache)."""
    EXOSYSTEMS: ClassVar[int] = 8      # exosystems kept (a sweep over values needs one)
    PROPAGATORS: ClassVar[int] = 64    # propagators kept, the oldest dropped first

    # ModeSystem (symbolic.reduction) per (mode, branches, couplings, nodes): the reduction with
    # the values left symbolic; one per mode visited
    mode_systems: dict[Hashable, object] = field(default_factory=dict)
    # sim.numeric_mode.BoundModes per ModeSystem: its numeric modes, at most NUMERIC_CACHE = 64
    # value sets each (``sim.numeric_mode.numeric_mode``)
    numeric_modes: dict[object, object] = field(default_factory=dict)
    # (channels, Exosystem) pairs of the inputs (sim.model._exosystem), newest first; the last
    # EXOSYSTEMS are kept
    exosystems: list[tuple[dict, object]] = field(default_factory=list)
    # structures (``Model.topology``) whose topology checks passed (``Model.check``)
    topology_passed: set[Hashable] = field(default_factory=set)
    # Propagator (sim.propagator) per (shape and bytes of a mode's matrix M, the sines' angular
    # frequencies [rad/s], its first sine state): at most PROPAGATORS
    propagators: dict[Hashable, object] = field(default_factory=dict)
    # switch clusters (sim.interaction.Clusters) per structure (``SwitchingLogic``)
    clusters: dict[Hashable, object] = field(default_factory=dict)
    # sim.jump_system.JumpTemplate per ModeSystem: its jump balance's rows without the values
    jump_templates: dict[object, object] = field(default_factory=dict)

    def clear(self) -> None:
        """Forget every entry (the Models made so far keep what they already hold)."""
        self.mode_systems.clear()
        self.numeric_modes.clear()
        self.exosystems.clear()
        self.topology_passed.clear()
        self.propagators.clear()
        self.clusters.clear()
        self.jump_templates.clear()

    def __reduce__(self):
        return NetworkCache, ()            # pickled (and copied) empty: the entries are rebuilt
