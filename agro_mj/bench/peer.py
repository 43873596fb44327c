"""The peer of the speed table: the same robot MJCF with MuJoCo's own wheel contact.

`mujoco_contact_model` loads the vehicle's ``scene_mujoco_contact.xml`` (written by
``agro-mj vehicle new``: the wheel cylinders in contact with the floor through MuJoCo's
soft contact); a vehicle folder without one gets the variant built from its scene, the wheel
geoms switched to contact with the floor. `MujocoContactRun` drives it through the same
scenario with the same compiled driver and chassis controllers as the plants
(`agro_mj.bench.kernels.mujoco_contact_rows`), so it differs from the multibody plant only in
the wheel contact: MuJoCo's solver instead of our tyre-soil kernel (and no logging).
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np

from agro_mj import constants as C
from agro_mj.plants.mujoco_model import drop_visuals
from agro_mj.plants.multibody_loop import multibody_ids
from agro_mj.vehicle import Vehicle

CONTACT_SCENE = "scene_mujoco_contact.xml"


def mujoco_contact_model(vehicle: Vehicle) -> mujoco.MjModel:
    """The vehicle's scene with MuJoCo's wheel contact (module docstring), without the visuals
    (`agro_mj.plants.mujoco_model.drop_visuals`), as the plant's model."""
    path = Path(vehicle.scene_path).parent / CONTACT_SCENE
    spec = mujoco.MjSpec.from_file(str(path if path.is_file() else vehicle.scene_path))
    if not path.is_file():
        for w in C.WHEELS:
            geom = spec.geom(C.WHEEL[w])
            geom.contype, geom.conaffinity, geom.condim = 1, 1, 3
            geom.friction = [0.9, 0.005, 0.0001]
    drop_visuals(spec)
    return spec.compile()


class MujocoContactRun:
    """One run of a described scenario (`agro_mj.run.description.RunDescription`) on the
    MuJoCo-contact model; `run` simulates it from the start (call it again to repeat)."""

    def __init__(self, run):
        from agro_mj.physics.drivetrain import new_chassis_state, pack_chassis

        v = run.vehicle
        self.description = run
        self.model = m = mujoco_contact_model(v)
        m.opt.timestep = run.dt
        self.data = d = mujoco.MjData(m)
        self.ids = multibody_ids(m)
        self.chassis = self.ids.chassis
        self.cp = pack_chassis(v, v.wheel_radius)
        self.cs = new_chassis_state()
        self.motor, self.brake = np.zeros(4), np.zeros(4)
        self.x_rear = 0.5 * (v.corner_positions[2, 0] + v.corner_positions[3, 0]) - v.chassis_com[0]
        self.home = m.key("home").qpos.copy() if m.nkey else d.qpos.copy()

    def start(self) -> None:
        """The robot on its wheels at the scenario's start pose, rolling at its initial speed."""
        from agro_mj.physics.drivetrain import new_chassis_state

        run, m, d = self.description, self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[:] = self.home
        x0, y0, yaw0 = run.start
        d.qpos[0], d.qpos[1] = x0, y0
        d.qpos[3:7] = (math.cos(yaw0 / 2), 0.0, 0.0, math.sin(yaw0 / 2))
        d.qvel[0], d.qvel[1] = run.speed0 * math.cos(yaw0), run.speed0 * math.sin(yaw0)
        d.qvel[self.ids.wheel_dadr] = run.speed0 / run.vehicle.wheel_radius
        self.cs[:] = new_chassis_state()
        mujoco.mj_forward(m, d)

    def run(self) -> float:
        """Simulate the whole scenario; returns the chassis x [m] at its end."""
        from agro_mj.bench.kernels import mujoco_contact_rows
        from agro_mj.plants.libmujoco import mujoco_timer_off

        run, m, d = self.description, self.model, self.data
        self.start()
        driver = run.new_driver().packed()
        with mujoco_timer_off():
            mujoco_contact_rows(m._address, d._address, d.qpos, d.qvel, d.xipos, d.xmat, d.ctrl, self.ids, self.cp,
                                self.cs, self.motor, self.brake, driver, run.rows, run.substeps, run.dt,
                                run.output_rate, self.x_rear)
        return float(d.xipos[self.chassis, 0])
