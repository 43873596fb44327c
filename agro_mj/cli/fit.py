"""``agro-mj fit tyre|soil|vehicle|synthetic``: calibration from field data.

Each command mirrors a function of `agro_mj.fit`; ``--plot`` draws with
`agro_mj.cli.figures` (from ``viz``). Every option is checked before any fitting starts.
"""

from __future__ import annotations

import json
from pathlib import Path

import click

from agro_mj import constants as C
from agro_mj.cli.numbers import Number
from agro_mj.cli import figures
from agro_mj.cli.fit_synthetic import synthetic
from agro_mj.cli.fit_output import echo_soil_estimates, fail, report
from agro_mj.cli.json_output import json_option
from agro_mj.plants.registry import PLANTS

_FIGURE_SUFFIXES = (".png", ".pdf", ".svg")


def _check_out(value, suffixes: tuple[str, ...], option: str) -> None:
    """Refuse an output of the wrong type, or one that cannot be written (before any fit)."""
    from agro_mj.outputs import OutputPathError, check_file

    if value is not None and Path(value).suffix.lower() not in suffixes:
        raise click.BadParameter(f"{value!r} must end in {' or '.join(suffixes)}", param_hint=option)
    if value is not None:
        try:
            check_file(value, option.lstrip("-"))
        except OutputPathError as exc:
            raise click.BadParameter(str(exc), param_hint=option) from exc


def _check_plot(plot) -> None:
    _check_out(plot, _FIGURE_SUFFIXES, "--plot")


def _names(value: str | None) -> tuple[str, ...] | None:
    return None if value is None else tuple(v.strip() for v in value.split(",") if v.strip())


def _inputs(outputs: dict, files: dict, others: dict | None = None) -> None:
    """Refuse (exit 2) an input file (``files``: option -> path or None) that is no regular
    file (a pipe, a device, a folder, a link loop), naming its option, and an output that is
    one of the inputs (``files`` and ``others``: option -> paths of inputs given by name)."""
    from agro_mj.cli.options import check_io
    from agro_mj.terrain.input_files import InputFileError, input_file

    for option, value in files.items():
        if value is not None:
            try:
                input_file(value, option)
            except InputFileError as exc:
                raise click.BadParameter(str(exc), param_hint=f"'{option}'") from exc
    check_io(outputs, {**files, **(others or {})})


def _percent(d: dict) -> str:
    return ", ".join(f"{k} {100 * v:.2f} %" for k, v in d.items())


@click.group("fit")
def fit() -> None:
    """Calibrate from field data: the tyre (.tir), the soil (SOIL.toml), the robot (FIT.json)."""


fit.add_command(synthetic)


@fit.command("tyre")
@click.argument("data", type=click.Path(dir_okay=False))
@click.option("--base", required=True, type=click.Path(dir_okay=False),
              help="starting .tir; coefficients the data cannot determine are kept from it")
@click.option("--out", required=True, type=click.Path(dir_okay=False), help="fitted .tir to write")
@json_option
@click.option("--plot", type=click.Path(dir_okay=False), help="figure of data against fit (.png/.pdf/.svg)")
@click.option("--validate", type=click.Path(dir_okay=False),
              help="held-out measurements (same columns): their rmse/nrmse are reported too")
@click.option("--stages", default=None, help="comma-separated stages to run (default all, in order)")
@click.option("--loss", type=click.Choice(["soft_l1", "huber", "cauchy", "arctan", "linear"]), default="soft_l1",
              show_default=True, help="robust loss of the least squares")
@click.option("--f-scale", type=Number(0.0, None, low_open=True), default=0.03, show_default=True,
              help="residual size where the loss turns robust, as a fraction of the channel's peak")
@click.option("--vehicle", default=C.DEFAULT_VEHICLE, show_default=True,
              help="robot for --vehicle-out (name or vehicle.toml)")
@click.option("--vehicle-out", type=click.Path(file_okay=False),
              help="also write FOLDER/vehicle.toml: the --vehicle robot on the fitted tyre")
