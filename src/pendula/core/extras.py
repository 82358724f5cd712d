"""Optional features and the extras that install them.

A feature that needs an optional dependency calls :func:`require_extra` before its first
import of it (and before it writes anything), so that a missing extra gives one line naming
the extra to install, from the API as an :class:`ImportError` and from the command line as
``pendula: error: ...`` with exit code 2.

>>> try:
...     require_extra("sweep", "pendula sweep", ("a_module_that_is_not_installed",))
... except ImportError as exc:
...     print(exc)
pendula sweep needs the sweep extra: pip install "pendula[sweep]"
"""

from __future__ import annotations

import importlib.util
from collections.abc import Iterable

__all__ = ["MissingExtraError", "require_extra", "EXTRAS"]

#: The modules each extra brings, as the features import them.
EXTRAS: dict[str, tuple[str, ...]] = {
    "sweep": ("dask", "distributed", "zarr"),
    "explore": ("panel", "bokeh"),
    "control": ("control",),
}


class MissingExtraError(ImportError):
    """An optional feature is used without the extra that installs its dependencies."""


def _installed(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):  # a parent that fails to import, a blocked module
        return False


def require_extra(extra: str, feature: str, modules: Iterable[str] | None = None) -> None:
    """Raise :class:`MissingExtraError` unless every module of ``extra`` is importable.

    Parameters
    ----------
    extra : str
        The extra's name in ``pendula[...]``.
    feature : str
        What needs it, as the message should name it (``"pendula sweep"``).
    modules : iterable of str, optional
        The modules to look for; default those of :data:`EXTRAS` for ``extra``.
    """
    names = tuple(EXTRAS[extra] if modules is None else modules)
    missing = [m for m in names if not _installed(m)]
    if missing:
        raise MissingExtraError(
            f'{feature} needs the {extra} extra: pip install "pendula[{extra}]"', name=missing[0]
        )
