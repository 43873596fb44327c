"""The command line starts without the numerical stack: ``agro-mj --help`` (and every
command's parsing) imports neither SciPy, pandas nor numba; a command loads what it runs."""

import json
import subprocess
import sys

_HEAVY = ("scipy", "pandas", "numba", "matplotlib", "mediapy", "rerun")


def test_the_command_line_imports_no_numerical_stack_before_a_command_runs():
    code = ("import json, sys; import agro_mj.cli; "
            f"print(json.dumps([m for m in {_HEAVY!r} if m in sys.modules]))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert json.loads(out.stdout) == []


def test_help_lists_every_command_including_the_plugins():
    out = subprocess.run([sys.executable, "-m", "agro_mj.cli", "--help"], capture_output=True, text=True, check=True)
    for command in ("run", "compare", "play", "sweep", "fit", "modes", "compile", "bench", "vehicle", "terrain"):
        assert f"  {command} " in out.stdout, command