def tyre_command(data, base, out, as_json, plot, validate, stages, loss, f_scale, vehicle, vehicle_out):
    """Fit the Magic Formula 6.1 tyre to DATA (CSV/Parquet: fz, kappa, alpha, gamma, vx, fx, fy, mz;
    optional mx, my; SI, ISO-W) by staged least squares, starting from --base."""
    from agro_mj.fit import FitDataError, fit_tyre
    from agro_mj.fit.tyre import read_tyre_data
    from agro_mj.fit.tyre_stages import STAGE_NAMES
    from agro_mj.output_guards import vehicle_files
    from agro_mj.tyre import TirError
    from agro_mj.vehicle import VehicleError

    _check_out(out, (".tir",), "--out")
    _check_plot(plot)
    _inputs({"--out": out, "--plot": plot, "--vehicle-out": vehicle_out and Path(vehicle_out) / "vehicle.toml"},
            {"DATA": data, "--base": base, "--validate": validate},
            {"--vehicle": vehicle_files(vehicle) if vehicle_out else None})
    chosen = _names(stages) or STAGE_NAMES
    unknown = [s for s in chosen if s not in STAGE_NAMES]
    if unknown:
        raise click.BadParameter(f"unknown stage(s) {', '.join(unknown)}; stages: {', '.join(STAGE_NAMES)}",
                                 param_hint="--stages")
    try:
        result = fit_tyre(data, base, stages=chosen, loss=loss, f_scale=f_scale, progress=not as_json)
        doc = result.to_dict()
        if validate:
            rmse, nrmse = result.errors(validate)
            doc["validation"] = {"data": validate, "rmse": rmse, "nrmse": nrmse}
        path = result.write(out)
        doc["out"] = str(path)
        if vehicle_out:
            from agro_mj.fit.vehicle_files import write_vehicle
            from agro_mj.vehicle import load

            v = load(vehicle)
            doc["vehicle"] = str(write_vehicle(v, vehicle_out, name=f"{v.name}_fitted_tyre", tyre_file=path,
                                               header=(f"{v.name} on the tyre fitted to {Path(data).name}",)))
        if plot:
            doc["plot"] = str(figures.fit_tyre(result, read_tyre_data(data, result.tyre), plot))
    except (FitDataError, TirError, VehicleError, ValueError) as exc:
        fail(exc, {FitDataError: "DATA", TirError: "--base", VehicleError: "--vehicle"})

    def body():
        click.echo(f"fitted {len(result.fitted)} coefficients to {data} ({result.points} points) from {base}; "
                   f"{len(result.kept)} model coefficients kept")
        click.echo(f"  {'stage':<13} {'channel':<7} {'points':>6} {'fitted':>6}  nRMSE")
        for s in result.stages:
            tail = f"skipped: {s.skipped}" if s.skipped else f"{100 * s.nrmse:.2f} %"
            click.echo(f"  {s.name:<13} {s.channel:<7} {s.points:>6} {len(s.fitted):>6}  {tail}")
        click.echo(f"  fitted data: nRMSE {_percent(result.nrmse)}")
        if validate:
            click.echo(f"  {validate}: nRMSE {_percent(doc['validation']['nrmse'])}")

    report(doc, as_json, body, result.notes, (doc.get(k) for k in ("out", "vehicle", "plot")))


@fit.command("soil")
@click.option("--plate", type=click.Path(dir_okay=False), help="plate-sinkage tests: width, sinkage [m], pressure [Pa]")
@click.option("--shear", type=click.Path(dir_okay=False),
              help="shear tests: normal_pressure [Pa], displacement [m], shear_stress [Pa]")
@click.option("--wheel", type=click.Path(dir_okay=False),
              help="single-wheel tests: slip, drawbar_pull [N], sinkage [m] (a torque [N m] column is checked, "
                   "not fitted); with --radius, --width, --load")
