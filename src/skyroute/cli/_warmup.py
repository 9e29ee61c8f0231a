"""``skyroute warmup``: compile the kernels ahead, so that the first real run starts at once."""

from __future__ import annotations

import os
from typing import Annotated

import typer

from ..warmup import GROUPS
from ._options import help_panels
from ._progress import make_console, plural

GROUP_NAMES = ", ".join(g.name for g in GROUPS)


@help_panels({"Compiling": ("workers", "quiet")})
def warmup_command(
    groups: Annotated[
        list[str] | None,
        typer.Argument(help=f"Kernel groups to compile (default: all): {GROUP_NAMES}.", metavar="GROUP"),
    ] = None,
    workers: Annotated[
        int,
        typer.Option(
            "--workers",
            help="Processes compiling at once (default: the cores, at most 4).",
            metavar="N",
            show_default=False,
        ),
    ] = 0,
    quiet: Annotated[bool, typer.Option("--quiet", help="Print nothing but errors.", metavar="")] = False,
) -> None:
    """Compile skyroute's kernels for this machine (they are cached on disk; later runs start at once).

    Without it, the first run of a command compiles what it uses, which takes
    about half a minute the first time.
    """
    from ..errors import InvalidInputError
    from ..warmup import cold_groups, warm

    if workers < 0:
        raise InvalidInputError(f"--workers must be 0 (the cores) or more, got {workers}.")
    console = make_console()
    say = (lambda *_: None) if quiet else console.print
    cold = cold_groups(groups)
    if not cold:
        say("every kernel is compiled already; nothing to do.")
        return
    n = workers or max(1, min(4, os.cpu_count() or 1))
    what = {g.name: g.what for g in GROUPS}
    say(f"compiling {plural(len(cold), 'group')} of kernels in {plural(min(n, len(cold)), 'process', 'processes')}")
    report = warm(cold, workers=n, progress=lambda name, done, total: say(f"  {name}: {what[name]}"))
    say(f"compiled in {report.wall_s:.1f} s")
