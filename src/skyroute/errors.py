"""Exceptions raised by skyroute.

Every error a user can cause derives from :class:`SkyrouteError`; the CLI
turns each into one sentence and a non-zero exit code.
"""

from __future__ import annotations

__all__ = [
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
