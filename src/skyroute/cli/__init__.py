"""The ``skyroute`` command line.

Each sub-command is a function in a module of its own; this module builds
the Typer application, registers the commands (the one list of them), and
turns every :class:`~skyroute.errors.SkyrouteError` into one sentence on
standard error and exit status 1. Options that several commands share are
declared once, in :mod:`._options`.
"""

from __future__ import annotations

import sys
from typing import Annotated

import typer

from .._version import __version__
from ..errors import Interrupted, SkyrouteError
from ._airspace import airspace_app
from ._antenna import antenna_command
from ._campaign import campaign_command
from ._export import export_command
from ._learn import learn_command
from ._map import map_command
from ._options import Command, Group, altitude_triples
from ._pareto import pareto_command
from ._plan import plan_command
from ._reproduce import reproduce_command
from ._scenario import scenario_app
from ._serve import serve_command
from ._sites import sites_app
from ._skymap import skymap_command
from ._snarm import snarm_command
from ._sweep import sweep_command
from ._warmup import warmup_command

app = typer.Typer(
    cls=Group,
    name="skyroute",
    help="Quality-aware trajectory planning for cellular-connected UAVs.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

EXIT_BAD_INPUT = 1
# 128 + SIGINT, as a shell reports a command stopped by Ctrl-C.
EXIT_INTERRUPTED = 130


def _print_version(value: bool) -> None:
    if value:
        typer.echo(f"skyroute {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option(
            "--version", help="Print the version and exit.", callback=_print_version, is_eager=True, metavar=""
        ),
    ] = False,
) -> None:
    """Quality-aware trajectory planning for cellular-connected UAVs."""


app.command("map", cls=Command)(map_command)
app.command("antenna", cls=Command)(antenna_command)
app.command("plan", cls=Command)(plan_command)
app.command("pareto", cls=Command)(pareto_command)
app.command("export", cls=Command)(export_command)
app.command("sweep", cls=Command)(sweep_command)
app.command("reproduce", cls=Command)(reproduce_command)
app.command("snarm", cls=Command)(snarm_command)
app.command("skymap", cls=Command)(skymap_command)
app.command("serve", cls=Command)(serve_command)
app.command("campaign", cls=Command)(campaign_command)
app.command("learn", cls=Command)(learn_command)
app.command("warmup", cls=Command)(warmup_command)
app.add_typer(scenario_app, name="scenario")
app.add_typer(sites_app, name="sites")
app.add_typer(airspace_app, name="airspace")


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``skyroute`` script."""
    try:
        app(args=altitude_triples(sys.argv[1:] if argv is None else list(argv)), standalone_mode=True)
    except SystemExit as exit_:
        code = int(exit_.code or 0)
        if code == EXIT_INTERRUPTED and _from_ctrl_c(exit_):
            typer.echo("error: interrupted; no file was left half-written.", err=True)
        return code
    except Interrupted as err:
        typer.echo(f"error: {err}", err=True)
        return EXIT_INTERRUPTED
    except SkyrouteError as err:
        typer.echo(f"error: {err}", err=True)
        return EXIT_BAD_INPUT
    except MemoryError:
        typer.echo("error: out of memory; use a smaller or coarser map.", err=True)
        return EXIT_BAD_INPUT
    return 0


def _from_ctrl_c(exc: BaseException) -> bool:
    """True when `exc` comes, through Typer's exit, from a KeyboardInterrupt (Typer exits with 130, silently)."""
    seen = exc.__context__
    while seen is not None:
        if isinstance(seen, KeyboardInterrupt):
            return True
        seen = seen.__cause__ or seen.__context__
    return False


if __name__ == "__main__":
    sys.exit(main())
