"""ISO 3888 lane-change courses scaled to a small robot.

How the courses are scaled (a decision; the standards are written for cars):

- lane widths follow the standards' own formulas with the robot's width W
  (ISO 3888-1: 1.1 W + 0.25, 1.2 W + 0.25, 1.3 W + 0.25 m; ISO 3888-2: 1.1 W + 0.25,
  W + 1, 1.3 W + 0.25 m), so the robot has the clearance a car of its width would have;
- lateral offsets scale by ``lateral_scale`` = W / 1.8 m (the robot's width over a
  reference car's): 3.5 m becomes 1.24 m for the 0.64 m wide Hunter SE;
- section lengths scale by ``length_scale``. The default 0.1716 makes the tighter (25 m)
  return transition of ISO 3888-1 a half-cosine of 4.29 m, whose peak lateral
  acceleration at the default 3 m/s is a = (dy/2) (pi v / L)^2 = 3.0 m/s^2
  -- the issue's target for the default run on hard ground.

The reference path joins the lane centre lines with half-cosine transitions over the
change sections. ``cones`` are the lane boundaries at each section's ends (pairs of cones),
for drawing and for checking which gates were hit.
"""

from __future__ import annotations

import numpy as np

CAR_WIDTH = 1.8  # reference car width for lateral scaling [m]


def _course(sections, lanes, offsets, length_scale, run_in, step=0.05):
    """Sections (m, unscaled), lanes [(section index, width, centre y)], cosine transitions."""
    ends = np.cumsum(np.asarray(sections, dtype=float) * length_scale)
    starts = np.concatenate([[0.0], ends[:-1]])
    x = np.arange(-run_in, ends[-1] + 30.0, step)
    y = np.zeros_like(x)
    centre = {i: c for i, _, c in lanes}
    # lane sections hold their centre; the sections between blend by half-cosine
    y[:] = offsets[0]
    for i in range(len(sections)):
        in_sec = (x >= starts[i]) & (x < ends[i])
        if i in centre:
            y[in_sec] = centre[i]
        else:
            y0, y1 = centre[i - 1], centre[i + 1]
            u = (x[in_sec] - starts[i]) / (ends[i] - starts[i])
            y[in_sec] = y0 + (y1 - y0) * 0.5 * (1.0 - np.cos(np.pi * u))
    y[x >= ends[-1]] = centre[len(sections) - 1]
    cones = []
    for i, width, c in lanes:
        for xc in (starts[i], ends[i]):
            cones += [(xc, c - width / 2), (xc, c + width / 2)]
    return {
        "path": np.column_stack([x, y]),
        "cones": np.array(cones),
        "sections": np.column_stack([starts, ends]),
        "lanes": [(int(i), float(w), float(c)) for i, w, c in lanes],
        "start": (-run_in, 0.0),
        "length": float(ends[-1]),
    }


def dlc_course(width: float, length_scale: float, lateral_scale: float, run_in: float = 3.0) -> dict:
    """ISO 3888-1 double lane change: sections 15 / 30 / 25 / 25 / 15 m; lane B offset 3.5 m."""
    w1, w3, w5 = 1.1 * width + 0.25, 1.2 * width + 0.25, 1.3 * width + 0.25
    offset = 3.5 * lateral_scale
    lanes = [(0, w1, 0.0), (2, w3, offset), (4, w5, 0.0)]
    return _course([15, 30, 25, 25, 15], lanes, [0.0], length_scale, run_in)


def iso3888_2_course(width: float, length_scale: float, lateral_scale: float, run_in: float = 3.0) -> dict:
    """ISO 3888-2 obstacle avoidance: sections 12 / 13.5 / 11 / 12.5 / 12 m; lane 2's right
    edge 1 m (scaled) left of lane 1's left edge."""
    w1, w2, w3 = 1.1 * width + 0.25, width + 1.0, max(1.3 * width + 0.25, 3.0 * lateral_scale)
    offset = w1 / 2 + 1.0 * lateral_scale + w2 / 2
    lanes = [(0, w1, 0.0), (2, w2, offset), (4, w3, 0.0)]
    return _course([12, 13.5, 11, 12.5, 12], lanes, [0.0], length_scale, run_in)
