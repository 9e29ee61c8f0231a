"""Radio scenarios: every parameter of a map, validated, with the paper's as defaults.

A scenario is read from TOML (``Scenario.from_toml``) or built in Python;
pydantic checks each key and its range, and an error names the key. The
defaults are the paper's Table 1, with each value the paper leaves open
chosen here and the reason given beside it; ``scenarios/paper.toml`` spells
the same values out.
"""

from __future__ import annotations

import math
import os
import tomllib
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal, TypeAlias

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from ..errors import ScenarioError
from . import antenna, pathloss
from ._kernel import LOS_MODES
from .layout import DEFAULT_BORESIGHTS_DEG, LAYOUTS

# The allowed names are the keys of the tables the kernel dispatches on, so
# that a model added to one and not the other cannot exist.
if TYPE_CHECKING:
    LayoutName: TypeAlias = str
    PathLossName: TypeAlias = str
    AntennaName: TypeAlias = str
    LosName: TypeAlias = str
else:
    LayoutName = Literal[tuple(LAYOUTS)]
    PathLossName = Literal[tuple(pathloss.SCENARIOS)]
    AntennaName = Literal[tuple(antenna.MODELS)]
    LosName = Literal[tuple(LOS_MODES)]


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Network(_Section):
    """The deployment (paper, section 4.1 and Table 1)."""

    layout: LayoutName = "hex19"
    isd_m: Annotated[float, Field(gt=0, le=100_000)] = 500.0
    bs_height_m: Annotated[float, Field(gt=0, le=500)] = 25.0
    tx_power_dbm: Annotated[float, Field(ge=-50, le=80)] = 46.0
    # Not stated in the paper; 3GPP system evaluations of a 19-site layout use
    # wrap-around so that every cell sees a full ring of interferers.
    wrap_around: bool = True
    sector_boresights_deg: tuple[float, float, float] = DEFAULT_BORESIGHTS_DEG


class Carrier(_Section):
    frequency_ghz: Annotated[float, Field(gt=0.5, le=100)] = 28.0
    bandwidth_mhz: Annotated[float, Field(gt=0, le=2000)] = 20.0


class Antenna(_Section):
    """BS antenna (see :mod:`skyroute.radio.antenna`)."""

    # The paper's "3GPP extended antenna model" names no array. Default: the
    # TR 38.901 section 7.8 calibration column, 10 x 1 elements at 0.5
    # wavelength, 12 degrees electrical downtilt; "36.814-3d" is the other reading.
    model: AntennaName = "38.901-column"
    elements: Annotated[int, Field(ge=1, le=256)] = 10
    spacing_wavelengths: Annotated[float, Field(gt=0, le=4)] = 0.5
    electrical_tilt_deg: Annotated[float, Field(ge=-90, le=90)] = 12.0
    mechanical_tilt_deg: Annotated[float, Field(ge=-90, le=90)] = 0.0


class UE(_Section):
    """The UAV receiver."""

    height_m: float | tuple[float, ...] = 200.0
    # TR 36.777 evaluations: UAV noise figure 9 dB, omnidirectional 0 dBi antenna.
    noise_figure_db: Annotated[float, Field(ge=0, le=30)] = 9.0
    antenna_gain_dbi: Annotated[float, Field(ge=-30, le=30)] = 0.0

    @field_validator("height_m")
    @classmethod
    def _heights_not_empty(cls, v):
        if isinstance(v, tuple) and not v:
            raise ValueError("at least one height is needed")
        return v

    @property
    def heights_m(self) -> tuple[float, ...]:
        return self.height_m if isinstance(self.height_m, tuple) else (self.height_m,)


class Propagation(_Section):
    scenario: PathLossName = "UMa-AV"
    # The paper assumes LOS at 200 m, which TR 36.777 Table B-1 also gives.
    los: LosName = "always"
    # Not mentioned by the paper: off, for a deterministic map.
    shadow_fading: bool = False
    shadow_decorrelation_m: Annotated[float, Field(gt=0, le=10_000)] = 25.0
    seed: Annotated[int, Field(ge=0)] = 0
    # 1.0: every other cell transmits at full power (the usual full-buffer load).
    interference_load: Annotated[float, Field(ge=0, le=1)] = 1.0