@click.option("--radius", type=Number(0.0, None, low_open=True, unit="m"), default=None, help="test wheel radius [m]")
@click.option("--width", type=Number(0.0, None, low_open=True, unit="m"), default=None, help="test wheel width [m]")
@click.option("--load", type=Number(0.0, None, low_open=True, unit="N"), default=None, help="test wheel load [N]")
@click.option("--out", required=True, type=click.Path(dir_okay=False), help="SOIL.toml to write")
@json_option
@click.option("--plot", type=click.Path(dir_okay=False), help="figure of data against fit (.png/.pdf/.svg)")
@click.option("--validate", type=click.Path(dir_okay=False),
              help="held-out plate tests (same columns): the RMS error of the predicted pressure per width")
@click.option("--base", default="sandy_loam", show_default=True,
              help="soil (preset or SOIL.toml) giving the fields the data do not measure")
@click.option("--name", default=None, help="name of the fitted soil [default: the --out file's stem]")
@click.option("--k-unload", type=Number(0.0, None, low_open=True, unit="Pa/m"), default=None,
              help="elastic unloading stiffness [Pa/m] (default: the base soil's)")
@click.option("--loss", type=click.Choice(["soft_l1", "huber", "cauchy", "arctan", "linear"]), default="soft_l1",
              show_default=True, help="robust loss of the least squares")
@click.option("--f-scale", type=Number(0.0, None, low_open=True), default=0.05, show_default=True,
              help="residual size where the loss turns robust, as a fraction of each test's peak")
def soil_command(plate, shear, wheel, radius, width, load, out, as_json, plot, validate, base, name, k_unload, loss,
                 f_scale):
    """Fit Bekker's n, kc, kphi to plate-sinkage tests and Mohr-Coulomb c, phi and Janosi's K
    to shear tests, or the Wong-Reece soil to single-wheel tests (--wheel); write a SOIL.toml
    that --soil accepts."""
    from agro_mj.fit import FitDataError, fit_soil
    from agro_mj.fit.soil import read_plate, read_shear
    from agro_mj.terrain.soil import UnknownSoilError
    from agro_mj.terrain.soil_file import SoilFileError

    if wheel is not None:
        from agro_mj.cli.fit_wheel import wheel_command

        if plate is not None or shear is not None:
            raise click.UsageError("--wheel fits single-wheel tests alone: give it without --plate and --shear")
        _check_out(out, (".toml",), "--out")
        _check_plot(plot)
        _inputs({"--out": out, "--plot": plot},
                {"--wheel": wheel, "--base": base if base.lower().endswith(".toml") else None})
        return wheel_command(wheel, radius, width, load, out, as_json, plot, base, name, loss, f_scale)
    if plate is None and shear is None:
        raise click.UsageError("give --plate, --shear or both, or --wheel")
    _check_out(out, (".toml",), "--out")
    _check_plot(plot)
    _inputs({"--out": out, "--plot": plot},
            {"--plate": plate, "--shear": shear, "--validate": validate,
             "--base": base if base.lower().endswith(".toml") else None})
    try:
        result = fit_soil(plate=plate, shear=shear, base=base, name=name or Path(out).stem, loss=loss,
                          f_scale=f_scale, k_unload=k_unload)
        doc = result.to_dict()
        if validate:
            doc["validation"] = {"data": validate, "plate_rms_rel": [
                {"width": b, "rms_rel": e} for b, e in result.plate_errors(validate).items()]}
        doc["out"] = str(result.write(out))
        if plot:
            doc["plot"] = str(figures.fit_soil(result, read_plate(plate) if plate else None,
                                                        read_shear(shear) if shear else None, plot))
    except (FitDataError, KeyError, ValueError) as exc:
        fail(exc, {SoilFileError: "--base", UnknownSoilError: "--base"})

    def body():
        click.echo(f"soil {result.soil.name!r} (95 % intervals):")
        echo_soil_estimates(result.estimates)
        if result.kept:
            click.echo(f"  kept from {base}: {', '.join(result.kept)}")
        for label, rms in (("plate", result.plate_rms), ("shear", result.shear_rms)):
            if rms is not None:
                click.echo(f"  {label} tests: RMS misfit {100 * rms:.2f} % of each test's peak")
        for row in doc.get("validation", {}).get("plate_rms_rel", []):
            click.echo(f"  {validate}: plate {row['width']:.4g} m predicted with {100 * row['rms_rel']:.2f} % RMS "
                       "error")

    report(doc, as_json, body, result.notes, (doc.get("out"), doc.get("plot")))


