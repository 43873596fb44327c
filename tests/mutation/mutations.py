"""The named physics mutations `run.py` applies, one at a time: each a small deliberate bug
(+5 % on one coefficient of a law, the sign of one inertial term, one event threshold moved)
as a text replacement in one source file, with the test files that cover that law.

Adding a mutation is one line: ``M(name, law, file, old, new, TESTS)`` (``old`` must occur
exactly once in ``file``; a tuple of ``(old, new)`` pairs replaces several places at once);
``x105(name, law, file, old, term, TESTS)`` scales ``term`` of ``old`` by 1.05 and
``threshold(name, CONSTANT, old, new, TESTS)`` moves an event threshold.
``pending=`` names what a mutation waits for (a law being written elsewhere): it is listed,
not run; ``note=`` is printed beside its result.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class M:
    name: str
    law: str
    path: str
    old: str | tuple
    new: str = ""
    tests: tuple[str, ...] = ()
    pending: str = ""
    note: str = ""

    @property
    def replacements(self) -> tuple[tuple[str, str], ...]:
        return self.old if isinstance(self.old, tuple) else ((self.old, self.new),)


def x105(name: str, law: str, path: str, old: str, term: str, tests: tuple[str, ...]) -> M:
    """``term`` of the law ``old`` (its first occurrence) scaled by 1.05."""
    return M(name, law, path, old, old.replace(term, "1.05 * " + term, 1), tests)


def threshold(name: str, constant: str, old: str, new: str, tests: tuple[str, ...]) -> M:
    """An event threshold ``constant`` of `agro_mj.run.events` moved from ``old`` to ``new``."""
    return M(name, "events", EVENTS_PY, f"{constant} = {old}\n", f"{constant} = {new}\n", tests)


TYRE = ("tests/tyre",)
TYRE_VEHICLE = TYRE + ("tests/plants/test_plant_physics.py", "tests/plants/test_vehicle_references.py")
SOIL = ("tests/terrain", "tests/plants/test_plant_physics.py", "tests/plants/test_farmland_physics.py")
ANALYTIC = ("tests/plants/test_analytic_inertia.py", "tests/plants/test_analytic.py",
            "tests/plants/test_vehicle_references.py", "tests/control/test_control_linearize.py")
STEERING = ("tests/physics/test_steering.py", "tests/plants/test_vehicle_references.py",
            "tests/control/test_control_linearize.py", "tests/plants/test_plant_physics.py")
EVENTS = ("tests/run/test_event_boundaries.py", "tests/run/test_reliability.py")
EVENT_BOUNDARIES = ("tests/run/test_event_boundaries.py",)
FORCES = "agro_mj/tyre/kernel/forces.py"
COMMON = "agro_mj/tyre/kernel/common.py"
SOIL_LAWS = "terrain/soil_laws.py"
DYNAMICS = "agro_mj/plants/analytic/dynamics.py"
EVENTS_PY = "agro_mj/run/events.py"
WONG_REECE_PY = "terrain/wong_reece.py"
WONG_REECE = ("tests/terrain/test_wong_reece.py",)
WR_STRESS = "sig = min(soil_pressure_k(P, s, b, z_ground, s + dz), p_tyre)"
TURN_SLIP = "agro_mj/tyre/kernel/turn_slip.py"
RELAXATION = "agro_mj/tyre/kernel/relaxation.py"
VERTICAL = "agro_mj/tyre/kernel/vertical.py"

MUTATIONS = (
    # tyre forces and moments (MF 6.1, 4.E9-4.E78)
    M("Fx0 peak x1.05", "tyre forces", COMMON, "* (1.0 - P[I_PDX3] * gamma * gamma) * lmux)",
      "* (1.0 - P[I_PDX3] * gamma * gamma) * lmux * 1.05)", TYRE),
    M("cornering stiffness x1.05", "tyre forces", COMMON, "* math.sin(P[I_PKY4] * math.atan(fz * P[I_DRV_INV_FZ0P] / den)) * P[I_LKY])",
      "* math.sin(P[I_PKY4] * math.atan(fz * P[I_DRV_INV_FZ0P] / den)) * P[I_LKY] * 1.05)", TYRE_VEHICLE),
    x105("pneumatic trail x1.05", "tyre moments", FORCES, "t = dtr * math.cos(", "dtr", TYRE),
    x105("residual torque x1.05", "tyre moments", FORCES, "mzr = dr * w * _cos_atan(br * alpha_r_eq)", "dr", TYRE),
    x105("overturning couple x1.05", "tyre moments", FORCES, "mx = (r0 * fzc * P[I_LMX] * (", "(r0", TYRE_VEHICLE),
    M("rolling resistance x1.05", "tyre moments", FORCES, "my = -r0 * P[I_FNOMIN] * P[I_LMY] * (",
      "my = -1.05 * r0 * P[I_FNOMIN] * P[I_LMY] * (", TYRE_VEHICLE),
    # combined slip (4.E50-4.E67)
    x105("combined Fx weight x1.05", "combined slip", FORCES, "fx = _weight(bxa, P[I_RCX1], exa, P[I_RHX1], ta) * fx0",
         "_weight", TYRE),
    x105("combined Fy weight x1.05", "combined slip", FORCES, "fy = gyk * fy0 + svyk", "gyk", TYRE),
    x105("SVyk x1.05", "combined slip", FORCES, "svyk = dvyk * math.sin(", "dvyk", TYRE),
    # turn slip (4.75-4.106)
    x105("zeta2 spin factor x1.05", "turn slip", TURN_SLIP, "z2 = _cos_atan(byp * (r0phi", "byp", TYRE),
    x105("turning moment x1.05", "turn slip", TURN_SLIP, "drp = ddrp * math.sin(", "ddrp", TYRE),
    # relaxation (2010 paper Eqs. 17-19)
    x105("sigma_kappa x1.05", "relaxation", RELAXATION, "sk = abs(kxk) / max(cx, 0.01 * cx0)", "abs", TYRE),
    x105("sigma_alpha x1.05", "relaxation", RELAXATION, "sa = abs(kya) / max(cy, 0.01 * cy0)", "abs", TYRE),
    # vertical (2010 paper Eqs. 1, 7, 20)
    M("vertical force x1.05", "vertical", VERTICAL, "          * scale)",
      "          * scale * 1.05)", TYRE + ("tests/plants/test_plant_physics.py",)),
    x105("effective radius deflection x1.05", "vertical", VERTICAL, "- P[I_FNOMIN] / cz * (", "P[", TYRE),
    # soil (Bekker, Janosi-Hanamoto, compaction, Mohr-Coulomb)
    x105("Bekker pressure x1.05", "Bekker", SOIL_LAWS, "return (P[S_KC] / b + P[S_KPHI]) * z ** P[S_N]", "(P", SOIL),
    M("Janosi K x1.05", "Janosi", SOIL_LAWS, "    x = abs(j) / k_shear\n", "    x = abs(j) / (1.05 * k_shear)\n", SOIL),
    x105("compaction resistance x1.05", "compaction", SOIL_LAWS, "return b * k * z ** (n + 1.0) / (n + 1.0)", "b", SOIL),
    M("Mohr-Coulomb strength x1.05", "Janosi", SOIL_LAWS, "return P[S_C] * area + normal_load * P[S_TANPHI]",
      "return 1.05 * (P[S_C] * area + normal_load * P[S_TANPHI])", SOIL),
    # Wong-Reece stresses over the arc and Lyasko's slip-sinkage (agro_mj.terrain.wong_reece)
    x105("Wong-Reece normal stress x1.05", "Wong-Reece", WONG_REECE_PY, WR_STRESS, "soil_pressure_k", WONG_REECE),
    M("Wong-Reece normal stress x0.95", "Wong-Reece", WONG_REECE_PY, WR_STRESS,
      WR_STRESS.replace("soil_pressure_k", "0.95 * soil_pressure_k", 1), WONG_REECE),
    x105("slip-sinkage x1.05", "slip-sinkage", WONG_REECE_PY, "return 1.0 + P[S_SLIP_SINKAGE] * (", "P[", WONG_REECE),
    M("slip-sinkage x0.95", "slip-sinkage", WONG_REECE_PY, "return 1.0 + P[S_SLIP_SINKAGE] * (",
      "return 1.0 + 0.95 * P[S_SLIP_SINKAGE] * (", WONG_REECE),
    # suspension (Eq. 22) and steering (Eqs. 1-2, the actuator)
    x105("spring x1.05", "suspension", DYNAMICS, "psus = -AP[A_KS + k] * (comp", "AP", ANALYTIC),
    x105("damper x1.05", "suspension", DYNAMICS, "- AP[A_CD + k] * sd", "AP", ANALYTIC),
    M("steering lag x1.05", "steering servo", "agro_mj/physics/drivetrain.py", "math.exp(-dt / cp[CP_LAG])",
      "math.exp(-dt / (1.05 * cp[CP_LAG]))", STEERING),
    M("steering rate limit x1.05", "steering servo", "agro_mj/physics/drivetrain.py",
      "step = min(max(lagged - current, -cp[CP_RATE] * dt), cp[CP_RATE] * dt)",
      "step = min(max(lagged - current, -1.05 * cp[CP_RATE] * dt), 1.05 * cp[CP_RATE] * dt)", STEERING),
    M("Ackermann angles swapped", "Ackermann", "agro_mj/physics/drivetrain.py",
      "return math.atan(two_l * t / (two_l - kingpin_track * t)), math.atan(two_l * t / (two_l + kingpin_track * t))",
      "return math.atan(two_l * t / (two_l + kingpin_track * t)), math.atan(two_l * t / (two_l - kingpin_track * t))",
      STEERING),
    M("Ackermann kingpin track x1.05", "Ackermann", "agro_mj/physics/drivetrain.py", "two_l = 2.0 * wheelbase",
      "two_l = 2.0 * wheelbase\n    kingpin_track = 1.05 * kingpin_track", STEERING),
    # aerodynamics (Eqs. 33-35)
    M("aerodynamic pressure x1.05", "aerodynamics", "agro_mj/physics/aero.py", "q = 0.5 * a.air_density * a.frontal_area",
      "q = 0.525 * a.air_density * a.frontal_area", ("tests/physics", "tests/plants/test_plant_physics.py")),
    # the analytic plant's inertial terms: one sign each
    M("sprung gyroscopic w x I w", "inertial terms", DYNAMICS, (
        ("acc[3] = aero_w[3] - (w1 * Iw2", "acc[3] = aero_w[3] + (w1 * Iw2"),
        ("acc[4] = aero_w[4] - (w2 * Iw0", "acc[4] = aero_w[4] + (w2 * Iw0"),
        ("acc[5] = aero_w[5] - (w0 * Iw1", "acc[5] = aero_w[5] + (w0 * Iw1")), tests=ANALYTIC),
    M("unsprung centripetal w x (w x rho)", "inertial terms", DYNAMICS,
      "x0, x1, x2 = w1 * p2 - w2 * p1, w2 * p0 - w0 * p2, w0 * p1 - w1 * p0",
      "x0, x1, x2 = w2 * p1 - w1 * p2, w0 * p2 - w2 * p0, w1 * p0 - w0 * p1", ANALYTIC),
    M("unsprung Coriolis 2 sdot w x z", "inertial terms", DYNAMICS, (
        ("+ 2.0 * sd * w1", "- 2.0 * sd * w1"), ("- 2.0 * sd * w0", "+ 2.0 * sd * w0")), tests=ANALYTIC),
    M("unsprung rotational gyroscopic w x J w", "inertial terms", DYNAMICS, (
        ("acc[3] -= w1 * j2 - w2 * j1", "acc[3] += w1 * j2 - w2 * j1"),
        ("acc[4] -= w2 * j0 - w0 * j2", "acc[4] += w2 * j0 - w0 * j2"),
        ("acc[5] -= w0 * j1 - w1 * j0", "acc[5] += w0 * j1 - w1 * j0")), tests=ANALYTIC),
    M("wheel spin gyroscopic w x h", "inertial terms", DYNAMICS, (
        ("h * (ad0 + w1 * ax2 - w2 * ax1)", "h * (ad0 - w1 * ax2 + w2 * ax1)"),
        ("h * (ad1 + w2 * ax0 - w0 * ax2)", "h * (ad1 - w2 * ax0 + w0 * ax2)"),
        ("h * (w0 * ax1 - w1 * ax0)", "h * (w1 * ax0 - w0 * ax1)")), tests=ANALYTIC),
    M("steering-rate gyroscopic couple", "inertial terms", DYNAMICS, "ad0, ad1 = -ddelta * ax1, ddelta * ax0",
      "ad0, ad1 = ddelta * ax1, -ddelta * ax0", ANALYTIC),
    M("spin coupling d(w.e)/dt", "inertial terms", DYNAMICS, "omd[k] -= (acc[3] * work[k, W_AXIS_B]",
      "omd[k] += (acc[3] * work[k, W_AXIS_B]", ANALYTIC),
    # event thresholds (agro_mj.run.events; the tip-over angles of agro_mj.vehicle)
    threshold("sliding distance 10 -> 10.5 mm", "SLIDE_DISTANCE", "0.01", "0.0105", EVENTS),
    threshold("settling time 1 -> 1.05 s", "SETTLE_TIME", "1.0", "1.05", EVENTS),
    threshold("settling time 1 -> 0.95 s", "SETTLE_TIME", "1.0", "0.95", EVENTS),
    threshold("chassis resting time 0.5 -> 0.525 s", "ON_GROUND_TIME", "0.5", "0.525", EVENTS),
    M("chassis resting with 3 wheels unloaded", "events", EVENTS_PY, ".sum(axis=1) >= 2", ".sum(axis=1) >= 3", EVENTS),
    M("tip-over angle x1.05", "events", "agro_mj/vehicle/schema.py", "return math.atan2(roll, h), math.atan2(pitch, h)",
      "return 1.05 * math.atan2(roll, h), 1.05 * math.atan2(pitch, h)", EVENTS),
    threshold("stuck fraction 10 -> 30 %", "STUCK_FRACTION", "0.1", "0.3", EVENTS),
    M("bogged sinkage r0 -> 1.05 r0", "events", EVENTS_PY, "deep = sink > r0", "deep = sink > 1.05 * r0", EVENTS),
    threshold("stuck speed 0.05 -> 0.0525 m/s", "STUCK_SPEED", "0.05", "0.0525", EVENT_BOUNDARIES),
    threshold("traction fraction 50 -> 52.5 %", "TRACTION_FRACTION", "0.5", "0.525", EVENT_BOUNDARIES),
    threshold("traction time 2 -> 2.1 s", "TRACTION_TIME", "2.0", "2.1", EVENT_BOUNDARIES),
    threshold("motor saturation 95 -> 90 %", "SATURATION", "0.95", "0.9", EVENT_BOUNDARIES),
)
