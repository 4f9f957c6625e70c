"""Whole validity grids kept on disk, so that later processes and Dask workers load in
milliseconds what the first one built.

A grid is kept only for a checker that names everything its answers depend on
(``content_digest()``: ours do, from their mesh or map, robot radius and margin), and
only when complete. Its file is named by a digest of that, the grid's geometry, OMPL's
motion-check step and the source of the code that decides validity, and holds the digest
again: a file that does not read back, or holds another one, is deleted and the grid
built anew, never trusted. The folder (``cache.cache_folder("grids")``) is kept under
``MAX_BYTES`` by removing the grids least recently used. Setting ``GRIDPLAN_NO_CACHE=1``
(the command line's ``--no-cache``) turns it off.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import os
import zipfile
from functools import cache
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np
from ompl import base as ob

from ..batch_validity import offers
from ..cache import cache_folder, oldest_first, write_atomically
from ..constants import NO_CACHE_VARIABLE
from .spec import GridSpec
from .validity import ValidityGrid

# The grids folder is kept under this size.
MAX_BYTES = 2 * 1024**3


@runtime_checkable
class DigestChecker(Protocol):
    """A checker that names everything its answers depend on, so its grids can be kept on disk."""

    def content_digest(self) -> bytes:
        """A digest of everything the checker's answers depend on: checkers with equal
        digests answer alike."""
        ...


def grid_key(si: ob.SpaceInformation, spec: GridSpec) -> str | None:
    """The name the grid of ``si``'s checker over ``spec`` is kept under, or None where
    it is not kept (a checker without a digest, or caching turned off)."""
    checker = si.getStateValidityChecker()
    if os.environ.get(NO_CACHE_VARIABLE) == "1" or not offers(checker, DigestChecker):
        return None
    space = si.getStateSpace()
    digest = hashlib.sha256(checker.content_digest())
    geometry = [*spec.low, *spec.high, spec.resolution, space.getLongestValidSegmentLength()]
    digest.update(np.array(geometry, dtype=float).tobytes())
    digest.update(np.array([*spec.shape, space.getValidSegmentCountFactor()]).tobytes())
    digest.update(_builder_digest())
    return digest.hexdigest()


def load(grid: ValidityGrid, key: str) -> bool:
    """Fill ``grid`` from its kept file if there is a sound one; a broken or foreign file
    is deleted."""
    path = _path(key)
    if not path.exists():
        return False
    try:
        with np.load(path, allow_pickle=False) as kept:
            if kept["key"].tobytes().decode() != key:
                raise ValueError("another grid's file")
            arrays = {name: kept[name] for name in ("cells", "motions", "decided")}
            counts = kept["counts"]
        for name, array in arrays.items():
            target = getattr(grid, name)
            if array.shape != target.shape or array.dtype != target.dtype:
                raise ValueError(f"{name} of shape {array.shape}")
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        with contextlib.suppress(OSError):
            path.unlink()
        return False
    for name, array in arrays.items():
        getattr(grid, name)[:] = array
    grid.certified_moves, grid.checked_moves = (int(count) for count in counts)
    grid.built_rows = grid.spec.shape[0]
    with contextlib.suppress(OSError):
        os.utime(path)  # used now: the last to be removed
    return True


def save(grid: ValidityGrid, key: str) -> None:
    """Keep a complete grid under ``key``, making room in the folder (a folder that
    cannot be written to is left alone)."""
    buffer = io.BytesIO()
    np.savez(
        buffer,
        key=np.frombuffer(key.encode(), dtype=np.uint8),
        cells=grid.cells,
        motions=grid.motions,
        decided=grid.decided,
        counts=np.array([grid.certified_moves, grid.checked_moves]),
    )
    data = buffer.getvalue()
    with contextlib.suppress(OSError):
        _make_room(len(data))
        write_atomically(_path(key), data)


def _path(key: str) -> Path:
    return cache_folder("grids") / f"{key}.npz"


def _make_room(size: int) -> None:
    folder = cache_folder("grids")
    kept = list(oldest_first(folder, "*.npz"))
    total = sum(length for _, length in kept) + size
    for path, length in kept:
        if total <= MAX_BYTES:
            break
        with contextlib.suppress(OSError):
            path.unlink()
            total -= length


@cache
def _builder_digest() -> bytes:
    """A digest of the source that decides validity: a grid built by other code is not
    this code's grid."""
    package = Path(__file__).resolve().parent.parent
    sources = [package / "batch_validity.py", *sorted((package / "grid").glob("*.py"))]
    sources += sorted((package / "collision").glob("*.py"))
    digest = hashlib.sha256()
    for source in sources:
        digest.update(source.read_bytes())
    return digest.digest()
