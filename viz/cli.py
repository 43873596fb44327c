"""``agro-mj`` subcommands that render: added to the root group by ``register``."""

from __future__ import annotations

import click


def register(root: click.Group) -> None:
    """Attach the viz commands to the ``agro-mj`` root group (entry point ``agro_mj.cli``)."""
