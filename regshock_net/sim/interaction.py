"""Which switches interact: the clusters whose states mode selection must decide together.

A switch changes the flows and potentials of the rest of the network only through elements
with a law linking across and flow. An across source (or a transformer port whose other side
is pinned) fixes a potential difference whatever flows through it, and a through source fixes
a flow whatever the potentials, so neither passes the change on; the ground class (every node
tied to ground by across sources) absorbs it. Two switches interact when a path of other
elements joins their terminals without passing through the ground class. Clusters that do not
interact are decided independently: 50 half-wave branches on one ideal source are 50 clusters
of one switch, not one problem of 2^50 modes.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..core.elements import GROUND, Branch, Coupling
from ..core.laws import fixes, stored


class _UnionFind:
    def __init__(self) -> None:
        self.parent: dict[str, str] = {}

    def find(self, a: str) -> str:
        self.parent.setdefault(a, a)
        root = a
        while self.parent[root] != root:
            root = self.parent[root]
        while self.parent[a] != root:
            self.parent[a], a = root, self.parent[a]
        return root

    def union(self, a: str, b: str) -> bool:
        ra, rb = self.find(a), self.find(b)
        if ra == rb:
            return False
        if rb == self.find(GROUND):          # keep ground as the root of its class
            ra, rb = rb, ra
        self.parent[rb] = ra
        return True


@dataclass
class Clusters:
    """Cluster index of every switch, and of every store branch (None: pinned by sources,
    no switch can move it)."""
    of_switch: dict[str, int]
    of_store: dict[str, int | None]

    def members(self, names) -> dict[int, list[str]]:
        """The given switch names grouped by cluster, in the order given."""
        out: dict[int, list[str]] = {}
        for n in names:
            out.setdefault(self.of_switch[n], []).append(n)
        return out


def switch_clusters(branches: list[Branch], couplings: list[Coupling], switches: list[str]) -> Clusters:
    """Clusters of the branches of a mode with every switch closed (so that every path a
    switch may open is counted)."""
    switch_set = set(switches)
    by_name = {b.name: b for b in branches}
    pin = _UnionFind()                       # nodes whose potential difference is fixed
    pin.find(GROUND)
    for b in branches:
        if fixes(b) == "across" and b.element not in switch_set:
            pin.union(b.a, b.b)
    changed = True
    while changed:                           # a transformer with one side fixed fixes the other
        changed = False
        for c in couplings:
            p1, p2 = by_name.get(c.port1), by_name.get(c.port2)
            if p1 is None or p2 is None:
                continue
            if pin.find(p1.a) == pin.find(p1.b):
                changed |= pin.union(p2.a, p2.b)
            elif pin.find(p2.a) == pin.find(p2.b):
                changed |= pin.union(p1.a, p1.b)
    ground = pin.find(GROUND)
    link = _UnionFind()

    def join(nodes) -> None:
        roots = [pin.find(n) for n in nodes if pin.find(n) != ground]
        for r in roots[1:]:
            link.union(roots[0], r)
        for r in roots[:1]:
            link.find(r)
    for b in branches:
        if (b.kind is not None and fixes(b) is None) or b.element in switch_set:     # stores, conductances
            join((b.a, b.b))
    for c in couplings:
        p1, p2 = by_name.get(c.port1), by_name.get(c.port2)
        if p1 is None or p2 is None:
            continue
        if pin.find(p1.a) != pin.find(p1.b) and pin.find(p2.a) != pin.find(p2.b):
            join((p1.a, p1.b, p2.a, p2.b))

    index: dict[str, int] = {}

    def cluster_of(nodes, fresh: str) -> int | None:
        roots = {link.find(pin.find(n)) for n in nodes if pin.find(n) != ground}
        if not roots:
            return None if fresh == "" else index.setdefault(fresh, len(index))
        root = min(roots)
        return index.setdefault(root, len(index))
    of_switch = {}
    for name in switches:
        nodes = [n for b in branches if b.element == name for n in (b.a, b.b)]
        of_switch[name] = cluster_of(nodes, f"#switch:{name}")
    of_store = {b.name: cluster_of((b.a, b.b), "") for b in branches
                if stored(b)}
    return Clusters(of_switch, of_store)
