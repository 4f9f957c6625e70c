"""ROS map_server maps: a YAML file and an image, read as nav2_map_server reads them.

The YAML keys are nav2's (``map_io.cpp``, ``loadMapYaml``): ``image`` (relative to the
YAML file's folder unless absolute), ``resolution`` (m per pixel), ``origin`` ``[x, y,
yaw]`` of the lower-left pixel's corner, ``negate``, ``occupied_thresh``, ``free_thresh``
and optionally ``mode`` (``trinary``, the default, ``scale`` or ``raw``). A non-zero yaw
is refused. Pixels become OccupancyGrid values exactly as ``loadMapFromFile`` computes
them (``map_server_values``), and values become cells as Nav2's costmap static layer
reads them with its defaults: 100 and above occupied, -1 unknown, the rest free.

ROS 1's map_server differs in corner cases only: its raw mode applies ``negate``, and its
scale mode marks a pixel unknown only when fully transparent (nav2: when not opaque).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from PIL import Image, UnidentifiedImageError

from ..checks import finite_number, is_finite_number, positive_number
from ..errors import GridplanInputError
from .names import world_name
from .occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyWorld

MODES = ("trinary", "scale", "raw")
# Larger maps are refused: their validity grids alone would take gigabytes.
MAX_MAP_CELLS = 50_000_000
# nav_msgs/OccupancyGrid values.
GRID_FREE, GRID_OCCUPIED, GRID_UNKNOWN = 0, 100, -1


@dataclass(frozen=True)
class MapMetadata:
    """The map YAML's settings, validated."""

    image: Path
    resolution: float
    origin: tuple[float, float]
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str


def load_ros_map(path: Path, allow_unknown: bool = False) -> OccupancyWorld:
    """Read a map_server map (``map.yaml`` beside its image) as an OccupancyWorld.

    Unknown cells (and everything beyond the image) are blocked unless ``allow_unknown``.
    """
    metadata = read_map_yaml(path)
    values = map_server_values(read_map_image(metadata.image, path), metadata)
    # Image rows run down from the top; the map's cell (0, 0) is the lower-left pixel.
    return OccupancyWorld(
        occupancy_cells(values)[::-1].T,
        metadata.origin,
        metadata.resolution,
        allow_unknown=allow_unknown,
        name=world_name(path),
        source=path,
        kind="ROS map",
    )


def occupancy_cells(values: np.ndarray) -> np.ndarray:
    """The cell codes of OccupancyGrid values, as Nav2's costmap static layer reads them
    with its defaults: each value as an unsigned byte, 255 (that is -1) unknown, 100 and
    above occupied, the rest free. So -1 is unknown, 100 occupied, 0 to 99 free, and the
    values no OccupancyGrid should hold (101 to 127, -128 to -2) occupied."""
    byte = np.asarray(values).astype(np.int8).view(np.uint8)
    cells = np.full(byte.shape, FREE, dtype=np.int8)
    cells[byte >= GRID_OCCUPIED] = OCCUPIED
    cells[byte == np.uint8(GRID_UNKNOWN & 0xFF)] = UNKNOWN
    return cells


def read_map_yaml(path: Path) -> MapMetadata:
    """The settings of a map_server YAML file; GridplanInputError naming a bad key."""
    where = f"map file {path}"
    if not path.is_file():
        raise GridplanInputError(f"{where} not found; pass the map's YAML file")
    try:
        data = yaml.safe_load(path.read_text())
    except (yaml.YAMLError, UnicodeDecodeError) as err:
        raise GridplanInputError(f"{where} is not valid YAML: {_first_line(err)}") from None
    if not isinstance(data, dict):
        raise GridplanInputError(f"{where} must be a map_server YAML mapping (image: ..., ...)")
    missing = [
        key
        for key in ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
        if key not in data
    ]
    if missing:
        raise GridplanInputError(f"{where} lacks {', '.join(missing)} (map_server requires them)")

    image = data["image"]
    if not isinstance(image, str) or not image:
        raise GridplanInputError(f"{where}: image must name the map's image file")
    origin = data["origin"]
    if not (isinstance(origin, list) and len(origin) == 3 and all(map(is_finite_number, origin))):
        raise GridplanInputError(
            f"{where}: origin must be [x, y, yaw] in m and rad, got {origin!r}"
        )
    if origin[2] != 0:
        raise GridplanInputError(
            f"{where}: origin yaw {origin[2]:g} rad is not supported; rotate the image "
            "so that the map is axis-aligned and set the yaw to 0"
        )
    negate = data["negate"]
    if negate not in (0, 1):  # nav2 reads an int, else a bool; True == 1 and False == 0
        raise GridplanInputError(f"{where}: negate must be 0 or 1, got {negate!r}")
    occupied = finite_number(data["occupied_thresh"], f"{where}: occupied_thresh")
    free = finite_number(data["free_thresh"], f"{where}: free_thresh")
    if not 0 <= free < occupied <= 1:
        raise GridplanInputError(
            f"{where}: thresholds must satisfy 0 <= free_thresh < occupied_thresh <= 1, "
            f"got free_thresh {free:g} and occupied_thresh {occupied:g}"
        )
    mode = data.get("mode", "trinary")
    if mode not in MODES:
        raise GridplanInputError(f"{where}: mode must be one of {', '.join(MODES)}, got {mode!r}")
    return MapMetadata(
        image=path.parent / image,  # an absolute image path replaces the folder
        resolution=positive_number(data["resolution"], f"{where}: resolution (m per pixel)"),
        origin=(float(origin[0]), float(origin[1])),
        negate=bool(negate),
        occupied_thresh=occupied,
        free_thresh=free,
        mode=mode,
    )


