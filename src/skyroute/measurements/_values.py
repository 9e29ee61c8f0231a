"""Text tables and their values: the one place where a CSV's cells become numbers, times and flags.

Every CSV reader of this package reads its file as text here (UTF-8, a byte-order
mark allowed; comma, tab or semicolon separated) and turns each column into
values with :func:`floats`, :func:`integers`, :func:`times` or :func:`flags`,
which also say which cells held something that is not such a value (a row with
one is dropped, counted as "with an unreadable ...").
"""

from __future__ import annotations

import contextlib
import csv
import io
import re
import struct
import warnings
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from .._damage import DAMAGED
from ..errors import InvalidInputError

__all__ = ["HEAD_BYTES", "first_line_columns", "flags", "floats", "integers", "parsing", "read_text_table", "times"]

#: How much of a file detection reads.
HEAD_BYTES = 65_536
_SEPARATORS = (",", "\t", ";")
# Time of day without a date, as some drive-test tools write it: 10:03:21.250.
_TIME_OF_DAY = re.compile(r"^\d{1,2}:\d{2}:\d{2}(\.\d+)?$")
_TRUE, _FALSE = {"true", "1", "yes"}, {"false", "0", "no"}


@contextlib.contextmanager
def parsing(path: Path, what: str) -> Iterator[None]:
    """Turn whatever a parser raises or warns on damaged content into one sentence naming `path`.

    A parser's warning (pandas' ParserWarning, numpy's on a garbled number) means the file
    is not what it claims to be, so it is refused rather than let through; MemoryError is a
    size field that a damaged file states far too large; struct.error is a binary record cut short.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            yield
        except InvalidInputError:
            raise
        except UnicodeDecodeError:
            raise InvalidInputError(f"{path}: not a text file in UTF-8, so not {what}.") from None
        except (*DAMAGED, Warning, MemoryError, struct.error) as err:
            detail = " ".join(str(err).split())[:80]
            raise InvalidInputError(
                f"{path}: not a readable {what} (damaged or truncated{': ' + detail if detail else ''})."
            ) from None


def _separator(line: str) -> str:
    return max(_SEPARATORS, key=line.count)


def first_line_columns(head: bytes) -> list[str] | None:
    """The column names on the first line of `head` (a file's first bytes), or None if it is not UTF-8 text."""
    first = head.split(b"\n", 1)[0]
    if b"\x00" in first:
        return None
    try:
        text = first.decode("utf-8-sig")
    except UnicodeDecodeError:
        return None
    line = text.splitlines()[0] if text.strip() else ""
    if not line:
        return None
    try:
        row = next(csv.reader(io.StringIO(line), delimiter=_separator(line)))
    except (csv.Error, StopIteration):
        return None
    return [c.strip() for c in row]


def read_text_table(path: Path, what: str):
    """The cells of the CSV at `path` as strings (a pandas frame; an empty cell is ``""``)."""
    from . import pandas

    pd = pandas()
    with parsing(path, what):
        with open(path, encoding="utf-8-sig", newline="") as f:
            line = f.readline()
        frame = pd.read_csv(
            path,
            sep=_separator(line),
            dtype=str,
            keep_default_na=False,
            na_filter=False,
            encoding="utf-8-sig",
            engine="c",
            skipinitialspace=True,
        )
    if frame.columns.duplicated().any():
        raise InvalidInputError(f"{path}: a column is named twice, so its values are ambiguous.")
    frame.columns = [str(c).strip() for c in frame.columns]
    return frame


def _strings(cells) -> tuple[np.ndarray, np.ndarray]:
    """The stripped strings of a column, and which are empty."""
    text = np.char.strip(np.asarray(cells, dtype=object).astype(str))
    return text, text == ""


def floats(cells) -> tuple[np.ndarray, np.ndarray]:
    """Float64 values of text cells (NaN where empty or "nan"), and which cells are unreadable (or infinite).

    >>> values, bad = floats(np.array(["1.5", "", "nan", "x", "inf"], dtype=object))
    >>> values.tolist(), bad.tolist()
    ([1.5, nan, nan, nan, nan], [False, False, False, True, True])
    """
    text = np.asarray(cells, dtype=object)
    filled = np.flatnonzero(text != "")
    values = np.full(text.shape, np.nan)
    try:
        # numpy parses each string as Python's float() does: exactly, so that a CSV round-trips.
        values[filled] = text[filled].astype(np.float64)
    except (ValueError, TypeError, OverflowError):
        text, empty = _strings(cells)
        values = np.full(text.shape, np.nan)
        for k in np.flatnonzero(~empty):
            try:
                values[k] = float(text[k])
            except ValueError:
                values[k] = np.inf  # unreadable: counted below, with the infinite
    bad = np.isinf(values)
    values[bad] = np.nan
    return values, bad


def integers(cells) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integer values of text cells (int64, with a mask of those present), and which cells are unreadable."""
    values, bad = floats(cells)
    present = np.isfinite(values)
    whole = present & (values == np.round(values)) & (np.abs(values) < 2.0**53)
    bad |= present & ~whole
    out = np.zeros(values.shape, dtype=np.int64)
    out[whole] = values[whole].astype(np.int64)
    return out, whole, bad


def flags(cells) -> tuple[np.ndarray, np.ndarray]:
    """Booleans of text cells (true/false, 1/0, yes/no; empty is False), and which cells are unreadable."""
    text, empty = _strings(cells)
    low = np.char.lower(text)
    yes = np.isin(low, list(_TRUE))
    return yes, ~(empty | yes | np.isin(low, list(_FALSE)))


def times(cells):
    """UTC times (a pandas series, ns) of text cells, and which cells are unreadable.

    ISO 8601 with a time zone, or without one (read as UTC); a time of day alone
    (``10:03:21.250``) is read on 1970-01-01, a day later after each midnight the
    times pass.
    """
    from . import pandas

    pd = pandas()
    text, empty = _strings(cells)
    series = pd.Series(text, dtype=object).where(~empty)
    parsed = _in_ns_range(pd.to_datetime(series, utc=True, format="ISO8601", errors="coerce"))
    clock = ~empty & parsed.isna().to_numpy()
    clock[clock] = [bool(_TIME_OF_DAY.match(t)) for t in text[clock]]
    if clock.any():
        of_day = pd.to_timedelta(series[clock], errors="coerce")
        # A log that passes midnight: each step back by more than 12 h is the next day.
        steps = np.diff(of_day.to_numpy(dtype="timedelta64[ns]").astype(np.int64), prepend=0)
        days = np.cumsum(steps < -12 * 3600 * 10**9)
        at = pd.Timestamp(0, tz="UTC") + of_day + pd.to_timedelta(days, unit="D")
        parsed[clock] = _in_ns_range(at).to_numpy()
    return parsed, ~empty & parsed.isna().to_numpy()


def _in_ns_range(parsed):
    """`parsed` (UTC times) in nanoseconds, NaT where a time lies outside what they hold (1677 to 2262)."""
    from . import pandas

    pd = pandas()
    low, high = pd.Timestamp.min.tz_localize("UTC"), pd.Timestamp.max.tz_localize("UTC")
    return parsed.where((parsed >= low) & (parsed <= high)).astype("datetime64[ns, UTC]")
