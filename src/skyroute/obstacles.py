"""Blocked cells: where no flight may go, whatever the radio says (no-fly zones, buildings, given cells).

A blocked cell is not an outage cell. An outage cell may be crossed at a
price (alpha); a blocked cell is never entered, and no move passes through
one (``docs/airspace.md``: a move is refused when any cell of the
axis-aligned box spanned by its two end cells is blocked).

A grid keeps its blocked cells as :class:`Obstacles`: the union mask that
the searches read, and each :class:`Obstacle` that made it (its name, its
kind and its cells inside a bounding box) so that a refusal can name the
zone an endpoint lies in, or the zones that cut a source off.

Examples
--------
>>> import numpy as np
>>> mask = np.zeros((4, 5), bool)
>>> mask[1:3, 2] = True
>>> obs = Obstacles.from_mask(mask, name="wall")
>>> obs
Obstacles(4 x 5, 2 cells blocked by 1: 'wall')
>>> obs.names_at((2, 2)), obs.names_at((0, 0))
(['wall'], [])
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .errors import InvalidMapError

__all__ = ["KINDS", "Obstacle", "Obstacles", "with_obstacles"]

#: What an obstacle is, and how a sentence names it.
KINDS: dict[str, str] = {
    "zone": "the no-fly zone {name!r}",
    "building": "{name}",
    "cells": "the blocked cells {name!r}",
}


@dataclass(frozen=True, eq=False)
class Obstacle:
    """One reason cells are blocked: a named zone, the buildings, or cells given as a mask.

    Attributes
    ----------
    name : str
        What a message calls it ("helipad", "buildings").
    kind : str
        One of :data:`KINDS`.
    start : tuple of int
        Index of the first cell of its bounding box (``(i, j)`` or ``(i, j, k)``).
    cells : ndarray of bool
        The cells it blocks inside that box.
    info : dict
        JSON-ready facts kept with it: limits (``lower_m``, ``upper_m``), a
        reason, its geometry in WGS 84 (``geometry``, GeoJSON) where it has one.
    """

    name: str
    kind: str
    start: tuple[int, ...]
    cells: np.ndarray
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise InvalidMapError(f"an obstacle's kind must be one of {', '.join(KINDS)}, got {self.kind!r}.")
        if self.cells.dtype != bool or self.cells.ndim != len(self.start):
            raise InvalidMapError("an obstacle's cells must be a boolean box of as many axes as its start index.")

    @property
    def label(self) -> str:
        """How a sentence names it: "the no-fly zone 'helipad'", "buildings"."""
        return KINDS[self.kind].format(name=self.name)

    @property
    def n_cells(self) -> int:
        return int(self.cells.sum())

    def box(self) -> tuple[slice, ...]:
        """The slices of the grid that its `cells` cover."""
        return tuple(slice(s, s + n) for s, n in zip(self.start, self.cells.shape, strict=True))

    def mask(self, shape: tuple[int, ...]) -> np.ndarray:
        """Its cells as a full boolean array of the grid's `shape`."""
        out = np.zeros(shape, dtype=bool)
        out[self.box()] = self.cells
        return out

    def __repr__(self) -> str:
        return f"Obstacle({self.name!r}, {self.kind}, {self.n_cells} cells)"

    @classmethod
    def from_mask(cls, mask, name: str, kind: str = "cells", info: dict | None = None) -> Obstacle:
        """The obstacle of the True cells of `mask`, cropped to their bounding box."""
        m = np.asarray(mask, dtype=bool)
        hits = np.argwhere(m)
        if hits.size == 0:
            return cls(name, kind, (0,) * m.ndim, np.zeros((0,) * m.ndim, dtype=bool), dict(info or {}))
        lo, hi = hits.min(axis=0), hits.max(axis=0) + 1
        box = tuple(slice(int(a), int(b)) for a, b in zip(lo, hi, strict=True))
        return cls(name, kind, tuple(int(a) for a in lo), m[box].copy(), dict(info or {}))


