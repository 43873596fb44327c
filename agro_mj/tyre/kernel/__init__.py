"""Magic Formula 6.1 kernels: numba-compiled scalar functions on the packed array ``P``.

Equations: Pacejka & Besselink, *Tire and Vehicle Dynamics*, 3rd ed. (2012), §4.3.2
(4.E1-4.E78), with the MF 6.1 inflation-pressure terms of Besselink, Schmeitz & Pacejka
(2010), and turn slip (the zeta factors of §4.3.3) when the packed set has it on
(``P[I_DRV_TURN_SLIP]``, `agro_mj.tyre.packing.pack`). Axes and slips ISO-W as
MFeval: x forward along the wheel heading, y left, z up; kappa = (Omega*Re - Vcx)/|Vcx|,
tan(alpha) = Vcy/|Vcx|; with PKY1 < 0 (the usual fit) a positive alpha gives a negative
Fy. Units SI.

Modules: ``common`` (shared terms), ``forces`` (``mf_forces``), ``turn_slip`` (spin slips,
zeta factors), ``relaxation`` (slip stiffnesses, relaxation lengths, ``slip_state_step``),
``vertical`` (vertical force and stiffness, effective radius), ``arrays`` (loops for the
Python API).

All kernels are scalar and allocation-free (``cache=True``, ``fastmath=False``,
``error_model="numpy"``: IEEE arithmetic, no Python exceptions in the hot path).
``pressure <= 0`` means the file's INFLPRES. Each module that reads ``P`` checks at import
the layout id it was written for. numba's disk cache only watches the file a kernel is
defined in: after editing a kernel that others call, clear the caches (``*.nbi``, ``*.nbc``).
See docs/tyre.md for where this departs from the book and from MFeval.
"""

from agro_mj.tyre.kernel.arrays import load_array, mf_forces_array, read_only, slip_state_step_array, vertical_array
from agro_mj.tyre.kernel.forces import mf_forces
from agro_mj.tyre.kernel.relaxation import mf_relaxation_lengths, mf_slip_stiffnesses, slip_state_step
from agro_mj.tyre.kernel.turn_slip import spin_slips
from agro_mj.tyre.kernel.vertical import mf_effective_radius, mf_vertical_force, mf_vertical_stiffness

__all__ = [
    "load_array",
    "mf_effective_radius",
    "mf_forces",
    "mf_forces_array",
    "mf_relaxation_lengths",
    "mf_slip_stiffnesses",
    "mf_vertical_force",
    "mf_vertical_stiffness",
    "read_only",
    "slip_state_step",
    "slip_state_step_array",
    "spin_slips",
    "vertical_array",
]
