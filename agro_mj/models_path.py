"""Where the shipped robot models live.

``models/`` is installed as the package ``agro_mj.models`` (``pyproject.toml`` maps the
directory), so a plain ``pip install .`` finds it; a source checkout finds it beside the
package.
"""

from importlib import resources
from pathlib import Path


def models_dir() -> Path:
    """The folder holding one sub-folder per robot (``<robot>.xml``, ``scene.xml``, ``vehicle.toml``)."""
    try:
        installed = Path(str(resources.files("agro_mj.models")))
        if installed.is_dir():
            return installed
    except ModuleNotFoundError:
        pass
    return Path(__file__).resolve().parent.parent / "models"
