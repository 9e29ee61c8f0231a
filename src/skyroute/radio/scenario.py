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
import warnings
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal, TypeAlias

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from .._memory import check_file_size
from ..config import MAX_SCENARIO_BYTES
from ..errors import InvalidInputError, ScenarioError
from ..geo import GeoFrame
from . import antenna, pathloss
from ._kernel import LOS_MODES
from ._renamed import renamed_keys, warn_renamed
from .layout import DEFAULT_BORESIGHTS_DEG, LAYOUTS

# The allowed names are the keys of the tables the kernel dispatches on, so
# that a model added to one and not the other cannot exist.
if TYPE_CHECKING:
    LayoutName: TypeAlias = str
    PathLossName: TypeAlias = str
    AntennaName: TypeAlias = str
    LosName: TypeAlias = str
    PresetName: TypeAlias = str
    CombineName: TypeAlias = str
else:
    LayoutName = Literal[(*LAYOUTS, "sites", "positions")]
    PathLossName = Literal[tuple(pathloss.SCENARIOS)]
    AntennaName = Literal[tuple(antenna.MODELS)]
    LosName = Literal[tuple(LOS_MODES)]
    PresetName = Literal[tuple(antenna.PRESETS)]
    CombineName = Literal[antenna.COMBINES]


# The sections with renamed keys (radio/_renamed.py), by class.
_SECTION_OF = {"UE": "ue", "Propagation": "propagation", "BuildingsSection": "buildings"}


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    @model_validator(mode="before")
    @classmethod
    def _renamed(cls, data: Any) -> Any:
        # A key's old name (a users' scenario file, a keyword of replace) still reads, with a warning.
        return renamed_keys(_SECTION_OF.get(cls.__name__, ""), data)


class Network(_Section):
    """The deployment (paper, section 4.1 and Table 1)."""

    layout: LayoutName = "hex19"
    isd_m: Annotated[float, Field(gt=0, le=100_000)] = 500.0
    bs_height_m: Annotated[float, Field(gt=0, le=500)] = 25.0
    tx_power_dbm: Annotated[float, Field(ge=-50, le=80)] = 46.0
    # Not stated in the paper. 3GPP system evaluations wrap a 19-site layout
    # around; the paper's pairs exist only without it (docs/reproduction.md),
    # as in a study of one 19-site cluster.
    wrap_around: bool = False
    sector_boresights_deg: tuple[float, float, float] = DEFAULT_BORESIGHTS_DEG
    # layout = "sites": the cells come from this CSV (skyroute.radio.sites), relative to the TOML's folder;
    # its rows give each cell's height, azimuth, tilts and power, in place of the keys above.
    sites_file: str | None = None
    # layout = "positions": one cell a site at these [x, y] metres of the map frame, boresight along x, at
    # bs_height_m and tx_power_dbm (for an antenna omni in azimuth, as "vertical-omni").
    site_positions_m: tuple[tuple[float, float], ...] | None = None
    # "rooftop": each cell's antenna stands at least roof_clearance_m above the roof under its site (the
    # [buildings] section's), so at max(its height, roof + clearance); "mast": at its height.
    mount: Literal["mast", "rooftop"] = "mast"
    roof_clearance_m: Annotated[float, Field(ge=0, le=100)] = 3.0

    @model_validator(mode="after")
    def _sites_file_with_sites(self):
        if self.layout == "sites":
            if self.sites_file is None:
                raise ValueError('network.layout = "sites" needs network.sites_file, a CSV of the cells')
            if self.wrap_around:
                raise ValueError("network.wrap_around repeats the hex19 layout and cannot apply to a sites file")
        elif self.sites_file is not None:
            raise ValueError(f'network.sites_file is read only with layout = "sites", not {self.layout!r}')
        if self.layout == "positions":
            if not self.site_positions_m:
                raise ValueError('network.layout = "positions" needs network.site_positions_m, a list of [x, y] m')
            if not all(math.isfinite(v) for xy in self.site_positions_m for v in xy):
                raise ValueError("network.site_positions_m must hold finite numbers of metres")
            if self.wrap_around:
                raise ValueError("network.wrap_around repeats the hex19 layout and cannot apply to listed positions")
        elif self.site_positions_m is not None:
            raise ValueError(f'network.site_positions_m is read only with layout = "positions", not {self.layout!r}')
        return self


