"""`read`: measurement files of every known format, one registry of them, into one `Measurements`."""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._checks import check_choice
from ..errors import InvalidInputError
from . import COLUMNS, Measurements, pandas
from ._clean import Piece, apply_altitude, clean
from ._clean import alt_from_name as altitude_in_name
from ._drivetest import is_drive_test, read_drive_test, write_drive_test
from ._tidy import is_tidy, read_csv, read_parquet, write_csv, write_parquet
from ._ulog import MAGIC, MODEM_SUFFIX, read_ulog
from ._values import HEAD_BYTES, first_line_columns

__all__ = ["FORMATS", "FORMAT_NAMES", "Format", "ReadOptions", "detect", "formats_help", "read", "write"]


@dataclass(frozen=True)
class ReadOptions:
    """What the readers of `FORMATS` are told (checked by `read`)."""

    time_tolerance_s: float = 1.0
    clock_offset_s: float = 0.0
    ground_amsl_m: float | None = None
    modem: str | os.PathLike | None = None


@dataclass(frozen=True)
class Format:
    """A measurement format: its name (``fmt=``), what it is, how its content is recognised, its reader.

    ``detect(head, columns)`` sees the file's first bytes and the column names of its first
    line (None when it is not text); ``own_altitude`` says that its rows carry their altitude;
    ``write`` writes a `Measurements` in the format (None: read only) to a file of one of
    ``suffixes``.
    """

    name: str
    help: str
    detect: Callable[[bytes, list[str] | None], bool]
    read: Callable[[Path, ReadOptions], Piece]
    suffixes: tuple[str, ...]
    own_altitude: bool = False
    write: Callable[[Measurements, Path], None] | None = None


#: Every format `read` knows, in the order detection tries them.
FORMATS: tuple[Format, ...] = (
    Format(
        "ulog",
        "a PX4 ULog flight log, with its modem log (modem=, or NAME.modem.csv beside NAME.ulg)",
        lambda head, columns: head.startswith(MAGIC),
        read_ulog,
        (".ulg",),
        own_altitude=True,
    ),
    Format(
        "parquet",
        "skyroute's tidy table as Parquet (docs/measurements.md)",
        lambda head, columns: head.startswith(b"PAR1"),
        read_parquet,
        (".parquet",),
        write=write_parquet,
    ),
    Format(
        "csv",
        "skyroute's tidy table as CSV (docs/measurements.md)",
        lambda head, columns: columns is not None and is_tidy(columns),
        read_csv,
        (".csv",),
        write=write_csv,
    ),
    Format(
        "drive-test",
        "a drive-test tool export: Time, Latitude, Longitude, RSRP (LTE pcell), ... on sparse event rows",
        lambda head, columns: columns is not None and is_drive_test(columns),
        read_drive_test,
        (".csv",),
        write=write_drive_test,
    ),
)
FORMAT_NAMES = tuple(f.name for f in FORMATS)
_BY_NAME = {f.name: f for f in FORMATS}


def formats_help() -> str:
    """One line per format, for ``--help`` and messages."""
    return "; ".join(f"{f.name}: {f.help}" for f in FORMATS)


def write(meas: Measurements, path: str | os.PathLike, fmt: str | None = None) -> Path:
    """Write `meas` to `path` whole or not at all, in `fmt` or the format its suffix says; the path.

    ``.csv`` is skyroute's tidy CSV and ``.parquet`` its Parquet, which read back as the same
    table; ``fmt="drive-test"`` writes the drive-test export layout (one altitude a file).

    Examples
    --------
    >>> import pandas as pd, tempfile, pathlib
    >>> from skyroute.measurements import Measurements, read, write
    >>> m = Measurements(pd.DataFrame({"x_m": [0.0, 10.0], "y_m": [0.0, 0.0], "alt_m": [60.0, 60.0],
    ...                                "sinr_db": [3.5, -1.25]}))
    >>> with tempfile.TemporaryDirectory() as d:
    ...     back = read(write(m, pathlib.Path(d) / "m.csv"))
    >>> back.values("sinr_db").tolist()
    [3.5, -1.25]
    """
    target = Path(path)
    suffix = target.suffix.lower()
    writers = [f for f in FORMATS if f.write is not None]
    form: Format | None
    if fmt is not None:
        check_choice(fmt, tuple(f.name for f in writers), "format to write")
        form = _BY_NAME[fmt]
        if suffix not in form.suffixes:
            raise InvalidInputError(f"a {fmt} file is named {' or '.join(form.suffixes)}, got {target}.")
    else:
        form = next((f for f in writers if suffix in f.suffixes), None)
        if form is None:
            named = sorted({s for f in writers for s in f.suffixes})
            raise InvalidInputError(f"measurements are written as {' or '.join(named)}, got {target}.")
    assert form.write is not None
    form.write(meas, target)
    return target


