"""Fit a Magic Formula 6.1 tyre to wheel-force measurements: staged least squares.

``fit_tyre(data, base)`` starts from the ``.tir`` ``base`` and runs the stages of
`agro_mj.fit.tyre_stages` in order, each on its own rows and channel, with bounds and a
robust loss; the coefficients a stage cannot determine from the data keep the base's
values. The model is the project's own (`agro_mj.tyre.MagicFormula`, the kernels both
plants run), so the file written is the tyre the simulation uses. Residuals are divided by
the channel's peak |value|, so a stage's RMS is its nRMSE.

DATA columns (SI, ISO-W, as `MagicFormula.steady_state`): fz [N], kappa [-], alpha [rad],
gamma [rad], vx [m/s], fx, fy [N], mz [N·m]; optional mx, my [N·m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from tqdm import tqdm

from agro_mj.checks import number
from agro_mj.fit.data import Column, FitDataError, check_rows, max_above, max_below, read_table, source_name
from agro_mj.fit.lsq import solve
from agro_mj.fit.tyre_stages import MODEL_COEFFICIENTS, STAGE_NAMES, STAGES, bounds, data_tags, select_rows
from agro_mj.tyre import MagicFormula, TirFile, write_tir
from agro_mj.tyre.packing import pack
from agro_mj.tyre.tir_writer import section_of

TYRE_COLUMNS = (
    Column("fz", "N", "vertical load", max_below(20.0, "looks like kN; give N")),
    Column("kappa", "-", "longitudinal slip", max_above(3.0, "looks like percent; give the ratio (10 % = 0.1)")),
    Column("alpha", "rad", "slip angle", max_above(1.2, "looks like degrees; give radians")),
    Column("gamma", "rad", "inclination angle", max_above(0.6, "looks like degrees; give radians")),
    Column("vx", "m/s", "wheel centre speed"),
    Column("fx", "N", "longitudinal force"),
    Column("fy", "N", "lateral force"),
    Column("mz", "N*m", "aligning moment"),
)
MOMENT_COLUMNS = (Column("mx", "N*m", "overturning moment"), Column("my", "N*m", "rolling resistance moment"))
CHANNELS = ("fx", "fy", "mz", "mx", "my")
_NEEDS = {"load2": "2 loads", "load3": "3 loads", "cam": "camber", "cam_even": "both camber signs or 2 camber sizes",
          "cam_mag2": "2 non-zero camber sizes", "kappa_sign": "kappa of both signs",
          "alpha_sign": "alpha of both signs", "alpha_mag2": "2 slip-angle sizes", "drive": "non-zero kappa",
          "speed2": "2 speeds", "speed3": "3 speeds"}


MIN_STAGE_ROWS = 10
"""Fewest rows a stage fits from (and ``rows_per_coefficient`` rows per coefficient)."""


def read_tyre_data(source, base: MagicFormula) -> pd.DataFrame:
    """The measurement table, checked (columns, units, loads > 0, force sizes against fz)."""
    df = read_table(source, TYRE_COLUMNS, MOMENT_COLUMNS, what="tyre data")
    where = source_name(source)
    if np.any(df["fz"] <= 0):
        row = int(np.flatnonzero(df["fz"].to_numpy() <= 0)[0])
        raise FitDataError(f"{where}: column 'fz', data row {row + 1}: {df['fz'].iloc[row]:g} N; "
                           "every row needs the wheel loaded (fz > 0 N)")
    fz_max = float(df["fz"].max())
    for name in ("fx", "fy"):
        ratio = float(np.max(np.abs(df[name]))) / fz_max
        if ratio > 5.0:
            raise FitDataError(f"{where}: column {name!r} reaches {ratio:.3g} x the largest fz: "
                               f"{name} and fz must both be in N")
    for name in ("mz", "mx", "my"):
        if name in df and float(np.max(np.abs(df[name]))) > 2.0 * fz_max * base.unloaded_radius:
            raise FitDataError(f"{where}: column {name!r} reaches {float(np.max(np.abs(df[name]))):.4g}, more than "
                               f"2 x fz x r0 = {2 * fz_max * base.unloaded_radius:.4g}: give N*m (not N*mm)")
    return df


class _Candidate:
    """The base ``.tir`` with some coefficients replaced, packed on demand."""

    def __init__(self, base: TirFile):
        self.base = base
        self.sections = {k: dict(v) for k, v in base.sections.items()}
        self.where = {}

    def _section(self, key: str) -> str:
        if key not in self.where:
            found = [s for s, entries in self.base.sections.items() if s != "UNITS" and key in entries]
            self.where[key] = found[0] if found else section_of(key)
            self.sections.setdefault(self.where[key], {})
        return self.where[key]

    def set(self, values: dict) -> None:
        for key, value in values.items():
            self.sections[self._section(key)][key] = float(value)

    def tyre(self) -> MagicFormula:
        tir = TirFile(path=self.base.path, sections={k: dict(v) for k, v in self.sections.items()},
                      units=self.base.units, tables=self.base.tables, lines=self.base.lines)
        return MagicFormula(tir=tir, packed=pack(tir))


def _forces(tyre: MagicFormula, df: pd.DataFrame):
    return tyre.steady_state(df["fz"].to_numpy(), df["kappa"].to_numpy(), df["alpha"].to_numpy(),
                             df["gamma"].to_numpy(), df["vx"].to_numpy())


def errors(tyre: MagicFormula, df: pd.DataFrame) -> tuple[dict, dict]:
    """(rmse, nrmse) of each measured channel: RMS of the misfit [N, N·m], and that over
    the channel's peak |measured value|."""
    f = _forces(tyre, df)
    rmse, nrmse = {}, {}
    for ch in CHANNELS:
        if ch in df:
            r = float(np.sqrt(np.mean((np.asarray(getattr(f, ch)) - df[ch].to_numpy()) ** 2)))
            rmse[ch], nrmse[ch] = r, r / max(float(np.max(np.abs(df[ch]))), 1e-12)
    return rmse, nrmse


