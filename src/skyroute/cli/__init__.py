"""The ``skyroute`` command line.

Each sub-command lives in a module of its own; this module builds the Typer
application and turns every :class:`~skyroute.errors.SkyrouteError` into one
sentence on standard error and exit status 1.
"""

from __future__ import annotations

import sys

import typer

from ..errors import SkyrouteError

app = typer.Typer(
    name="skyroute",
    help="Quality-aware trajectory planning for cellular-connected UAVs.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

EXIT_BAD_INPUT = 1


@app.callback()
def _root() -> None:
    """Quality-aware trajectory planning for cellular-connected UAVs."""


def _register() -> None:
    from . import _map, _pareto, _plan, _reproduce, _sweep  # noqa: F401  (each module adds its command to `app`)


_register()


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``skyroute`` script."""
    try:
        app(args=argv, standalone_mode=True)
    except SystemExit as exit_:
        return int(exit_.code or 0)
    except SkyrouteError as err:
        typer.echo(f"error: {err}", err=True)
        return EXIT_BAD_INPUT
    except MemoryError:
        typer.echo("error: out of memory; use a smaller or coarser map.", err=True)
        return EXIT_BAD_INPUT
    return 0


if __name__ == "__main__":
    sys.exit(main())
