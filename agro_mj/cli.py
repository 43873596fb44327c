"""The ``agro-mj`` command line. Every subcommand mirrors a Python function of the package.

Commands that need rendering live in ``viz`` (the layer above) and join this group through
the ``agro_mj.cli`` entry-point group, so ``agro_mj`` never imports ``viz``.
"""

from __future__ import annotations

from importlib.metadata import entry_points

import click

from agro_mj import constants as C


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="agro-mj")
def main() -> None:
    """agro-mj: wheeled agricultural robots on farmland, in MuJoCo and in the paper's 14-DOF model."""


# --------------------------------------------------------------------------- vehicle


@main.group()
def vehicle() -> None:
    """Inspect the shipped robots (models/)."""


@vehicle.command("list")
def vehicle_list() -> None:
    """List the shipped robots."""
    from agro_mj.vehicle import known_vehicles

    for name in known_vehicles():
        click.echo(name)


@vehicle.command("show")
@click.argument("name", default=C.DEFAULT_VEHICLE)
def vehicle_show(name: str) -> None:
    """Print the derived parameters of robot NAME (mass, CoG, inertia, axle and wheel loads)."""
    from agro_mj.vehicle import VehicleError, load

    try:
        v = load(name)
    except VehicleError as exc:
        raise click.ClickException(str(exc)) from exc
    rows = v.derived_table()
    width = max(len(q) for q, _, _ in rows)
    click.echo(f"{v.name}  ({v.mjcf_path.name}, {v.toml_path.name})")
    for quantity, value, unit in rows:
        click.echo(f"  {quantity:<{width}}  {value}  {unit}")


# --------------------------------------------------------------------------- terrain


@main.group(invoke_without_command=True)
@click.option("--list", "list_", is_flag=True, help="List the named terrain presets.")
@click.pass_context
def terrain(ctx: click.Context, list_: bool) -> None:
    """Terrain presets (heightfields and soil maps); `terrain show NAME --png out.png` draws one."""
    if list_ or ctx.invoked_subcommand is None:
        from terrain.presets import list_presets

        for name, description in list_presets():
            click.echo(f"{name:<16} {description}")


def _load_plugins() -> None:
    for ep in entry_points(group="agro_mj.cli"):
        ep.load()(main)


_load_plugins()
