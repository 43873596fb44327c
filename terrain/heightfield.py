"""Regular-grid heightfield: storage, validation and height/normal queries.

Grid convention: ``heights[j, i]`` is the ground height [m] at the node
x = x0 + i·dx, y = y0 + j·dy (world frame ISO 8855, z up); ``origin = (x0, y0)`` is the
node [0, 0]. Rows run along +y, columns along +x — the same layout as MuJoCo's
``hfield_data`` (row 0 at -y), so the nodes are MuJoCo's vertices.

Two interpolations between the nodes:

- *triangulated* (:func:`hf_height_normal`, :meth:`Heightfield.height_triangulated`): each
  cell split into two planar triangles along the diagonal from node (i, j) to (i+1, j+1),
  exactly as MuJoCo's ray casting, collision prisms and renderer split it. This is the
  surface both plants use, so physics, MuJoCo and the render see the same ground.
- *bilinear* (:meth:`Heightfield.height`, :meth:`Heightfield.normal`): smooth within a cell;
  for analysis and plotting. The two agree on the nodes and the cell edges and differ inside
  a cell by at most |h00 + h11 - h10 - h01|/4.

Points outside the grid are clamped to the edge: the surface continues flat outward from
its border values, and the normal is that of the continued surface (zero slope across the
border).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

DEFAULT_START_MARGIN = 10.0
"""Default placement of generated and loaded fields: x starts this far [m] behind the origin
(the vehicle start) and y is centred on it."""


MAX_NODES = 4096 * 4096
"""Nodes (pixels of an image) a heightfield may have unless more are asked for
(``max_nodes``): about 16.8 M, 0.2 GB of float64 heights."""
BYTES_PER_NODE = 13
"""Peak memory [B] per node of loading a 16-bit PNG heightfield (measured: 9 M nodes, 115 MB)."""


class HeightfieldError(ValueError):
    """Invalid heightfield data, spacing or file."""


def check_nodes(nx: int, ny: int, source: str, max_nodes: int | None = None, allow: str = "") -> None:
    """Refuse a grid of more than ``max_nodes`` (default `MAX_NODES`) nodes before it is
    read or made; the message states the memory it needs and ``allow`` how to ask for it."""
    limit = MAX_NODES if max_nodes is None else int(max_nodes)
    n = int(nx) * int(ny)
    if n > limit:
        raise HeightfieldError(
            f"{source}: {nx} x {ny} = {n:,} nodes need about {n * BYTES_PER_NODE / 1e9:.1f} GB of memory "
            f"to load; more than the {limit:,} allowed" + (f" ({allow})" if allow else ""))


def default_origin(size_x: float, size_y: float) -> tuple[float, float]:
    """World position of node [0, 0] for a field of extent (size_x, size_y) [m] that starts
    ``DEFAULT_START_MARGIN`` behind x = 0 and is centred on y = 0."""
    return (-DEFAULT_START_MARGIN, -0.5 * size_y)


@dataclass(eq=False)
class Heightfield:
    """Heights [m] on a regular grid; ``spacing = (dx, dy)`` [m], ``origin = (x0, y0)`` [m]
    world position of node ``heights[0, 0]``. ``source`` names the file it came from (used in
    error messages). ``heights`` is float64, C-contiguous and may be edited in place (ruts)."""

    heights: np.ndarray
    spacing: tuple[float, float]
    origin: tuple[float, float] = (0.0, 0.0)
    source: str = ""

    def __post_init__(self) -> None:
        where = f" (from {self.source})" if self.source else ""
        h = np.ascontiguousarray(self.heights, dtype=np.float64)
        if h.ndim != 2:
            raise HeightfieldError(f"heights must be a 2-D array (ny, nx), got shape {h.shape}{where}")
        if h.shape[0] < 2 or h.shape[1] < 2:
            raise HeightfieldError(f"heights needs at least 2x2 nodes, got shape {h.shape}{where}")
        bad = ~np.isfinite(h)
        if bad.any():
            j, i = np.argwhere(bad)[0]
            raise HeightfieldError(
                f"heights has {int(bad.sum())} non-finite cell(s) (NaN/inf); first at "
                f"[j={j}, i={i}] = {h[j, i]}{where}"
            )
        self.heights = h
        self.spacing = _pair("spacing", self.spacing, where)
        self.origin = _pair("origin", self.origin, where, positive=False)

    # --- geometry ---------------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        """(ny, nx) number of nodes."""
        return self.heights.shape

    @property
    def size(self) -> tuple[float, float]:
        """Extent (Lx, Ly) [m] spanned by the nodes."""
        ny, nx = self.heights.shape
        return ((nx - 1) * self.spacing[0], (ny - 1) * self.spacing[1])

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, xmax, ymin, ymax) [m] of the nodes."""
        lx, ly = self.size
        x0, y0 = self.origin
        return (x0, x0 + lx, y0, y0 + ly)

    @property
    def meta(self) -> np.ndarray:
        """``[x0, y0, dx, dy]`` for the kernels."""
        return np.array([self.origin[0], self.origin[1], self.spacing[0], self.spacing[1]])

    @property
    def x(self) -> np.ndarray:
        """Node x coordinates (nx,) [m]."""
        return self.origin[0] + self.spacing[0] * np.arange(self.heights.shape[1])

    @property
    def y(self) -> np.ndarray:
        """Node y coordinates (ny,) [m]."""
        return self.origin[1] + self.spacing[1] * np.arange(self.heights.shape[0])

    def copy(self) -> Heightfield:
        """Deep copy (heights duplicated)."""
        return Heightfield(self.heights.copy(), self.spacing, self.origin, self.source)

    # --- queries ----------------------------------------------------------------------------
    def height(self, x, y) -> np.ndarray:
        """Bilinear height [m] at world (x, y) (broadcast arrays); clamped outside the grid."""
        return self._query(x, y, 0)[0]

    def normal(self, x, y) -> np.ndarray:
        """Unit upward normal (..., 3) of the bilinear surface at (x, y)."""
        return self._query(x, y, 0)[1]

    def height_triangulated(self, x, y) -> np.ndarray:
        """Height [m] on MuJoCo's triangulation of the grid (the plants' surface)."""
        return self._query(x, y, 1)[0]

    def normal_triangulated(self, x, y) -> np.ndarray:
        """Unit upward normal (..., 3) of the triangle under (x, y) (the plants' normal)."""
        return self._query(x, y, 1)[1]

    def _query(self, x, y, method: int):
        xb, yb = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
        shape = xb.shape
        xf = np.ascontiguousarray(xb).ravel()
        yf = np.ascontiguousarray(yb).ravel()
        h = np.empty(xf.size)
        n = np.empty((xf.size, 3))
        _eval_many(self.heights, self.meta, xf, yf, method, h, n)
        return h.reshape(shape), n.reshape(shape + (3,))


