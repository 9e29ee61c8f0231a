"""``skyroute learn``: a quality volume learned from measurement logs, with its uncertainty, and its validation."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from ._campaign import parse_altitudes
from ._options import help_panels
from ._progress import Progress, ProgressOption, QuietOption, make_console, plural


def _read_all(logs: list[Path], alt_m: float | None, alt_from_name: bool, console):
    """The measurements of every path, as one table; what each reading dropped is printed."""
    from ..measurements import Measurements, pandas, read

    parts = [read(p, alt_m=alt_m, alt_from_name=alt_from_name) for p in logs]
    for p, m in zip(logs, parts, strict=True):
        console.print(f"{p}: {m.summary()}")
    if len(parts) == 1:
        return parts[0]
    pd = pandas()
    frames = {m.frame for m in parts}
    if len(frames) > 1 and not all({"lat", "lon"} <= set(m.table.columns) for m in parts):
        from ..errors import InvalidInputError

        raise InvalidInputError("the logs are in different map frames; read them in one folder or one frame.")
    neighbours, offset = [], 0
    for m in parts:
        if m.neighbours is not None and len(m.neighbours):
            nb = m.neighbours.copy()
            nb["row"] = nb["row"].to_numpy() + offset
            neighbours.append(nb)
        offset += len(m)
    dropped: dict[str, int] = {}
    for m in parts:
        for reason, n in m.dropped.items():
            dropped[reason] = dropped.get(reason, 0) + n
    table = pd.concat([m.table for m in parts], ignore_index=True)
    return Measurements(
        table, pd.concat(neighbours, ignore_index=True) if neighbours else None,
        tuple(s for m in parts for s in m.sources), dropped, parts[0].frame if len(frames) == 1 else None,
    )  # fmt: skip


@help_panels(
    {
        "Input": ("quantity", "alt_m", "alt_from_name", "scenario"),
        "Learning": ("method", "trend", "threshold_db"),
        "Output": ("out", "altitudes", "resolution", "quiet", "show_progress"),
        "Validation": ("validate", "report", "block_m", "folds"),
    }
)
def learn_command(
    logs: Annotated[
        list[Path],
        typer.Argument(help="Measurement files or folders (tidy CSV/Parquet, drive-test, ULog).", metavar="LOGS"),
    ],
    out: Annotated[
        Path,
        typer.Option(
            "--out", help="The learned QualityVolume (.npz): soft outage, mean and std layers.", metavar="FILE"
        ),
    ],  # fmt: skip
    quantity: Annotated[str, typer.Option("--quantity", help="The column learned.", metavar="NAME")] = "sinr_db",
    alt_m: Annotated[
        float | None, typer.Option("--alt-m", help="Altitude of every row of logs that carry none, m.", metavar="M")
    ] = None,
    alt_from_name: Annotated[
        bool, typer.Option("--alt-from-name", help="Take each file's altitude from its name (60m.csv).", metavar="")
    ] = False,
    scenario: Annotated[
        str | None,
        typer.Option(
            "--scenario",
            help="The network's radio model as the trend: a shipped scenario or a .toml file.",
            metavar="NAME|FILE",
        ),
    ] = None,  # fmt: skip
    method: Annotated[str, typer.Option("--method", help="kriging or knn.", metavar="NAME")] = "kriging",
    trend: Annotated[
        str | None,
        typer.Option(
            "--trend",
            help="none, altitude or scenario (default: scenario with --scenario, else altitude).",
            metavar="NAME",
        ),
    ] = None,  # fmt: skip
    noise_db: Annotated[
        float | None,
        typer.Option(
            "--noise-db",
            help="The logs' known measurement noise (standard deviation), dB: the rest of the nugget stays in the "
            "map's own uncertainty (kriging).",
            metavar="DB",
        ),
    ] = None,  # fmt: skip
    threshold_db: Annotated[
        float | None,
        typer.Option("--threshold-db", help="Outage threshold, dB (default: the scenario's, else -3).", metavar="DB"),
    ] = None,
    altitudes: Annotated[
        str | None,
        typer.Option("--altitudes", help="The volume's altitudes, m (default: the logged ones).", metavar="M,M,..."),
    ] = None,
    resolution: Annotated[
        float,
        typer.Option(
            "--resolution",
            help="The volume's cell size, m (over the scenario's area with --scenario, else the samples' extent).",
            metavar="M",
        ),
    ] = 10.0,  # fmt: skip
    validate: Annotated[
        bool,
        typer.Option(
            "--validate", help="Block cross-validation and a held-out altitude, beside the baselines.", metavar=""
        ),
    ] = False,  # fmt: skip
    report: Annotated[
        Path | None,
        typer.Option(
            "--report", help="Folder for the validation's report.md and figures (implies --validate).", metavar="DIR"
        ),
    ] = None,  # fmt: skip
    block_m: Annotated[
        float, typer.Option("--block-m", help="Side of the validation's blocks, m.", metavar="M")
    ] = 100.0,
    folds: Annotated[int, typer.Option("--folds", help="Folds of the block cross-validation.", metavar="N")] = 5,
    quiet: QuietOption = False,
    show_progress: ProgressOption = False,
) -> None:
    """Learn the quality map from measurement logs: a volume to plan on, and with --validate how good it is."""
    import numpy as np

    from .._atomic import check_output, check_output_dir
    from ..errors import InvalidInputError
    from ..learn import METHODS, TRENDS, learn
    from ..learn._trend import altitude_layers
    from ..qmap import DEFAULT_THRESHOLD_DB
    from ._options import load_scenario

    target = check_output(out, (".npz",), "--out")
    assert target is not None
    folder = None if report is None else check_output_dir(report, "--report")
    if method not in METHODS:
        raise InvalidInputError(f"--method is one of {', '.join(METHODS)}, got {method!r}.")
    if trend is not None and trend not in TRENDS:
        raise InvalidInputError(f"--trend is one of {', '.join(TRENDS)}, got {trend!r}.")
    if trend is not None and method == "knn":
        raise InvalidInputError("--trend applies to kriging; kNN has none.")
    if noise_db is not None and method == "knn":
        raise InvalidInputError("--noise-db applies to kriging; kNN's spread is its neighbours'.")
    if trend == "scenario" and scenario is None:
        raise InvalidInputError("--trend scenario needs --scenario, the network's radio model.")
    alts = None if altitudes is None else parse_altitudes(altitudes, "--altitudes")
    s = None if scenario is None else load_scenario(scenario)
    chosen_trend = trend or ("scenario" if s is not None else "altitude")
    threshold = threshold_db if threshold_db is not None else (
        s.quality.threshold_db if s is not None else DEFAULT_THRESHOLD_DB
    )  # fmt: skip
    console = make_console()
    meas = _read_all(list(logs), alt_m, alt_from_name, console)
    options: dict[str, Any] = {"method": method} | (
        {"trend": chosen_trend, "scenario": s} if method == "kriging" else {}
    )
    if noise_db is not None:
        options["noise_db"] = noise_db
    with Progress("skyroute learn", quiet=quiet, lines=show_progress) as progress:
        progress.update(f"learning {quantity} from {plural(len(meas.flying()), 'row')}")
        lm = learn(meas, quantity, **options)
        if alts is None:
            flying = meas.flying().values("alt_m")
            keys = altitude_layers(flying)
            alts = sorted(float(np.mean(flying[keys == k])) for k in np.unique(keys))
        progress.update(f"predicting {plural(len(alts), 'layer')} at {resolution:g} m")
        extent = None  # the samples' bounding box; with a scenario, its mapped area
        if s is not None:
            (x0, y0), (n, m), r = s.area.origin_m, s.area.cells, s.area.resolution_m
            extent = (x0, x0 + n * r, y0, y0 + m * r)
        volume = lm.to_volume(resolution, alts, threshold, extent)
        volume.save(target)
        validation = None
        if validate or folder is not None:
            from ..learn.validate import validate as run_validation

            splits = ("block CV", "held-out altitude") if len(alts) > 1 else ("block CV",)
            learn_options = (
                {k: v for k, v in options.items() if k in ("trend", "noise_db")} if method == "kriging" else {}
            )
            validation = run_validation(
                meas, quantity, threshold_db=threshold, scenario=s, block_m=block_m, folds=folds,
                learn_options=learn_options, splits=splits, progress=progress.update,
            )  # fmt: skip
    console.print(repr(lm))
    shares = ", ".join(f"{a:g} m {100 * volume.outage[:, :, k].mean():.1f} %" for k, a in enumerate(volume.altitudes_m))
    console.print(f"outage (P > 0.5) below {threshold:g} dB: {shares}")
    written = [str(target)]
    if validation is not None:
        from ..learn.validate import report_markdown, slice_of, write_report

        console.print(report_markdown(validation), markup=False)
        if folder is not None:
            written += [str(p) for p in write_report(validation, folder, slice_of(lm, meas, resolution))]
    console.print(f"-> {', '.join(written)}")
