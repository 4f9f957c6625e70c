"""Package names imported on first use: a package that re-exports from heavy modules
(numpy, OMPL) stays cheap to import, so ``gridplan --help`` loads neither."""

from __future__ import annotations

from collections.abc import Callable
from importlib import import_module
from typing import Any


def names_on_first_use(package: str, modules: dict[str, str]) -> Callable[[str], Any]:
    """The module ``__getattr__`` of ``package`` that imports ``name`` from its submodule
    ``modules[name]`` when first asked for (AttributeError for any other name)."""

    def __getattr__(name: str) -> Any:
        if name in modules:
            return getattr(import_module(f".{modules[name]}", package), name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return __getattr__
