"""Gymnasium environments (the optional extra ``imipath[gym]``).

Importing this package registers ``imipath/GridNav-v0`` (:class:`~imipath.envs.grid_nav.
GridNavEnv`), so ``gymnasium.make("imipath/GridNav-v0")`` finds it; without the import,
``gymnasium.make("imipath.envs:imipath/GridNav-v0")`` imports it on the way. The package also
declares :func:`register_envs` in Gymnasium's ``gymnasium.envs`` entry-point group, which
Gymnasium versions before 1.0 load by themselves. Without Gymnasium, importing it raises a
:class:`~imipath.errors.MissingExtraError` naming ``imipath[gym]``.
"""

from __future__ import annotations

from imipath.extras import needs

ENV_ID = "imipath/GridNav-v0"
"""The registered id of :class:`~imipath.envs.grid_nav.GridNavEnv`."""


def register_envs() -> None:
    """Register ``imipath/GridNav-v0`` with Gymnasium (once; later calls do nothing).

    Raises:
        MissingExtraError: Gymnasium is not installed (``pip install "imipath[gym]"``).
    """
    with needs("gym"):  # from the registration module: before 1.0 Gymnasium calls this while
        # its own package is still being imported (the entry point), with the module loaded
        from gymnasium.envs.registration import register, registry

    if ENV_ID not in registry:
        register(id=ENV_ID, entry_point="imipath.envs.grid_nav:GridNavEnv")


register_envs()

__all__ = ["ENV_ID", "register_envs"]
