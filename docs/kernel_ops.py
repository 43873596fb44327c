"""Operation count of the wheel-on-ground kernel, for the GPU estimate of docs/scaling.md.

Counts the floating-point instructions and the libm calls in numba's optimised LLVM IR of one
wheel's tyre force (`agro_mj.tyre.kernel.mf_forces`: MF 6.1 with turn slip), its transient
slips (`slip_state_step`) and the whole tyre-soil contact of one wheel
(`agro_mj.physics.contact.wheel_contact`, every soil branch included: an upper bound on hard
ground) and the terrain's height-and-normal query (`hf_height_normal`). Static counts: each
instruction once, whether its branch runs or not. They are compiled afresh in a temporary
numba cache (a function loaded from the cache has no IR to count): a few minutes.

    python docs/kernel_ops.py          # prints a JSON object of the counts
"""

from __future__ import annotations

import json
import os
import re
import sys
import tempfile
from collections import Counter

ARITH = ("fadd", "fsub", "fmul", "fdiv", "fneg", "fcmp", "frem")
CALL = re.compile(r"call[^@]*@(?:llvm\.)?([A-Za-z_][\w.]*)\(")
LIBM = {"atan", "atan2", "sin", "cos", "tan", "exp", "log", "pow", "sqrt", "tanh", "asin", "acos", "hypot",
        "log1p", "expm1", "cbrt", "fabs"}


def count(dispatcher) -> dict:
    """Arithmetic instructions and libm calls in the optimised module of the dispatcher's first
    compiled signature: its own body and every compiled function it calls, each once (not the
    CPython and C wrappers, not numba's reference counting)."""
    text = next(iter(dispatcher.inspect_llvm().values()))
    names = re.findall(r"^define [^\n]*?@(\S+?)\(", text, re.M)
    blocks = re.findall(r"^define .*?^}", text, re.S | re.M)
    body = "\n".join(b for n, b in zip(names, blocks) if not re.search(r"cpython|cfunc|NRT_", n))
    ops = Counter()
    for line in body.splitlines():
        line = line.strip()
        m = re.match(r"%\S+ = (\w+)", line)
        if m and m.group(1) in ARITH:
            ops[m.group(1)] += 1
        for name in CALL.findall(line):
            base = name.split(".")[0]
            if base in LIBM:
                ops["libm_" + base] += 1
    arith = sum(v for k, v in ops.items() if not k.startswith("libm_"))
    libm = sum(v for k, v in ops.items() if k.startswith("libm_"))
    return {"arithmetic": arith, "libm_calls": libm, "by_kind": dict(sorted(ops.items()))}


def main() -> None:
    os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp()  # compiled here, so their IR is at hand
    import numpy as np

    from agro_mj import constants as C
    from agro_mj.bench.kernels import contact_loop, mf_forces_loop, slip_state_loop, terrain_queries
    from agro_mj.physics.contact import N_DIAG, N_STATE, SOIL_WONG_REECE, wheel_contact, wheel_row
    from agro_mj.terrain.heightfield import Heightfield, hf_height_normal
    from agro_mj.terrain.soil import get_soil
    from agro_mj.tyre import MagicFormula
    from agro_mj.tyre.kernel import mf_forces, slip_state_step
    from agro_mj.vehicle import load

    v = load(C.DEFAULT_VEHICLE)
    tyre = MagicFormula.shared(v.tyre_path).with_turn_slip(True)
    mf_forces_loop(tyre.packed, 1)  # compile the signatures runs use
    slip_state_loop(tyre.packed, 1)
    contact_loop(tyre.packed, get_soil("hard").packed, v.wheel_radius, v.wheel_width, tyre.ground_pressure(), 1,
                 SOIL_WONG_REECE)
    hf = Heightfield(np.zeros((11, 11)), (0.1, 0.1), (-0.5, -0.5))
    terrain_queries(hf.heights, hf.meta, np.zeros(1), np.zeros(1))
    # both are inlined into their callers: compile each once on its own to count it
    row = wheel_row([0.0, 0.0, v.wheel_radius - 0.01], [0.0, 1.0, 0.0], [2.0, 0.05, 0.0], [0.0, 0.0, 1.0])
    wheel_contact(tyre.packed, get_soil("hard").packed, row, 2.0, 0.1, 0.0, v.wheel_radius, v.wheel_width, 0.0,
                  tyre.ground_pressure(), 0.0, 1.0, 1e-3, np.zeros(N_STATE), np.zeros(N_DIAG), SOIL_WONG_REECE)
    hf_height_normal(hf.heights, hf.meta, 0.0, 0.0)
    out = {name: count(fn) for name, fn in (("mf_forces", mf_forces), ("slip_state_step", slip_state_step),
                                            ("wheel_contact", wheel_contact), ("hf_height_normal", hf_height_normal))}
    json.dump(out, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
