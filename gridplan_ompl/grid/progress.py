"""How far a grid build has got, for whoever shows it (the command line draws a bar).

A caller that wants to show builds wraps its work in ``showing_builds(show)``, where
``show(total)`` is a context manager giving a ``Progress`` callback; builds inside call
it as they finish blocks of cells. Elsewhere builds report to no one.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager, nullcontext
from contextvars import ContextVar

# (cells done, cells in all)
Progress = Callable[[int, int], None]
Show = Callable[[int], AbstractContextManager[Progress]]

_SHOW: ContextVar[Show | None] = ContextVar("gridplan_build_progress", default=None)


def _no_progress(done: int, total: int) -> None:
    pass


@contextmanager
def showing_builds(show: Show) -> Iterator[None]:
    """Within this block, grid builds report to ``show``."""
    token = _SHOW.set(show)
    try:
        yield
    finally:
        _SHOW.reset(token)


def build_progress(total: int) -> AbstractContextManager[Progress]:
    """Where a build of ``total`` cells reports how far it has got."""
    show = _SHOW.get()
    return nullcontext(_no_progress) if show is None else show(total)