class Area(_Section):
    """The mapped grid: N x M cells from the lower-left corner `origin_m`."""

    # The paper's focus area is 61 x 61 cells of 10 m; its position in the
    # network is not given. Default: centred on the central site.
    origin_m: tuple[float, float] = (-305.0, -305.0)
    cells: tuple[Annotated[int, Field(ge=1, le=100_000)], Annotated[int, Field(ge=1, le=100_000)]] = (61, 61)
    resolution_m: Annotated[float, Field(gt=0, le=10_000)] = 10.0


class Quality(_Section):
    threshold_db: Annotated[float, Field(ge=-100, le=100)] = -3.0


class Scenario(_Section):
    """A complete radio scenario; the defaults are the paper's.

    Examples
    --------
    >>> s = Scenario.paper()
    >>> s.carrier.frequency_ghz, s.ue.height_m, s.antenna.model
    (28.0, 200.0, '38.901-column')
    >>> s.replace(ue={"height_m": 100.0}).ue.height_m
    100.0
    """

    network: Network = Network()
    carrier: Carrier = Carrier()
    antenna: Antenna = Antenna()
    ue: UE = UE()
    propagation: Propagation = Propagation()
    area: Area = Area()
    quality: Quality = Quality()

    @model_validator(mode="after")
    def _heights_in_model_range(self):
        lo, hi = pathloss.SCENARIOS[self.propagation.scenario].height_range_m
        for h in self.ue.heights_m:
            if not (math.isfinite(h) and lo <= h <= hi):
                raise ValueError(
                    f"ue.height_m {h:g} is outside the {self.propagation.scenario} model's range, {lo:g} to {hi:g} m"
                )
        return self

    @classmethod
    def paper(cls) -> Scenario:
        """The paper's scenario (Table 1) with the choices documented above."""
        return cls()

    @classmethod
    def from_dict(cls, data: dict, source: str = "scenario") -> Scenario:
        """Validate a nested dict; errors become one :class:`ScenarioError` naming the key."""
        try:
            return cls.model_validate(data)
        except ValidationError as err:
            raise ScenarioError(f"{source}: {_describe(err)}") from None

    @classmethod
    def from_toml(cls, path: str | os.PathLike) -> Scenario:
        """Read and validate a TOML scenario file."""
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as err:
            raise ScenarioError(f"{path}: cannot read the scenario file ({err.strerror}).") from None
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as err:
            raise ScenarioError(f"{path}: not valid TOML ({err}).") from None
        return cls.from_dict(data, str(path))

    def replace(self, **sections) -> Scenario:
        """A copy with some keys changed: ``s.replace(ue={"height_m": 100})``."""
        data = self.model_dump()
        for name, values in sections.items():
            if name not in data:
                raise ScenarioError(f"unknown section {name!r}; sections: {', '.join(data)}.")
            data[name].update(values)
        return Scenario.from_dict(data)

    def to_dict(self) -> dict:
        """All values, resolved, as plain Python data (JSON-ready)."""
        return self.model_dump(mode="json")


def _describe(err: ValidationError) -> str:
    first = err.errors()[0]
    loc = ".".join(str(p) for p in first["loc"] if not isinstance(p, int))
    kind = first["type"]
    if kind == "extra_forbidden":
        section = ".".join(str(p) for p in first["loc"][:-1])
        model: Any = Scenario
        for part in first["loc"][:-1]:
            model = model.model_fields[str(part)].annotation
        allowed = ", ".join(model.model_fields)
        return f"unknown key '{loc}'" + (
            f"; the [{section}] keys are: {allowed}." if section else f"; sections are: {allowed}."
        )
    message = first["msg"]
    if kind == "value_error":
        message = message.removeprefix("Value error, ")
        return f"{message}." if not loc else f"{loc}: {message}."
    got = first.get("input")
    return f"{loc}: {message[0].lower() + message[1:]} (got {got!r})."
