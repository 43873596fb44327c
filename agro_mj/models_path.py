"""Where the shipped robot models live.

``models/`` is installed as the package ``agro_mj.models`` (``pyproject.toml`` maps the
directory), so a plain ``pip install .`` finds it. A source checkout uses the ``models/``
beside the imported package, so the code and the models always come from one tree (an
editable install of another checkout would otherwise map ``agro_mj.models`` elsewhere).
``AGRO_MJ_MODELS`` names another folder of robots.
"""

import os
from functools import lru_cache
from importlib import resources
from pathlib import Path

MODELS_ENV = "AGRO_MJ_MODELS"


def models_dir() -> Path:
    """The folder holding one sub-folder per robot (``<robot>.xml``, ``scene.xml``, ``vehicle.toml``)."""
    return _models_dir(os.environ.get(MODELS_ENV))


@lru_cache(maxsize=8)
def _models_dir(override: str | None) -> Path:
    """`models_dir` for the value of ``AGRO_MJ_MODELS`` (found once per process and value)."""
    if override:
        return Path(override).expanduser().resolve()
    root = Path(__file__).resolve().parent.parent
    if (root / "pyproject.toml").is_file() and (root / "models" / "__init__.py").is_file():
        return root / "models"
    try:
        installed = Path(str(resources.files("agro_mj.models")))
        if installed.is_dir():
            return installed
    except ModuleNotFoundError:
        pass
    return root / "models"
