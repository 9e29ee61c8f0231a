"""Exact searches on an explicit graph whose costs sit on its edges: Dijkstra, the length-outage front, budgets.

A grid or a volume scores cells; some planners score edges instead (a graph
of nodes every few cells, each edge's outage length integrated along its
segment). :class:`EdgeGraph` holds such a graph in CSR form with two costs
per edge, its length and its expected outage length, and three exact
searches run on it:

- :func:`shortest` (and :func:`shortest_paths`, one source to several
  destinations): Dijkstra on ``length + weight_outage * outage``, the
  additive model at ``alpha = 1 + weight_outage``;
- :func:`front`: the Pareto front of (length, outage length), by BOA*;
- :func:`least_outage_within`: the least-outage path no longer than a
  length budget, ties to the shorter, by the same label search keyed on
  the outage first and pruned by the budget.

Examples
--------
Four nodes: the direct edge 0-3 is short and in outage, the detour through
1 is served, the one through 2 half served.

>>> from skyroute.search.graph import EdgeGraph, front, least_outage_within, shortest
>>> g = EdgeGraph.from_edges(
...     4, [0, 0, 1, 0, 2], [3, 1, 3, 2, 3], [10.0, 8.0, 8.0, 7.0, 7.0], [10.0, 0.0, 0.0, 3.0, 3.0]
... )
>>> g
EdgeGraph(nodes=4, edges=10)
>>> shortest(g, 0, 3).nodes.tolist(), shortest(g, 0, 3, weight_outage=8.0).nodes.tolist()
([0, 3], [0, 1, 3])
>>> [(p.length_m, p.outage_m) for p in front(g, 0, 3)]
[(10.0, 10.0), (14.0, 6.0), (16.0, 0.0)]
>>> least_outage_within(g, 0, 3, 15.0).nodes.tolist()
[0, 2, 3]
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from .._checks import check_cost
from ..config import BOUND_SLACK
from ..errors import InfeasibleConstraintError, InvalidInputError, NoPathError
from . import _graph
from ._driver import PAUSE_POPS, SearchBudget, _drive
from ._labels import label_path
from .volume import _FrontSearch, _nondominated

__all__ = ["EdgeGraph", "GraphPath", "front", "least_outage_within", "shortest", "shortest_paths"]


@dataclass(frozen=True, eq=False, repr=False)
class EdgeGraph:
    """A directed graph in CSR form with a length and an outage length on each edge.

    Build one with :meth:`from_edges`, which checks the edges once; the
    searches of :mod:`skyroute.search.graph` take it as it is.

    Attributes
    ----------
    indptr : ndarray of int64, shape (n + 1,)
        The edges leaving node u are the slots ``indptr[u] : indptr[u + 1]``.
    indices : ndarray of int32, shape (E,)
        The node each slot goes to (by increasing node within a row).
    length_m : ndarray of float64, shape (E,)
        Each slot's length, metres (finite, >= 0).
    outage_m : ndarray of float64, shape (E,)
        Each slot's outage length, metres, in ``[0, length_m]``: the length
        flown in outage, or its expectation.
    edge_of : ndarray of int64, shape (E,)
        The edge, as numbered in :meth:`from_edges`, each slot comes from
        (two slots for an edge of a symmetric graph).
    symmetric : bool
        Whether every edge was given both ways with the same costs.
    xyz_m : ndarray of float64, shape (n, 3), optional
        Node coordinates, metres (a path's points are ``xyz_m[path.nodes]``).
        With them :func:`shortest` is A*, the straight line to the
        destination its heuristic.
    """

    indptr: np.ndarray
    indices: np.ndarray
    length_m: np.ndarray
    outage_m: np.ndarray
    edge_of: np.ndarray
    symmetric: bool = True
    xyz_m: np.ndarray | None = None

    def __repr__(self) -> str:
        return f"EdgeGraph(nodes={self.n_nodes}, edges={self.n_edges})"

    @property
    def n_nodes(self) -> int:
        return int(self.indptr.size - 1)

    @property
    def n_edges(self) -> int:
        """Directed edges (slots): twice the edges given to a symmetric graph."""
        return int(self.indices.size)

    @classmethod
    def from_edges(
        cls,
        n: int,
        u,
        v,
        length_m,
        outage_m,
        *,
        symmetric: bool = True,
        xyz_m=None,
    ) -> EdgeGraph:
        """The graph of `n` nodes with edge i from ``u[i]`` to ``v[i]``, checked once.

        Parameters
        ----------
        n : int
            Number of nodes, numbered 0 to n - 1.
        u, v : array_like of int, shape (m,)
            The ends of each edge.
        length_m, outage_m : array_like of float, shape (m,)
            Each edge's length, metres (finite, >= 0), and outage length,
            metres, in ``[0, length_m]`` (to `BOUND_SLACK`).
        symmetric : bool
            Each edge goes both ways with the same costs (default); an edge
            given both ways is then refused as a repeat. False: each edge
            goes from ``u[i]`` to ``v[i]`` only.
        xyz_m : array_like of float, shape (n, 3), optional
            Node coordinates, metres; no edge may be shorter than the
            straight line between its nodes (to `BOUND_SLACK`).

        Raises
        ------
        InvalidInputError
            One sentence for the first fault found: arrays of unequal
            lengths, a node out of range, a self loop, an edge repeated, a
            negative, infinite or NaN length, an outage outside
            ``[0, length]``, or coordinates of the wrong shape.
        """
        n_nodes = _count(n)
        arrays = {
            "u": np.asarray(u),
            "v": np.asarray(v),
            "length_m": np.asarray(length_m, dtype=float),
            "outage_m": np.asarray(outage_m, dtype=float),
        }
        sizes = {name: a.size for name, a in arrays.items()}
        if any(a.ndim != 1 for a in arrays.values()) or len(set(sizes.values())) != 1:
            shapes = ", ".join(f"{name} {a.shape}" for name, a in arrays.items())
            raise InvalidInputError(f"u, v, length_m and outage_m must be 1-D with one entry per edge, got {shapes}.")
        ends = [_nodes(arrays[name], name, n_nodes) for name in ("u", "v")]
        a, b = ends
        loop = np.flatnonzero(a == b)
        if loop.size:
            raise InvalidInputError(f"edge {loop[0]} is a self loop at node {a[loop[0]]}.")
        length, outage = arrays["length_m"], arrays["outage_m"]
        _check_lengths(length)
        _check_outage(outage, length)
        xyz = None if xyz_m is None else _coordinates(xyz_m, n_nodes, a, b, length)
        m = a.size
        edge = np.arange(m, dtype=np.int64)
        if symmetric:
            a, b, edge = np.concatenate([a, b]), np.concatenate([b, a]), np.concatenate([edge, edge])
        order = np.lexsort((b, a))
        a, b, edge = a[order], b[order], edge[order]
        repeat = np.flatnonzero((a[1:] == a[:-1]) & (b[1:] == b[:-1]))
        if repeat.size:
            i, j = sorted((int(edge[repeat[0]]), int(edge[repeat[0] + 1])))
            how = " (a symmetric graph takes each edge once, in either direction)" if symmetric else ""
            raise InvalidInputError(f"edges {i} and {j} both join node {a[repeat[0]]} to node {b[repeat[0]]}{how}.")
        indptr = np.zeros(n_nodes + 1, dtype=np.int64)
        np.cumsum(np.bincount(a, minlength=n_nodes), out=indptr[1:])
        graph = cls(
            indptr=indptr,
            indices=b.astype(np.int32),
            length_m=np.ascontiguousarray(length[edge]),
            outage_m=np.ascontiguousarray(outage[edge]),
            edge_of=edge,
            symmetric=bool(symmetric),
            xyz_m=xyz,
        )
        for arr in (graph.indptr, graph.indices, graph.length_m, graph.outage_m, graph.edge_of):
            arr.setflags(write=False)
        return graph

    def with_outage(self, outage_m) -> EdgeGraph:
        """The same graph (its arrays shared) with another outage length per edge.

        `outage_m` has one entry per edge as numbered in :meth:`from_edges`,
        checked as there (within ``[0, length]``).

        Examples
        --------
        >>> g = EdgeGraph.from_edges(3, [0, 1], [1, 2], [5.0, 5.0], [0.0, 0.0])
        >>> g.with_outage([5.0, 1.0]).outage_m.tolist()
        [5.0, 5.0, 1.0, 1.0]
        """
        m = int(self.edge_of.max()) + 1 if self.edge_of.size else 0
        outage = np.asarray(outage_m, dtype=float)
        if outage.shape != (m,):
            raise InvalidInputError(f"outage_m must have one entry per edge ({m}), got shape {outage.shape}.")
        length = np.empty(m)
        length[self.edge_of] = self.length_m
        _check_outage(outage, length)
        slots = np.ascontiguousarray(outage[self.edge_of])
        slots.setflags(write=False)
        return replace(self, outage_m=slots)

    def reverse(self) -> EdgeGraph:
        """The graph with every edge turned round (itself when symmetric)."""
        if self.symmetric:
            return self
        tail = self.tails()
        order = np.lexsort((tail, self.indices))
        indptr = np.zeros_like(self.indptr)
        np.cumsum(np.bincount(self.indices, minlength=self.n_nodes), out=indptr[1:])
        return replace(
            self,
            indptr=indptr,
            indices=tail[order].astype(np.int32),
            length_m=self.length_m[order],
            outage_m=self.outage_m[order],
            edge_of=self.edge_of[order],
        )

    def tails(self) -> np.ndarray:
        """The node each slot leaves (int64, shape (E,))."""
        return np.repeat(np.arange(self.n_nodes, dtype=np.int64), np.diff(self.indptr))

    def check_node(self, node, name: str) -> int:
        """`node` as a node index of this graph, or raise InvalidInputError naming it."""
        k = _integer(node, f"the {name} must be a node index (an integer)")
        if not 0 <= k < self.n_nodes:
            raise InvalidInputError(f"the {name} {k} is not a node of the graph (0 to {self.n_nodes - 1}).")
        return int(k)


@dataclass(frozen=True, eq=False)
class GraphPath:
    """A path of an :class:`EdgeGraph` and its costs.

    Attributes
    ----------
    nodes : ndarray of int64, shape (K + 1,)
        The nodes, source first.
    length_m : float
        Its length, metres (the edges' lengths summed in path order).
    outage_m : float
        Its outage length, metres (summed the same way).
    cost : float
        What the search minimised, summed edge by edge: ``length + weight_outage
        * outage`` for :func:`shortest`; the length for the paths of
        :func:`front` and :func:`least_outage_within`, which minimise two costs.
    """

    nodes: np.ndarray
    length_m: float
    outage_m: float
    cost: float

    def __repr__(self) -> str:
        return (
            f"GraphPath({len(self.nodes)} nodes, length_m={self.length_m:.6g}, outage_m={self.outage_m:.6g}, "
            f"cost={self.cost:.6g})"
        )


def shortest(g: EdgeGraph, src, dst, *, weight_outage: float = 0.0) -> GraphPath:
    """The path of least ``length + weight_outage * outage`` from `src` to `dst`, by Dijkstra.

    ``weight_outage = alpha - 1`` is the additive model at `alpha`; SKYMAP's
    edge cost ``l (1 + lambda (c_u + c_v) / 2)`` is ``weight_outage = lambda``
    on outage lengths ``l (c_u + c_v) / 2``.

    A graph with coordinates (`EdgeGraph.xyz_m`) is searched by A*, the
    straight-line distance to `dst` its heuristic (a lower bound of every
    weight, which is at least the length): the same cost, fewer nodes.

    Ties: the heap pops the least key (the cost so far, plus the heuristic
    for A*), then the larger cost so far, then the earlier push, and a
    node's predecessor changes only on a strictly smaller cost, so of
    equal-cost paths the one returned reaches each node from the neighbour
    settled first (the edges of a node in order of the node they go to).

    Raises
    ------
    InvalidInputError
        A node that is not the graph's, or a weight that is not a finite
        number >= 0.
    NoPathError
        `dst` cannot be reached from `src`.
    """
    return shortest_paths(g, src, [dst], weight_outage=weight_outage)[0]


def shortest_paths(g: EdgeGraph, src, dsts: Sequence[int], *, weight_outage: float = 0.0) -> list[GraphPath]:
    """:func:`shortest` from `src` to each of `dsts`, from one search (it stops when all are reached).

    Dijkstra, even with coordinates, unless `dsts` holds one entry (A*):
    of equal-cost paths, then, the one returned may differ from
    :func:`shortest`'s.

    Examples
    --------
    >>> g = EdgeGraph.from_edges(3, [0, 1], [1, 2], [5.0, 5.0], [0.0, 5.0])
    >>> [p.nodes.tolist() for p in shortest_paths(g, 0, [2, 1])]
    [[0, 1, 2], [0, 1]]
    """
    s = g.check_node(src, "source")
    targets = np.array([g.check_node(d, "destination") for d in dsts], dtype=np.int64)
    w = check_cost("weight_outage", weight_outage)
    dist, g1, g2, pred = _dijkstra(g, s, targets, g.length_m, g.outage_m, w)
    every = np.arange(g.n_nodes, dtype=np.int64)  # the search's labels are the nodes themselves
    paths = []
    for d in targets:
        if not math.isfinite(dist[d]):
            raise NoPathError(f"no path from node {s} to node {d}: no edges lead from one to the other.")
        nodes = label_path(every, pred, d)
        paths.append(GraphPath(nodes=nodes, length_m=float(g1[d]), outage_m=float(g2[d]), cost=float(dist[d])))
    return paths


def front(g: EdgeGraph, src, dst, *, budget: SearchBudget | None = None) -> list[GraphPath]:
    """One path per point of the exact Pareto front of (length, outage length) from `src` to `dst`, by length.

    BOA* (Hernandez et al., 2023) with exact heuristics: the least length and
    the least outage length to `dst` (Dijkstra backward from it, on the
    reversed graph when not symmetric). Float sums of the same edges in
    another order differ in their last bits, so second costs are compared
    with the slack `BOUND_SLACK` and the front is filtered once more: points
    equal to the slack count as one.

    Raises
    ------
    InvalidInputError
        A node that is not the graph's.
    NoPathError
        `dst` cannot be reached from `src`.
    SearchLimitError
        The search would pass the memory or time of `budget`.
    """
    s, d = g.check_node(src, "source"), g.check_node(dst, "destination")
    h1, h2 = _to_dst(g, s, d)
    search = _GraphFront(g.length_m, g.outage_m, g, s, d, h1, h2)
    _drive([search], budget)  # type: ignore[list-item]
    found = [(float(search.lg1[e]), float(search.lg2[e]), int(e)) for e in search.sols[: search.state[2]]]
    return [
        GraphPath(nodes=label_path(search.lnode, search.lparent, e), length_m=length, outage_m=outage, cost=length)
        for length, outage, e in _nondominated(found)
    ]


def least_outage_within(
    g: EdgeGraph, src, dst, max_length_m: float, *, budget: SearchBudget | None = None
) -> GraphPath:
    """The path of least outage length from `src` to `dst` no longer than `max_length_m`; of equal outage, the shorter.

    Exact: the label search of :func:`front` with the costs' roles swapped
    (labels leave in order of outage, then length) and every label whose
    length plus the least length still to fly passes the budget dropped;
    the first path to reach `dst` has the least outage, and the search goes
    on only over paths of that outage (to `BOUND_SLACK`) for a shorter one.
    Usually far cheaper than the whole front.

    Raises
    ------
    InvalidInputError
        A node that is not the graph's, or a budget that is not a number
        >= 0 (``inf`` is none: the least-outage end of the front).
    NoPathError
        `dst` cannot be reached from `src`.
    InfeasibleConstraintError
        The budget is below the shortest path's length (named).
    SearchLimitError
        The search would pass the memory or time of `budget`.
    """
    s, d = g.check_node(src, "source"), g.check_node(dst, "destination")
    limit = _check_budget(max_length_m)
    h_length, h_outage = _to_dst(g, s, d)
    infeasible = InfeasibleConstraintError(
        f"no path from node {s} to node {d} is {limit:g} m long or shorter: the shortest is {h_length[s]:.6g} m."
    )
    if h_length[s] > limit + BOUND_SLACK:
        raise infeasible
    search = _GraphFront(g.outage_m, g.length_m, g, s, d, h_outage, h_length, bound2=limit, first_only=True)
    _drive([search], budget)  # type: ignore[list-item]
    if search.state[2] == 0:  # only when the budget is the shortest length and sums round past it
        raise infeasible
    e = int(search.sols[search.state[2] - 1])  # the last solution is the shortest of least outage
    length = float(search.lg2[e])
    return GraphPath(
        nodes=label_path(search.lnode, search.lparent, e), length_m=length, outage_m=float(search.lg1[e]), cost=length
    )


_NO_XYZ = np.zeros((0, 3))


def _dijkstra(g: EdgeGraph, src: int, targets: np.ndarray, c1: np.ndarray, c2: np.ndarray, weight2: float):
    n = g.n_nodes
    dist, g1, g2 = np.full(n, np.inf), np.full(n, np.inf), np.full(n, np.inf)
    pred = np.full(n, -1, dtype=np.int64)
    # A* where the graph has coordinates (its lengths bound by their straight lines, checked when built).
    xyz = g.xyz_m if g.xyz_m is not None and c1 is g.length_m else _NO_XYZ
    _graph.dijkstra(g.indptr, g.indices, c1, c2, float(weight2), src, targets, xyz, dist, g1, g2, pred)
    return dist, g1, g2, pred


def _to_dst(g: EdgeGraph, src: int, dst: int) -> tuple[np.ndarray, np.ndarray]:
    """The least length and the least outage length from every node to `dst`; NoPathError if `src` has none."""
    back = g.reverse()
    everything = np.empty(0, dtype=np.int64)
    h_length = _dijkstra(back, dst, everything, back.length_m, back.outage_m, 0.0)[0]
    if not math.isfinite(h_length[src]):
        raise NoPathError(f"no path from node {src} to node {dst}: no edges lead from one to the other.")
    h_outage = _dijkstra(back, dst, everything, back.outage_m, back.length_m, 0.0)[0]
    return h_length, h_outage


class _GraphFront(_FrontSearch):
    """One BOA* on an :class:`EdgeGraph` (`._graph.boa_run`), run in rounds by `._drive` within a budget.

    The first cost (`c1`) orders the labels, the second (`c2`) is compared
    at the nodes; `h1`, `h2` bound what each still costs to `dst`. The
    arrays that grow, and how, are those of the volume's front search.
    """

    def __init__(self, c1, c2, g: EdgeGraph, src, dst, h1, h2, *, bound2=math.inf, first_only=False):
        self.graph = (g.indptr, g.indices, c1, c2)
        self.dst, self.h1, self.bound2, self.first_only = dst, h1, float(bound2), bool(first_only)
        # `._drive` counts the search's `cls` besides its arrays: here the graph's structure and costs.
        self.cls = g.indices
        self.extra_bytes = g.indptr.nbytes + c1.nbytes + c2.nbytes + h1.nbytes
        self.n_moves = int(np.diff(g.indptr).max(initial=0))
        self.g2min = np.full(g.n_nodes, np.inf)
        self.h2 = h2
        cap = 4096
        self.lnode, self.lparent = np.empty(cap, dtype=np.int64), np.empty(cap, dtype=np.int64)
        self.lg1, self.lg2 = np.empty(cap), np.empty(cap)
        self.hk, self.hf, self.hs = np.empty(cap), np.empty(cap), np.empty(cap, dtype=np.int64)
        self.sols = np.empty(64, dtype=np.int64)
        self.lnode[0], self.lparent[0], self.lg1[0], self.lg2[0] = src, -1, 0.0, 0.0
        self.hk[0], self.hf[0], self.hs[0] = float(h1[src]), -float(h2[src]), 0
        self.state = np.array([1, 1, 0, 0], dtype=np.int64)  # labels, heap size, solutions, expanded
        self.stop = np.array([math.inf])
        self.peak_open = 1
        self.status = _graph.PAUSE
        self.done = False

    def used(self) -> int:
        return super().used() + self.extra_bytes

    def chunk(self, max_pops: int = PAUSE_POPS) -> None:
        self.status = _graph.boa_run(
            self.graph, self.dst, self.h1, self.h2, self.bound2, self.first_only, self.g2min,
            (self.lnode, self.lparent, self.lg1, self.lg2), (self.hk, self.hf, self.hs), self.sols, self.state,
            self.stop, max_pops,
        )  # fmt: skip
        self.peak_open = max(self.peak_open, int(self.state[1]))
        self.done = self.status not in (_graph.PAUSE, _graph.GROW)


def _check_budget(max_length_m) -> float:
    """A length budget: a number >= 0, or inf for none (the least outage, then the shortest such path)."""
    try:
        if isinstance(max_length_m, bool | np.bool_):
            raise TypeError
        value = float(max_length_m)
    except (TypeError, ValueError):
        value = math.nan
    if not value >= 0:
        raise InvalidInputError(f"max_length_m must be a number of metres >= 0 (inf: no limit), got {max_length_m!r}.")
    return value


def _integer(value, refusal: str) -> int:
    """`value` as an int (a Python or NumPy integer, not a bool), or raise InvalidInputError: `refusal`, got it."""
    try:
        if isinstance(value, bool | np.bool_):
            raise TypeError
        return operator.index(value)
    except TypeError:
        raise InvalidInputError(f"{refusal}, got {value!r}.") from None


def _count(n) -> int:
    k = _integer(n, "the number of nodes must be an integer")
    if k < 1:
        raise InvalidInputError(f"the number of nodes must be at least 1, got {k}.")
    return int(k)


def _nodes(a: np.ndarray, name: str, n: int) -> np.ndarray:
    """The end `name` of every edge as int64, or raise for a non-integer or out-of-range node."""
    if a.size and not np.issubdtype(a.dtype, np.integer):
        bad = np.flatnonzero(~np.isfinite(a.astype(float)) | (a.astype(float) != np.round(a.astype(float))))
        if not np.issubdtype(a.dtype, np.number) or bad.size:
            i = int(bad[0]) if bad.size else 0
            raise InvalidInputError(f"edge {i} has {name} = {a[i].item()!r}, which is not a node index (an integer).")
    ends = a.astype(np.int64)
    out = np.flatnonzero((ends < 0) | (ends >= n))
    if out.size:
        i = int(out[0])
        raise InvalidInputError(f"edge {i} has {name} = {ends[i]}, not a node of the graph (0 to {n - 1}).")
    return ends


def _coordinates(xyz_m, n: int, a: np.ndarray, b: np.ndarray, length: np.ndarray) -> np.ndarray:
    """`xyz_m` as a read-only (n, 3) array, or raise: not finite, another shape, or an edge shorter than its chord."""
    xyz = np.array(xyz_m, dtype=float)
    if xyz.shape != (n, 3) or not np.isfinite(xyz).all():
        raise InvalidInputError(
            f"xyz_m must hold finite coordinates, one row of 3 a node ({n}, 3), got shape {xyz.shape}."
        )
    # A* takes the straight line as a bound of the length still to fly: no edge may be shorter.
    chord = np.linalg.norm(xyz[a] - xyz[b], axis=1)
    short = np.flatnonzero(length < chord - BOUND_SLACK)
    if short.size:
        i = int(short[0])
        raise InvalidInputError(
            f"edge {i} is {length[i]:.6g} m long, shorter than the {chord[i]:.6g} m between its nodes in xyz_m."
        )
    xyz.setflags(write=False)
    return xyz


def _check_lengths(length: np.ndarray) -> None:
    bad = np.flatnonzero(~(np.isfinite(length) & (length >= 0)))
    if bad.size:
        i = int(bad[0])
        raise InvalidInputError(f"edge {i} has length_m = {length[i].item()!r}, not a finite number >= 0.")


def _check_outage(outage: np.ndarray, length: np.ndarray) -> None:
    # The slack: an outage length computed as the length times a share of 1 may pass it in the last bits.
    bad = np.flatnonzero(~((outage >= 0) & (outage <= length + BOUND_SLACK)))
    if bad.size:
        i = int(bad[0])
        raise InvalidInputError(
            f"edge {i} has outage_m = {outage[i].item()!r}, outside [0, length_m = {length[i].item()!r}]."
        )
