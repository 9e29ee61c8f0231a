"""What the parsers skyroute reads files with raise on damaged content, in one list, and numpy's files read with it.

Every reader catches :data:`DAMAGED` at the place it parses, and raises its
own :class:`~skyroute.errors.SkyrouteError` subclass with a sentence that
names the file, so that a damaged file never shows a traceback.
"""

from __future__ import annotations

import contextlib
import csv
import math
import os
import tokenize
import warnings
import zipfile
import zlib
from collections.abc import Iterator

import numpy as np

from ._memory import check_allocation
from .errors import InvalidMapError, SkyrouteError

#: The exceptions a parser raises on truncated, damaged or foreign content:
#:
#: - ValueError (UnicodeDecodeError and json's decode error among them), TypeError, KeyError,
#:   IndexError: a well-formed file with the wrong content;
#: - SyntaxError: numpy parses a .npy header, and a dtype string such as ",  ", with
#:   ``ast.literal_eval``;
#: - RuntimeError: RecursionError from a header, JSON or TOML nested too deeply; zipfile's
#:   error for an .npz member whose flags say it is encrypted; NotImplementedError for a
#:   compression or dtype that is not supported;
#: - EOFError, OSError, zipfile.BadZipFile, zlib.error: an archive cut short or garbled;
#: - OverflowError: a number too large for a float; csv.Error, tokenize.TokenError: a CSV,
#:   an old .npy header that cannot be tokenised.
DAMAGED = (
    ValueError,
    TypeError,
    KeyError,
    IndexError,
    SyntaxError,
    RuntimeError,
    EOFError,
    OSError,
    zipfile.BadZipFile,
    zlib.error,
    OverflowError,
    csv.Error,
    tokenize.TokenError,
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


def open_npy(path, error: type[SkyrouteError] = InvalidMapError) -> np.ndarray:
    """The array of the ``.npy`` at `path`, memory-mapped, once its header is checked against the file's size.

    numpy maps a file by the shape its header states, multiplying the dimensions in fixed-width
    integers: a damaged shape overflows (with a warning) before numpy finds the file too short.
    The header is read first here, and a file shorter than its header says is refused.
    """
    with open(path, "rb") as f:
        try:
            with quiet_numpy_header():
                version = np.lib.format.read_magic(f)
                # Versions 2 and 3 differ only in the header's encoding (latin-1, UTF-8), which for
                # the ASCII keys and the numeric dtypes that a map may have reads the same.
                read = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
                shape, _, dtype = read(f)
        except DAMAGED:
            raise error(f"{path}: not a readable .npy file (its header is damaged or truncated).") from None
        cells = math.prod(shape)
        data_bytes = os.fstat(f.fileno()).st_size - f.tell()
    if cells * dtype.itemsize > data_bytes:
        raise error(
            f"{path}: the header says {' x '.join(map(str, shape))} values of {dtype.itemsize} bytes, "
            f"but the file holds {data_bytes} bytes of data (truncated or damaged)."
        )
    check_allocation(shape, dtype.itemsize, f"{path}: a map")
    try:
        with quiet_numpy_header():
            return np.load(path, mmap_mode="r", allow_pickle=False)
    except DAMAGED:
        raise error(f"{path}: not a readable .npy file (its header or data is damaged or truncated).") from None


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
def open_npz(path, what: str = ".npz file", error: type[SkyrouteError] = InvalidMapError) -> Iterator[NpzArrays]:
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
