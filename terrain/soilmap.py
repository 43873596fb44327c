"""Spatially varying soil: a table of soils and a grid field selecting or blending them.

``field[j, i]`` lives at x = x0 + i·dx, y = y0 + j·dy (the heightfield convention; the soil
grid may be coarser than the heightfield). Outside the grid the edge values are used.

- ``mode='nearest'``: the field holds soil indices; the soil of the nearest node applies.
- ``mode='linear'``: the field holds a soil coordinate u in [0, n_soils - 1], interpolated
  bilinearly in space; the soil at u interpolates the packed parameters of soils floor(u)
  and floor(u) + 1 linearly (a parameter-space blend for smooth transitions such as a wet
  patch, not a mixture law). ``tan(phi)`` is recomputed from the blended ``phi``, and the
  ``rigid`` flag is that of the nearer soil.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from agro_mj.terrain.heightfield import default_origin
from agro_mj.terrain.soil import N_SOIL_PARAMS, S_PHI, S_RIGID, S_TANPHI, Soil

BLEND_NEAREST = 0
BLEND_LINEAR = 1
_MODES = {"nearest": BLEND_NEAREST, "linear": BLEND_LINEAR}


@dataclass(eq=False)
class SoilMap:
    """``soils`` table, ``field`` (ny, nx) grid of indices or soil coordinates,
    ``spacing = (dx, dy)`` [m], ``origin = (x0, y0)`` [m] of node [0, 0], ``mode``."""

    soils: list[Soil]
    field: np.ndarray
    spacing: tuple[float, float] = (1.0, 1.0)
    origin: tuple[float, float] = (0.0, 0.0)
    mode: str = "nearest"

    def __post_init__(self) -> None:
        self.soils = list(self.soils)
        if not self.soils or not all(isinstance(s, Soil) for s in self.soils):
            raise ValueError("SoilMap.soils must be a non-empty list of Soil")
        if self.mode not in _MODES:
            raise ValueError(f"SoilMap.mode={self.mode!r}; known: {', '.join(_MODES)}")
        f = np.ascontiguousarray(self.field, dtype=np.float64)
        if f.ndim != 2 or f.shape[0] < 1 or f.shape[1] < 1:
            raise ValueError(f"SoilMap.field must be a non-empty 2-D array, got shape {f.shape}")
        if not np.all(np.isfinite(f)):
            raise ValueError(f"SoilMap.field has {int((~np.isfinite(f)).sum())} non-finite value(s)")
        top = len(self.soils) - 1
        if f.min() < 0.0 or f.max() > top:
            raise ValueError(f"SoilMap.field values [{f.min()}, {f.max()}] outside [0, {top}] (n_soils - 1)")
        if self.mode == "nearest" and not np.array_equal(f, np.round(f)):
            raise ValueError("SoilMap.field must hold integer soil indices in mode 'nearest'")
        self.field = f
        sp = np.broadcast_to(np.asarray(self.spacing, dtype=np.float64), (2,))
        org = np.broadcast_to(np.asarray(self.origin, dtype=np.float64), (2,))
        if not (np.all(np.isfinite(sp)) and np.all(sp > 0.0) and np.all(np.isfinite(org))):
            raise ValueError(f"SoilMap: spacing={self.spacing!r} must be finite > 0, origin={self.origin!r} finite")
        self.spacing = (float(sp[0]), float(sp[1]))
        self.origin = (float(org[0]), float(org[1]))

    # --- constructors -----------------------------------------------------------------------
    @classmethod
    def uniform(cls, soil: Soil) -> SoilMap:
        """The same soil everywhere."""
        return cls([soil], np.zeros((1, 1)), mode="nearest")

    @classmethod
    def blend(cls, dry: Soil, wet: Soil, weight_field, spacing, origin=(0.0, 0.0)) -> SoilMap:
        """Linear blend from ``dry`` (weight 0) to ``wet`` (weight 1) on a grid."""
        return cls([dry, wet], np.clip(np.asarray(weight_field, dtype=np.float64), 0.0, 1.0),
                   spacing, origin, mode="linear")

    @classmethod
    def patch(cls, base: Soil, patch_soil: Soil, centre, radius: float, edge_width: float,
              size=(120.0, 30.0), resolution: float = 0.25, origin=None) -> SoilMap:
        """Round patch of ``patch_soil`` of ``radius`` [m] at ``centre`` in ``base`` soil,
        fading over ``edge_width`` [m] outside the radius (smoothstep), on a grid of
        ``size`` [m] at ``resolution`` [m] (``origin`` None: default placement)."""
        if not (radius >= 0.0 and edge_width >= 0.0 and resolution > 0.0):
            raise ValueError(
                f"SoilMap.patch: radius={radius!r}, edge_width={edge_width!r} >= 0, resolution={resolution!r} > 0"
            )
        lx, ly = (float(v) for v in size)
        nx = int(round(lx / resolution)) + 1
        ny = int(round(ly / resolution)) + 1
        org = default_origin(lx, ly) if origin is None else origin
        x = org[0] + resolution * np.arange(nx)
        y = org[1] + resolution * np.arange(ny)
        r = np.hypot(x[None, :] - centre[0], y[:, None] - centre[1])
        if edge_width > 0.0:
            t = np.clip((r - radius) / edge_width, 0.0, 1.0)
            w = 1.0 - t * t * (3.0 - 2.0 * t)
        else:
            w = (r <= radius).astype(np.float64)
        return cls.blend(base, patch_soil, w, (resolution, resolution), org)

    # --- packed views -----------------------------------------------------------------------
    @property
    def table(self) -> np.ndarray:
        """(n_soils, N_SOIL_PARAMS) packed soils."""
        return np.stack([s.packed for s in self.soils])

    @property
    def meta(self) -> np.ndarray:
        """``[x0, y0, dx, dy]`` of the field grid."""
        return np.array([self.origin[0], self.origin[1], self.spacing[0], self.spacing[1]])

    @property
    def mode_int(self) -> int:
        """``BLEND_NEAREST`` or ``BLEND_LINEAR`` for :func:`soilmap_params`."""
        return _MODES[self.mode]

    def soil_at(self, x, y) -> np.ndarray:
        """Packed soil parameters (..., N_SOIL_PARAMS) at world (x, y) (broadcast arrays)."""
        xb, yb = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
        xf = np.ascontiguousarray(xb).ravel()
        yf = np.ascontiguousarray(yb).ravel()
        out = np.empty((xf.size, N_SOIL_PARAMS))
        _soil_many(self.table, self.field, self.meta, self.mode_int, xf, yf, out)
        return out.reshape(xb.shape + (N_SOIL_PARAMS,))


# ----------------------------------------------------------------------------------------------
# kernels


@numba.njit(cache=True, inline="always")
def _cell(f, n):
    if f < 0.0:
        f = 0.0
    elif f > n - 1.0:
        f = n - 1.0
    i = int(f)
    if i > n - 2:
        i = max(n - 2, 0)
    return i, f - i


@numba.njit(cache=True, inline="always")
def soilmap_params(table, field, meta, mode_int, x, y, out):
    """Write the packed soil at world (x, y) into ``out`` (length N_SOIL_PARAMS).
    Allocation-free; outside the grid the edge values apply; non-finite (x, y) use node [0, 0]."""
    ny, nx = field.shape
    fx = (x - meta[0]) / meta[2]
    fy = (y - meta[1]) / meta[3]
    if not (math.isfinite(fx) and math.isfinite(fy)):
        fx = 0.0
        fy = 0.0
    if mode_int == BLEND_NEAREST:
        i = int(min(max(math.floor(fx + 0.5), 0.0), nx - 1.0))
        j = int(min(max(math.floor(fy + 0.5), 0.0), ny - 1.0))
        k = int(field[j, i])
        for p in range(table.shape[1]):
            out[p] = table[k, p]
        return
    if nx > 1:
        i, tx = _cell(fx, nx)
    else:
        i, tx = 0, 0.0
    if ny > 1:
        j, ty = _cell(fy, ny)
    else:
        j, ty = 0, 0.0
    i1 = min(i + 1, nx - 1)
    j1 = min(j + 1, ny - 1)
    u = ((1.0 - tx) * (1.0 - ty) * field[j, i] + tx * (1.0 - ty) * field[j, i1]
         + (1.0 - tx) * ty * field[j1, i] + tx * ty * field[j1, i1])
    n_soils = table.shape[0]
    if n_soils == 1:
        k = 0
        w = 0.0
    else:
        u = min(max(u, 0.0), n_soils - 1.0)
        k = min(int(u), n_soils - 2)
        w = u - k
    k1 = min(k + 1, n_soils - 1)
    for p in range(table.shape[1]):
        out[p] = (1.0 - w) * table[k, p] + w * table[k1, p]
    out[S_TANPHI] = math.tan(out[S_PHI])
    out[S_RIGID] = table[k1, S_RIGID] if w >= 0.5 else table[k, S_RIGID]


@numba.njit(cache=True)
def _soil_many(table, field, meta, mode_int, xs, ys, out):
    for k in range(xs.size):
        soilmap_params(table, field, meta, mode_int, xs[k], ys[k], out[k])
