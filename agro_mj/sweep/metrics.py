"""Summary metrics of one run (`run_metrics`; definitions in ``docs/sweeps.md``)."""

from __future__ import annotations

import math

import numpy as np

from agro_mj.constants import WHEELS
from agro_mj.run.drawbar import METRICS as DRAWBAR_METRICS
from agro_mj.run.events import Rows

METRICS = ("max_roll", "max_sinkage", "mean_slip", "traction_efficiency", "energy_per_m", "time_to_complete",
           "distance_travelled", "sim_time") + DRAWBAR_METRICS
V_MOVING = 0.1
"""|vx| [m/s] above which the robot counts as moving (`mean_slip`)."""
MIN_DISTANCE = 0.01
"""Distance [m] below which `energy_per_m` is undefined (NaN)."""


def run_metrics(result, driven=(True, True, True, True), distance: float | None = None) -> dict:
    """Summary metrics of one `Result` (or its table). Per-row wheel power P_w = torque_w *
    omega_w [W]; row weights dt = time to the next row of the same pass.

    - ``max_roll`` [rad]: max |roll|; ``max_sinkage`` [m]: max sinkage over the four wheels;
    - ``mean_slip``: mean |kappa_w| over the driven wheels and the rows with |vx| > `V_MOVING`;
    - ``traction_efficiency``: over the rows with positive input power sum_w P_w > 0,
      sum(dt * (sum_w fx_w) * vx) / sum(dt * sum_w P_w) -- drawbar (net tractive) power over
      the motors' shaft power;
    - ``energy_per_m`` [J/m]: sum(dt * sum_w max(P_w, 0)) / distance travelled;
    - ``distance_travelled`` [m]: path length of the centre of mass (summed over passes);
    - ``time_to_complete`` [s]: with ``distance``, the time at which ``distance_travelled``
      reaches it; else, on a course (``meta["course"]["length"]``), the time the centre of
      mass crosses the course's end x = length; else the simulated time of a completed run;
      NaN when not reached (``incomplete`` in the returned dict says why);
    - ``sim_time`` [s]: the last row's time;
    - with a drawbar load (`agro_mj.run.drawbar`): ``drawbar_stop_pull`` [N] and
      ``drawbar_stop_time`` [s], the pull at which and when the robot stopped,
      ``drawbar_stop_slip`` its wheels' slip then, ``drawbar_peak_efficiency`` the highest
      tractive efficiency of its drawbar curve; NaN otherwise.
    """
    table = result.table if hasattr(result, "table") else result
    meta = getattr(result, "meta", {}) or {}
    nan = float("nan")
    out = dict.fromkeys(METRICS, nan)
    out["incomplete"] = None
    if table is None or len(table) == 0:
        return out
    rows = Rows(table)  # every column in one conversion, then by name

    def col(name: str) -> np.ndarray:
        return np.ascontiguousarray(rows[name])  # as the table's own column

    def block(names: list[str]) -> np.ndarray:
        return rows.data[:, [rows.index[n] for n in names]]

    t = col("t")
    passes = col("pass_index") if "pass_index" in rows else np.zeros(len(t))
    same = np.zeros(len(t), bool)
    same[:-1] = passes[1:] == passes[:-1]
    dt = np.zeros(len(t))
    dt[:-1] = np.where(same[:-1], np.diff(t), 0.0)
    dt = np.nan_to_num(dt)
    x, y = col("x"), col("y")
    ds = np.zeros(len(t))
    ds[1:] = np.where(same[:-1], np.hypot(np.diff(x), np.diff(y)), 0.0)
    ds = np.nan_to_num(ds)
    s = np.cumsum(ds)
    vx = col("vx")
    torque = np.column_stack([col(f"torque_{w}") for w in WHEELS])
    omega = np.column_stack([col(f"omega_{w}") for w in WHEELS])
    fx = np.column_stack([col(f"fx_{w}") for w in WHEELS])
    power = np.nan_to_num(torque * omega)
    p_in = power.sum(axis=1)
    p_draw = np.nan_to_num(fx.sum(axis=1) * vx)
    with np.errstate(all="ignore"):
        out["max_roll"] = _finite_max(np.abs(col("roll")))
        out["max_sinkage"] = _finite_max(block([f"sinkage_{w}" for w in WHEELS]))
        mask = np.isfinite(vx) & (np.abs(vx) > V_MOVING)
        kappa = np.abs(block([f"kappa_{w}" for w, d in zip(WHEELS, driven) if d])[mask])
        kappa = kappa[np.isfinite(kappa)]
        out["mean_slip"] = float(kappa.mean()) if kappa.size else nan
        pos = p_in > 0
        e_in = float(np.sum(dt[pos] * p_in[pos]))
        out["traction_efficiency"] = float(np.sum(dt[pos] * p_draw[pos]) / e_in) if e_in > 0 else nan
        energy = float(np.sum(dt[:, None] * np.maximum(power, 0.0)))
        out["distance_travelled"] = float(s[-1])
        out["energy_per_m"] = energy / s[-1] if s[-1] > MIN_DISTANCE else nan
    out["sim_time"] = float(t[-1])
    out.update(_drawbar(result))
    course = meta.get("course") or {}
    completed = getattr(result, "error", None) is None
    if distance is not None:
        out["time_to_complete"] = _crossing(t, s, float(distance))
        if math.isnan(out["time_to_complete"]):
            out["incomplete"] = f"covered {s[-1]:.2f} m of the {float(distance):g} m target in {t[-1]:.2f} s"
    elif isinstance(course, dict) and course.get("length") is not None:
        length = float(course["length"])
        out["time_to_complete"] = _crossing(t, np.nan_to_num(x, nan=-np.inf), length)
        if math.isnan(out["time_to_complete"]):
            out["incomplete"] = f"did not reach the end of the course (x = {length:.2f} m) in {t[-1]:.2f} s"
    elif completed:
        out["time_to_complete"] = float(t[-1])
    return out


def _drawbar(result) -> dict:
    """The drawbar figures of a run with a hitch load (`agro_mj.run.drawbar`), else {}."""
    from agro_mj.run.drawbar import drawbar_report, hitch_of

    if not hasattr(result, "table") or hitch_of(result) is None:
        return {}
    from agro_mj.vehicle import load

    return drawbar_report(result, load(result.vehicle)).metrics()


def _finite_max(a) -> float:
    a = np.asarray(a, float)
    a = a[np.isfinite(a)]
    return float(a.max()) if a.size else float("nan")


def _crossing(t, s, level: float) -> float:
    """First time ``s`` reaches ``level`` (linear interpolation), NaN if never."""
    above = np.nonzero(s >= level)[0]
    if not above.size:
        return float("nan")
    k = int(above[0])
    if k == 0 or not np.isfinite(s[k - 1]) or s[k] == s[k - 1]:
        return float(t[k])
    return float(t[k - 1] + (t[k] - t[k - 1]) * (level - s[k - 1]) / (s[k] - s[k - 1]))
