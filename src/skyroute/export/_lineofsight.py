"""Compiled line of sight over the grid, for smoothing a path (see `.waypoints`)."""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def segment_clear(blocked, x0, y0, x1, y1):
    """True if the segment from (x0, y0) to (x1, y1), in cell units, touches no blocked cell.

    Cell ``(i, j)`` is the square ``[i, i + 1) x [j, j + 1)``. Every cell that
    the closed segment meets counts, a corner or an edge touched included
    (a supercover), so that a segment passing exactly between two blocked
    cells is refused. Cells outside the grid count as blocked.
    """
    n, m = blocked.shape
    dx = x1 - x0
    dy = y1 - y0
    steps = int(math.ceil(2.0 * max(abs(dx), abs(dy)))) + 1
    # Walk the segment in pieces shorter than half a cell; each piece's bounding box holds
    # every cell the piece meets, so testing the boxes (with touching edges) covers the segment.
    for s in range(steps):
        ta = s / steps
        tb = (s + 1) / steps
        xa, ya = x0 + ta * dx, y0 + ta * dy
        xb, yb = x0 + tb * dx, y0 + tb * dy
        lo_x, hi_x = min(xa, xb), max(xa, xb)
        lo_y, hi_y = min(ya, yb), max(ya, yb)
        i0 = int(math.floor(lo_x))
        i1 = int(math.floor(hi_x))
        j0 = int(math.floor(lo_y))
        j1 = int(math.floor(hi_y))
        # A coordinate on a cell edge touches the cell below it too.
        if lo_x == i0:
            i0 -= 1
        if lo_y == j0:
            j0 -= 1
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                if not _meets(i, j, xa, ya, xb, yb):
                    continue
                if i < 0 or j < 0 or i >= n or j >= m or blocked[i, j]:
                    return False
    return True


@njit(cache=True)
def _meets(i, j, xa, ya, xb, yb):
    """True if the closed segment (xa, ya)-(xb, yb) meets the closed square of cell (i, j)."""
    # Liang-Barsky clipping of the segment against [i, i + 1] x [j, j + 1].
    t0, t1 = 0.0, 1.0
    dx, dy = xb - xa, yb - ya
    for p, q in ((-dx, xa - i), (dx, i + 1 - xa), (-dy, ya - j), (dy, j + 1 - ya)):
        if p == 0.0:
            if q < 0.0:
                return False
        else:
            r = q / p
            if p < 0.0:
                if r > t1:
                    return False
                t0 = max(t0, r)
            else:
                if r < t0:
                    return False
                t1 = min(t1, r)
    return t0 <= t1