def _head(path: Path) -> bytes:
    try:
        with open(path, "rb") as f:
            return f.read(HEAD_BYTES)
    except OSError as err:
        raise InvalidInputError(f"{path}: cannot be read ({err.strerror}).") from None


def detect(path: str | os.PathLike) -> Format | None:
    """The format of the file at `path`, told from its content, or None when it matches none."""
    head = _head(Path(path))
    columns = first_line_columns(head)
    return next((f for f in FORMATS if f.detect(head, columns)), None)


def _no_format(path: Path) -> InvalidInputError:
    columns = first_line_columns(_head(path))
    if columns:
        seen = f"its columns ({', '.join(columns[:8])}{', ...' if len(columns) > 8 else ''}) match"
    else:
        seen = "its content matches"
    return InvalidInputError(
        f"{path}: {seen} no measurement format; the formats are {', '.join(FORMAT_NAMES)} (docs/measurements.md)."
    )


def _check_number(value, what: str, *, positive: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{what} must be a number, got {value!r}.") from None
    if not math.isfinite(v) or (positive and v <= 0.0):
        raise InvalidInputError(f"{what} must be a finite{' positive' if positive else ''} number, got {value!r}.")
    return v


def _files(folder: Path) -> tuple[list[Path], list[str]]:
    """The files of `folder` to read, and what is said of those left aside (modem logs go with their flight log)."""
    entries = sorted(p for p in folder.iterdir() if p.is_file() and not p.name.startswith("."))
    notes = []
    files = []
    for p in entries:
        if p.name.endswith(MODEM_SUFFIX):
            flight = p.with_name(p.name[: -len(MODEM_SUFFIX)] + ".ulg")
            if not flight.is_file():
                notes.append(f"{p}: a modem log without its flight log {flight.name}, left out")
            continue
        files.append(p)
    return files, notes


def read(
    path: str | os.PathLike,
    *,
    alt_m: float | None = None,
    fmt: str | None = None,
    alt_from_name: bool = False,
    time_tolerance_s: float = 1.0,
    clock_offset_s: float = 0.0,
    ground_amsl_m: float | None = None,
    modem: str | os.PathLike | None = None,
) -> Measurements:
    """Read measurements from a file, or from every file of a known format in a folder.

    Parameters
    ----------
    path : path-like
        A file, or a folder (its files in name order; a modem log ``NAME.modem.csv`` is
        read with its flight log ``NAME.ulg``; a file of no known format is left out and
        said in the summary).
    alt_m : float, optional
        The altitude above ground of every row, m, for files that carry none.
    fmt : str, optional
        One of `FORMAT_NAMES`; by default each file's format is told from its content.
    alt_from_name : bool
        Take the altitude of each file that carries none from its name (``60m.csv``: 60 m);
        a flight log (ULog) keeps its own.
    time_tolerance_s : float
        How far in time a sample may be from the position it takes, s.
    clock_offset_s : float
        Seconds added to a modem log's times to put them on its flight log's clock.
    ground_amsl_m : float, optional
        The ground's altitude above mean sea level under a flight log, m (default: its home).
    modem : path-like, optional
        The modem log of a single flight log.

    Returns
    -------
    Measurements
        The rows kept, what was dropped by reason (`Measurements.summary`), the rows on the
        ground marked, and the frame of `Measurements.xy_m`.

    Raises
    ------
    InvalidInputError
        A file that matches no format, is damaged, or holds nothing usable, or a bad option.

    Examples
    --------
    >>> from skyroute.measurements import read
    >>> meas = read("tests/data/measurements/60m.csv", alt_from_name=True)
    >>> len(meas), meas.ground_count, meas.dropped
    (111, 35, {'without a position within 1 s': 4})
    """
    pd = pandas()
    p = Path(path)
    if fmt is not None:
        check_choice(fmt, FORMAT_NAMES, "measurement format")
    if alt_m is not None and alt_from_name:
        raise InvalidInputError("give the altitude either as alt_m or from the file names, not both.")
    options = ReadOptions(
        time_tolerance_s=_check_number(time_tolerance_s, "the time tolerance (s)", positive=True),
        clock_offset_s=_check_number(clock_offset_s, "the clock offset (s)"),
        ground_amsl_m=None if ground_amsl_m is None else _check_number(ground_amsl_m, "the ground altitude (m)"),
        modem=modem,
    )
    given_alt = None if alt_m is None else _check_number(alt_m, "the altitude (m)")
    if p.is_dir():
        if modem is not None:
            raise InvalidInputError(
                f"{p} is a folder: modem= goes with one flight log; in a folder, name each NAME{MODEM_SUFFIX}."
            )
        files, notes = _files(p)
    elif p.is_file():
        files, notes = [p], []
    else:
        raise InvalidInputError(f"{p}: no such file or folder of measurements.")
    pieces = []
    for f in files:
        form = _BY_NAME[fmt] if fmt is not None else detect(f)
        if form is None:
            if len(files) == 1 and not p.is_dir():
                raise _no_format(f)
            notes.append(f"{f}: of no known format, left out")
            continue
        if form.name != "ulog" and modem is not None:
            raise InvalidInputError(f"{f}: modem= goes with a ULog flight log, and this is a {form.name} file.")
        piece = form.read(f, options)
        if form.own_altitude:
            # A flight log measures its altitude: alt_from_name is for the files that carry none.
            if given_alt is not None:
                raise InvalidInputError(f"{f}: a {form.name} file gives each row's altitude; leave out alt_m.")
            alt = None
        else:
            alt = altitude_in_name(f) if alt_from_name else given_alt
        apply_altitude(piece, alt)
        clean(piece)
        if not len(piece.table):
            raise InvalidInputError(f"{f}: nothing usable ({_reasons(piece.dropped) or 'no rows'}).")
        pieces.append(piece)
    if not pieces:
        raise InvalidInputError(f"{p}: no measurement file in this folder; the formats are {', '.join(FORMAT_NAMES)}.")
    return _assemble(pieces, notes, pd)


def _reasons(dropped: dict[str, int]) -> str:
    from . import dropped_text

    return dropped_text(dropped)


def _assemble(pieces: list[Piece], notes: list[str], pd) -> Measurements:
    """One `Measurements` of the cleaned pieces: rows renumbered, neighbours on their rows, counts summed."""
    geo = [{"lat", "lon"} <= set(piece.table.columns) for piece in pieces]
    if any(geo) and not all(geo):
        named = [piece.source for piece, g in zip(pieces, geo, strict=True) if not g]
        raise InvalidInputError(
            f"{named[0]}: its positions are in a map frame (x_m, y_m) and others' in latitude and longitude; "
            "read them apart."
        )
    tables, neighbours = [], []
    dropped: dict[str, int] = {}
    offset = 0
    for piece in pieces:
        table = piece.table
        renumber = pd.Series(np.arange(len(table)) + offset, index=table["_row"].to_numpy())
        if piece.neighbours is not None and len(piece.neighbours):
            nb = piece.neighbours.copy()
            nb["row"] = renumber.loc[nb["row"].to_numpy()].to_numpy()
            neighbours.append(nb)
        tables.append(table.drop(columns="_row"))
        offset += len(table)
        for reason, n in piece.dropped.items():
            dropped[reason] = dropped.get(reason, 0) + n
        notes = [*notes, *piece.notes]
    if any("ground" in t.columns for t in tables):
        tables = [t if "ground" in t.columns else t.assign(ground=False) for t in tables]
    table = pd.concat(tables, ignore_index=True)
    order = [c.name for c in COLUMNS if c.name in table.columns]
    table = table[order].astype({c.name: c.dtype for c in COLUMNS if c.name in table.columns})
    nb_table = None
    if neighbours:
        nb_table = pd.concat(neighbours, ignore_index=True)[["row", "pci", "rsrp_dbm", "rsrq_db"]]
        nb_table = nb_table.astype({"row": "int64", "pci": "Int64", "rsrp_dbm": "float64", "rsrq_db": "float64"})
        nb_table = nb_table.sort_values("row", kind="stable").reset_index(drop=True)
    return Measurements(table, nb_table, tuple(p.source for p in pieces), dropped, None, tuple(notes))
