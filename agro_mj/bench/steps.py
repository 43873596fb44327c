"""Step costs of the multibody plant against a bare ``mj_step`` of the same model."""

from __future__ import annotations

import mujoco
import numpy as np

from agro_mj import constants as C
from agro_mj.bench.timing import best, interleaved, ratio

CHUNK = 200
"""Physics steps per timed chunk; each chunk restarts from the saved state."""


class RollingState:
    """A plant rolling at 2 m/s on flat ``soil`` (by the law ``soil_model``) after 0.5 s, and its
    saved MuJoCo and contact state, so every timed chunk starts from the same contact situation."""

    def __init__(self, soil: str, soil_model: str = "wong_reece"):
        from agro_mj.physics.drivetrain import MODE_DRIVE
        from agro_mj.plants.multibody import MultibodyPlant
        from agro_mj.vehicle import load
        from agro_mj.terrain.presets import load_terrain
        from agro_mj.terrain.soil import get_soil
        from agro_mj.terrain.soilmap import SoilMap

        self.plant = plant = MultibodyPlant(load(C.DEFAULT_VEHICLE), load_terrain("flat"),
                                            SoilMap.uniform(get_soil(soil)), soil_model=soil_model)
        plant.reset(speed=2.0)
        plant.advance(500, 0.0, 2.0, MODE_DRIVE)
        self.model, self.data = plant.model, plant.data
        self.spec = mujoco.mjtState.mjSTATE_INTEGRATION
        self.saved = np.empty(mujoco.mj_stateSize(self.model, self.spec))
        mujoco.mj_getState(self.model, self.data, self.saved, self.spec)
        self.cstate = plant.cstate.copy()
        self.cs = plant.cs.copy()

    def restore(self) -> None:
        mujoco.mj_setState(self.model, self.data, self.saved, self.spec)
        self.plant.cstate[:] = self.cstate
        self.plant.cs[:] = self.cs

    def full(self, chunks: int) -> None:
        """``chunks`` x `CHUNK` steps of the plant (tyres, controllers, aero)."""
        from agro_mj.physics.drivetrain import MODE_DRIVE

        for _ in range(chunks):
            self.restore()
            self.plant.advance(CHUNK, 0.0, 2.0, MODE_DRIVE)

    def bare(self, chunks: int, timer: bool = False) -> None:
        """``chunks`` x `CHUNK` plain ``mj_step`` (compiled loop; the tyre wrenches of the saved
        state stay frozen in ``xfrc_applied``)."""
        from agro_mj.plants.libmujoco import bare_steps

        for _ in range(chunks):
            self.restore()
            bare_steps(self.model, self.data, CHUNK, timer=timer)

    def bare_python(self, chunks: int) -> None:
        for _ in range(chunks):
            self.restore()
            for _ in range(CHUNK):
                mujoco.mj_step(self.model, self.data)


def bench_steps(quick: bool = False) -> dict:
    """Per-step costs [µs], all from the same state (the robot rolling at 2 m/s on its tyres),
    interleaved: ``mj_step_us`` a bare ``mj_step`` of the plant's model in a compiled loop with
    MuJoCo's profiling timer off, as the plant's loop runs (`agro_mj.plants.multibody`);
    ``mj_step_timer_us`` the same with MuJoCo's default timer callback; ``mj_step_python_us``
    bare from a Python loop; ``full_step_us`` / ``full_step_soil_us`` the plant's whole step
    on hard ground / sandy loam (four tyre-soil contacts, chassis controllers, aero);
    ``full_step_soil_uniform_us`` the same on sandy loam with ``soil_model="uniform"``;
    ``overhead_ratio`` / ``overhead_ratio_soil`` = full / bare and ``soil_wong_reece_over_uniform``
    = the sandy-loam step by Wong-Reece over the uniform law, the medians of the per-round
    ratios."""
    chunks, rounds = (10, 3) if quick else (50, 7)
    hard, soil, uniform = RollingState("hard"), RollingState("sandy_loam"), RollingState("sandy_loam", "uniform")
    times = interleaved({
        "bare": lambda: hard.bare(chunks),
        "bare_timer": lambda: hard.bare(chunks, timer=True),
        "bare_python": lambda: hard.bare_python(max(chunks // 5, 1)),
        "full": lambda: hard.full(chunks),
        "full_soil": lambda: soil.full(chunks),
        "full_soil_uniform": lambda: uniform.full(chunks),
    }, rounds)
    per_step = {name: best(times, name) / (chunks * CHUNK) * 1e6 for name in times}
    per_step["bare_python"] *= chunks / max(chunks // 5, 1)
    return {
        "mj_step_us": round(per_step["bare"], 3),
        "mj_step_timer_us": round(per_step["bare_timer"], 3),
        "mj_step_python_us": round(per_step["bare_python"], 3),
        "full_step_us": round(per_step["full"], 3),
        "overhead_ratio": round(ratio(times, "full", "bare"), 3),
        "full_step_soil_us": round(per_step["full_soil"], 3),
        "overhead_ratio_soil": round(ratio(times, "full_soil", "bare"), 3),
        "full_step_soil_uniform_us": round(per_step["full_soil_uniform"], 3),
        "soil_wong_reece_over_uniform": round(ratio(times, "full_soil", "full_soil_uniform"), 3),
    }
