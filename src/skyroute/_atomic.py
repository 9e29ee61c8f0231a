"""Safe outputs: validated before any work, written whole or not at all, to regular files only.

- :func:`check_output` is called by every writing command before it starts:
  the suffix must fit the format, the folder must be (or become) a folder,
  and an existing target must be a regular file. ``-`` names standard output
  where a text format allows it.
- :func:`atomic_path` writes beside the target and renames onto it, so that a
  failure or an interrupt never leaves a half-written file. The result gets
  the permissions a plain ``open()`` would give it: those of the file it
  replaces, or ``0666`` less the umask for a new one.
- A process killed outright (``kill -9``) leaves its temporary file, named
  ``.NAME.XXXXXXXX.tmp.SUFFIX``; :func:`remove_leftovers` clears them from an
  output folder when the command is run there again.
"""

from __future__ import annotations

import contextlib
import os
import re
import stat
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

from .errors import InvalidInputError

__all__ = ["STDOUT", "atomic_path", "check_output", "check_output_dir", "remove_leftovers", "write_bytes", "write_text"]

#: The output name that means standard output (text formats only).
STDOUT = "-"

_KINDS = {
    stat.S_ISDIR: "a folder",
    stat.S_ISFIFO: "a FIFO",
    stat.S_ISCHR: "a character device",
    stat.S_ISBLK: "a block device",
    stat.S_ISSOCK: "a socket",
}


def _kind(mode: int) -> str:
    for test, name in _KINDS.items():
        if test(mode):
            return name
    return "not a regular file"


def _check_target(target: Path) -> None:
    try:
        st = target.stat()
    except FileNotFoundError:
        return
    except NotADirectoryError:
        raise InvalidInputError(f"{target}: a part of this path is a file, not a folder.") from None
    except OSError as err:
        raise InvalidInputError(f"{target}: cannot be written ({err.strerror}).") from None
    if not stat.S_ISREG(st.st_mode):
        raise InvalidInputError(f"{target} is {_kind(st.st_mode)}, not a regular file; give a file name to write.")


def _check_folder(folder: Path) -> None:
    for parent in (folder, *folder.parents):
        if parent.exists():
            if not parent.is_dir():
                raise InvalidInputError(f"{parent} is a file, so {folder} cannot be a folder.")
            if not os.access(parent, os.W_OK | os.X_OK):
                raise InvalidInputError(f"{parent}: no permission to write there.")
            return


def check_output(
    path: str | os.PathLike | None, suffixes: tuple[str, ...], option: str, *, allow_stdout: bool = False
) -> Path | None:
    """Validate an output path before any work; returns it, or None for no output.

    Parameters
    ----------
    path : str, path-like or None
        The output; ``"-"`` is standard output where `allow_stdout`.
    suffixes : tuple of str
        The suffixes the format accepts, lower case with the dot.
    option : str
        The option's name, for the message (``"--json"``).

    Raises
    ------
    InvalidInputError
        A suffix that does not fit, a folder that is a file, or an existing
        target that is not a regular file (a folder, FIFO, device or socket).
    """
    if path is None:
        return None
    if str(path) == STDOUT:
        if allow_stdout:
            return Path(STDOUT)
        raise InvalidInputError(f"{option} cannot write to standard output; give a file name.")
    target = Path(path)
    if target.suffix.lower() not in suffixes:
        raise InvalidInputError(f"{option} must name a {' or '.join(suffixes)} file, got {target}.")
    _check_target(target)
    _check_folder(target.parent)
    return target


def check_output_dir(path: str | os.PathLike, option: str) -> Path:
    """Validate an output folder before any work: a folder, or a path where one can be made."""
    folder = Path(path)
    if folder.exists() and not folder.is_dir():
        raise InvalidInputError(f"{option} {folder} is a file, not a folder.")
    _check_folder(folder)
    return folder


def _new_file_mode(target: Path) -> int:
    try:
        return stat.S_IMODE(target.stat().st_mode)
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside `path`; rename it onto `path` on success.

    The temporary file keeps the suffix of `path`, so that writers which
    choose a format by suffix (NumPy, matplotlib) see the right one. An
    existing target that is not a regular file is refused, never replaced.
    """
    target = Path(path)
    _check_target(target)
    _check_folder(target.parent)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=f"{_TMP}{target.suffix}", dir=target.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.chmod(tmp_path, _new_file_mode(target))
        os.replace(tmp_path, target)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def write_bytes(path: str | os.PathLike, data: bytes, *, keep_same: bool = False) -> bool:
    """Write `data` to `path` atomically; returns whether the file was written.

    With `keep_same`, a regular file that already holds exactly `data` is
    left as it is (its inode and modification time unchanged).
    """
    target = Path(path)
    if keep_same and _holds(target, data):
        return False
    with atomic_path(target) as tmp:
        tmp.write_bytes(data)
    return True


def write_text(path: str | os.PathLike, text: str, *, keep_same: bool = False) -> bool:
    """Write `text` to `path` atomically (UTF-8); ``"-"`` writes it to standard output.

    Returns whether the file was written (see :func:`write_bytes` for `keep_same`).
    """
    if str(path) == STDOUT:
        sys.stdout.write(text)
        sys.stdout.flush()
        return True
    return write_bytes(path, text.encode("utf-8"), keep_same=keep_same)


def _holds(target: Path, data: bytes) -> bool:
    try:
        st = target.stat()
        if not stat.S_ISREG(st.st_mode) or st.st_size != len(data):
            return False
        return target.read_bytes() == data
    except OSError:
        return False


# The temporary files of atomic_path: "." + stem + "." + mkstemp's 8 characters + ".tmp" + suffix.
_TMP = ".tmp"
_LEFTOVER = re.compile(r"\..+\.[a-z0-9_]{8}\.tmp(\.[^.]*)?")


def remove_leftovers(folder: str | os.PathLike) -> int:
    """Delete the temporary files that killed writers left in `folder`; returns how many.

    Only names of the form :func:`atomic_path` gives are touched.
    """
    removed = 0
    try:
        entries = list(os.scandir(os.fspath(folder)))
    except OSError:
        return 0
    for entry in entries:
        if _LEFTOVER.fullmatch(entry.name) and entry.is_file(follow_symlinks=False):
            with contextlib.suppress(FileNotFoundError):
                os.unlink(entry.path)
                removed += 1
    return removed
