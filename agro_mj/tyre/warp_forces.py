"""A prototype of the steady-state MF 6.1 forces with turn slip on NVIDIA Warp
(``pip install agro-mj[warp]``): `mf_forces_warp` evaluates `agro_mj.tyre.kernel.mf_forces`
for N wheels in one ``wp.launch``, in float64, on Warp's CPU or CUDA backend.

The Warp functions are not written here: they are generated at first use from the numba
kernels' own source (`agro_mj.tyre.warp_translate.translate`), so the two evaluate the same
laws and a change to a numba kernel changes its Warp twin. Warp caches the compiled module
(``~/.cache/warp``) under a hash of the generated source. See docs/scaling.md.
"""

import functools
import linecache
import types

import numpy as np

from agro_mj.tyre import params as tp
from agro_mj.tyre.kernel import mf_forces
from agro_mj.tyre.warp_translate import translate

_INPUTS = ("fz", "kappa", "alpha", "gamma", "vx", "pressure", "psi_dot", "omega")
_OUTPUTS = ("fx", "fy", "mz", "mx", "my")
_MODULE = "agro_mj.tyre.warp_forces_generated"
_SOURCE_NAME = "<agro_mj.tyre.warp_forces: generated from agro_mj.tyre.kernel>"
_KERNEL = f'''

@wp.kernel
def mf_forces_kernel(P: wp.array(dtype=wp.float64), x: wp.array2d(dtype=wp.float64),
                     out: wp.array2d(dtype=wp.float64)):
    i = wp.tid()
    {", ".join(_OUTPUTS)} = mf_forces(P, {", ".join(f"x[i, {j}]" for j in range(len(_INPUTS)))})
''' + "".join(f"    out[i, {j}] = {name}\n" for j, name in enumerate(_OUTPUTS))


def _warp():
    try:
        import warp
    except ImportError as e:
        raise ImportError("mf_forces_warp needs NVIDIA Warp: pip install agro-mj[warp]") from e
    return warp


@functools.cache
def warp_source() -> str:
    """The Warp module's source: `mf_forces` and its callees translated, and the batch kernel."""
    return translate(mf_forces) + _KERNEL


@functools.cache
def _kernel():
    wp = _warp()
    source = warp_source()
    # Warp reads a function's source through inspect, which reads it through linecache
    linecache.cache[_SOURCE_NAME] = (len(source), None, source.splitlines(keepends=True), _SOURCE_NAME)
    namespace = {"wp": wp, "__name__": _MODULE}
    exec(compile(source, _SOURCE_NAME, "exec"), namespace)
    # no fused multiply-adds: each product rounded as numba (fastmath=False) rounds it
    wp.set_module_options({"fuse_fp": False}, module=types.SimpleNamespace(__name__=_MODULE))
    return namespace["mf_forces_kernel"]


def mf_forces_warp(P, fz, kappa, alpha, gamma, vx, pressure, psi_dot, omega, device="cpu") -> np.ndarray:
    """(N, 5) array of (fx, fy, mz, mx, my) [N, N·m] of `agro_mj.tyre.kernel.mf_forces` for
    the packed parameters ``P`` (`agro_mj.tyre.packing.pack`) at N wheels, the inputs
    broadcast together and flattened (units and conventions as ``mf_forces``), computed
    by Warp on ``device`` ("cpu", "cuda:0", ...) in one launch."""
    P = np.ascontiguousarray(P, dtype=np.float64)
    if P.shape != (tp.N_PARAMS,):
        raise ValueError(f"P: shape {P.shape}, expected ({tp.N_PARAMS},), the packed parameters of one tyre")
    values = (fz, kappa, alpha, gamma, vx, pressure, psi_dot, omega)
    try:
        columns = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in values))
    except ValueError as e:
        shapes = ", ".join(f"{n} {np.shape(v)}" for n, v in zip(_INPUTS, values))
        raise ValueError(f"inputs: shapes do not broadcast together ({shapes})") from e
    x = np.ascontiguousarray(np.stack([c.ravel() for c in columns], axis=1))
    wp = _warp()
    kernel = _kernel()
    n = x.shape[0]
    out = wp.zeros((n, len(_OUTPUTS)), dtype=wp.float64, device=device)
    if n:
        wp.launch(kernel, dim=n, device=device, inputs=[wp.array(P, dtype=wp.float64, device=device),
                                                        wp.array(x, dtype=wp.float64, device=device), out])
    return out.numpy()
