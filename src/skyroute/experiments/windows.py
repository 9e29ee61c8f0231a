"""Where the paper's focus area could lie: pairs like the paper's, searched window by window.

The paper gives neither its focus area's position in the network nor its
source-destination cells. A pair is *like the paper's* when its alpha = 1
length is within `LENGTH_TOLERANCE` of the paper's, its shortest path crosses
holes, and an outage-free path joins it. Among such pairs, the one whose
shortest-path QOR (modified Dijkstra) and detour lengthening come nearest the
paper's is taken; those two numbers are therefore selection criteria.

The search is exact where it decides and cheap where it ranks:

- a window is skipped when no served region in it spans the pair's length
  (the octile extent of a region's bounding box bounds every served path in it);
- detour lengths come from one ``scipy.sparse.csgraph`` Dijkstra per sampled
  source over the served cells (the alpha = inf path length, exactly);
- candidates are ranked with the outage share along the straight segment as a
  stand-in for the QOR, and the best few are planned with the paper's modified
  Dijkstra for their true QOR.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import find_objects, label
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from ..planning import plan
from ..qmap import QualityMap
from . import paper_values as paper
from .sweep import Pair

__all__ = [
    "LENGTH_TOLERANCE",
    "PairNote",
    "ServedRegions",
    "Window",
    "choose_pair",
    "search_windows",
    "served_regions",
]

#: Pairs' alpha = 1 length must match the paper's within this fraction (near enough to call a pair the paper's).
LENGTH_TOLERANCE = 0.02

# Sources sampled per window and pair, candidates planned for their true QOR, and the
# sample spacing along a straight segment (in cells) for the QOR stand-in.
_SOURCES = 40
_PLANNED = 12
_SEGMENT_STEP_CELLS = 0.5
_EIGHT = np.ones((3, 3), dtype=bool)


@dataclass(frozen=True)
class PairNote:
    """How a pair was chosen: candidates checked, the score, and the chosen numbers."""

    candidates: int
    score: float
    shortest_m: float
    qor_pct: float
    detour_pct: float


@dataclass(frozen=True)
class ServedRegions:
    """The 8-connected served regions of a map: how many, and the largest's size and octile extent."""

    count: int
    largest_cells: int
    largest_extent_m: float


@dataclass(frozen=True)
class Window:
    """A focus-area window that holds pairs like the paper's.

    `i`, `j` are the window's first cell in the searched map, `score` the sum
    of its pairs' scores (percentage points of QOR plus of detour lengthening).
    """

    i: int
    j: int
    origin_m: tuple[float, float]
    outage_share: float
    score: float
    pairs: list[tuple[Pair, PairNote]]


def _octile_m(res: float, di, dj):
    lo = np.minimum(np.abs(di), np.abs(dj))
    hi = np.maximum(np.abs(di), np.abs(dj))
    return res * (hi + (math.sqrt(2.0) - 1.0) * lo)


def served_regions(qm: QualityMap) -> ServedRegions:
    """Count the served regions and measure the largest by cells and by octile extent (metres)."""
    labels, n = label(~qm.outage, structure=_EIGHT)
    if n == 0:
        return ServedRegions(0, 0, 0.0)
    sizes = np.bincount(labels.ravel())[1:]
    extents = [
        float(_octile_m(qm.resolution_m, sl[0].stop - sl[0].start - 1, sl[1].stop - sl[1].start - 1))
        for sl in find_objects(labels)
    ]
    return ServedRegions(int(n), int(sizes.max()), max(extents))


def _served_graph(outage: np.ndarray, res: float):
    """The alpha = inf graph: served cells, 8 moves, corner cutting allowed (the default rule)."""
    n, m = outage.shape
    ids = np.arange(n * m).reshape(n, m)
    rows, cols, weights = [], [], []
    for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
        j0, j1 = max(0, -dj), m - max(0, dj)
        u = ids[0 : n - di, j0:j1].ravel()
        v = ids[di:n, j0 + dj : j1 + dj].ravel()
        ok = ~outage.ravel()[u] & ~outage.ravel()[v]
        step = res * (math.sqrt(2.0) if di and dj else 1.0)
        rows += [u[ok], v[ok]]
        cols += [v[ok], u[ok]]
        weights += [np.full(2 * int(ok.sum()), step)]
    data = np.concatenate(weights) if weights else np.zeros(0)
    return coo_matrix((data, (np.concatenate(rows), np.concatenate(cols))), shape=(n * m, n * m)).tocsr()


