"""agro-mj: dynamics of wheeled agricultural robots on farmland.

Two plants of one robot (a MuJoCo multibody plant with our tyre-soil forces, and the
paper's 14-DOF analytic model), scenario playback, terrain experiments and comparison.
"""

__version__ = "0.1.0"
