"""Renamed keys, keywords and attributes: the old name keeps working for now, with a warning.

A :class:`FutureWarning` (shown to the users of a command, not only to
developers), issued through the warnings machinery, which shows each one
once per place it comes from.
"""

from __future__ import annotations

import warnings
from typing import Any

#: The renamed keys of a scenario's sections: section -> {old key: new key}.
SCENARIO_KEYS = {
    "propagation": {"scenario": "pathloss_model"},
    "buildings": {"alpha": "built_fraction"},
    "ue": {"height_m": "altitude_m"},
}


def warn_renamed(old: str, new: str, stacklevel: int = 3) -> None:
    """Warn that `old` is now `new` (a :class:`FutureWarning`, pointing `stacklevel` frames up)."""
    warnings.warn(f"{old} is renamed {new}; the old name will go in a later release.", FutureWarning, stacklevel)


def renamed_keys(section: str, data: Any) -> Any:
    """`data`, a section's keys, with the old names of `section`'s renamed keys moved to the new ones.

    Both names at once are refused (a :class:`ValueError` naming both), as
    the two could disagree.

    Examples
    --------
    >>> import warnings
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore")
    ...     renamed_keys("buildings", {"alpha": 0.5, "seed": 1})
    {'seed': 1, 'built_fraction': 0.5}
    """
    renames = SCENARIO_KEYS.get(section, {})
    if not isinstance(data, dict) or not renames.keys() & data.keys():
        return data
    data = dict(data)
    for old, new in renames.items():
        if old in data:
            if new in data:
                raise ValueError(f"{section}.{old} is the old name of {section}.{new}; give only {new}")
            # Pointing here, inside skyroute, rather than into pydantic: one place, so one warning a process.
            warn_renamed(f"{section}.{old}", f"{section}.{new}", stacklevel=2)
            data[new] = data.pop(old)
    return data
