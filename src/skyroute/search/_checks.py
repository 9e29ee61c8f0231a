"""The searches' own input checks and refusals: the move sets, an endpoint in impassable outage or a blocked cell."""

from __future__ import annotations

from ..errors import InvalidInputError, NoPathError
from ..obstacles import Obstacles
from ..rules import NEIGHBOURS


def check_neighbours(neighbours) -> int:
    """`neighbours` as 4 or 8, or raise."""
    if neighbours not in NEIGHBOURS or isinstance(neighbours, bool):
        raise InvalidInputError(f"neighbours must be 8 or 4, got {neighbours!r}.")
    return int(neighbours)


def outage_endpoint(name: str, cell) -> NoPathError:
    """The sentence for an endpoint in outage when alpha = inf makes outage impassable."""
    return NoPathError(
        f"the {name} {tuple(int(v) for v in cell)} is in outage, and alpha = inf forbids entering outage cells."
    )


def blocked_endpoint(name: str, cell, obstacles: Obstacles) -> InvalidInputError:
    """The sentence for an endpoint in a blocked cell, naming what blocks it."""
    at = tuple(int(v) for v in cell)
    return InvalidInputError(f"the {name} {at} lies in {_and(obstacles.labels_at(at))}, which no flight may enter.")


def check_endpoints_free(obstacles: Obstacles | None, **cells) -> None:
    """Raise `blocked_endpoint` for the first of `cells` (name=cell) that is blocked."""
    if obstacles is None:
        return
    for name, cell in cells.items():
        if obstacles.mask[tuple(int(v) for v in cell)]:
            raise blocked_endpoint(name, cell, obstacles)


def cut_off(src, dst, obstacles: Obstacles | None, reached, also: tuple[str, ...] = ()) -> NoPathError | None:
    """The NoPathError for blocked cells that close off the source, or None when none border what it reached.

    `reached` is a boolean array of the grid's shape: the cells the search
    reached from `src`; `also` names other walls that border it ("the
    ceiling"). Every obstacle with a cell next to `reached` is named.
    """
    labels = [ob.label for ob in obstacles.bordering(reached)] if obstacles is not None else []
    labels += list(also)
    if not labels:
        return None
    s, d = tuple(int(v) for v in src), tuple(int(v) for v in dst)
    # Passive, so that the verb agrees with "the no-fly zone 'a'" and "buildings" alike.
    return NoPathError(f"no path from {s} to {d}: every cell reachable from {s} is closed off by {_and(labels)}.")


def _and(labels: list[str]) -> str:
    return labels[0] if len(labels) == 1 else ", ".join(labels[:-1]) + " and " + labels[-1]