@dataclass(frozen=True)
class StageReport:
    """What one stage did: its rows and coefficients, the misfit after it, the solver's count
    of evaluations, the scaled condition number, and why coefficients were not fitted."""

    name: str
    channel: str
    points: int
    fitted: tuple[str, ...]
    not_fitted: dict
    description: str = ""
    rmse: float | None = None
    nrmse: float | None = None
    nfev: int = 0
    condition: float | None = None
    skipped: str | None = None

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("name", "description", "channel", "points", "fitted", "not_fitted",
                                              "rmse", "nrmse", "nfev", "condition", "skipped")}


@dataclass(frozen=True, eq=False)
class TyreFit:
    """A fitted tyre: ``tyre`` (a `MagicFormula`), the ``fitted`` coefficients with their
    ``values``, ``base_values`` and ``stderr``, the model coefficients ``kept`` from the
    base, the per-``stages`` reports and the misfit on the fitted data."""

    base: Path
    source: str
    tyre: MagicFormula
    values: dict
    base_values: dict
    stderr: dict
    fitted: tuple[str, ...]
    kept: tuple[str, ...]
    stages: tuple[StageReport, ...]
    rmse: dict
    nrmse: dict
    points: int
    notes: tuple[str, ...] = field(default=())

    def predict(self, points: pd.DataFrame) -> pd.DataFrame:
        """fx, fy, mz, mx, my of the fitted tyre at ``points`` (fz, kappa, alpha, gamma, vx)."""
        f = _forces(self.tyre, points)
        return pd.DataFrame({ch: np.atleast_1d(getattr(f, ch)) for ch in CHANNELS})

    def errors(self, data) -> tuple[dict, dict]:
        """(rmse, nrmse) of the fitted tyre on other measurements (a table, path or DataFrame)."""
        return errors(self.tyre, read_tyre_data(data, self.tyre))

    def to_dict(self) -> dict:
        return {"rmse": self.rmse, "nrmse": self.nrmse, "fitted": list(self.fitted), "kept": list(self.kept),
                "points": self.points, "base": str(self.base), "data": self.source,
                "coefficients": {k: {"value": self.values[k], "base": self.base_values[k], "stderr": self.stderr[k]}
                                 for k in self.fitted},
                "stages": [s.to_dict() for s in self.stages], "notes": list(self.notes)}

    def write(self, path) -> Path:
        """Write the fitted ``.tir``: the base file with the fitted values and a header;
        `agro_mj.outputs.OutputPathError` when ``path`` is the base or the data file."""
        from agro_mj.output_guards import check_distinct

        check_distinct({"path": path}, {"base": self.base, "data": self.source})
        n = ", ".join(f"{ch} {100 * v:.2f} %" for ch, v in self.nrmse.items())
        header = (f"FITTED by agro-mj fit tyre (agro_mj.fit.fit_tyre) to {Path(self.source).name} "
                  f"({self.points} points) from base {self.base.name}.",
                  f"nRMSE on the fitted data: {n}.",
                  f"Fitted ({len(self.fitted)}): {' '.join(self.fitted)}.",
                  f"Every other value is the base's ({len(self.kept)} model coefficients kept).")
        return write_tir(self.base, path, self.values, header=header, added_comment="$fitted by agro-mj fit tyre")