def _pair(name: str, value, where: str, positive: bool = True) -> tuple[float, float]:
    arr = np.atleast_1d(np.asarray(value, dtype=np.float64))
    if arr.size == 1:
        arr = np.repeat(arr, 2)
    if arr.shape != (2,):
        raise HeightfieldError(f"{name} must be a scalar or a pair, got {value!r}{where}")
    if not np.all(np.isfinite(arr)):
        raise HeightfieldError(f"{name}={value!r} must be finite{where}")
    if positive and np.any(arr <= 0.0):
        raise HeightfieldError(f"{name}={value!r} must be > 0{where}")
    return (float(arr[0]), float(arr[1]))


# ----------------------------------------------------------------------------------------------
# kernels


@numba.njit(cache=True, inline="always")
def _locate(f, n):
    """Clamp grid coordinate f to [0, n-1]; return (cell index, fraction, inside flag)."""
    inside = True
    if f < 0.0:
        f = 0.0
        inside = False
    elif f > n - 1.0:
        f = n - 1.0
        inside = False
    i = int(f)
    if i > n - 2:
        i = n - 2
    return i, f - i, inside


@numba.njit(cache=True, inline="always")
def _cell(H, meta, x, y):
    """The four node heights of the cell holding world (x, y), the position (tx, ty) in it
    and whether (x, y) lies inside the grid along x and y (clamped outside)."""
    i, tx, inx = _locate((x - meta[0]) / meta[2], H.shape[1])
    j, ty, iny = _locate((y - meta[1]) / meta[3], H.shape[0])
    return H[j, i], H[j, i + 1], H[j + 1, i], H[j + 1, i + 1], tx, ty, inx, iny


@numba.njit(cache=True, inline="always")
def hf_height_normal(H, meta, x, y):
    """Height [m] and unit normal (nx, ny, nz) at world (x, y) on MuJoCo's triangulation of
    the grid ``H[j, i]`` with ``meta = [x0, y0, dx, dy]``. Scalar, allocation-free; clamps
    outside the grid; NaN input gives NaN output."""
    if not (math.isfinite(x) and math.isfinite(y)):
        return math.nan, math.nan, math.nan, math.nan
    h00, h10, h01, h11, tx, ty, inx, iny = _cell(H, meta, x, y)
    dx = meta[2]
    dy = meta[3]
    if tx >= ty:  # triangle (i,j) (i+1,j) (i+1,j+1)
        ax = h10 - h00
        ay = h11 - h10
    else:  # triangle (i,j) (i+1,j+1) (i,j+1)
        ax = h11 - h01
        ay = h01 - h00
    h = h00 + tx * ax + ty * ay
    gx = ax / dx if inx else 0.0
    gy = ay / dy if iny else 0.0
    s = 1.0 / math.sqrt(1.0 + gx * gx + gy * gy)
    return h, -gx * s, -gy * s, s


@numba.njit(cache=True)
def hf_height_normal_bilinear(H, meta, x, y):
    """As :func:`hf_height_normal` on the bilinear surface of each cell."""
    if not (math.isfinite(x) and math.isfinite(y)):
        return math.nan, math.nan, math.nan, math.nan
    h00, h10, h01, h11, tx, ty, inx, iny = _cell(H, meta, x, y)
    dx = meta[2]
    dy = meta[3]
    ex0 = h10 - h00
    ex1 = h11 - h01
    h = h00 + tx * ex0 + ty * (h01 - h00) + tx * ty * (ex1 - ex0)
    gx = ((1.0 - ty) * ex0 + ty * ex1) / dx if inx else 0.0
    gy = ((1.0 - tx) * (h01 - h00) + tx * (h11 - h10)) / dy if iny else 0.0
    s = 1.0 / math.sqrt(1.0 + gx * gx + gy * gy)
    return h, -gx * s, -gy * s, s


@numba.njit(cache=True)
def _eval_many(H, meta, xs, ys, method, out_h, out_n):
    for k in range(xs.size):
        if method == 1:
            h, a, b, c = hf_height_normal(H, meta, xs[k], ys[k])
        else:
            h, a, b, c = hf_height_normal_bilinear(H, meta, xs[k], ys[k])
        out_h[k] = h
        out_n[k, 0] = a
        out_n[k, 1] = b
        out_n[k, 2] = c