@dataclass(frozen=True)
class MapImage:
    """A map image's pixels: ``channels`` (H, W, C) integers, gray or RGB with alpha
    last when ``has_alpha``, ``full_scale`` their white (255, or 65535 for 16 bits).
    Row 0 is the top of the map."""

    channels: np.ndarray
    full_scale: int
    has_alpha: bool


def read_map_image(image: Path, yaml_path: Path) -> MapImage:
    """The pixels of the image a map YAML names; GridplanInputError if it cannot be used."""
    where = f"map image {image} (named by {yaml_path})"
    if not image.is_file():
        raise GridplanInputError(f"{where} not found")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            picture = Image.open(image)
    except (Image.DecompressionBombWarning, Image.DecompressionBombError):
        raise GridplanInputError(_too_large(where, MAX_MAP_CELLS + 1)) from None
    except (UnidentifiedImageError, OSError) as err:
        raise GridplanInputError(f"{where} could not be read as an image: {err}") from None
    with picture:
        width, height = picture.size
        if width * height > MAX_MAP_CELLS:
            raise GridplanInputError(_too_large(where, width * height))
        try:
            picture.load()
        except (OSError, ValueError) as err:
            raise GridplanInputError(f"{where} could not be decoded: {err}") from None
        return _pixels(picture, where)


def _too_large(where: str, pixels: int) -> str:
    return (
        f"{where} has {pixels:,} pixels, more than the {MAX_MAP_CELLS:,} cells a map may have; "
        "crop or downsample the image"
    )


def _pixels(picture: Image.Image, where: str) -> MapImage:
    mode = picture.mode
    if mode.startswith("I;16") or mode == "I":  # 16-bit gray (Pillow may widen it to "I")
        values = np.asarray(picture)
        if values.min() < 0 or values.max() > 65535:
            raise GridplanInputError(f"{where}: pixel values beyond 16 bits are not supported")
        return MapImage(values.astype(np.uint16)[:, :, None], 65535, False)
    if mode == "F":
        raise GridplanInputError(f"{where}: floating-point images are not supported")
    if mode in ("P", "PA"):
        transparent = mode == "PA" or "transparency" in picture.info
        picture = picture.convert("RGBA" if transparent else "RGB")
    elif mode == "1":
        picture = picture.convert("L")
    elif mode not in ("L", "LA", "RGB", "RGBA"):
        picture = picture.convert("RGB")
    values = np.asarray(picture)
    if values.ndim == 2:
        values = values[:, :, None]
    return MapImage(values, 255, picture.mode in ("LA", "RGBA"))


def map_server_values(image: MapImage, metadata: MapMetadata) -> np.ndarray:
    """The OccupancyGrid value (-1, or 0..100) of each pixel, in image order, as
    nav2_map_server's ``loadMapFromFile`` computes it.

    A pixel's shade is the mean of its R, G and B (a gray pixel has all three equal to
    its level) and, in trinary mode only, its alpha, over the full scale.
    """
    channels, full, has_alpha = image.channels, image.full_scale, image.has_alpha
    colour = channels[:, :, :-1] if has_alpha else channels
    alpha = channels[:, :, -1] if has_alpha else np.full(channels.shape[:2], full)
    rgb_sum = colour.sum(axis=2, dtype=np.int32) * (3 // colour.shape[2])
    if metadata.mode == "trinary" and has_alpha:
        shade = (rgb_sum + alpha) / (4 * full)
    else:
        shade = rgb_sum / (3 * full)
    if metadata.mode == "raw":
        percent = np.round(shade * 255)
        return np.where(percent <= GRID_OCCUPIED, percent, GRID_UNKNOWN).astype(np.int8)
    occupancy = shade if metadata.negate else 1.0 - shade
    occupied = metadata.occupied_thresh < occupancy
    free = occupancy < metadata.free_thresh
    values = np.full(shade.shape, GRID_UNKNOWN, dtype=np.int8)
    if metadata.mode == "scale":
        between = ~occupied & ~free
        span = metadata.occupied_thresh - metadata.free_thresh
        values[between] = np.rint((occupancy[between] - metadata.free_thresh) / span * 100)
        opaque = alpha == full
        values[~opaque] = GRID_UNKNOWN
        values[opaque & occupied] = GRID_OCCUPIED
        values[opaque & free] = GRID_FREE
        return values
    values[occupied] = GRID_OCCUPIED
    values[free] = GRID_FREE
    return values


def _first_line(err: Exception) -> str:
    return " ".join(str(err).split())
