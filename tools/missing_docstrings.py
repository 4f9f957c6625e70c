"""List the public functions, classes and methods of gridplan_ompl that have no docstring.

Public: a name without a leading underscore, reachable from a module's namespace (a
module's own attribute, or a method of such a class), and defined in gridplan_ompl (not
imported from elsewhere). Each is listed once, by the module that defines it. Exit status
1 when any lacks a docstring.

Run: ``python tools/missing_docstrings.py [--all]`` (``--all`` lists the documented too).
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import sys
from collections.abc import Iterator

import gridplan_ompl


def _modules() -> Iterator[object]:
    yield gridplan_ompl
    for info in pkgutil.walk_packages(gridplan_ompl.__path__, "gridplan_ompl."):
        if any(part.startswith("_") for part in info.name.split(".")[1:]):
            continue
        yield importlib.import_module(info.name)


def _own(obj: object) -> bool:
    module = getattr(obj, "__module__", None) or ""
    return module == "gridplan_ompl" or module.startswith("gridplan_ompl.")


def _unwrap(obj: object) -> object:
    # numba's dispatchers keep the Python function as py_func.
    return getattr(obj, "py_func", obj)


def public_api() -> dict[str, bool]:
    """Every public function, class and method by qualified name, and whether it has a docstring."""
    found: dict[str, bool] = {}
    for module in _modules():
        for name, value in vars(module).items():
            if name.startswith("_"):
                continue
            value = _unwrap(value)
            if not (inspect.isclass(value) or inspect.isfunction(value)) or not _own(value):
                continue
            if value.__module__ != module.__name__:
                continue  # listed by the module that defines it
            qualified = f"{value.__module__}.{value.__qualname__}"
            found[qualified] = (
                bool(inspect.getdoc(value)) if not inspect.isclass(value) else bool(value.__doc__)
            )
            if not inspect.isclass(value):
                continue
            for attribute, member in vars(value).items():
                if attribute.startswith("_"):
                    continue
                if isinstance(member, (staticmethod, classmethod)):
                    member = member.__func__
                if isinstance(member, property):
                    member = member.fget
                if inspect.isfunction(member):
                    found[f"{qualified}.{attribute}"] = bool(member.__doc__)
    return found


def main() -> int:
    api = public_api()
    missing = sorted(name for name, documented in api.items() if not documented)
    for name in sorted(api) if "--all" in sys.argv else missing:
        print(name if "--all" not in sys.argv else f"{'  ' if api[name] else '- '}{name}")
    print(f"{len(missing)} of {len(api)} public functions, classes and methods have no docstring")
    return 1 if missing else 0


if __name__ == "__main__":
    raise SystemExit(main())