@dataclass(frozen=True, eq=False)
class Obstacles:
    """The blocked cells of a grid and the obstacles that block them.

    Attributes
    ----------
    shape : tuple of int
        The grid's shape, ``(N, M)`` or ``(N, M, K)``.
    items : tuple of Obstacle
        Each obstacle, in the order added.
    mask : ndarray of bool
        Their union: True where no flight may go.
    """

    shape: tuple[int, ...]
    items: tuple[Obstacle, ...]
    mask: np.ndarray

    @classmethod
    def of(cls, shape, items) -> Obstacles:
        """The obstacles `items` on a grid of `shape`; raise if one lies outside it."""
        shape = tuple(int(s) for s in shape)
        mask = np.zeros(shape, dtype=bool)
        for ob in items:
            if len(ob.start) != len(shape) or any(
                s < 0 or s + n > size for s, n, size in zip(ob.start, ob.cells.shape, shape, strict=True)
            ):
                raise InvalidMapError(f"the obstacle {ob.name!r} lies outside the grid of shape {shape}.")
            mask[ob.box()] |= ob.cells
        return cls(shape, tuple(items), mask)

    @classmethod
    def from_mask(cls, mask, name: str = "blocked cells", kind: str = "cells", info: dict | None = None) -> Obstacles:
        """One obstacle: the True cells of a boolean `mask` of the grid's shape."""
        m = np.asarray(mask)
        if m.dtype != bool:
            raise InvalidMapError(f"a blocked mask must be boolean, got {m.dtype}.")
        return cls.of(m.shape, [Obstacle.from_mask(m, name, kind, info)])

    def added(self, other) -> Obstacles:
        """These and `other` (an :class:`Obstacle`, :class:`Obstacles` or a boolean mask) together."""
        if isinstance(other, Obstacles):
            new = other.items
        elif isinstance(other, Obstacle):
            new = (other,)
        else:
            new = Obstacles.from_mask(other).items
        return Obstacles.of(self.shape, self.items + tuple(new))

    @property
    def n_blocked(self) -> int:
        return int(self.mask.sum())

    def names_at(self, cell) -> list[str]:
        """The names of the obstacles that block `cell`."""
        idx = tuple(int(c) for c in cell)
        return [ob.name for ob in self.items if self._holds(ob, idx)]

    def labels_at(self, cell) -> list[str]:
        """How a sentence names each obstacle that blocks `cell` ("the no-fly zone 'helipad'")."""
        idx = tuple(int(c) for c in cell)
        return [ob.label for ob in self.items if self._holds(ob, idx)]

    def bordering(self, region) -> list[Obstacle]:
        """The obstacles with a blocked cell next to `region` (a boolean array of the grid's shape).

        Next to: one step away along every axis at once or fewer (8 neighbours
        in 2-D, 26 in 3-D), which is every move a search could have tried.
        """
        from scipy.ndimage import binary_dilation

        r = np.asarray(region, dtype=bool)
        ring = binary_dilation(r, structure=np.ones((3,) * r.ndim, dtype=bool)) & ~r
        return [ob for ob in self.items if (ring[ob.box()] & ob.cells).any()]

    @staticmethod
    def _holds(ob: Obstacle, idx: tuple[int, ...]) -> bool:
        rel = tuple(i - s for i, s in zip(idx, ob.start, strict=True))
        return all(0 <= r < n for r, n in zip(rel, ob.cells.shape, strict=True)) and bool(ob.cells[rel])

    def layer(self, k: int) -> Obstacles:
        """Layer `k` of a volume's obstacles, as a map's (those that block none of it left out)."""
        items = []
        for ob in self.items:
            rel = k - ob.start[2]
            if 0 <= rel < ob.cells.shape[2] and ob.cells[:, :, rel].any():
                items.append(Obstacle(ob.name, ob.kind, ob.start[:2], ob.cells[:, :, rel].copy(), ob.info))
        return Obstacles.of(self.shape[:2], items)

    def lifted(self, n_layers: int = 1) -> Obstacles:
        """A map's obstacles on every one of `n_layers` layers of a volume."""
        items = [
            Obstacle(ob.name, ob.kind, (*ob.start, 0), np.repeat(ob.cells[:, :, None], n_layers, axis=2), ob.info)
            for ob in self.items
        ]
        return Obstacles.of((*self.shape, n_layers), items)

    def __repr__(self) -> str:
        dims = " x ".join(str(s) for s in self.shape)
        names = ", ".join(repr(ob.name) for ob in self.items[:3]) + (", ..." if len(self.items) > 3 else "")
        return f"Obstacles({dims}, {self.n_blocked} cells blocked by {len(self.items)}: {names})"

    # -- .npz ---------------------------------------------------------------
    def npz_arrays(self) -> dict[str, Any]:
        """The ``.npz`` arrays that keep them: the mask, each obstacle's facts, and their boxes' cells."""
        heads = [
            {"name": ob.name, "kind": ob.kind, "start": list(ob.start), "box": list(ob.cells.shape), "info": ob.info}
            for ob in self.items
        ]
        cells = np.concatenate([ob.cells.ravel() for ob in self.items]) if self.items else np.zeros(0, bool)
        return {
            "blocked": self.mask,
            "blocked_items": np.array(json.dumps(heads, default=str)),
            "blocked_cells": cells,
        }

    @classmethod
    def from_npz(cls, data, shape) -> Obstacles | None:
        """The obstacles an open ``.npz`` `data` keeps (None if it keeps none); raise if they do not fit `shape`."""
        if "blocked" not in data.files:
            return None
        mask = np.asarray(data["blocked"], dtype=bool)
        if mask.shape != tuple(shape):
            raise InvalidMapError(f"its blocked layer has shape {mask.shape}, the grid {tuple(shape)}.")
        if "blocked_items" not in data.files:
            return cls.from_mask(mask)
        try:
            heads = json.loads(str(data["blocked_items"]))
            flat = np.asarray(data["blocked_cells"], dtype=bool)
            items, at = [], 0
            for h in heads:
                size = int(np.prod(h["box"]))
                cells = flat[at : at + size].reshape(h["box"])
                at += size
                items.append(
                    Obstacle(str(h["name"]), str(h["kind"]), tuple(int(s) for s in h["start"]), cells, h["info"])
                )
        except (KeyError, TypeError, ValueError):
            raise InvalidMapError("its blocked layer's obstacles are damaged.") from None
        out = cls.of(shape, items)
        if not np.array_equal(out.mask, mask):
            raise InvalidMapError("its blocked layer does not match the obstacles kept with it.")
        return out


def with_obstacles(current: Obstacles | None, shape, blocked, name: str = "blocked cells", kind: str = "cells"):
    """`current` (or none) with `blocked` added: a boolean mask of `shape`, an Obstacle or Obstacles; None stays."""
    if blocked is None:
        return current
    base = current if current is not None else Obstacles.of(shape, [])
    if isinstance(blocked, Obstacles | Obstacle):
        return base.added(blocked)
    m = np.asarray(blocked)
    if m.dtype != bool or m.shape != tuple(shape):
        raise InvalidMapError(f"a blocked mask must be a boolean array of the grid's shape {tuple(shape)}.")
    return base.added(Obstacles.from_mask(m, name, kind))
