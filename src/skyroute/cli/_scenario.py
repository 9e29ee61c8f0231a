"""``skyroute scenario``: the shipped scenarios, listed or printed as a TOML to start from."""

from __future__ import annotations

from typing import Annotated

import typer

from ._options import Command, Group

scenario_app = typer.Typer(
    cls=Group,
    help="The scenarios shipped with skyroute: list them, or print one as a TOML file to edit.",
    no_args_is_help=True,
)


@scenario_app.command("list", cls=Command)
def list_command() -> None:
    """List the shipped scenarios, each with its one-line description."""
    from ..radio.scenario import packaged_scenario_description, packaged_scenarios

    for name in packaged_scenarios():
        typer.echo(f"{name}\t{packaged_scenario_description(name)}")


@scenario_app.command("show", cls=Command)
def show_command(
    name: Annotated[str, typer.Argument(help="A shipped scenario (skyroute scenario list).", metavar="NAME")],
) -> None:
    """Print a shipped scenario as commented TOML: ``skyroute scenario show paper > my.toml``."""
    from ..radio.scenario import packaged_scenario_path

    typer.echo(packaged_scenario_path(name).read_text(encoding="utf-8"), nl=False)
