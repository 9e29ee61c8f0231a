"""How counts read in the messages and titles of every layer."""

from __future__ import annotations


def plural(n: int, word: str, words: str | None = None) -> str:
    """``1 pair``, ``2 pairs``: `n` and the word, plural unless `n` is 1 (`words` when not just an added s).

    >>> plural(1, "handover"), plural(3, "handover"), plural(1_200, "alpha", "alphas")
    ('1 handover', '3 handovers', '1,200 alphas')
    """
    return f"{n:,} {word if n == 1 else (words or word + 's')}"