def _start_values(stage: str, df: pd.DataFrame, current: dict, tyre: MagicFormula) -> dict:
    """Data-based starting values of the peak and slope coefficients (MF-Tool style): the
    peak |F|/Fz and the slope at zero slip of the rows nearest the nominal load."""
    fz0 = tyre.fnomin
    near = np.abs(df["fz"].to_numpy() / fz0 - 1.0)
    rows = df[(near <= near.min() + 0.05) & (np.abs(df["gamma"]) < 1e-3)]
    if len(rows) < 6:
        return {}
    fz = float(rows["fz"].mean())
    lam = {k: float(tyre.tir.get(k, 1.0)) for k in ("LMUX", "LMUY", "LKX", "LKY")}
    out = {}
    if stage == "longitudinal":
        k, fx = rows["kappa"].to_numpy(), rows["fx"].to_numpy()
        out["PDX1"] = float(np.max(np.abs(fx))) / fz / lam["LMUX"]
        lin = np.abs(k) <= max(0.02, np.sort(np.abs(k))[min(3, k.size - 1)])
        if np.sum(lin) >= 3 and np.ptp(k[lin]) > 0:
            out["PKX1"] = float(np.polyfit(k[lin], fx[lin], 1)[0]) / fz / lam["LKX"]
    elif stage == "lateral":
        ta, fy = np.tan(rows["alpha"].to_numpy()), rows["fy"].to_numpy()
        out["PDY1"] = float(np.max(np.abs(fy))) / fz / lam["LMUY"]
        lin = np.abs(ta) <= max(math.radians(1.0), np.sort(np.abs(ta))[min(3, ta.size - 1)])
        if np.sum(lin) >= 3 and np.ptp(ta[lin]) > 0:
            slope = float(np.polyfit(ta[lin], fy[lin], 1)[0])
            shape = math.sin(current["PKY4"] * math.atan(fz / (fz0 * current["PKY2"])))
            if abs(shape) > 1e-3:
                out["PKY1"] = slope / (fz0 * shape * lam["LKY"])
    return {k: v for k, v in out.items() if math.isfinite(v)}


