"""What every ``agro-mj fit`` command does with its outcome: bad input refused (exit 2, naming
its option) or a fault (exit 1), then the JSON document or the report, its notes and the
files written."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import NoReturn

import click

from agro_mj.cli.json_output import echo_json


def fail(exc: Exception, hints: dict, options: tuple[str, ...] | None = None) -> NoReturn:
    """Bad input (exit 2, naming its option: ``hints`` {error type: option}, ``options`` the
    run values it may name, `agro_mj.cli.options.refuse`'s by default); a fault (exit 1)."""
    from agro_mj.cli.options import refusal_types, refuse

    if isinstance(exc, refusal_types()):
        raise (refuse(exc, hints=hints) if options is None else refuse(exc, options=options, hints=hints)) from exc
    raise click.ClickException(str(exc).strip("'\"")) from exc


def report(doc: dict, as_json: bool, body: Callable[[], None], notes: Iterable[str],
           written: Iterable[str | None]) -> None:
    """The fit's JSON document (``as_json``), or its report: ``body()``, the notes, then a
    ``wrote`` line for each file written (None: not written)."""
    if as_json:
        echo_json(doc)
        return
    body()
    for note in notes:
        click.echo(f"  note: {note}")
    for path in written:
        if path is not None:
            click.echo(f"wrote {path}")


def echo_soil_estimates(estimates: dict) -> None:
    """A fitted soil's estimates with their 95 % intervals, one a line (phi in degrees)."""
    for key, e in estimates.items():
        shown = (math.degrees(e.value), math.degrees(e.low), math.degrees(e.high), "deg") if key == "phi" else \
            (e.value, e.low, e.high, e.unit)
        click.echo(f"  {key:<5} {shown[0]:>12.6g}  [{shown[1]:.6g}, {shown[2]:.6g}] {shown[3]}")
