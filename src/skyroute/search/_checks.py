"""The searches' own input checks and refusals: the move sets of a grid, an endpoint in impassable outage."""

from __future__ import annotations

from ..errors import InvalidInputError, NoPathError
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
