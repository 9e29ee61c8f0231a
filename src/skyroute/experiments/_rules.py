"""How the experiments hand `FlightRules` to the planners: this one place, until the planners take the object."""

from __future__ import annotations

from ..rules import FlightRules

__all__ = ["rule_keywords"]


def rule_keywords(rules: FlightRules) -> dict:
    """The rules of `rules` that differ from their defaults, as the planners' keyword arguments.

    Only what differs is passed, so a search that does not take a rule
    (:func:`skyroute.pareto` has no `neighbours`) still takes the defaults.

    Examples
    --------
    >>> rule_keywords(FlightRules(neighbours=4, corner_cutting=False))
    {'corner_cutting': False, 'neighbours': 4}
    >>> rule_keywords(FlightRules())
    {}
    """
    return {name: getattr(rules, name) for name in rules.changed()}
