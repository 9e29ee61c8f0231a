"""How counts and durations read in the messages and titles of every layer."""

from __future__ import annotations


def plural(n: int, word: str, words: str | None = None) -> str:
    """``1 pair``, ``2 pairs``: `n` and the word, plural unless `n` is 1 (`words` when not just an added s).

    >>> plural(1, "handover"), plural(3, "handover"), plural(1_200, "alpha", "alphas")
    ('1 handover', '3 handovers', '1,200 alphas')
    """
    return f"{n:,} {word if n == 1 else (words or word + 's')}"


def duration_text(seconds: float) -> str:
    """A duration as people read it: seconds below 2 min, minutes below 2 h, then hours.

    >>> duration_text(90), duration_text(600), duration_text(9000)
    ('90 s', '10 min', '2.5 h')
    """
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"
