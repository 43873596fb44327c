"""One run as a sequence of stages: `RunStepper` (set up, pass by pass, rows chunk by chunk,
then the `Result`).

`agro_mj.simulate` drives one stepper alone; `agro_mj.batch.simulate_many` drives many, each
pass's rows of all of them in one compiled parallel call, and hands every stepper the
outcome of its own rows (`RunStepper.take_rows`), so both paths run the same stages in the
same order on the same buffers and give the same results.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from tqdm import tqdm

from agro_mj import constants as C
from agro_mj.physics.drivetrain import MODE_BRAKE
from agro_mj.plants.layout import N_STATUS, N_WARNINGS, OPT_PRESSURE, PS_BOGGED
from agro_mj.plants.settled_starts import SettledStarts
from agro_mj.run.description import RunDescription, plant_class
from agro_mj.run.events import Rows, detect
from agro_mj.run.loop import (LOG_MODE, LOG_OBS, LOG_PASS, LOG_SPEED, LOG_STEER, LOG_T, N_LOG, STOP_COMMAND,
                              STOP_DRIVER, STOP_END, STOP_FAULT, STOP_HFIELD, DriverContractError, DriverFailed,
                              compiled_driver, python_rows, run_rows)
from agro_mj.run.result import PLANT_COLUMNS, Event, GroundUpdate, Result
from agro_mj.run.sensor_run import attach_sensors, start_tap
from agro_mj.run.tyre_ranges import tyre_range_report
from agro_mj.tyre.params import I_INFLPRES

HUGE = 1e10
"""|signal| above which a state is huge (MuJoCo's own bound, mjMAXVAL)."""
TABLE_COLUMNS = ("t",) + PLANT_COLUMNS + ("speed_cmd", "steer_cmd", "mode", "pass_index")
"""The result table's columns, the log's first ones (the last two, whole numbers, as ints)."""
FLOAT_COLUMNS, INT_COLUMNS = pd.Index(TABLE_COLUMNS[:-2]), pd.Index(TABLE_COLUMNS[-2:])


class RunStepper:
    """The stages of one described run (module docstring): build the plant and the buffers,
    then for each pass `start_pass`, rows until `pass_open` is False (`step_rows` alone, or a
    batch's outcome through `take_rows`), `end_pass`; finally `result`. ``starts``: the settled
    starts the runs of a batch share (`agro_mj.plants.settled_starts`); ``plant``: the run's
    plant in its freshly built state (`agro_mj.batch.plant_pool`; None: built here)."""

    def __init__(self, run: RunDescription, driver=None, progress: bool = False, starts: SettledStarts | None = None,
                 plant=None):
        self.run = run
        v = run.vehicle
        if plant is None:
            plant = plant_class(run.model)(v, run.terrain, run.soil_map, dt=run.dt, **run.plant_kwargs())
        self.plant = plant
        if run.plant_edit is None:  # ``starts``: settled starts shared with other runs (an edited plant settles alone)
            plant.settled_starts = starts
        start_tap(plant, run)
        self.command_source = driver or run.new_driver()
        self.bundle = compiled_driver(plant, self.command_source)
        self.x_rear = 0.5 * (v.corner_positions[2, 0] + v.corner_positions[3, 0]) - v.chassis_com[0]
        total = (run.rows + 1) * run.passes
        self.log = np.full((total, N_LOG), np.nan)
        self.poses = np.zeros((total, plant.qpos().size))
        self.rates = np.zeros((total, plant.qvel().size))
        self.status = np.zeros((total, N_STATUS), dtype=np.int64)
        self.warning_counts = np.zeros((total, N_WARNINGS), dtype=np.int64)
        self.events: list[Event] = []
        self.ground_history: list[GroundUpdate] = []
        self.virgin = plant.hf.heights.copy() if run.ruts else None
        self.error = self.cause = None
        self.kernel_bogged = None  # the plant's first report of wheels that cannot carry their load
        self.i, self.p, self.passes = 0, 0, run.passes
        self.t = 0.0
        if run.plant_edit is not None:
            try:
                run.plant_edit(plant)
            except Exception as exc:  # a hook's failure is the run's fault, reported as one
                self.error, self.cause = f"plant_edit raised {type(exc).__name__}: {exc}, before physics step 0", exc
                self.passes = 0
        # with a progress bar the compiled loop returns every simulated second, else once per pass
        self.chunk = max(int(round(run.output_rate)), 1) if progress else run.rows + 1
        self.bar = tqdm(total=run.rows * run.passes, desc=f"{run.scenario} ({run.model})", unit="row",
                        disable=not progress, leave=False)
        self.pass_open = False

    @property
    def passes_left(self) -> bool:
        """Whether another pass is to run (none after an error)."""
        return self.p < self.passes and not self.error

    def start_pass(self) -> None:
        """Put the robot at the start of pass ``p`` and open it; a fault of the settle before
        t = 0 (``plant.settle_fault``) is the run's fault instead, its t = 0 row logged."""
        run = self.run
        self.plant.reset(*run.start, run.speed0)
        if hasattr(self.command_source, "reset"):
            self.command_source.reset()
        self.t_offset = self.p * run.duration
        self.first, self.k, self.stop, self.done = self.i, 0, STOP_END, 0
        if self.plant.settle_fault:
            self.log_start_row()
            self.error = f"{self.plant.settle_fault}, while settling before t = 0"
            self.pass_open = False
            return
        self.pass_open = True

    def log_start_row(self) -> None:
        """Log the plant's row at t = 0 of the pass (no command: speed and steer NaN, brakes on)."""
        plant, i = self.plant, self.i
        self.log[i, LOG_T] = self.t_offset
        self.log[i, LOG_OBS:LOG_OBS + len(PLANT_COLUMNS)] = plant.observe()
        self.log[i, LOG_MODE], self.log[i, LOG_PASS] = MODE_BRAKE, self.p
        self.poses[i], self.rates[i] = plant.qpos(), plant.qvel()
        self.status[i], self.warning_counts[i] = plant.status, plant.warnings
        self.i = i + 1

    def rows_args(self) -> tuple:
        """The next chunk's arguments of `agro_mj.run.loop.run_rows` after the plant and the bundle."""
        run = self.run
        return (self.k, min(self.k + self.chunk, run.rows + 1), run.rows, run.output_rate, run.substeps,
                self.t_offset, self.x_rear, self.p, self.i, self.log, self.poses, self.rates, self.status,
                self.warning_counts)

    def step_rows(self) -> None:
        """Run the next chunk of the pass's rows here (compiled when the bundle allows, else in Python)."""
        args = self.rows_args()
        try:
            outcome = (run_rows(self.plant, self.bundle, *args) if self.bundle is not None
                       else python_rows(self.plant, self.command_source, *args))
        except DriverContractError:  # not a fault of the run: the driver is bad input
            self.bar.close()
            raise
        except DriverFailed as failed:  # a driver's failure stops the run; its rows are kept
            rate, substeps = self.run.output_rate, self.run.substeps
            exc = failed.__cause__
            self.t = failed.k / rate
            self.error, self.cause = (f"the driver raised {type(exc).__name__}: {exc} at t={self.t:.4f} s, "
                                      f"step {failed.k * substeps}", exc)
            outcome = failed.i, failed.k + 1, STOP_DRIVER, self.done
        self.take_rows(*outcome)

    def take_rows(self, i: int, k_next: int, stop: int, done: int) -> None:
        """The outcome of a chunk of rows (`agro_mj.run.loop.run_rows`' return value); closes
        the pass when it ended or stopped."""
        n_rows = self.run.rows
        self.bar.update(min(k_next, n_rows) - min(self.k, n_rows))
        self.i, self.k, self.stop, self.done = i, k_next, stop, done
        if stop != STOP_END or self.k > n_rows:
            self.end_pass()

    def end_pass(self) -> None:
        """What follows a pass: the fault's description, the first bogged wheels, the ruts'
        ground update, the ``pass_end`` event."""
        run, plant = self.run, self.plant
        self.pass_open = False
        k_last = self.k - 1  # the pass's last logged row
        self.t = t = k_last / run.output_rate
        if self.stop == STOP_COMMAND:
            speed, steer = self.log[self.i - 1, LOG_SPEED], self.log[self.i - 1, LOG_STEER]
            self.error = (f"non-finite command (speed={speed}, steer={steer}) at t={t:.4f} s, "
                          f"step {k_last * run.substeps}")
        elif self.stop == STOP_FAULT:
            self.error = f"{plant.fault}, physics step {k_last * run.substeps + self.done}"
        elif self.stop == STOP_HFIELD:
            plant.sync_hfield()  # raises: the ruts left the model's heightfield range
        if self.kernel_bogged is None:
            self.kernel_bogged = first_bogged(self.status[self.first:self.i], run.output_rate, self.t_offset)
        if run.ruts:
            self.ground_history.append(ground_update(t + self.t_offset, self.virgin, plant.hf.heights))
        if self.p + 1 < self.passes:
            self.events.append(Event(t + self.t_offset, "pass_end", f"pass {self.p + 1} of {self.passes}"))
        self.p += 1

    def result(self) -> Result:
        """The run's `Result` (after its last pass; ``error`` says why a fault stopped it)."""
        self.bar.close()
        run, plant, i, error = self.run, self.plant, self.i, self.error
        names = TABLE_COLUMNS
        rows = self.log[:i]
        bad_row = first_bad_row(rows, run)
        if bad_row is not None and error is None:
            i, error = bad_row
            rows = self.log[:i]
        table = pd.concat([pd.DataFrame(rows[:, :-2], columns=FLOAT_COLUMNS, copy=True),  # the floats as one block
                           pd.DataFrame(rows[:, -2:].astype(int), columns=INT_COLUMNS)], axis=1)  # whole numbers
        result = Result(
            scenario=run.scenario, model=run.model, vehicle=run.vehicle.name, table=table, qpos=self.poses[:i],
            qvel=self.rates[:i],
            events=sorted(self.events + detect(rows, run, names, self.kernel_bogged), key=lambda e: e.t),
            meta={"terrain": run.terrain_name, "terrain_args": dict(run.terrain_args), "soil": run.soil,
                  "dt": run.dt, "output_rate": run.output_rate, "params": run.resolved_params(),
                  "course": run.course, "run": run.to_json(), "state_columns": plant.state_columns,
                  "compiled_loop": self.bundle is not None, "tyre_ranges": tyre_ranges(Rows(rows, names), plant)},
            error=error,
            ground=plant.hf if run.ruts else None,
            ground_history=self.ground_history,
            status=self.status[:i],
            mujoco_warnings=self.warning_counts[:i],
        )
        attach_sensors(result, plant, run)
        return result


def tyre_ranges(table, plant) -> dict:
    """`agro_mj.run.tyre_ranges.tyre_range_report` of the run's rows (a table, or `Rows`): each
    wheel's mounted tyre, the pressure the plants give it (the run's, else the file's INFLPRES)."""
    packed, opt = plant.tyres.params, plant.tyres.opt
    pressure = opt[OPT_PRESSURE] if opt[OPT_PRESSURE] > 0.0 else packed[0, I_INFLPRES]
    return tyre_range_report(table, packed, float(pressure))


def first_bogged(status: np.ndarray, output_rate: float, t_offset: float) -> tuple[float, list[str]] | None:
    """(t [s], wheel names) at the end of the pass's first control period in which the plant
    flagged wheels sunk deeper than their radius (``status``: the pass's status log), or None."""
    rows = np.flatnonzero(status[:, PS_BOGGED])
    if rows.size == 0:
        return None
    k, mask = int(rows[0]), int(status[rows[0], PS_BOGGED])
    return (k + 1) / output_rate + t_offset, [w for b, w in enumerate(C.WHEELS) if mask >> b & 1]


def first_bad_row(rows: np.ndarray, run: RunDescription) -> tuple[int, str] | None:
    """(index, description) of the first row whose plant signals are non-finite or huge, or
    None: one vectorised pass over the rows after the run, instead of a check per row
    (``rows``: t, `PLANT_COLUMNS`, speed_cmd, steer_cmd, mode, pass_index)."""
    signals = rows[:, 1:1 + len(PLANT_COLUMNS)]
    with np.errstate(invalid="ignore"):
        fine = np.abs(signals) <= HUGE
    if fine.all():
        return None
    k = int(np.flatnonzero(~fine.all(axis=1))[0])
    names = [c for c, ok in zip(PLANT_COLUMNS, fine[k]) if not ok]
    values = ", ".join(f"{c}={signals[k, PLANT_COLUMNS.index(c)]:g}" for c in names[:4])
    t = float(rows[k, 0])
    step = int(round((t - rows[k, -1] * run.duration) * run.output_rate)) * run.substeps
    return k, (f"non-finite or huge (> {HUGE:g}) state: {values}{' ...' if len(names) > 4 else ''} "
               f"at t={t:.4f} s, physics step {step}")


def ground_update(t: float, virgin: np.ndarray, heights: np.ndarray) -> GroundUpdate:
    """The block of nodes the ruts have changed so far (the whole block, for a renderer)."""
    rows, cols = np.nonzero(heights != virgin)
    if rows.size == 0:
        return GroundUpdate(t, 0, 0, 0, 0, heights[:0, :0].copy())
    j0, j1, i0, i1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    return GroundUpdate(t, int(j0), int(j1), int(i0), int(i1), heights[j0:j1, i0:i1].copy())