def _segment_outage(outage: np.ndarray, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """Share of outage along the straight segments from `src` (2,) to each of `dst` (K, 2), 0 to 1."""
    span = np.abs(dst - src).max(axis=1)
    samples = max(2, int(span.max() / _SEGMENT_STEP_CELLS) + 1)
    t = np.linspace(0.0, 1.0, samples)
    pts = np.rint(src[None, None, :] + t[None, :, None] * (dst - src)[:, None, :]).astype(np.int64)
    return outage[pts[..., 0], pts[..., 1]].mean(axis=1)


def choose_pair(
    qm: QualityMap, name: str, rng: np.random.Generator, exclude: set[tuple[int, int]]
) -> tuple[Pair, PairNote] | None:
    """The pair on `qm` most like the paper's `name`, or None when no pair qualifies."""
    target = paper.PAIRS[name]
    res = qm.resolution_m
    lo_m = (1 - LENGTH_TOLERANCE) * target.shortest_m
    hi_m = (1 + LENGTH_TOLERANCE) * target.shortest_m
    labels, _ = label(~qm.outage, structure=_EIGHT)
    big = [
        k + 1
        for k, sl in enumerate(find_objects(labels))
        if _octile_m(res, sl[0].stop - sl[0].start - 1, sl[1].stop - sl[1].start - 1) >= lo_m
    ]
    if not big:
        return None
    cells = np.argwhere(np.isin(labels, big))
    sources = cells[rng.permutation(len(cells))[:_SOURCES]]
    graph = _served_graph(qm.outage, res)
    m = qm.shape[1]
    dist = dijkstra(graph, directed=False, indices=sources[:, 0] * m + sources[:, 1])
    served = np.argwhere(~qm.outage)
    found = []
    for k, src in enumerate(sources):
        octile = _octile_m(res, served[:, 0] - src[0], served[:, 1] - src[1])
        detour_m = dist[k, served[:, 0] * m + served[:, 1]]
        ok = (octile >= lo_m) & (octile <= hi_m) & np.isfinite(detour_m)
        if not ok.any():
            continue
        dst = served[ok]
        detour_pct = 100.0 * (detour_m[ok] / octile[ok] - 1.0)
        proxy = 100.0 * _segment_outage(qm.outage, src, dst)
        rough = np.abs(proxy - target.qor_shortest_pct["dijkstra"]) + np.abs(detour_pct - target.detour_pct)
        found += [
            (float(r), (int(src[0]), int(src[1])), (int(d[0]), int(d[1])), float(p))
            for r, d, p in zip(rough, dst, detour_pct, strict=True)
        ]
    found = [f for f in found if f[1] not in exclude and f[2] not in exclude]
    if not found:
        return None
    found.sort()
    best: tuple[float, Pair, PairNote] | None = None
    for _, a, b, detour_pct in found[:_PLANNED]:
        shortest = plan(qm, a, b, alpha=1.0, algorithm="dijkstra", model="paper")
        if shortest.qor_pct == 0:
            continue
        score = abs(shortest.qor_pct - target.qor_shortest_pct["dijkstra"]) + abs(detour_pct - target.detour_pct)
        if best is None or score < best[0]:
            note = PairNote(len(found), score, shortest.length_m, shortest.qor_pct, detour_pct)
            best = (score, Pair(name, a, b), note)
    return None if best is None else (best[1], best[2])


def search_windows(big: QualityMap, cells: tuple[int, int], stride_cells: int, seed: int) -> tuple[list[Window], int]:
    """The windows of `cells` on `big` (every `stride_cells`, edges included) that hold both pairs, best first.

    Returns them with the number of windows searched. Each window draws its own
    seeded samples, so that its result does not depend on the others.
    """
    n, m = cells
    if big.shape[0] < n or big.shape[1] < m:
        raise ValueError(f"the searched map {big.shape} is smaller than the window {cells}")
    starts_i = sorted({*range(0, big.shape[0] - n + 1, stride_cells), big.shape[0] - n})
    starts_j = sorted({*range(0, big.shape[1] - m + 1, stride_cells), big.shape[1] - m})
    windows = []
    for i in starts_i:
        for j in starts_j:
            origin = (big.origin_m[0] + i * big.resolution_m, big.origin_m[1] + j * big.resolution_m)
            qm = QualityMap.from_outage(big.outage[i : i + n, j : j + m], big.resolution_m, origin)
            rng = np.random.default_rng([seed, i, j])
            chosen: list[tuple[Pair, PairNote]] = []
            used: set[tuple[int, int]] = set()
            for name in paper.PAIRS:
                pick = choose_pair(qm, name, rng, used)
                if pick is None:
                    break
                chosen.append(pick)
                used |= {pick[0].source, pick[0].destination}
            if len(chosen) == len(paper.PAIRS):
                score = sum(note.score for _, note in chosen)
                windows.append(Window(i, j, origin, qm.outage_share, score, chosen))
    windows.sort(key=lambda w: (w.score, w.i, w.j))
    return windows, len(starts_i) * len(starts_j)
