"""``skyroute campaign``: simulate a measurement campaign over a scenario, the logs and the true map."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..config import CAMPAIGN_SHADOW_DECORRELATION_M as SHADOW_DECORRELATION_M
from ..config import CAMPAIGN_SHADOW_STD_DB as SHADOW_STD_DB
from ..config import CAMPAIGN_SHADOW_VERTICAL_DECORRELATION_M as SHADOW_VERTICAL_DECORRELATION_M
from ._options import ScenarioOption, help_panels
from ._progress import Progress, ProgressOption, QuietOption, make_console, plural

TRUTH_FILE = "truth.npz"


def parse_altitudes(text: str, option: str) -> list[float]:
    """Metres separated by commas (``20,60,100``), each once, or one sentence naming `option`."""
    from ..errors import InvalidInputError

    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InvalidInputError(
            f"{option} takes metres separated by commas, such as 20,60,100; got {text!r}."
        ) from None
    if not values or len(set(values)) != len(values):
        raise InvalidInputError(f"{option} needs one or more different altitudes, got {text!r}.")
    return sorted(values)


@help_panels(
    {
        "Campaign": ("scenario", "altitudes", "pattern", "spacing_m", "sample_every_m", "noise_db", "seed"),
        "Shadowing": ("shadow_db", "decorrelation_m", "vertical_decorrelation_m"),
        "Output": ("out", "layout", "quiet", "show_progress"),
    }
)
def campaign_command(
    scenario: ScenarioOption,
    out: Annotated[
        Path,
        typer.Option(
            "--out",
            help=f"Folder for the logs (60m.csv, one per altitude) and the true map ({TRUTH_FILE}).",
            metavar="DIR",
        ),
    ],  # fmt: skip
    altitudes: Annotated[
        str, typer.Option("--altitudes", help="Altitudes flown, m above ground, comma-separated.", metavar="M,M,...")
    ] = "20,60,100",
    pattern: Annotated[str, typer.Option("--pattern", help="lawnmower or random.", metavar="NAME")] = "lawnmower",
    spacing_m: Annotated[
        float, typer.Option("--spacing-m", help="Distance between the lawnmower's lines, m.", metavar="M")
    ] = 50.0,
    sample_every_m: Annotated[
        float | None,
        typer.Option(
            "--sample-every-m", help="Distance between logged rows along the track (default: a cell).", metavar="M"
        ),
    ] = None,  # fmt: skip
    noise_db: Annotated[
        float, typer.Option("--noise-db", help="Standard deviation of each logged value's error, dB.", metavar="DB")
    ] = 2.0,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the shadow fading, tracks and noise.", metavar="S")] = 0,
    shadow_db: Annotated[
        float, typer.Option("--shadow-db", help="Standard deviation of the shadow fading, dB.", metavar="DB")
    ] = SHADOW_STD_DB,
    decorrelation_m: Annotated[
        float,
        typer.Option("--decorrelation-m", help="Horizontal decorrelation distance of the shadowing, m.", metavar="M"),
    ] = SHADOW_DECORRELATION_M,  # fmt: skip
    vertical_decorrelation_m: Annotated[
        float,
        typer.Option(
            "--vertical-decorrelation-m", help="Vertical decorrelation distance of the shadowing, m.", metavar="M"
        ),
    ] = SHADOW_VERTICAL_DECORRELATION_M,  # fmt: skip
    layout: Annotated[
        str,
        typer.Option(
            "--layout",
            help="tidy (skyroute's CSV) or drive-test (the export layout; needs a geo frame).",
            metavar="NAME",
        ),
    ] = "tidy",  # fmt: skip
    quiet: QuietOption = False,
    show_progress: ProgressOption = False,
) -> None:
    """Fly a simulated measurement campaign over a scenario, shadow fading on: logs, and the truth to score against."""
    from .._atomic import check_output_dir
    from ..errors import InvalidInputError
    from ..experiments.campaign import LOG_FORMATS, Shadowing, simulate, write_logs
    from ._options import load_scenario

    folder = check_output_dir(out, "--out")
    alts = parse_altitudes(altitudes, "--altitudes")
    if layout not in LOG_FORMATS:
        raise InvalidInputError(f"--layout is one of {', '.join(LOG_FORMATS)}, got {layout!r}.")
    s = load_scenario(scenario)
    if layout == "drive-test" and s.area.frame is None:
        raise InvalidInputError("--layout drive-test writes latitude and longitude; give the scenario [area] anchor.")
    with Progress("skyroute campaign", quiet=quiet, lines=show_progress) as progress:
        progress.update(f"flying {plural(len(alts), 'altitude')}")
        meas, truth = simulate(
            s, altitudes_m=alts, pattern=pattern, spacing_m=spacing_m, noise_db=noise_db, seed=seed,
            sample_every_m=sample_every_m, shadowing=Shadowing(shadow_db, decorrelation_m, vertical_decorrelation_m),
        )  # fmt: skip
        progress.update("writing the logs")
        written = write_logs(meas, folder, layout)
        truth.volume().save(folder / TRUTH_FILE)
    console = make_console()
    sigma = ", ".join(f"{a:g} m {sd:.1f} dB" for a, sd in truth.shadow_std_db.items())
    console.print(
        f"{plural(len(meas), 'row')} at {plural(len(alts), 'altitude')} ({pattern}, {spacing_m:g} m apart, noise "
        f"{noise_db:g} dB); shadow fading {sigma}, decorrelation "
        f"{truth.scenario.propagation.shadow_decorrelation_m:g} m across, {vertical_decorrelation_m:g} m in height."
    )
    console.print(f"-> {', '.join(str(p) for p in written)}, {folder / TRUTH_FILE}")
