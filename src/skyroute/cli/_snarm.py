"""``skyroute snarm``: the SNARM city rebuilt, and the exact optimum of its objective beside the learned returns."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._options import ProgressOption, QuietOption
from ._progress import Progress, make_console


def snarm_command(
    out: Annotated[Path, typer.Option("--out", help="Folder for report.md, the tables and figures.", metavar="DIR")],
    starts: Annotated[int, typer.Option("--starts", help="Starts drawn uniformly (seeded).", metavar="N")] = 2000,
    samples: Annotated[
        int | None, typer.Option("--samples", help="Fading draws a point (default: the scenario's 1000).", metavar="N")
    ] = None,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the starts.", metavar="S")] = 0,
    compat: Annotated[
        str,
        typer.Option(
            "--compat", help="none, or snarm-code: the published code's LOS defects (docs/snarm.md).", metavar="MODE"
        ),
    ] = "none",  # fmt: skip
    quiet: QuietOption = False,
    show_progress: ProgressOption = False,
) -> None:
    """Rebuild the SNARM city and plan its task: shortest, binary-map and optimal paths against the learned returns."""
    from .._atomic import check_output_dir
    from ..errors import InvalidInputError
    from ..experiments.snarm import report_markdown, run_snarm, write_outputs
    from ..radio import Scenario

    out = check_output_dir(out, "--out")
    if starts < 1:
        raise InvalidInputError(f"--starts must be at least 1, got {starts}.")
    if compat not in ("none", "snarm-code"):
        raise InvalidInputError(f"--compat is none or snarm-code, got {compat!r}.")
    s = Scenario.packaged("snarm").replace(buildings={"compat": compat})
    if samples is not None:
        s = s.replace(propagation={"fading_samples": samples})
    console = make_console()
    with Progress("skyroute snarm", quiet=quiet, lines=show_progress) as progress:
        study = run_snarm(s, starts=starts, seed=seed, progress=progress.update)
        progress.update("writing the tables and figures")
        write_outputs(study, out)
    console.print(report_markdown(study), markup=False)
    console.print(
        f"-> {out / 'report.md'}, methods.csv, returns.csv, outage_map.npz, city.png, outage_map.png, returns.png"
    )
