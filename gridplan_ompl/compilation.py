"""Noticing that this process compiled numba kernels instead of loading them from the cache.

The compiled kernels (``cache=True``) are kept on disk by numba: beside the package's
sources, in the user's cache folder where the install is read-only, or in
``NUMBA_CACHE_DIR`` when that is set. Only a process that finds no cached copy compiles,
which takes seconds; ``report`` says so once in OMPL's log, however many planners of the
process compile kernels of their own afterwards.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numba
from numba.core import event


class _CompileTimer(event.Listener):
    """Adds up the wall time of numba's (outermost) compilations of jitted functions."""

    def __init__(self) -> None:
        self.depth = 0
        self.started = 0.0
        self.seconds = 0.0
        self.reported = False

    def on_start(self, event: event.Event) -> None:
        if self.depth == 0:
            self.started = time.perf_counter()
        self.depth += 1

    def on_end(self, event: event.Event) -> None:
        self.depth -= 1
        if self.depth == 0:
            self.seconds += time.perf_counter() - self.started


_timer = _CompileTimer()
event.register("numba:compile", _timer)


def cached_cfunc(signature: Any, function: Callable) -> Any:
    """``numba.cfunc(signature, cache=True)(function)``, its compile time noted when it was
    not found in the cache (cfuncs compile outside numba's compile events)."""
    started = time.perf_counter()
    compiled = numba.cfunc(signature, cache=True)(function)
    if compiled.cache_hits == 0:
        _timer.seconds += time.perf_counter() - started
    return compiled


def report(log: Callable[[str], None]) -> None:
    """Log the compile time so far, the first time there is any."""
    if _timer.seconds > 0 and not _timer.reported:
        log(
            f"gridplan_ompl: compiled its numba kernels in {_timer.seconds:.1f} s (no cached "
            "copy found); numba keeps them on disk, so later processes load them at once"
        )
        _timer.reported = True
