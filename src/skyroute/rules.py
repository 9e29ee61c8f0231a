"""How a flight may move and what it pays besides length (`FlightRules`), and the bounds on it (`Bounds`).

Both are frozen and checked once, in their constructors: the searches below
them only search. Each rule and each bound is declared once, in `RULES` and
`BOUNDS`, with the map kinds and the searches that honour it; a planner asks
:meth:`FlightRules.check_for` before it runs, so a rule that a search cannot
honour is refused by name instead of being dropped.

The map kinds are ``"map"`` (a 2-D :class:`~skyroute.QualityMap`) and
``"volume"`` (a :class:`~skyroute.QualityVolume`); the searches are
``"plan"`` (one path at a fixed alpha, :func:`skyroute.plan`), ``"bounded"``
(the shortest path within `Bounds`), ``"pareto"`` (the exact front) and
``"field"`` (a distance field, :func:`skyroute.distance_field`).

`min_altitude_m` and `max_altitude_m` are the flight's floor and ceiling, in
metres above the ground (the altitudes of a volume's layers); a preset
(`PRESETS`) is a named set of rules that a regulation fixes, such as
:meth:`FlightRules.open_category`. `ROOF_CLEARANCE_M` and `WALL_CLEARANCE_M`
are the clearances a flight keeps from buildings unless told otherwise
(``docs/airspace.md``).

Adding a cost term: a field here, a line in `RULES`, its use in the kernels
and its share in the metrics; nothing between them lists the rules.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

from ._checks import check_cost
from .errors import InvalidInputError

__all__ = [
    "BOUNDS",
    "KINDS",
    "PRESETS",
    "ROOF_CLEARANCE_M",
    "RULES",
    "SEARCHES",
    "WALL_CLEARANCE_M",
    "Bound",
    "Bounds",
    "FlightRules",
    "Preset",
    "Rule",
    "fold",
]

KINDS = ("map", "volume")
SEARCHES = ("plan", "bounded", "pareto", "field")
NEIGHBOURS = (8, 4)
VERTICAL = ("any", "column")
#: The clearance a flight keeps above a building's roof, m, unless told otherwise (docs/airspace.md).
ROOF_CLEARANCE_M = 3.0
#: The clearance a flight keeps out from a building's walls, m, unless told otherwise (docs/airspace.md).
WALL_CLEARANCE_M = 5.0


@dataclass(frozen=True)
class Rule:
    """One rule of movement: its name (a field of `FlightRules`), what it means, and who honours it."""

    name: str
    help: str
    kinds: tuple[str, ...]
    searches: tuple[str, ...]


# Who honours what. A search not listed refuses a rule that differs from its default.
RULES: tuple[Rule, ...] = (
    Rule(
        "corner_cutting",
        "allow a diagonal step between two cells that alpha = inf makes impassable (the paper's rule; without "
        "it, MovingAI's, no diagonal step next to any of them); no diagonal passes beside a blocked cell either "
        "way",
        KINDS,
        SEARCHES,
    ),
    Rule("neighbours", "in-layer moves: 8 (king's moves) or 4 (straight moves only)", KINDS, ("plan", "field")),
    Rule(
        "vertical",
        "on a volume: 'any' (26 moves) or 'column' (straight climbs and descents only)",
        ("volume",),
        ("plan", "bounded", "pareto", "field"),
    ),  # fmt: skip
    Rule(
        "min_altitude_m",
        "the floor: the lowest altitude a flight may use, m above the ground (the layers below are closed)",
        ("volume",),
        ("plan", "bounded", "pareto", "field"),
    ),
    Rule(
        "max_altitude_m",
        "the ceiling: the highest altitude a flight may use, m above the ground (the layers above are closed)",
        ("volume",),
        ("plan", "bounded", "pareto", "field"),
    ),
    Rule("climb_cost", "metres of cost per metre climbed", ("volume",), ("plan", "field")),
    Rule("descent_cost", "metres of cost per metre descended", ("volume",), ("plan", "field")),
    Rule("handover_cost", "metres of cost per change of serving cell (needs serving cells)", KINDS, ("plan", "field")),
)


@dataclass(frozen=True)
class FlightRules:
    """How a flight may move and what it pays besides its length; checked once, here.

    Parameters
    ----------
    corner_cutting : bool
        Allow a diagonal step between two cells that alpha = inf makes
        impassable (default True). No diagonal passes beside a blocked cell
        either way (``docs/airspace.md``).
    neighbours : {8, 4}
        The in-layer moves.
    vertical : {"any", "column"}
        On a volume: the 26 moves, or straight climbs and descents only.
    min_altitude_m, max_altitude_m : float or None
        On a volume: the floor and the ceiling of the flight, m above the
        ground; the layers below the floor and above the ceiling are closed
        to it. None: no floor, no ceiling.
    climb_cost, descent_cost : float
        On a volume: metres of cost per metre climbed or descended, >= 0.
    handover_cost : float
        Metres of cost per change of serving cell, >= 0.

    Examples
    --------
    >>> FlightRules(neighbours=4)
    FlightRules(neighbours=4)
    >>> FlightRules.open_category()
    FlightRules(max_altitude_m=120.0)
    >>> FlightRules(climb_cost=2).check_for("map", "plan")
    Traceback (most recent call last):
    ...
    skyroute.errors.InvalidInputError: climb_cost applies to a volume, not to a map.
    """

    corner_cutting: bool = True
    neighbours: int = 8
    vertical: str = "any"
    min_altitude_m: float | None = None
    max_altitude_m: float | None = None
    climb_cost: float = 0.0
    descent_cost: float = 0.0
    handover_cost: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.corner_cutting, bool | int) or self.corner_cutting not in (True, False):
            raise InvalidInputError(f"corner_cutting must be True or False, got {self.corner_cutting!r}.")
        object.__setattr__(self, "corner_cutting", bool(self.corner_cutting))
        if isinstance(self.neighbours, bool) or self.neighbours not in NEIGHBOURS:
            raise InvalidInputError(f"neighbours must be 8 or 4, got {self.neighbours!r}.")
        object.__setattr__(self, "neighbours", int(self.neighbours))
        if self.vertical not in VERTICAL:
            raise InvalidInputError(f"vertical must be one of {', '.join(VERTICAL)}, got {self.vertical!r}.")
        for name in ("min_altitude_m", "max_altitude_m"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, _finite(name, value))
        low, high = self.min_altitude_m, self.max_altitude_m
        if low is not None and high is not None and low > high:
            raise InvalidInputError(f"min_altitude_m ({low:g}) is above max_altitude_m ({high:g}).")
        for name in ("climb_cost", "descent_cost", "handover_cost"):
            object.__setattr__(self, name, check_cost(name, getattr(self, name)))

    def __repr__(self) -> str:
        changed = ", ".join(f"{n}={getattr(self, n)!r}" for n in self.changed())
        return f"FlightRules({changed})"

    @classmethod
    def open_category(cls, **changes) -> FlightRules:
        """The rules of the EU open category: a ceiling of 120 m above the ground, and `changes`.

        Regulation (EU) 2019/947, Annex, UAS.OPEN.010(2): a UAS of the open
        category is kept within 120 m from the closest point of the surface
        of the earth (the exception near an artificial obstacle taller than
        105 m, on its owner's request, is not modelled). A lower ceiling is
        within the category; a higher one is refused by name.

        Examples
        --------
        >>> FlightRules.open_category(min_altitude_m=30, climb_cost=1)
        FlightRules(min_altitude_m=30.0, max_altitude_m=120.0, climb_cost=1.0)
        >>> FlightRules.open_category(max_altitude_m=150)  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        skyroute.errors.InvalidInputError: max_altitude_m (150 m) is above the ceiling of open_category (120 m ...
        """
        return _PRESET["open_category"].rules(**changes)

    def changed(self) -> tuple[str, ...]:
        """The names of the rules that differ from their defaults, in `RULES` order."""
        default = _DEFAULT_RULES
        return tuple(r.name for r in RULES if getattr(self, r.name) != getattr(default, r.name))

    def replace(self, **changes) -> FlightRules:
        """A copy with `changes`, checked again."""
        return replace(self, **changes)

    def check_for(self, kind: str, search: str) -> FlightRules:
        """`self` when every rule that differs from its default is honoured by `search` on `kind`, or raise.

        Raises
        ------
        InvalidInputError
            Naming the first rule that `search` on a `kind` would drop.
        """
        for name in self.changed():
            rule = _RULE[name]
            if kind not in rule.kinds:
                other = " or ".join(f"a {k}" for k in rule.kinds)
                raise InvalidInputError(f"{name} applies to {other}, not to a {kind}.")
            if search not in rule.searches:
                raise InvalidInputError(
                    f"{name} is not honoured by {_SEARCH_NAMES[search]}; leave it at its default "
                    f"({getattr(_DEFAULT_RULES, name)!r}) there."
                )
        return self


@dataclass(frozen=True)
class Preset:
    """A named set of rules that a regulation fixes: its name, what it means, the document, and its limits.

    `ceilings` are the rules it sets as upper limits: a lower value given with
    the preset is within it, a higher one is refused by name.
    """

    name: str
    help: str
    source: str
    ceilings: tuple[tuple[str, float], ...]

    def rules(self, **changes) -> FlightRules:
        """`FlightRules` of the preset with `changes` (None: the preset's value); one beyond it is refused by name."""
        values: dict[str, Any] = {k: v for k, v in changes.items() if v is not None}
        for name, limit in self.ceilings:
            given = values.setdefault(name, limit)
            if _finite(name, given) > limit:
                raise InvalidInputError(
                    f"{name} ({_finite(name, given):g} m) is above the ceiling of {self.name} ({limit:g} m above the "
                    f"ground, {self.source}); give at most {limit:g} m."
                )
        return FlightRules(**values)


#: The presets of rules (`FlightRules.open_category`); the CLI has one flag a preset.
PRESETS: tuple[Preset, ...] = (
    Preset(
        "open_category",
        "the EU open category: a ceiling of 120 m above the ground",
        "Regulation (EU) 2019/947, UAS.OPEN.010",
        (("max_altitude_m", 120.0),),
    ),
)

_RULE = {r.name: r for r in RULES}
_PRESET = {p.name: p for p in PRESETS}
_DEFAULT_RULES = FlightRules()
_SEARCH_NAMES = {
    "plan": "a plan at a fixed alpha",
    "bounded": "a bounded plan (max_*)",
    "pareto": "the Pareto front",
    "field": "a distance field",
}


@dataclass(frozen=True)
class Bound:
    """One bound on a flight: its name (a field of `Bounds`), unit and meaning, and what it limits.

    A bound on the outage makes the plan the shortest flight within it; a
    bound on the length (`length`) makes it the flight of least (expected)
    outage within it (`effect` says which, for the help texts).
    """

    name: str
    unit: str
    help: str
    run: bool  # a bound on the longest contiguous outage (solved by its own search), not on the total
    length: bool = False  # a bound on the length, not on the outage

    @property
    def effect(self) -> str:
        """What the plan is with this bound, in words."""
        return "the flight is the least outage within it" if self.length else "the flight is the shortest within it"


BOUNDS: tuple[Bound, ...] = (
    Bound("max_qod", "states", "the longest contiguous outage, in states", True),
    Bound("max_qod_s", "s", "the longest contiguous outage, in seconds at the planning speed", True),
    Bound("max_outage_s", "s", "the total (expected) time in outage, at the planning speed", False),
    Bound("max_outage_m", "m", "the total (expected) distance flown in outage", False),
    Bound("max_qor_pct", "%", "the share of the path's states in outage (QOR)", False),
    Bound("max_length_m", "m", "the path's length", False, length=True),
    Bound("max_length_pct", "%", "the path's length over the shortest path's, in percent", False, length=True),
)


@dataclass(frozen=True)
class Bounds:
    """Bounds on a flight's outage and length; checked once, here.

    With outage bounds alone the plan is the shortest flight that meets
    them; with a length bound (``max_length_m``, or ``max_length_pct``: 5
    keeps it within 1.05 times the shortest path's length) it is the flight
    of least (expected) outage within it that meets the others. A run bound
    (``max_qod`` or ``max_qod_s``) is given alone.

    Examples
    --------
    >>> Bounds(max_outage_m=100)
    Bounds(max_outage_m=100.0)
    >>> bool(Bounds()), Bounds(max_qor_pct=5).given()
    (False, {'max_qor_pct': 5.0})
    """

    max_qod: float | None = None
    max_qod_s: float | None = None
    max_outage_s: float | None = None
    max_outage_m: float | None = None
    max_qor_pct: float | None = None
    max_length_m: float | None = None
    max_length_pct: float | None = None

    def __post_init__(self) -> None:
        for b in BOUNDS:
            value = getattr(self, b.name)
            if value is None:
                continue
            v = _finite(b.name, value)
            if v < 0:
                raise InvalidInputError(f"{b.name} must be a number >= 0, got {value!r}.")
            object.__setattr__(self, b.name, v)
        given = self.given()
        runs = [b.name for b in BOUNDS if b.run and b.name in given]
        if runs and len(given) > 1:
            raise InvalidInputError(
                "a bound on the longest outage (max_qod or max_qod_s) cannot be combined with another bound; "
                "give it alone."
            )

    def __bool__(self) -> bool:
        return bool(self.given())

    def __repr__(self) -> str:
        return "Bounds(" + ", ".join(f"{k}={v!r}" for k, v in self.given().items()) + ")"

    def given(self) -> dict[str, float]:
        """The bounds that are set, by name, in `BOUNDS` order."""
        return {b.name: getattr(self, b.name) for b in BOUNDS if getattr(self, b.name) is not None}


def fold(
    rules: FlightRules | None, bounds: Bounds | None, flat: dict[str, Any], *, where: str, bounded: bool = True
) -> tuple[FlightRules, Bounds]:
    """The rules and the bounds of a call, with its flat keywords (exactly the fields' names) folded in.

    `flat` holds the keywords a caller gave beside `rules` and `bounds`
    (``neighbours=4``, ``max_qod=2``): each must be the name of a field of
    `FlightRules`, or (when `bounded`) of `Bounds`. A field given both in an
    object and on its own is refused by name, so that neither silently wins.

    Raises
    ------
    TypeError
        A keyword that is no field (as Python's own message for `where`).
    InvalidInputError
        A field given twice, a bound where `bounded` is False, or a value its
        constructor refuses.

    Examples
    --------
    >>> fold(None, None, {"neighbours": 4, "max_qod": 1}, where="plan")
    (FlightRules(neighbours=4), Bounds(max_qod=1.0))
    >>> fold(FlightRules(), None, {"neighbours": 4}, where="plan")
    Traceback (most recent call last):
    ...
    skyroute.errors.InvalidInputError: neighbours is given both in rules and on its own; give it once.
    """
    known = _RULE_NAMES + (_BOUND_NAMES if bounded else ())
    for name in flat:
        if name in _BOUND_NAMES and not bounded:
            raise InvalidInputError(f"{name} bounds one plan (skyroute.plan); {where} takes no bound.")
        if name not in known:
            raise TypeError(f"{where}() got an unexpected keyword argument {name!r}")
    rule_kw = {k: v for k, v in flat.items() if k in _RULE_NAMES}
    bound_kw = {k: v for k, v in flat.items() if k in _BOUND_NAMES}
    for given, extra, what in ((rules, rule_kw, "rules"), (bounds, bound_kw, "bounds")):
        if given is not None and extra:
            raise InvalidInputError(f"{next(iter(extra))} is given both in {what} and on its own; give it once.")
    if rules is not None and not isinstance(rules, FlightRules):
        raise InvalidInputError(f"rules must be a FlightRules, got {type(rules).__name__}.")
    if bounds is not None and not isinstance(bounds, Bounds):
        raise InvalidInputError(f"bounds must be a Bounds, got {type(bounds).__name__}.")
    return (
        FlightRules(**rule_kw) if rules is None else rules,
        Bounds(**bound_kw) if bounds is None else bounds,
    )


def _finite(name: str, value) -> float:
    if isinstance(value, bool):
        raise InvalidInputError(f"{name} must be a number, got {value!r}.")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a number, got {value!r}.") from None
    if not math.isfinite(v):
        raise InvalidInputError(f"{name} must be a finite number, got {value!r}.")
    return v


_RULE_NAMES = tuple(r.name for r in RULES)
_BOUND_NAMES = tuple(b.name for b in BOUNDS)