class Carrier(_Section):
    frequency_ghz: Annotated[float, Field(gt=0.5, le=100)] = 28.0
    bandwidth_mhz: Annotated[float, Field(gt=0, le=2000)] = 20.0


# Keys that belong to one kind of antenna model.
_COLUMN_KEYS = {"elements": 10, "spacing_wavelengths": 0.5}  # TR 38.901 section 7.8 calibration column
_PATTERN_KEYS = (
    "g_max_dbi",
    "phi_3db_deg",
    "fbr_db",
    "theta_3db_deg",
    "sll_upper_db",
    "sll_lower_db",
    "combine",
    "cap_db",
)
# Electrical tilt when none is given: the calibration column's 12 degrees (TR
# 38.901 section 7.8), and the Kathrein panel's 6 degrees for the extended model.
_DEFAULT_TILT_DEG = {"38.901-column": 12.0, "36.814-3d": 12.0, "3gpp-extended": 6.0, "vertical-omni": 12.0}


class Antenna(_Section):
    """BS antenna (see :mod:`skyroute.radio.antenna` and ``docs/radio.md``).

    `model` picks the pattern. ``"3gpp-extended"`` takes a `preset` (default
    ``"kathrein-742215"``) and any of its parameters, each overriding the
    preset's; ``"36.814-3d"`` is that model with the TR 36.814 preset. Keys
    that do not apply to the model are refused, and those left out are filled
    from the model's defaults, so that a resolved scenario states every value.
    """

    # Table 1's "3GPP extended antenna model": Gunnarsson et al. (VTC 2008-Fall).
    model: AntennaName = "3gpp-extended"
    preset: PresetName | None = None
    g_max_dbi: Annotated[float, Field(ge=-20, le=40)] | None = None
    phi_3db_deg: Annotated[float, Field(gt=0, le=360)] | None = None
    fbr_db: Annotated[float, Field(ge=0, le=80)] | None = None
    theta_3db_deg: Annotated[float, Field(gt=0, le=180)] | None = None
    sll_upper_db: Annotated[float, Field(ge=-80, le=0)] | None = None
    sll_lower_db: Annotated[float, Field(ge=-80, le=0)] | None = None
    combine: CombineName | None = None
    cap_db: Annotated[float, Field(ge=0, le=100)] | None = None
    elements: Annotated[int, Field(ge=1, le=256)] | None = None
    spacing_wavelengths: Annotated[float, Field(gt=0, le=4)] | None = None
    electrical_tilt_deg: Annotated[float, Field(ge=-90, le=90)] | None = None
    mechanical_tilt_deg: Annotated[float, Field(ge=-90, le=90)] = 0.0

    @model_validator(mode="before")
    @classmethod
    def _resolve(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        data = dict(data)
        model = data.get("model", "3gpp-extended")
        if model not in antenna.MODELS:
            return data  # the field's own check names the allowed models
        spec = antenna.MODELS[model]
        given = {k for k, v in data.items() if v is not None}
        if spec.code != antenna.COLUMN and given & set(_COLUMN_KEYS):
            key = sorted(given & set(_COLUMN_KEYS))[0]
            raise ValueError(f"antenna.{key} applies to model '38.901-column' only, not to {model!r}")
        if not spec.configurable and given & {"preset", *_PATTERN_KEYS}:
            key = sorted(given & {"preset", *_PATTERN_KEYS})[0]
            raise ValueError(f"antenna.{key} applies to model '3gpp-extended' only; {model!r} has a fixed pattern")
        if model not in _DEFAULT_TILT_DEG and "electrical_tilt_deg" in given:
            raise ValueError(f"antenna.electrical_tilt_deg does not apply to {model!r}, which has no electrical tilt")
        if spec.code == antenna.COLUMN:
            for key, default in _COLUMN_KEYS.items():
                if data.get(key) is None:
                    data[key] = default
        if model in _DEFAULT_TILT_DEG and data.get("electrical_tilt_deg") is None:
            data["electrical_tilt_deg"] = _DEFAULT_TILT_DEG[model]
        if spec.configurable:
            preset_name = data.get("preset") or spec.preset
            data["preset"] = preset_name
            preset = antenna.PRESETS.get(str(preset_name))
            if preset is not None:
                for key in _PATTERN_KEYS:
                    if data.get(key) is None:
                        data[key] = getattr(preset, key)
        return data

    @property
    def kernel_model(self) -> int:
        """The kernel's code for this model (:mod:`skyroute.radio.antenna`)."""
        return antenna.MODELS[self.model].code

    def pattern(self, electrical_tilt_deg: float | None = None, preset: str | None = None) -> antenna.Pattern:
        """The element's pattern parameters, as the kernel reads them.

        `electrical_tilt_deg` (default: this antenna's) and `preset` (a cell
        of a sites file with a panel of its own) override the scenario's.
        """
        spec = antenna.MODELS[self.model]
        if spec.code == antenna.ISOTROPIC:
            return antenna.NO_PATTERN
        etilt = self.electrical_tilt_deg if electrical_tilt_deg is None else electrical_tilt_deg
        tilt = float(etilt or 0.0) if spec.tilted_pattern else 0.0
        if preset is not None or not spec.configurable:
            chosen = preset if preset is not None else spec.preset
            assert chosen is not None
            return antenna.PRESETS[chosen].pattern(tilt)
        return antenna.Pattern(
            float(self.g_max_dbi or 0.0),
            float(self.phi_3db_deg or 0.0),
            float(self.fbr_db or 0.0),
            float(self.theta_3db_deg or 0.0),
            tilt,
            float(self.sll_upper_db or 0.0),
            float(self.sll_lower_db or 0.0),
            self.combine == "capped",
            float(self.cap_db or 0.0),
        )

    @property
    def peak_gain_dbi(self) -> float:
        """Peak gain of the antenna, dBi (with the column's ``10 log10 M``)."""
        return antenna.peak_gain_dbi(self.kernel_model, self.pattern(), self.elements or 1)

    def gain_dbi(self, theta_deg: float, phi_deg: float) -> float:
        """Gain toward zenith `theta_deg` and azimuth `phi_deg` of the antenna frame, dBi."""
        return antenna.gain_dbi(
            self.kernel_model,
            self.pattern(),
            float(theta_deg),
            float(phi_deg),
            int(self.elements or 1),
            float(self.spacing_wavelengths or 0.5),
            float(self.electrical_tilt_deg or 0.0),
        )

    def summary(self) -> str:
        """One line naming the pattern, its parameters and its peak gain."""
        p = self.pattern()
        tilt = f", electrical tilt {self.electrical_tilt_deg:g} deg" if self.electrical_tilt_deg is not None else ""
        mech = f", mechanical tilt {self.mechanical_tilt_deg:g} deg" if self.mechanical_tilt_deg else ""
        if self.kernel_model == antenna.ISOTROPIC:
            return f"isotropic, 0 dBi{mech}"
        name = f"{self.model} ({self.preset})" if self.preset else self.model
        column = f", {self.elements} x 1 column at {self.spacing_wavelengths:g} wavelength" if self.elements else ""
        rule = f"capped at {p.cap_db:g} dB" if p.capped else "additive"
        # A zero front-to-back ratio leaves no horizontal cut (A_H = 0): the pattern is omni in azimuth.
        azimuth = f"phi_3dB {p.phi_3db_deg:g} deg, FBR {p.fbr_db:g} dB" if p.fbr_db else "omni in azimuth"
        return (
            f"{name}: G_m {p.g_max_dbi:g} dBi, {azimuth}, theta_3dB "
            f"{p.theta_3db_deg:g} deg, SLL {p.sll_upper_db:g} / {p.sll_lower_db:g} dB (above / below), {rule}"
            f"{column}{tilt}{mech}; peak {self.peak_gain_dbi:.1f} dBi"
        )


class UE(_Section):
    """The UAV receiver: its altitude above the ground, one or several (metres), and its radio."""

    altitude_m: float | tuple[float, ...] = 200.0
    # TR 36.777 evaluations: UAV noise figure 9 dB, omnidirectional 0 dBi antenna.
    noise_figure_db: Annotated[float, Field(ge=0, le=30)] = 9.0
    antenna_gain_dbi: Annotated[float, Field(ge=-30, le=30)] = 0.0

    @field_validator("altitude_m")
    @classmethod
    def _altitudes_not_empty(cls, v):
        if isinstance(v, tuple) and not v:
            raise ValueError("at least one altitude is needed")
        return v

    @property
    def altitudes_m(self) -> tuple[float, ...]:
        """The UAV altitudes, metres, as a tuple (one or several)."""
        return self.altitude_m if isinstance(self.altitude_m, tuple) else (self.altitude_m,)

    @property
    def height_m(self) -> float | tuple[float, ...]:
        """Deprecated name of `altitude_m`."""
        warn_renamed("UE.height_m", "UE.altitude_m")
        return self.altitude_m

    @property
    def heights_m(self) -> tuple[float, ...]:
        """Deprecated name of `altitudes_m`."""
        warn_renamed("UE.heights_m", "UE.altitudes_m")
        return self.altitudes_m


class Propagation(_Section):
    # The path-loss model: a TR 36.777 Annex B aerial scenario (radio/pathloss.py's SCENARIOS).
    pathloss_model: PathLossName = "UMa-AV"
    # The paper assumes LOS at 200 m, which TR 36.777 Table B-1 also gives. "buildings": each link's
    # LOS from the [buildings] section, by the exact 3-D segment test of radio/buildings.py.
    los: LosName = "always"
    # Not mentioned by the paper: off, for a deterministic map.
    shadow_fading: bool = False
    # The horizontal decorrelation distance of the shadow fields (radio/shadowing.py), metres.
    shadow_decorrelation_m: Annotated[float, Field(gt=0, le=10_000)] = 25.0
    # The shadowing's standard deviation, dB; unset: TR 36.777 Table B-3's for the model, LOS state and height.
    shadow_std_db: Annotated[float | None, Field(ge=0, le=30)] = None
    # The vertical decorrelation distance, metres (a Gauss-Markov process in height, radio/shadowing.py);
    # unset: one 2-D field at every height.
    shadow_vertical_decorrelation_m: Annotated[float | None, Field(gt=0, le=10_000)] = None
    seed: Annotated[int, Field(ge=0)] = 0
    # 1.0: every other cell transmits at full power (the usual full-buffer load).
    interference_load: Annotated[float, Field(ge=0, le=1)] = 1.0
    # false: the SIR, without thermal noise (as the SNARM study states its quality).
    noise: bool = True
    # Small-scale fading for the outage probability map (radio/fading.py): "none", or Rician with
    # `rician_k_db` on LOS links and Rayleigh on NLOS links, by `fading_samples` seeded draws.
    fading: Literal["none", "rician-rayleigh"] = "none"
    rician_k_db: Annotated[float, Field(ge=-50, le=50)] = 15.0
    fading_samples: Annotated[int, Field(ge=10, le=1_000_000)] = 1000
    # "los": an NLOS link's path loss is at least its LOS formula's (as TR 36.777 gives UMi-AV and RMa-AV, and
    # the SKYMAP benchmark UMa-AV); "none": each formula as the model states it (TR 36.777's UMa-AV NLOS has no floor).
    nlos_floor: Literal["none", "los"] = "none"
    # The path loss's 3-D distance is at least this, metres (the SKYMAP benchmark: 10 m); 0: as it is.
    min_distance_m: Annotated[float, Field(ge=0, le=1000)] = 0.0

    @property
    def scenario(self) -> str:
        """Deprecated name of `pathloss_model`."""
        warn_renamed("Propagation.scenario", "Propagation.pathloss_model")
        return self.pathloss_model


class BuildingsSection(_Section):
    """Buildings for ``propagation.los = "buildings"`` (:mod:`skyroute.radio.buildings`).

    `source` ``"p1410"`` generates the seeded ITU-R P.1410 city over
    ``[0, side_m]^2`` (`built_fraction`, `beta_per_km2` and `gamma_m` are
    the Recommendation's alpha, beta and gamma); ``"file"`` reads boxes from `file`, a CSV relative to
    the scenario's folder. `compat` ``"snarm-code"`` reproduces the published
    SNARM code's line-of-sight test (docs/snarm.md), off by default.
    """

    source: Literal["none", "p1410", "file"] = "none"
    file: str | None = None
    side_m: Annotated[float, Field(gt=0, le=100_000)] = 2000.0
    built_fraction: Annotated[float, Field(gt=0, lt=1)] = 0.3
    beta_per_km2: Annotated[float, Field(gt=0, le=100_000)] = 300.0
    gamma_m: Annotated[float, Field(gt=0, le=1000)] = 50.0
    max_height_m: Annotated[float, Field(gt=0, le=1000)] = 90.0
    clusters: Annotated[int, Field(ge=1, le=100)] = 3
    road_m: Annotated[float, Field(ge=0, le=1000)] = 20.0
    seed: Annotated[int, Field(ge=0)] = 0
    compat: Literal["none", "snarm-code"] = "none"
    # How the P.1410 city is laid out (radio/buildings.py): "clusters", square buildings in clusters between
    # roads; "lattice", one lattice with jittered centres and sides, as the SKYMAP benchmark's code places it.
    layout: Literal["clusters", "lattice"] = "clusters"
    # Heights are clipped to [min_height_m, max_height_m].
    min_height_m: Annotated[float, Field(ge=0, le=1000)] = 0.0
    # layout = "lattice": each centre moves by U(-jitter_m, jitter_m) along x and y, and each side is
    # sqrt(alpha / beta) times U(1 - size_spread, 1 + size_spread), the two sides apart (defaults 3 m and 0.2).
    jitter_m: Annotated[float | None, Field(ge=0, le=1000)] = None
    size_spread: Annotated[float | None, Field(ge=0, lt=1)] = None
    # The city as a height raster of raster_m pixels over [0, side_m]^2 holds it: each side moved down to a
    # pixel edge (the SKYMAP benchmark: 2 m); unset: the boxes as drawn.
    raster_m: Annotated[float | None, Field(gt=0, le=1000)] = None

    @model_validator(mode="after")
    def _file_with_file(self):
        if (self.source == "file") != (self.file is not None):
            raise ValueError('buildings.file is given exactly when buildings.source = "file"')
        if self.layout != "lattice":
            for key in ("jitter_m", "size_spread"):
                if getattr(self, key) is not None:
                    raise ValueError(f'buildings.{key} applies to layout = "lattice" only, not {self.layout!r}')
        if self.min_height_m > self.max_height_m:
            raise ValueError("buildings.min_height_m is above buildings.max_height_m")
        return self

    @property
    def spec(self):
        """The P.1410 city's parameters as :func:`~skyroute.radio.buildings.p1410_city` takes them."""
        from .buildings import CitySpec

        lattice = {k: v for k, v in (("jitter_m", self.jitter_m), ("size_spread", self.size_spread)) if v is not None}
        return CitySpec(
            side_m=self.side_m, built_fraction=self.built_fraction, beta_per_km2=self.beta_per_km2,
            gamma_m=self.gamma_m, min_height_m=self.min_height_m, max_height_m=self.max_height_m, layout=self.layout,
            clusters=self.clusters, road_m=self.road_m, raster_m=self.raster_m, **lattice,
        )  # fmt: skip

    @property
    def alpha(self) -> float:
        """Deprecated name of `built_fraction`."""
        warn_renamed("BuildingsSection.alpha", "BuildingsSection.built_fraction")
        return self.built_fraction


class Area(_Section):
    """The mapped grid: N x M cells from the lower-left corner `origin_m`."""

    # The paper's focus area is 61 x 61 cells of 10 m; its position in the
    # network is not given. Default: the window whose pairs come nearest the
    # paper's (`skyroute reproduce`, docs/reproduction.md), at the layout's edge.
    origin_m: tuple[float, float] = (800.0, -1100.0)
    cells: tuple[Annotated[int, Field(ge=1, le=100_000)], Annotated[int, Field(ge=1, le=100_000)]] = (61, 61)
    resolution_m: Annotated[float, Field(gt=0, le=10_000)] = 10.0
    # Where the metres lie on the Earth (skyroute.geo): the WGS84 [lat, lon] of the frame's (0, 0) m,
    # or a projected CRS whose easting and northing are the frame. Neither: a local frame only.
    anchor: tuple[float, float] | None = None
    crs: str | None = None

    @model_validator(mode="after")
    def _one_frame(self):
        if self.anchor is not None and self.crs is not None:
            raise ValueError("area.anchor and area.crs both give the geo frame; keep one")
        self.frame  # noqa: B018 -- checks the anchor's range and the CRS
        return self

    @property
    def frame(self) -> GeoFrame | None:
        """The area's :class:`~skyroute.geo.GeoFrame`, if it has one."""
        try:
            if self.anchor is not None:
                return GeoFrame.at(*self.anchor)
            if self.crs is not None:
                return GeoFrame.from_dict({"crs": self.crs})
        except InvalidInputError as err:
            raise ValueError(str(err).rstrip(".")) from None
        return None


class Quality(_Section):
    threshold_db: Annotated[float, Field(ge=-100, le=100)] = -3.0


class Scenario(_Section):
    """A complete radio scenario; the defaults are the paper's.

    Examples
    --------
    >>> s = Scenario.paper()
    >>> s.carrier.frequency_ghz, s.ue.altitude_m, s.antenna.model
    (28.0, 200.0, '3gpp-extended')
    >>> s.replace(ue={"altitude_m": 100.0}).ue.altitude_m
    100.0
    """

    network: Network = Network()
    carrier: Carrier = Carrier()
    antenna: Antenna = Antenna()
    ue: UE = UE()
    propagation: Propagation = Propagation()
    area: Area = Area()
    quality: Quality = Quality()
    buildings: BuildingsSection = BuildingsSection()

    @model_validator(mode="after")
    def _buildings_for_los(self):
        if self.propagation.los == "buildings":
            if self.buildings.source == "none":
                raise ValueError('propagation.los = "buildings" needs a [buildings] section with a source')
            if self.network.wrap_around:
                raise ValueError("network.wrap_around repeats the sites but not the buildings; turn it off")
        if self.network.mount == "rooftop" and self.buildings.source == "none":
            raise ValueError('network.mount = "rooftop" needs a [buildings] section with a source (the roofs)')
        return self

    @model_validator(mode="after")
    def _heights_in_model_range(self):
        model = self.propagation.pathloss_model
        lo, hi = pathloss.SCENARIOS[model].height_range_m
        for h in self.ue.altitudes_m:
            if not (math.isfinite(h) and lo <= h <= hi):
                raise ValueError(f"ue.altitude_m {h:g} is outside the {model} model's range, {lo:g} to {hi:g} m")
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
    def packaged(cls, name: str) -> Scenario:
        """A scenario shipped with skyroute, by name (see :func:`packaged_scenarios`).

        Raises
        ------
        ScenarioError
            An unknown name; the message lists the known ones.
        """
        return cls.from_toml(packaged_scenario_path(name))

    @classmethod
    def from_toml(cls, path: str | os.PathLike) -> Scenario:
        """Read and validate a TOML scenario file."""
        path = Path(path)
        try:
            check_file_size(path, MAX_SCENARIO_BYTES, "a scenario file", ScenarioError)
            text = path.read_text(encoding="utf-8")
        except OSError as err:
            raise ScenarioError(
                f"{path}: cannot read the scenario file ({err.strerror}); a shipped scenario is named without a "
                f"path or suffix: {', '.join(packaged_scenarios())} (skyroute scenario show NAME prints one)."
            ) from None
        except UnicodeDecodeError:
            raise ScenarioError(f"{path}: not a text file in UTF-8, so not a TOML scenario.") from None
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as err:
            raise ScenarioError(f"{path}: not valid TOML ({err}).") from None
        except RecursionError:
            # tomllib parses nested arrays and inline tables by recursion, with no depth limit of its own.
            raise ScenarioError(f"{path}: not a TOML scenario (its arrays or tables are nested too deeply).") from None
        network = data.get("network")
        if isinstance(network, dict) and isinstance(network.get("sites_file"), str):
            # A sites file is named relative to the scenario's own folder.
            network["sites_file"] = str((path.parent / network["sites_file"]).resolve())
        buildings = data.get("buildings")
        if isinstance(buildings, dict) and isinstance(buildings.get("file"), str):
            buildings["file"] = str((path.parent / buildings["file"]).resolve())
        with warnings.catch_warnings(record=True) as renamed:
            warnings.simplefilter("always", FutureWarning)
            scenario = cls.from_dict(data, str(path))
        for w in renamed:  # a renamed key: the warning names the file too
            warnings.warn(f"{path}: {w.message}", w.category, stacklevel=2)
        if scenario.network.layout == "sites":
            from .sites import network_cells

            network_cells(scenario)  # a bad sites file is refused with the scenario, before any work
        return scenario

    def city(self):
        """The scenario's :class:`~skyroute.radio.buildings.Buildings`, or None without a [buildings] source."""
        from .buildings import p1410_city, read_buildings

        b = self.buildings
        if b.source == "none":
            return None
        if b.source == "file":
            assert b.file is not None
            return read_buildings(b.file, self.area.frame)
        return p1410_city(b.spec, seed=b.seed)

    def replace(self, **sections) -> Scenario:
        """A copy with some keys changed: ``s.replace(ue={"altitude_m": 100})``."""
        data = self.model_dump()
        for name, values in sections.items():
            if name not in data:
                raise ScenarioError(f"unknown section {name!r}; sections: {', '.join(data)}.")
            try:
                values = renamed_keys(name, values)
            except ValueError as err:
                raise ScenarioError(f"{err}.") from None
            if name == "antenna" and values.get("model", data[name]["model"]) != data[name]["model"]:
                # Another model: its own keys start from its defaults, not the old model's values.
                data[name] = {"mechanical_tilt_deg": data[name]["mechanical_tilt_deg"]}
            elif name == "antenna" and values.get("preset", data[name]["preset"]) != data[name]["preset"]:
                # Another preset: the pattern's keys start from it.
                data[name] = {k: v for k, v in data[name].items() if k not in _PATTERN_KEYS}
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
        # A section's own check names its key in full already.
        return f"{message}." if not loc or message.startswith(f"{loc}.") else f"{loc}: {message}."
    got = first.get("input")
    return f"{loc}: {message[0].lower() + message[1:]} (got {got!r})."


def packaged_scenarios() -> list[str]:
    """Names of the scenarios shipped with skyroute (``src/skyroute/scenarios/*.toml``), sorted."""
    folder = resources.files("skyroute") / "scenarios"
    return sorted(p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml"))


def packaged_scenario_description(name: str) -> str:
    """The one-line description of a shipped scenario: its file's first line, a comment, before an empty ``#``.

    >>> packaged_scenario_description("paper-wraparound")
    "The paper's scenario with its 19 sites wrapped around, as 3GPP system-level studies run them."
    """
    lines = packaged_scenario_path(name).read_text(encoding="utf-8").splitlines()
    if len(lines) >= 2 and lines[0].startswith("# ") and lines[1].strip() == "#":
        return lines[0].removeprefix("# ").strip()
    return ""


def packaged_scenario_path(name: str) -> Path:
    """The file of a shipped scenario.

    Raises
    ------
    ScenarioError
        An unknown name; the message lists the known ones.
    """
    names = packaged_scenarios()
    if name not in names:
        raise ScenarioError(f"no scenario named {name!r} is shipped; the packaged ones are: {', '.join(names)}.")
    return Path(str(resources.files("skyroute") / "scenarios" / f"{name}.toml"))
