"""Where the package keeps what it computed once (robots read from URDF, validity grids),
and how it writes there.

Everything lives under one folder: ``GRIDPLAN_CACHE_DIR`` when set, else the user's cache
folder (``platformdirs``: ``~/.cache/gridplan_ompl`` on Linux, as numba's and pip's are).
Each entry is named by a digest of all it depends on, so it is found again exactly when
it is still right; files are written whole or not at all. Delete the folder at will.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import platformdirs


def cache_folder(kind: str) -> Path:
    """The folder entries of ``kind`` (``robots``, ``grids``) are kept in."""
    root = os.environ.get("GRIDPLAN_CACHE_DIR") or platformdirs.user_cache_dir("gridplan_ompl")
    return Path(root) / kind


def write_atomically(path: Path, data: bytes) -> None:
    """``data`` into ``path``, which another process never sees half written."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile("wb", dir=path.parent, delete=False) as file:
        try:
            file.write(data)
            file.close()
            os.replace(file.name, path)
        except BaseException:
            Path(file.name).unlink(missing_ok=True)
            raise


def oldest_first(folder: Path, pattern: str) -> Iterator[tuple[Path, int]]:
    """(file, size) of the files matching ``pattern`` in ``folder``, least recently used
    (read or written) first."""
    entries = []
    for path in folder.glob(pattern):
        try:
            status = path.stat()
        except OSError:  # removed by another process meanwhile
            continue
        entries.append((max(status.st_atime, status.st_mtime), path, status.st_size))
    for _, path, size in sorted(entries):
        yield path, size
