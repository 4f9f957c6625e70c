"""What a world read from a file is called: its file's stem, or its folder's name when the
stem says nothing (``map.yaml``, ``world.stl``, ``scene.obj``)."""

from __future__ import annotations

from pathlib import Path

# Stems that name the kind of file rather than the place.
GENERIC_STEMS = ("map", "world", "scene")


def world_name(path: Path) -> str:
    """``path``'s stem, or the name of its folder when the stem is one of GENERIC_STEMS
    (in any case) and the folder has a name."""
    stem = path.stem
    if stem.lower() in GENERIC_STEMS:
        folder = path.resolve().parent.name
        if folder:
            return folder
    return stem
