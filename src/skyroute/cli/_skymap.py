"""``skyroute skymap``: the SKYMAP benchmark rebuilt, every row of its Tables 8 and 9, and exact length budgets."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._options import ProgressOption, QuietOption
from ._progress import Progress, make_console


def skymap_command(
    out: Annotated[Path, typer.Option("--out", help="Folder for report.md, pairs.csv and the figures.", metavar="DIR")],
    cities: Annotated[
        str | None,
        typer.Option("--cities", help="City seeds: a range (1-5, the default) or a list (1,3).", metavar="SEEDS"),
    ] = None,
    pairs: Annotated[int, typer.Option("--pairs", help="Pairs a city (seeded).", metavar="N")] = 40,
    compat: Annotated[
        str,
        typer.Option(
            "--compat", help="none, or skymap-code: the published code's choices (docs/skymap.md).", metavar="MODE"
        ),
    ] = "none",
    city: Annotated[
        Path | None,
        typer.Option("--city", help="A city given as arrays (docs/skymap.md) instead of --cities.", metavar="FILE.npz"),
    ] = None,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the samples, pairs and Monte Carlo.", metavar="S")] = 0,
    quiet: QuietOption = False,
    show_progress: ProgressOption = False,
) -> None:
    """Rebuild the SKYMAP cities and plan their pairs: every row of Tables 8 and 9, and the exact length budgets."""
    from .._atomic import check_output_dir
    from ..errors import InvalidInputError
    from ..experiments.skymap import COMPAT, OUTPUTS, parse_cities, report_markdown, run_skymap, write_outputs
    from ..experiments.skymap_city import load

    out = check_output_dir(out, "--out")
    if pairs < 1:
        raise InvalidInputError(f"--pairs must be at least 1, got {pairs}.")
    if compat not in ("none", *COMPAT):
        raise InvalidInputError(f"--compat is none or {', '.join(COMPAT)}, got {compat!r}.")
    if city is not None and cities is not None:
        raise InvalidInputError("give --city or --cities, not both: a city given as arrays is the only city studied.")
    ids = parse_cities(cities or "1-5")
    given = load(city) if city is not None else None
    console = make_console()
    with Progress("skyroute skymap", quiet=quiet, lines=show_progress) as progress:
        study = run_skymap(ids, pairs=pairs, seed=seed, compat=None if compat == "none" else compat, city=given,
                           progress=progress.update)  # fmt: skip
        progress.update("writing the report, the table and the figures")
        write_outputs(study, out)
    console.print(report_markdown(study), markup=False)
    console.print(f"-> {out / OUTPUTS[0]}, " + ", ".join(OUTPUTS[1:]))
