"""Refuse allocations that cannot fit before making them."""

from __future__ import annotations

import os

from .errors import InvalidMapError


def available_bytes() -> int:
    """Memory the process may still allocate, in bytes (MemAvailable on Linux)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return 1 << 62


def check_file_size(path, limit_bytes: int, what: str, error: type[Exception] = InvalidMapError) -> None:
    """Raise `error` if the file at `path` is larger than `limit_bytes` (a text input that cannot be that big)."""
    size = os.path.getsize(path)
    if size > limit_bytes:
        raise error(f"{path}: {size / 2**20:.1f} MiB is too large for {what} (at most {limit_bytes / 2**20:.0f} MiB).")


def read_csv_rows(path, limit_bytes: int, what: str, error: type[Exception]) -> list[dict[str, str]]:
    """The rows of a CSV file with a header (`what`: "a sites CSV"), within `limit_bytes`; `error` for a bad file."""
    import csv
    from pathlib import Path

    p = Path(path)
    if not p.is_file():
        raise error(f"{p}: no such file for {what}.")
    check_file_size(p, limit_bytes, what, error)
    try:
        with open(p, encoding="utf-8", newline="") as f:
            return list(csv.DictReader(f))
    except UnicodeDecodeError:
        raise error(f"{p}: not a text file in UTF-8, so not {what}.") from None
    except (OSError, csv.Error) as err:
        raise error(f"{p}: not readable as {what} ({err}).") from None


def check_allocation(shape: tuple[int, ...], bytes_per_cell: float, what: str) -> None:
    """Raise :class:`InvalidMapError` if `shape` cells of `bytes_per_cell` do not fit.

    The message names the grid size and the memory it would need, so that the
    user can choose a coarser resolution or a smaller area.
    """
    n_cells = 1
    for n in shape:
        n_cells *= int(n)
    need = n_cells * bytes_per_cell
    have = available_bytes()
    if need > have:
        dims = " x ".join(str(int(n)) for n in shape)
        raise InvalidMapError(
            f"{what} of {dims} cells would need {need / 2**30:.1f} GiB, "
            f"but only {have / 2**30:.1f} GiB of memory is available."
        )