def fit_tyre(data, base, *, stages=STAGE_NAMES, loss: str = "soft_l1", f_scale: float = 0.03,
             kappa_tol: float = 0.002, alpha_tol: float = math.radians(0.25), rows_per_coefficient: int = 3,
             progress: bool = False) -> TyreFit:
    """Fit the Magic Formula coefficients of ``base`` (a ``.tir`` path) to ``data`` (a
    table path or DataFrame, columns in the module docstring), stage by stage.

    ``stages``: the stage names to run (`tyre_stages.STAGE_NAMES`, in that order); ``loss``,
    ``f_scale``: robust loss and its scale as a fraction of the channel's peak; ``kappa_tol``
    [-], ``alpha_tol`` [rad]: how far from zero a slip still counts as pure; a stage runs
    when it has ``rows_per_coefficient`` rows per coefficient (and 10 at least; a table on which
    no stage can run is refused). Raises `agro_mj.checks.InputError` for a non-finite or
    out-of-range ``f_scale``, tolerance or ``rows_per_coefficient``, `FitDataError` for
    unusable data, ``ValueError`` for an unknown stage."""
    unknown = [s for s in stages if s not in STAGE_NAMES]
    if unknown:
        raise ValueError(f"unknown stage(s) {unknown}; stages: {', '.join(STAGE_NAMES)}")
    f_scale = number("f_scale", f_scale, 0.0, None, low_open=True)
    kappa_tol = number("kappa_tol", kappa_tol, 0.0, None)
    alpha_tol = number("alpha_tol", alpha_tol, 0.0, None, unit="rad")
    rows_per_coefficient = number("rows_per_coefficient", rows_per_coefficient, 1, None, integer=True)
    base_path = Path(base)
    base_tyre = MagicFormula.from_tir(base_path)
    df = read_tyre_data(data, base_tyre)
    check_rows(data, len(df), MIN_STAGE_ROWS, f"a tyre fit (every stage fits from {rows_per_coefficient} rows per "
                                              f"coefficient, {MIN_STAGE_ROWS} at least)")
    peaks = {ch: max(float(np.max(np.abs(df[ch]))), 1e-12) for ch in CHANNELS if ch in df}
    base_values = {c: float(base_tyre.tir.get(c, 0.0)) for c in MODEL_COEFFICIENTS}
    current = dict(base_values)
    cand = _Candidate(base_tyre.tir)
    stderr, reports, notes = {}, [], []
    bar = tqdm(desc="fit tyre", unit="eval", disable=not progress, leave=False)
    for stage in STAGES:
        if stage.name not in stages:
            continue
        if stage.channel not in df:
            reports.append(StageReport(stage.name, stage.channel, 0, (), {}, stage.description,
                                       skipped=f"no {stage.channel} column"))
            continue
        slips = (df["kappa"].to_numpy(), df["alpha"].to_numpy(), kappa_tol, alpha_tol)
        rows = df[select_rows(stage.rows, *slips)].reset_index(drop=True)
        support = df[select_rows(stage.support, *slips)]
        tags = data_tags(support, base_tyre.fnomin) if len(support) else set()
        names = [c for c, needs in stage.coefficients if set(needs) <= tags]
        why = {c: "needs " + ", ".join(_NEEDS[n] for n in needs if n not in tags)
               for c, needs in stage.coefficients if c not in names}
        need = max(MIN_STAGE_ROWS, rows_per_coefficient * len(names))
        if len(support) < need:
            skipped = f"stage skipped: {len(support)} {stage.support} rows, needs {need}"
            why = {c: skipped for c, _ in stage.coefficients}
            reports.append(StageReport(stage.name, stage.channel, len(support), (), why, stage.description,
                                       skipped=f"{len(support)} {stage.support} rows, needs {need}"))
            continue
        for name, value in _start_values(stage.name, rows, current, base_tyre).items():
            if name in names:
                lo, hi = bounds(name, base_values[name])
                current[name] = min(max(value, lo), hi)
        lower, upper = np.array([bounds(n, base_values[n]) for n in names]).T
        measured = rows[stage.channel].to_numpy() / peaks[stage.channel]

        def residuals(x, names=names, rows=rows, measured=measured, channel=stage.channel):
            cand.set(dict(zip(names, x)))
            model = np.asarray(getattr(_forces(cand.tyre(), rows), channel)) / peaks[channel]
            return model - measured

        sol = solve(residuals, [current[n] for n in names], lower, upper, loss=loss, f_scale=f_scale,
                    callback=lambda: bar.update(1))
        current.update(zip(names, (float(v) for v in sol.x)))
        stderr.update(zip(names, (float(v) for v in sol.stderr)))
        cand.set({n: current[n] for n in names})
        r = float(np.sqrt(np.mean(residuals(sol.x) ** 2)))
        reports.append(StageReport(stage.name, stage.channel, len(rows), tuple(names), why, stage.description,
                                   rmse=r * peaks[stage.channel], nrmse=r, nfev=sol.nfev, condition=sol.condition))
        if sol.active.any():
            notes.append(f"{stage.name}: on a bound: " + ", ".join(n for n, a in zip(names, sol.active) if a))
    bar.close()
    fitted = tuple(n for r in reports for n in r.fitted)
    if not fitted:
        raise FitDataError(f"{source_name(data)}: no stage had the rows it needs, nothing was fitted: "
                           + "; ".join(f"{r.name}: {r.skipped}" for r in reports))
    tyre = cand.tyre()
    rmse, nrmse = errors(tyre, df)
    return TyreFit(base=base_path, source=source_name(data), tyre=tyre, values={n: current[n] for n in fitted},
                   base_values=base_values, stderr=stderr, fitted=fitted,
                   kept=tuple(c for c in MODEL_COEFFICIENTS if c not in fitted), stages=tuple(reports),
                   rmse=rmse, nrmse=nrmse, points=len(df), notes=tuple(notes))
