"""The planners' choices and the checks of their options, free of compiled code.

The algorithms and models, alpha, a timeout and a cost are checked here once,
for the planners in :mod:`skyroute.search` and for whatever reads them before
any search runs (a sweep's options, the CLI, the web API), so that those
readers need not load the compiled kernels.
"""

from __future__ import annotations

import math

from .errors import InvalidInputError

__all__ = [
    "ALGORITHMS",
    "MODELS",
    "check_choice",
    "check_cost",
    "check_timeout",
    "check_unbounded_choices",
    "parse_alpha",
]

ALGORITHMS = ("dijkstra", "astar")
MODELS = ("additive", "paper")


def parse_alpha(alpha) -> float:
    """Return `alpha` as a float in ``[1, inf]``; accepts "inf" and "infinity".

    Raises
    ------
    InvalidInputError
        If alpha is not a number, is NaN, or is below 1.

    Examples
    --------
    >>> parse_alpha("inf"), parse_alpha(1.3)
    (inf, 1.3)
    """
    if isinstance(alpha, str):
        text = alpha.strip().lower()
        if text in ("inf", "infinity", "+inf"):
            return math.inf
        try:
            value = float(text)
        except ValueError:
            raise InvalidInputError(f"alpha must be a number >= 1 or 'inf', got {alpha!r}.") from None
    elif isinstance(alpha, bool):
        raise InvalidInputError(f"alpha must be a number >= 1 or 'inf', got {alpha!r}.")
    else:
        try:
            value = float(alpha)
        except (TypeError, ValueError):
            raise InvalidInputError(f"alpha must be a number >= 1 or 'inf', got {alpha!r}.") from None
    if math.isnan(value):
        raise InvalidInputError("alpha must be a number >= 1 or 'inf', got NaN.")
    if value < 1.0:
        raise InvalidInputError(f"alpha must be at least 1 (1 = shortest path), got {value:g}.")
    return value


def check_choice(value: str, allowed: tuple[str, ...], what: str) -> str:
    """`value` when it is one of `allowed`, or raise naming `what` and the choices."""
    if value not in allowed:
        raise InvalidInputError(f"unknown {what} {value!r}; choose one of {', '.join(allowed)}.")
    return value


def check_timeout(timeout_s) -> float:
    """Return `timeout_s` as a positive number of seconds, or raise."""
    try:
        value = float(timeout_s)
    except (TypeError, ValueError):
        raise InvalidInputError(f"the timeout must be a number of seconds, got {timeout_s!r}.") from None
    if not value > 0:
        raise InvalidInputError(f"the timeout must be a positive number of seconds, got {timeout_s!r}.")
    return value


def check_cost(name: str, value) -> float:
    """A cost per metre or per handover: a finite number >= 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a number, got {value!r}.") from None
    if not (math.isfinite(v) and v >= 0):
        raise InvalidInputError(f"{name} must be a finite number >= 0, got {value!r}.")
    return v


def check_unbounded_choices(bound: str | None, **choices: tuple[object, object]) -> None:
    """Refuse, with an outage bound named `bound`, a grid search's choice given other than its default.

    `choices` maps each choice's name to ``(value, default)``. The shortest
    flight within a bound is found by a label search, which has no algorithm
    or model to choose; a choice that would not be used is refused by name.

    Examples
    --------
    >>> check_unbounded_choices("max_qod", model=("additive", "additive"))
    >>> check_unbounded_choices("max_qod", model=("paper", "additive"))
    Traceback (most recent call last):
    ...
    skyroute.errors.InvalidInputError: model chooses the search of a plan at a fixed alpha; with max_qod the flight is the shortest within the bound, found by its label search.
    """  # noqa: E501
    if bound is None:
        return
    for name, (value, default) in choices.items():
        if value != default:
            raise InvalidInputError(
                f"{name} chooses the search of a plan at a fixed alpha; with {bound} the flight is the shortest "
                "within the bound, found by its label search."
            )
