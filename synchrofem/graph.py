"""Connected components of an undirected graph: the one helper for clusters of parts joined by
ties, couplings or closed contacts."""

from __future__ import annotations

from typing import Hashable, Iterable


def components(nodes: Iterable[Hashable], edges: Iterable[tuple[Hashable, Hashable]]
               ) -> list[list[Hashable]]:
    """Connected components, each in the order of ``nodes``, listed by their first node.

    >>> components("abcd", [("a", "c"), ("d", "d")])
    [['a', 'c'], ['b'], ['d']]
    """
    nodes = list(nodes)
    parent = {n: n for n in nodes}

    def root(n):
        while parent[n] != n:
            parent[n] = parent[parent[n]]
            n = parent[n]
        return n

    for a, b in edges:
        ra, rb = root(a), root(b)
        if ra != rb:
            parent[rb] = ra
    out: dict[Hashable, list] = {}
    for n in nodes:
        out.setdefault(root(n), []).append(n)
    return list(out.values())
