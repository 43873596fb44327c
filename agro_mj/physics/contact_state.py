"""The per-wheel layouts of the contact path: its row (``W_*``: what the plant hands a wheel's
contact and what the contact writes back), its persistent state (``ST_*``) and its diagnostics
(``D_*``), shared by `agro_mj.physics.contact` (which re-exports them),
`agro_mj.physics.wheel_ground` and `agro_mj.physics.wong_reece_contact`."""

import numpy as np

# persistent state: the tyre's slip states u, v [m]; the soil's memory (deepest effective sinkage
# [m]); the last forces [N] and penetration [m]; the soil's shear-displacement profile under the
# patch (mean and rear, x and y [m]); the mobilised fraction of compaction resistance; the share g
# of the tread's arc-minus-chord shear, the profile's slip b/chord [-] and the depth of soil the
# slipping tread dug out [m] (Wong-Reece)
ST_U, ST_V, ST_ZMAX, ST_FX, ST_FY, ST_DELTA = 0, 1, 2, 3, 4, 5
ST_JM_X, ST_JM_Y, ST_JR_X, ST_JR_Y, ST_RC = 6, 7, 8, 9, 10
ST_GEOM, ST_SLIP, ST_DUG = 11, 12, 13
N_STATE = 14
# diagnostics written every step: forces, moments, slips, sinkage, tyre deflection, camber, speed,
# compaction resistance (the normal stresses' horizontal resultant, rolling), slip radius; the
# mobilised fraction of the soil's shear strength, the contact length [m], the flat's half-length
# (> 0: the tyre's elastic mode) [m]; the thrust (the shear's horizontal resultant) [N], the motion
# resistance applied (the normal stresses' mobilised horizontal resultant) [N], Wong's slip of the
# shear profile [-], the depth of soil dug out from under the wheel (in the sinkage) [m]
(D_FZ, D_FX, D_FY, D_MZ, D_MX, D_MY, D_KAPPA, D_ALPHA, D_SINKAGE, D_DEFLECTION, D_GAMMA, D_VX, D_RC, D_RE,
 D_SHEAR, D_LENGTH, D_FLAT, D_THRUST, D_RESIST, D_SLIP, D_DUG) = range(21)
N_DIAG = 21

# per-wheel row, world frame: centre [m], centre velocity [m/s], spin axis (unit), wheel angular
# velocity [rad/s] (the plant's); ground normal under the centre, contact force [N] and its
# moment about the centre [N m], velocity of the point the slips are taken at [m/s], yaw rate
# of the wheel plane about the normal [rad/s] (the kernel's)
W_CENTRE, W_VEL, W_AXIS, W_RATE, W_NORMAL, W_FORCE, W_TORQUE, W_VC, W_YAW = 0, 3, 6, 9, 12, 15, 18, 21, 24
N_WHEEL_ROW = 25


def wheel_row(centre, axis, contact_velocity, normal) -> np.ndarray:
    """A wheel's row ``W_*`` (N_WHEEL_ROW,) holding its centre [m], unit spin axis, the velocity
    of the point its slips are taken at [m/s] and the unit ground normal (world frame): what
    `agro_mj.physics.contact.wheel_contact` reads; the rest zero."""
    row = np.zeros(N_WHEEL_ROW)
    row[W_CENTRE:W_CENTRE + 3] = centre
    row[W_AXIS:W_AXIS + 3] = axis
    row[W_VC:W_VC + 3] = contact_velocity
    row[W_NORMAL:W_NORMAL + 3] = normal
    return row
