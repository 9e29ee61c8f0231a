"""Progress of a long command and the console it prints on: the one helper every command uses.

When standard error is a terminal, a long command shows a Rich display there
that vanishes when it ends (unless ``--quiet``). When it is not (a log), the
command shows nothing, unless ``--progress`` asks for plain lines on standard
error, one every few seconds (:data:`~skyroute.config.PROGRESS_EVERY_S`),
each naming the stage, the work done out of the total and the time elapsed,
so that a log of a long run is not silent. Off a terminal the console prints
full lines: Rich would wrap them at 80 columns.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable
from typing import Annotated, Any, Literal

import typer

from .._text import duration_text as duration_text
from .._text import plural as plural
from ..config import PROGRESS_EVERY_S

QuietOption = Annotated[
    bool,
    typer.Option(
        "--quiet", help="No progress display on a terminal (when standard error is not one, none unless --progress).",
        metavar="",
    ),
]  # fmt: skip
ProgressOption = Annotated[
    bool,
    typer.Option(
        "--progress",
        help="When standard error is not a terminal (a log): a progress line there every few seconds "
        "(stage, done/total, elapsed).",
        metavar="",
    ),
]

#: Columns of a console that is not a terminal: wide enough that no line of a table or a report wraps.
FULL_LINE_WIDTH = 100_000


def make_console(stderr: bool = False):
    """A Rich console on standard output (or error) that, off a terminal, prints full lines.

    Its text is never Rich markup: a file name such as ``run[2].png`` prints as it is.
    """
    from rich.console import Console

    console = Console(stderr=stderr, markup=False)
    if not console.is_terminal:
        console.width = FULL_LINE_WIDTH
    return console


def _count(done: int | None, total: int | None) -> str:
    if done is None:
        return ""
    return f" {done:,}/{total:,}" if total is not None else f" {done:,}"


class Progress:
    """A long command's progress: a Rich display on a terminal, timed lines with ``--progress``, else nothing.

    Parameters
    ----------
    command : str
        The command's name, which starts each line (``skyroute sweep: ...``).
    console : rich.console.Console, optional
        The console of the display, standard error by default: a terminal
        display there, lines (with `lines`) when it is not a terminal, so that
        a command whose output is redirected still shows its progress.
    quiet : bool
        ``--quiet``: no display on a terminal.
    lines : bool
        ``--progress``: lines on standard error when `console` is not a terminal.
    every_s : float, optional
        Seconds between two lines (default :data:`~skyroute.config.PROGRESS_EVERY_S`).
    clock : callable, optional
        Seconds, monotonic (a test gives its own).
    stream : file, optional
        Where the lines go (default: standard error).
    heartbeat : bool
        With lines, a thread repeats the current line when no update came for
        `every_s` (a long stage without counts); a test with its own clock
        turns it off.

    Examples
    --------
    Off a terminal, with ``--progress``, a clock that reads 0, 1, 3 and 7 s:

    >>> import io, sys
    >>> from rich.console import Console
    >>> ticks = iter([0.0, 1.0, 3.0, 7.0])
    >>> off_terminal = Console(file=io.StringIO())
    >>> with Progress(
    ...     "skyroute demo", off_terminal, lines=True, clock=lambda: next(ticks), stream=sys.stdout, heartbeat=False
    ... ) as p:
    ...     for done in (1, 2, 3):
    ...         p.update("planning", done, 3)
    skyroute demo: planning 1/3, 1 s elapsed
    skyroute demo: planning 3/3, 7 s elapsed
    """

    def __init__(
        self, command: str, console=None, *, quiet: bool = False, lines: bool = False, every_s: float | None = None,
        clock: Callable[[], float] = time.monotonic, stream=None, heartbeat: bool = True,
    ) -> None:  # fmt: skip
        console = make_console(stderr=True) if console is None else console
        self.command = command
        self._stream = stream
        self._clock = clock
        self._every_s = PROGRESS_EVERY_S if every_s is None else every_s
        self._started = clock()
        self._state: tuple[str, int | None, int | None] | None = None
        self._last_line: float | None = None
        self._pending = False
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._bar: Any = None
        self._task: Any = None
        self._lines = False
        if console.is_terminal and not quiet:
            from rich.progress import BarColumn, SpinnerColumn, TextColumn, TimeElapsedColumn
            from rich.progress import Progress as RichProgress

            self._bar = RichProgress(
                SpinnerColumn(), TextColumn("{task.description}"), BarColumn(), TextColumn("{task.fields[count]}"),
                TimeElapsedColumn(), console=console, transient=True, redirect_stdout=False, redirect_stderr=False,
            )  # fmt: skip
        elif not console.is_terminal and lines:
            self._lines = True
            if heartbeat:
                # A stage may run long without an update (one radio map, one search): the line repeats.
                self._thread = threading.Thread(target=self._beat, name="skyroute-progress", daemon=True)

    def __enter__(self) -> Progress:
        if self._bar is not None:
            self._bar.__enter__()
            self._task = self._bar.add_task("", total=None, count="")
        if self._thread is not None:
            self._thread.start()
        return self

    def __exit__(self, kind, value, tb) -> Literal[False]:
        if self._bar is not None:
            self._bar.__exit__(kind, value, tb)
        if self._thread is not None:
            self._stop.set()
            self._thread.join()
        if kind is None and self._pending:
            with self._lock:
                self._write(self._clock())  # the last state, so that a log ends where the run ended
        return False

    def update(self, stage: str, done: int | None = None, total: int | None = None) -> None:
        """The command is at `stage`, with `done` of `total` units of it finished (either may be None)."""
        if self._bar is not None:
            assert self._task is not None
            self._bar.update(
                self._task, description=stage, completed=done or 0, total=total, count=_count(done, total).strip()
            )
            return
        if not self._lines:
            return
        with self._lock:
            self._state = (stage, done, total)
            now = self._clock()
            if self._last_line is None or now - self._last_line >= self._every_s:
                self._write(now)
            else:
                self._pending = True

    def _beat(self) -> None:
        while not self._stop.wait(self._every_s):
            with self._lock:
                now = self._clock()
                if self._state is not None and (self._last_line is None or now - self._last_line >= self._every_s):
                    self._write(now)

    def _write(self, now: float) -> None:
        assert self._state is not None
        stage, done, total = self._state
        line = f"{self.command}: {stage}{_count(done, total)}, {duration_text(now - self._started)} elapsed"
        print(line, file=self._stream or sys.stderr, flush=True)
        self._last_line = now
        self._pending = False

    def searching(self, labels: int, elapsed_s: float) -> None:
        """The label searches' progress callback (:class:`~skyroute.search.SearchBudget`)."""
        self.update("labels searched", labels)
