"""The ground of a run: the scenario's terrain and soil with the run's overrides
(`scenario_ground`), resolved into the terrain and the soil map the plants read
(`resolve_ground`), a random terrain generated with the run's seed."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import NamedTuple

from agro_mj import scenarios
from agro_mj.run.terrain_files import check_file_options, option_error
from agro_mj.terrain.geotiff import TerrainOptionError
from agro_mj.terrain.presets import Terrain, is_random, load_terrain
from agro_mj.terrain.soil import Soil, get_soil
from agro_mj.terrain.soilmap import SoilMap


class TerrainSeedError(scenarios.ScenarioParameterError):
    """A terrain seed that cannot be used (not an integer, or a terrain with no random layer)."""


class ScenarioGround(NamedTuple):
    """A scenario's ground as named in its setup (or by the run values over it)."""

    terrain: str | Terrain | None
    """The terrain (a preset or file name, or a Terrain)."""
    args: dict
    """The terrain preset's arguments."""
    soil: str | Soil | None
    """The soil (a preset name or a SOIL.toml path, or a Soil)."""


def scenario_ground(setup, params: Mapping) -> ScenarioGround:
    """The scenario's ground with the run values ``terrain`` and ``soil`` of its parameters
    (``--set terrain=``) over the scenario's own."""
    terrain = setup.terrain if params["terrain"] is None else params["terrain"]
    args = dict(setup.terrain_args) if params["terrain"] is None else {}
    return ScenarioGround(terrain, args, setup.soil if params["soil"] is None else params["soil"])


def resolve_ground(scenario: ScenarioGround, terrain, soil, seed,
                   file_options: dict) -> tuple[Terrain, SoilMap, str, dict]:
    """The terrain, the soil map, the terrain's name and its arguments (a preset's, or a
    terrain file's options); ``terrain`` and ``soil`` override the scenario's (names or
    objects); the terrain's own soil map wins over the scenario's soil, an explicit ``soil``
    over both."""
    if file_options:
        check_file_options(terrain, file_options)
    if isinstance(terrain, Terrain):
        if seed is not None:
            raise TerrainSeedError("terrain_seed", seed, "a Terrain object cannot be seeded",
                                   "a seed with a terrain given by name")
        ground, args = terrain, {}
    else:
        name, args = (terrain, dict(file_options)) if terrain else (scenario.terrain, scenario.args)
        try:
            ground = load_terrain(name, **args) if seed is None else _seeded_terrain(str(name),
                                                                                     tuple(sorted(args.items())), seed)
        except TerrainOptionError as exc:  # a GeoTIFF option: named as its run key (terrain_nodata ...)
            raise option_error(exc) from None
    soil_obj = soil if isinstance(soil, Soil) else None
    soil_name = str(soil) if isinstance(soil, (str, Path)) else scenario.soil
    if soil_obj is None and soil_name is not None:
        soil_obj = get_soil(soil_name)
    if ground.soil_map is not None and soil is None:
        return ground, ground.soil_map, ground.name, args
    return ground, ground.resolve_soil_map(soil_obj), ground.name, args


def _seeded_terrain(name: str, args: tuple, seed) -> Terrain:
    """The terrain generated with ``seed`` (cached per process by `load_terrain`: the plants
    copy the ground before writing ruts into it, so a cached terrain is never changed)."""
    if isinstance(seed, bool) or (not isinstance(seed, int) and not (hasattr(seed, "__index__"))):
        raise TerrainSeedError("seed", seed, "not an integer", "an integer")
    if not is_random(name):
        raise TerrainSeedError("seed", seed, f"terrain {name!r} is not random (none of its layers takes a seed)",
                               "a seed with a random terrain, such as terrain=iso_c")
    return load_terrain(name, **dict(args), seed=int(seed))
