"""The compiled kernels read their bundles by name (issue 25): no numba-compiled function unpacks
a tuple by position (``a, b, c = bundle``, ``f(*bundle)``), and what a plant hands the compiled
run loop is named tuples all the way down (`agro_mj.plants.loop_contract.LoopArgs`)."""

import ast
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def positional_unpacking(source: str) -> list[str]:
    """``name:line`` of each positional unpacking of a variable inside a numba-compiled function:
    an assignment of a name or an attribute (not an array's ``shape``) to several targets, or a
    starred name or attribute in a call."""
    found = []
    for fn in ast.walk(ast.parse(source)):
        if not isinstance(fn, ast.FunctionDef) or not any("jit" in ast.unparse(d) for d in fn.decorator_list):
            continue
        for node in ast.walk(fn):
            if (isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Tuple)
                    and isinstance(node.value, (ast.Name, ast.Attribute))
                    and not (isinstance(node.value, ast.Attribute) and node.value.attr == "shape")):
                found.append(f"{fn.name}:{node.lineno}")
            if isinstance(node, ast.Starred) and isinstance(node.value, (ast.Name, ast.Attribute)):
                found.append(f"{fn.name}:{node.lineno}")
    return found


def test_no_kernel_unpacks_a_bundle_by_position():
    found = {str(p.relative_to(ROOT)): hits for folder in ("agro_mj", "terrain")
             for p in sorted((ROOT / folder).rglob("*.py")) if (hits := positional_unpacking(p.read_text("utf-8")))}
    assert not found, f"bundles unpacked by position in compiled code: {found}"


def test_the_check_sees_positional_unpacking():
    source = ("@njit(cache=True)\ndef k(mj, tap):\n    pm, pd = mj\n    f(*tap.rows)\n    ny, nx = a.shape\n"
              "    x, y = mj.x, mj.y\n\ndef python(bundle):\n    a, b = bundle\n")
    assert positional_unpacking(source) == ["k:3", "k:4"]


def _plain_tuples(value, path="LoopArgs"):
    """The paths of the tuples inside ``value`` that are not named tuples."""
    if isinstance(value, tuple):
        if not hasattr(value, "_fields"):
            yield path
            return
        for name in value._fields:
            yield from _plain_tuples(getattr(value, name), f"{path}.{name}")


@pytest.mark.parametrize("model", ["multibody", "analytic"])
def test_a_plant_hands_the_loop_named_tuples_all_the_way_down(model):
    from agro_mj.run.description import describe
    from agro_mj.run.simulation import make_plant

    run = describe("straight", model=model, duration=0.1, ruts=True)
    plant = make_plant(model, run.vehicle, run.terrain, run.soil_map, run.dt, **run.plant_kwargs())
    args = plant.loop_args()
    assert list(_plain_tuples(args)) == []
    assert list(_plain_tuples(run.new_driver().packed(), "driver")) == []
    assert args.kernel.contact.diag is plant.diag and args.kernel.actuators.cmd is plant.cmd  # the plant's arrays
    assert isinstance(args.kernel.tyres.opt, np.ndarray)
    assert list(_plain_tuples((1, 2), "x")) == ["x"]  # the walk sees a plain tuple
