"""What the parsers skyroute reads files with raise on damaged content, in one list, and numpy's files read with it.

Every reader catches :data:`DAMAGED` at the place it parses, and raises its
own :class:`~skyroute.errors.SkyrouteError` subclass with a sentence that
names the file, so that a damaged file never shows a traceback.
"""

from __future__ import annotations

import contextlib
import csv
import tokenize
import warnings
import zipfile
import zlib
from collections.abc import Iterator

import numpy as np

from ._memory import check_allocation
from .errors import InvalidMapError, SkyrouteError

#: The exceptions a parser raises on truncated, damaged or foreign content. Beyond the usual
#: ValueError (UnicodeDecodeError and json's decode error among them), TypeError, KeyError and
#: IndexError of a well-formed file with the wrong content: numpy parses a .npy header as a Python
#: literal and its dtype string (a comma string such as ",  ") with ``ast.literal_eval``, which raise
#: SyntaxError and, nested deeply, RecursionError; an .npz is a zip (BadZipFile, zlib.error,
#: EOFError); a number too large for a float raises OverflowError; csv raises csv.Error; tokenize's
#: TokenError and NotImplementedError come from numpy's reading of old headers and rare dtypes.
DAMAGED = (
    ValueError,
    TypeError,
    KeyError,
    IndexError,
    EOFError,
    OSError,
    OverflowError,
    NotImplementedError,
    SyntaxError,
    RecursionError,
    zipfile.BadZipFile,
    zlib.error,
    tokenize.TokenError,
    csv.Error,
)


@contextlib.contextmanager
def quiet_numpy_header() -> Iterator[None]:
    """Silence what numpy's parse of a damaged .npy header warns: it says nothing to a user.

    ``ast.literal_eval`` warns of invalid escapes (DeprecationWarning, SyntaxWarning), numpy of a
    header it had to filter as Python 2's (UserWarning); the reader refuses such a file or reads it.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        warnings.simplefilter("ignore", SyntaxWarning)
        warnings.simplefilter("ignore", UserWarning)
        yield


class NpzArrays:
    """The arrays of an open ``.npz``, each read with damage turned into one sentence naming the file and array.

    Reading a member parses its .npy header; a header that claims more cells than the archive
    unpacks to (which the reader checked against memory) makes numpy's allocation fail with a
    MemoryError, so it too means a damaged member here.
    """

    def __init__(self, data, path, error: type[SkyrouteError] = InvalidMapError):
        self._data, self._path, self._error = data, path, error
        self.files: list[str] = list(data.files)

    def __contains__(self, key: str) -> bool:
        return key in self.files

    def __getitem__(self, key: str) -> np.ndarray:
        if key not in self.files:
            raise self._error(f"{self._path}: it has no array {key!r}.")
        try:
            with quiet_numpy_header():
                return self._data[key]
        except DAMAGED:
            pass
        except MemoryError:
            pass
        raise self._error(f"{self._path}: its array {key!r} is damaged or truncated.")


@contextlib.contextmanager
def open_npz(path, what: str = "an .npz file", error: type[SkyrouteError] = InvalidMapError) -> Iterator[NpzArrays]:
    """The arrays of the ``.npz`` at `path`, refused in one sentence if it is no archive or unpacks too large.

    The file is opened here, not by numpy, so that it is closed when numpy finds no archive in it.
    """
    with open(path, "rb") as f:
        try:
            npz = np.load(f, allow_pickle=False)
        except DAMAGED:
            npz = None
        if not isinstance(npz, np.lib.npyio.NpzFile):
            raise error(f"{path}: not a readable {what} (damaged, truncated or of another kind).")
        with npz:
            unpacked = sum(int(info.file_size) for info in npz.zip.infolist()) if npz.zip is not None else 0
            check_allocation((unpacked,), 1.0, f"{path}: the arrays")
            yield NpzArrays(npz, path, error)
