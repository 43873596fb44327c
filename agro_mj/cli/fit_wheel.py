"""``agro-mj fit soil --wheel``: the soil fitted to single-wheel tests (`agro_mj.fit.soil_wheel`)."""

from __future__ import annotations

from pathlib import Path

import click

from agro_mj.cli import figures
from agro_mj.cli.fit_output import echo_soil_estimates, fail, report


def wheel_command(wheel, radius, width, load, out, as_json, plot, base, name, loss, f_scale) -> None:
    """Fit, write the SOIL.toml (and the figure), print the estimates and the misfits."""
    from agro_mj.fit.data import FitDataError
    from agro_mj.fit.soil_wheel import fit_soil_wheel
    from agro_mj.terrain.soil import UnknownSoilError
    from agro_mj.terrain.soil_file import SoilFileError

    missing = [f"--{k}" for k, v in (("radius", radius), ("width", width), ("load", load)) if v is None]
    if missing:
        raise click.UsageError(f"--wheel needs {', '.join(missing)} (the test wheel)")
    try:
        result = fit_soil_wheel(wheel, radius=radius, width=width, load=load, base=base,
                                name=name or Path(out).stem, loss=loss, f_scale=f_scale)
        doc = result.to_dict()
        doc["out"] = str(result.write(out))
        if plot:
            doc["plot"] = str(figures.fit_soil_wheel(result, plot))
    except (FitDataError, KeyError, ValueError) as exc:
        fail(exc, {SoilFileError: "--base", UnknownSoilError: "--base", FitDataError: "--wheel"},
             options=("radius", "width", "load", "f_scale"))

    def body():
        click.echo(f"soil {result.soil.name!r} from single-wheel tests (95 % intervals):")
        echo_soil_estimates(result.estimates)
        click.echo(f"  kept from {base}: {', '.join(result.kept)}")
        click.echo(f"  RMS misfit: drawbar pull {result.drawbar_rms:.3g} N, sinkage {1000 * result.sinkage_rms:.3g} mm"
                   + (f"; torque (not fitted) {result.torque_rms:.3g} N m" if result.torque_rms is not None else ""))

    report(doc, as_json, body, result.notes, (doc.get("out"), doc.get("plot")))
