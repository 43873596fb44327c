"""Who renders a generated vehicle folder's ``thumbnail.png``: the ``viz`` layer installs
MuJoCo's off-screen renderer here when it is imported, so this layer never imports ``viz``
(and the command line, which imports ``viz``, does not load the vehicle generator to start)."""

from __future__ import annotations

THUMBNAIL_RENDERER: list = []
"""The installed renderer, ``render(scene_path, camera, png_path) -> png_path`` (at most one)."""


def register_thumbnail_renderer(render) -> None:
    """Install ``render(scene_path, camera, png_path) -> png_path``."""
    THUMBNAIL_RENDERER[:] = [render]
