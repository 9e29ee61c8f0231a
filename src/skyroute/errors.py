"""Exceptions raised by skyroute.

Every error a user can cause derives from :class:`SkyrouteError`; the CLI
turns each into one sentence and a non-zero exit code.
"""

from __future__ import annotations

__all__ = [
    "shown",
    "SkyrouteError",
    "InvalidMapError",
    "InvalidInputError",
    "NoPathError",
    "InfeasibleConstraintError",
    "ScenarioError",
    "Interrupted",
    "SearchLimitError",
    "MissingExtraError",
]


class SkyrouteError(Exception):
    """Base class of every error skyroute raises on bad input."""


class InvalidMapError(SkyrouteError):
    """A quality map (array or file) cannot be used as given."""


class InvalidInputError(SkyrouteError, ValueError):
    """An argument is out of its allowed range (a cell, alpha, a speed...)."""


class NoPathError(SkyrouteError):
    """No path joins source and destination under the given model."""


class InfeasibleConstraintError(NoPathError):
    """A bound on outage cannot be met by any path."""


class ScenarioError(SkyrouteError):
    """A radio scenario (TOML file or object) is invalid."""


class SearchLimitError(SkyrouteError):
    """A search reached its memory budget or its deadline; the message says where it stopped."""


class Interrupted(SkyrouteError):
    """The user stopped a command (Ctrl-C); the message says what was kept."""


class MissingExtraError(SkyrouteError):
    """A feature needs an optional dependency that is not installed; the message names the extra."""


def extra_module(name: str, extra: str, needs: str):
    """The module `name` of the optional dependencies `extra`, or `MissingExtraError` saying how to install it.

    `needs` opens the sentence: ``extra_module("rasterio", "geo", "GeoTIFF maps need")`` raises "GeoTIFF maps
    need rasterio, which is not installed: pip install 'skyroute[geo]'." where rasterio is missing.
    """
    import importlib

    try:
        return importlib.import_module(name)
    except ImportError:
        raise MissingExtraError(
            f"{needs} {name.split('.')[0]}, which is not installed: pip install 'skyroute[{extra}]'."
        ) from None


def shown(value, limit: int = 60) -> str:
    """`value` as a message shows it: its repr on one line, cut to `limit` characters.

    A value read from a damaged file may be a long array, whose repr spans lines; an error stays
    one sentence.

    Examples
    --------
    >>> import numpy as np
    >>> shown(np.arange(100.0))
    'array([ 0., 1., 2., ..., 97., 98., 99.])'
    >>> shown("x" * 100, limit=10)
    "'xxxxxx..."
    """
    import numpy as np

    text = (
        np.array2string(value, separator=", ", threshold=6, max_line_width=10**6)
        if isinstance(value, np.ndarray)
        else repr(value)
    )
    if isinstance(value, np.ndarray):
        text = f"array({text})"
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 3] + "..."
