"""The run loop: driver -> commands -> n physics steps -> observation row -> log, row after row.

One output row (``output_rate``, 100 Hz by default) is: observe the plant (`PLANT_COLUMNS`),
ask the driver for its command at the rear-axle centre, log the row (time, observation,
commands, pass) and the MJCF state (qpos, qvel), check the command, set it, run the plant's
physics steps of one control period, log the plant's status after them (``PS_*``: fault
code, bogged wheels ...) and MuJoCo's warning counts (``MjData.warning``: a bad qpos, qvel
or qacc that MuJoCo answered by resetting the data), and, ruts on, copy the ruts into
MuJoCo's heightfield.

Two paths run these same steps:

- compiled (`run_rows`): a built-in driver (`agro_mj.driver`, ``packed()``) on a plant with
  compiled kernels (``loop_args()``: the multibody plant; the analytic plant's fixed-step
  integrator) runs many rows per call with no Python in between, so a run is a handful of
  calls (one per pass, or one per second of simulated time with a progress bar). One loop
  body (`plant_rows`) serves every such plant: the plant hands it a
  `agro_mj.plants.loop_contract.LoopArgs` and owns the kernels it calls by name;
- Python (`python_rows`): any other driver (a callable ``driver(DriverInput) -> Command``)
  or the analytic plant's ODE integrators, one Python iteration per row. It is the slower
  path (some 10 µs of Python per row) and gives the same rows as the compiled one for the
  built-in drivers (tested).

Both stop at the pass's end, at a non-finite command (``STOP_COMMAND``: the row with it is
logged, no steps run), at a fault of the plant (``STOP_FAULT``: its row logged, the steps
done before the fault counted; a MuJoCo warning is one) or when the driver raises
(`DriverFailed`, Python path) and return (the next log row, the next row of the pass, the
reason, the steps done in the last control period).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from agro_mj.driver import DriverInput, drive
from agro_mj.physics.drivetrain import MODE_BRAKE, MODE_COAST, MODE_DRIVE
from agro_mj.checks import InputError, is_number
from agro_mj.plants.layout import CMD_MODE, CMD_SPEED, CMD_STEER, N_OBS, O_POS, O_RPY, O_VEL
from agro_mj.plants.loop_contract import ground_synced, plant_advance, plant_observe
from agro_mj.plants.libmujoco import mujoco_timer_off
from agro_mj.plants.multibody import RUT_SYNC_MARGIN

STOP_END, STOP_COMMAND, STOP_FAULT, STOP_HFIELD, STOP_WARNING, STOP_DRIVER = 0, 1, 2, 3, 4, 5
"""Why a call returned: its rows done (or the pass's end), a non-finite command, a plant
fault, ruts beyond the model's heightfield range (`MultibodyPlant.sync_hfield` says which),
a MuJoCo warning (the compiled loop's; `run_rows` turns it into the plant's fault), a
driver that raised (the Python loop's; `DriverFailed`)."""


class DriverContractError(InputError):
    """A custom driver that broke its contract: it returned something other than a
    `agro_mj.driver.Command` (``value``: what it returned; the message gives the time)."""


def check_command(cmd, t: float) -> None:
    """Refuse (`DriverContractError` naming ``driver``) a driver's return value that is not a
    command: it needs ``speed`` and ``steer`` (real numbers) and ``brake`` and ``coast``
    (booleans), as `agro_mj.driver.Command` has."""
    ok = all(is_number(getattr(cmd, k, None)) for k in ("speed", "steer")) and all(
        isinstance(getattr(cmd, k, None), (bool, np.bool_)) for k in ("brake", "coast"))
    if not ok:
        raise DriverContractError("driver", cmd, f"returned at t={t:.4f} s: not a command",
                                  "agro_mj.driver.Command(speed [m/s], steer [rad], brake, coast) from every call")


class DriverFailed(Exception):
    """The driver raised at row ``k`` of the pass; the rows before it are logged (up to log
    row ``i``); the driver's exception is the ``__cause__``."""

    def __init__(self, i: int, k: int):
        super().__init__(f"the driver raised at row {k}")
        self.i, self.k = i, k

# columns of the log beside the observation: t first, then the commands and the pass index
LOG_T, LOG_OBS = 0, 1
LOG_SPEED, LOG_STEER, LOG_MODE, LOG_PASS = (1 + N_OBS + i for i in range(4))
N_LOG = 1 + N_OBS + 4


@njit(cache=True)
def _command_and_log(driver, obs, k, rate, t_offset, x_rear, p, log, i):
    """The driver's command for the observation ``obs`` of row k, logged with it in ``log[i]``."""
    t = k / rate
    yaw = obs[O_RPY + 2]
    speed, steer, mode = drive(driver, t, obs[O_POS] + x_rear * math.cos(yaw), obs[O_POS + 1] + x_rear * math.sin(yaw),
                               yaw, obs[O_VEL])
    row = log[i]
    row[LOG_T] = t + t_offset
    for j in range(N_OBS):
        row[LOG_OBS + j] = obs[j]
    row[LOG_SPEED], row[LOG_STEER], row[LOG_MODE], row[LOG_PASS] = speed, steer, mode, p
    return speed, steer, mode


@njit(cache=True)
def _copy_into(rows, i, values):
    """rows[i] = values, element by element (a slice assignment would compile NumPy's
    shape-mismatch error machinery into the loop)."""
    for j in range(values.size):
        rows[i, j] = values[j]


@njit(cache=True)
def set_command(cmd, speed, steer, mode):
    """The driver's command (``speed`` [m/s], ``steer`` [rad], ``mode``) into a plant's command
    array ``cmd`` (the compiled loops' `agro_mj.plants.base.TyreSoilPlant.advance`)."""
    cmd[CMD_STEER] = steer
    cmd[CMD_MODE] = mode
    cmd[CMD_SPEED] = speed


@njit(cache=True)
def _log_row(driver, obs, k, n_rows, rate, t_offset, x_rear, p, log, i, poses, rates, qpos, qvel):
    """Row k: the driver's command logged with the observation, the pose and the rates in row i.
    Returns (speed, steer, mode, stop): ``stop`` the `STOP_*` code that ends the pass here (the
    last row, a non-finite command), -1 to go on."""
    speed, steer, mode = _command_and_log(driver, obs, k, rate, t_offset, x_rear, p, log, i)
    _copy_into(poses, i, qpos)
    _copy_into(rates, i, qvel)
    if k == n_rows:
        return speed, steer, mode, STOP_END
    if not (math.isfinite(speed) and math.isfinite(steer)):
        return speed, steer, mode, STOP_COMMAND
    return speed, steer, mode, -1


@njit(cache=True)
def plant_rows(k0, k1, n_rows, rate, substeps, t_offset, x_rear, p, i, plant, driver, log, poses, rates, status_log,
               warning_log):
    """Rows k0 .. k1 - 1 of a pass on a plant with compiled kernels (``plant``: its
    `agro_mj.plants.loop_contract.LoopArgs`; module docstring): the one loop body of every
    such plant, which picks the plant's kernels by the type of ``plant.kernel``."""
    for k in range(k0, k1):
        plant_observe(plant.kernel)
        speed, steer, mode, stop = _log_row(driver, plant.obs, k, n_rows, rate, t_offset, x_rear, p, log, i, poses,
                                            rates, plant.qpos, plant.qvel)
        i += 1
        if stop >= 0:
            return i, k + 1, stop, 0
        set_command(plant.cmd, speed, steer, mode)
        done = plant_advance(substeps, plant.kernel)
        _copy_into(status_log, i - 1, plant.status)
        _copy_into(warning_log, i - 1, plant.warnings)
        for w in plant.warnings:
            if w > 0:
                return i, k + 1, STOP_WARNING, done
        if done > 0 and not ground_synced(plant.sync, RUT_SYNC_MARGIN):
            return i, k + 1, STOP_HFIELD, done
        if done < substeps:
            return i, k + 1, STOP_FAULT, done
    return i, k1, STOP_END, 0


def compiled_driver(plant, driver) -> tuple | None:
    """The packed bundle of ``driver`` when the pair runs on the compiled path (a built-in
    driver on a plant with ``loop_args()``), else None."""
    packed = getattr(driver, "packed", None)
    if packed is None or plant.loop_args() is None:
        return None
    return packed()


def run_rows(plant, bundle: tuple, k0: int, k1: int, n_rows: int, rate: float, substeps: int, t_offset: float,
             x_rear: float, p: int, i: int, log: np.ndarray, poses: np.ndarray, rates: np.ndarray,
             status_log: np.ndarray, warning_log: np.ndarray):
    """Rows k0 .. k1 - 1 (k1 <= n_rows + 1) of pass p on the compiled path, logged from row i
    of ``log`` (table), ``poses`` (qpos), ``rates`` (qvel), ``status_log`` (the plant's
    ``status`` after the row's steps) and ``warning_log`` (its MuJoCo warning counts then)."""
    args = plant.loop_args()
    with mujoco_timer_off():
        outcome = plant_rows(k0, k1, n_rows, rate, substeps, t_offset, x_rear, p, i, args, bundle, log, poses, rates,
                             status_log, warning_log)
    return after_rows(plant, *outcome, substeps, status_log)


def after_rows(plant, i: int, k_next: int, stop: int, done: int, substeps: int, status_log: np.ndarray):
    """What follows the compiled rows of a plant (alone, or in a batch: `agro_mj.batch`): the
    rut sync's flag, a MuJoCo warning turned into the plant's fault; returns (i, k_next,
    stop, done) as `run_rows` does."""
    if plant.ruts is not None:
        plant.hfield_dirty = stop == STOP_HFIELD
    if stop == STOP_WARNING:  # the plant's own check names the fault, as after `advance`
        done = plant.check_warnings(substeps, (k_next - 1) * substeps * plant.dt, done)
        status_log[i - 1] = plant.status
        stop = STOP_FAULT
    return i, k_next, stop, done


def python_rows(plant, driver, k0: int, k1: int, n_rows: int, rate: float, substeps: int, t_offset: float,
                x_rear: float, p: int, i: int, log: np.ndarray, poses: np.ndarray, rates: np.ndarray,
                status_log: np.ndarray, warning_log: np.ndarray):
    """The same rows as `run_rows`, one Python iteration each, for any ``driver(DriverInput) -> Command``."""
    for k in range(k0, k1):
        obs = plant.observation()
        t = k / rate
        yaw = obs["yaw"]
        try:
            cmd = driver(DriverInput(t, obs["x"] + x_rear * math.cos(yaw), obs["y"] + x_rear * math.sin(yaw), yaw,
                                     obs["vx"]))
        except Exception as exc:
            raise DriverFailed(i, k) from exc
        check_command(cmd, t)
        mode = MODE_BRAKE if cmd.brake else MODE_COAST if cmd.coast else MODE_DRIVE
        log[i, LOG_T] = t + t_offset
        log[i, LOG_OBS:LOG_OBS + N_OBS] = obs.row
        log[i, LOG_SPEED:] = (cmd.speed, cmd.steer, mode, p)
        poses[i] = plant.qpos()
        rates[i] = plant.qvel()
        i += 1
        if k == n_rows:
            return i, k + 1, STOP_END, 0
        if not (math.isfinite(cmd.speed) and math.isfinite(cmd.steer)):
            return i, k + 1, STOP_COMMAND, 0
        done = plant.advance(substeps, cmd.steer, cmd.speed, mode)
        status_log[i - 1] = plant.status
        warning_log[i - 1] = plant.warnings
        if plant.ruts is not None:
            plant.sync_hfield()  # MuJoCo's ground (collision, render) follows the ruts as they form
        if done < substeps:
            return i, k + 1, STOP_FAULT, done
    return i, k1, STOP_END, 0