@fit.command("vehicle")
@click.argument("log", type=click.Path(dir_okay=False))
@click.option("--params", required=True, help="comma-separated parameters, e.g. LKY,LMUY (see docs/calibration.md)")
@click.option("--out", required=True, type=click.Path(dir_okay=False),
              help="FIT.json to write; the fitted robot goes in the folder of its stem")
@click.option("--model", type=click.Choice(PLANTS), default="analytic", show_default=True,
              help="plant that replays the log")
@click.option("--vehicle", default=C.DEFAULT_VEHICLE, show_default=True, help="robot name or vehicle.toml")
@click.option("--terrain", default="flat", show_default=True, help="terrain preset or heightfield file")
@click.option("--soil", default="hard", show_default=True, help="soil preset or SOIL.toml")
@click.option("--signals", default=None, help="logged signals to fit (default every one of wz, ay, roll, vx present)")
@click.option("--initial-speed", type=Number(0.0, None, unit="m/s", key="initial_speed"), default=None,
              help="speed at the log's first row [m/s] (default: from vx over the first 0.2 s, else the command)")
@click.option("--max-evals", type=Number(3, None, integer=True, key="max_evals"), default=60, show_default=True,
              help="most plant runs the least squares may use")
@json_option
@click.option("--plot", type=click.Path(dir_okay=False), help="figure of the log against the fit (.png/.pdf/.svg)")
def vehicle_command(log, params, out, model, vehicle, terrain, soil, signals, initial_speed, max_evals, as_json,
                    plot):
    """Identify robot parameters from a driving LOG (t, steer, speed; any of wz, ay, roll, vx):
    replay its commands through a plant and fit the logged signals."""
    from agro_mj.cli.options import input_files
    from agro_mj.fit import FitDataError, fit_vehicle
    from agro_mj.fit.vehicle import read_log
    from agro_mj.tyre import TirError

    _check_out(out, (".json",), "--out")
    _check_plot(plot)
    folder = Path(out).with_suffix("")
    written = [out, *(folder / n for n in ("vehicle.toml", "tyre.tir", "soil.toml"))]
    _inputs({"--out": written, "--plot": plot}, {"LOG": log}, input_files(vehicle=vehicle, terrain=terrain, soil=soil))
    try:
        result = fit_vehicle(log, _names(params), vehicle=vehicle, model=model, terrain=terrain, soil=soil,
                             signals=_names(signals), max_nfev=max_evals, speed0=initial_speed,
                             progress=not as_json)
        path = result.write(out)
        doc = json.loads(Path(path).read_text())
        doc["out"] = str(path)
        if plot:
            doc["plot"] = str(figures.fit_vehicle(result, read_log(log, _names(signals)), plot))
    except (FitDataError, TirError, KeyError, ValueError) as exc:
        fail(exc, {FitDataError: "LOG", TirError: "--vehicle"})

    def body():
        click.echo(f"{result.model} plant, {result.runs} runs ({result.nfev} least-squares iterations); "
                   "95 % intervals:")
        for p in result.parameters:
            e = result.estimates[p.name]
            click.echo(f"  {p.name:<18} {e.value:>10.5g}  [{e.low:.5g}, {e.high:.5g}] {p.unit}  (base {p.base:.5g})")
        e = result.speed0
        click.echo(f"  {'initial speed':<18} {e.value:>10.5g}  [{e.low:.5g}, {e.high:.5g}] m/s")
        click.echo(f"  nRMSE {_percent(result.nrmse)}")

    report(doc, as_json, body, result.notes,
           (f"{path} and {doc.get('vehicle')} (run --vehicle {doc.get('vehicle')})", doc.get("plot")))
