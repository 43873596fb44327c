"""Imports point down the layers (docs/architecture.md): every import of every module, those
inside functions included, names a package below its own in `LAYERS`; click is imported only
by the command line (the libraries expose functions)."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = {"agro_mj": "agro_mj", "terrain": "agro_mj.terrain", "viz": "agro_mj.viz"}
"""Repository folder -> the import name it installs as."""
LAYERS = ("terrain", "json_text", "exact_keys", "constants", "models_path", "checks", "outputs", "output_guards",
          "tyre", "vehicle", "physics", "plants", "sensors", "driver", "run_values", "scenarios", "run", "rig", "batch",
          "export", "sweep", "control", "gym", "fit", "bench", "precompile", "viz", "cli")
"""The packages and top-level modules of ``agro_mj``, bottom up: each imports only from those
before it. The package's ``__init__`` (the facade ``agro_mj.simulate``) is above them all."""


def modules():
    for folder, name in FOLDERS.items():
        for path in sorted((ROOT / folder).rglob("*.py")):
            parts = [name, *path.relative_to(ROOT / folder).with_suffix("").parts]
            if parts[-1] == "__init__":
                parts.pop()
            yield ".".join(parts), path


def layer(module: str) -> str | None:
    """The entry of `LAYERS` that ``module`` belongs to (None: the package itself, or not ours)."""
    parts = module.split(".")
    return parts[1] if parts[0] == "agro_mj" and len(parts) > 1 else None


def imported(tree: ast.AST):
    """(module, line) of every absolute import in ``tree`` (``from agro_mj import x``: ``agro_mj.x``)."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from ((a.name, node.lineno) for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module == "agro_mj":
                yield from ((f"agro_mj.{a.name}", node.lineno) for a in node.names)
            else:
                yield node.module, node.lineno


ALL = list(modules())


def test_every_package_has_a_layer():
    missing = sorted({layer(m) for m, _ in ALL} - set(LAYERS) - {None})
    assert not missing, f"add these to LAYERS (and docs/architecture.md): {missing}"


@pytest.mark.parametrize("module,path", ALL, ids=[m for m, _ in ALL])
def test_imports_point_down_the_layers(module, path):
    own = layer(module)
    if own is None:
        return  # agro_mj/__init__.py: the facade on top
    tree = ast.parse(path.read_text(encoding="utf-8"))
    up = [f"line {line}: {name}" for name, line in imported(tree)
          if layer(name) not in (None, own) and LAYERS.index(layer(name)) > LAYERS.index(own)]
    assert not up, f"{module} ({own}) imports from layers above it: {up}"


def test_only_the_command_line_imports_click():
    users = [m for m, path in ALL if layer(m) != "cli"
             and any(name.split(".")[0] == "click" for name, _ in imported(ast.parse(path.read_text("utf-8"))))]
    assert not users, f"click code outside agro_mj/cli/: {users}"


def test_the_check_sees_an_upward_import():
    """The rule fails where it should: physics importing the run layer is caught."""
    tree = ast.parse("def f():\n    from agro_mj.run import events\n")
    (name, line), = imported(tree)
    assert LAYERS.index(layer(name)) > LAYERS.index("physics") and line == 2


def _swallows(handler: ast.ExceptHandler) -> bool:
    """A handler of every error (bare, Exception, BaseException) whose body is only ``pass``."""
    broad = handler.type is None or (isinstance(handler.type, ast.Name)
                                     and handler.type.id in ("Exception", "BaseException"))
    return broad and all(isinstance(s, ast.Pass) for s in handler.body)


def test_no_module_swallows_every_error():
    found = [f"{m}:{h.lineno}" for m, path in ALL for h in ast.walk(ast.parse(path.read_text("utf-8")))
             if isinstance(h, ast.ExceptHandler) and _swallows(h)]
    assert not found, f"`except Exception: pass` hides every fault: {found}"
    (handler,) = [n for n in ast.walk(ast.parse("try:\n    f()\nexcept Exception:\n    pass\n"))
                  if isinstance(n, ast.ExceptHandler)]
    assert _swallows(handler)  # the check sees one
