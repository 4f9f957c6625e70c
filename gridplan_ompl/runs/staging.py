"""Outputs written all or nothing: built in a staging place beside them, then moved in;
and the staging folder of a run that can be resumed, which keeps its finished tasks."""

from __future__ import annotations

import hashlib
import json
import os
import pickle
import shutil
import struct
import tempfile
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from importlib.metadata import version
from pathlib import Path
from typing import Any

from ..errors import GridplanInputError, GridplanTaskError


@contextmanager
def staged_folder(destination: Path, force: bool, fix: str) -> Iterator[Path]:
    """Yield an empty folder beside ``destination`` to write into. When the block ends
    without an exception, the folder replaces ``destination``; otherwise it is deleted and
    ``destination`` is left as it was. Without ``force`` an existing ``destination`` is an
    error whose message ends with ``fix``."""
    check_destination(destination, force, fix)
    try:
        destination.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(
            tempfile.mkdtemp(
                prefix=f".{destination.name}.", suffix=".partial", dir=destination.parent
            )
        )
    except OSError as err:
        raise GridplanInputError(f"cannot write into {destination.parent}: {err}") from None
    # mkdtemp makes the folder private (0o700); the result gets the usual permissions.
    umask = os.umask(0)
    os.umask(umask)
    staging.chmod(0o777 & ~umask)
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    if destination.exists():
        shutil.rmtree(destination)
    staging.rename(destination)


def check_destination(destination: Path, force: bool, fix: str) -> None:
    """GridplanInputError unless ``staged_folder(destination, force, fix)`` may write it:
    to check before hours of work rather than after."""
    if destination.exists() and not destination.is_dir():
        raise GridplanInputError(f"{destination} is a file; give the path of a folder")
    if destination.exists() and not force:
        raise GridplanInputError(f"folder {destination} already exists; {fix}")
    if destination.exists() and _holds_the_user(destination.resolve()):
        raise GridplanInputError(
            f"folder {destination} holds the current folder or is the home folder; "
            "replacing it would delete them: give a folder of its own"
        )


@contextmanager
def staged_file(destination: Path) -> Iterator[Path]:
    """Yield a path beside ``destination`` to write one file to. When the block ends
    without an exception, that file replaces ``destination``; otherwise it is deleted."""
    try:
        destination.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=".gridplan-partial-", dir=destination.parent))
    except OSError as err:
        raise GridplanInputError(f"cannot write into {destination.parent}: {err}") from None
    try:
        yield staging / destination.name
        os.replace(staging / destination.name, destination)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def _holds_the_user(folder: Path) -> bool:
    """Is ``folder`` the working folder, one of its parents, or the home folder?"""
    return Path.cwd().resolve().is_relative_to(folder) or folder == Path.home().resolve()


# An unfinished run's staging folder: its configuration, and its finished tasks' results.
RUN_FILE = "run.json"
RESULTS_FILE = "results"
# Each result in RESULTS_FILE: its length and CRC-32, then the pickled result.
_HEADER = struct.Struct(">QI")


def digest(value: object) -> str:
    """A short digest of ``repr(value)``, for a setting too long to show (a list of
    queries) in a run's configuration."""
    return hashlib.sha256(repr(value).encode()).hexdigest()[:16]


def unfinished_run_folder(destination: Path) -> Path:
    """Where a resumable run that writes ``destination`` keeps what it has done so far."""
    return destination.parent / f".{destination.name}.partial"


class UnfinishedRun:
    """The staging folder of a run that can be resumed: the run's configuration (a JSON
    object of named settings, RUN_FILE) and the results of its finished tasks (RESULTS_FILE).

    ``kept`` are the results an earlier run of the same configuration left; ``add`` appends
    results as they arrive and forces them to disk, so a crash, a killed process or a
    reboot loses only the tasks still running. A result cut short by such a crash is
    dropped when the folder is read again. Results are pickled: read only folders this
    program wrote.
    """

    def __init__(self, folder: Path, kept: list[Any], whole: int) -> None:
        self.folder = folder
        self.kept = kept
        self.added = 0
        self._file = (folder / RESULTS_FILE).open("ab")
        self._file.truncate(whole)  # what follows the whole results, a crash cut short

    @property
    def count(self) -> int:
        """How many results the folder holds: the kept ones and those added since."""
        return len(self.kept) + self.added

    def add(self, *results: Any) -> None:
        """Append ``results`` to the folder, on disk when this returns."""
        for result in results:
            data = pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL)
            self._file.write(_HEADER.pack(len(data), zlib.crc32(data)) + data)
        self._file.flush()
        os.fsync(self._file.fileno())
        self.added += len(results)

    def close(self) -> None:
        """Close the results file (what was added is already on disk)."""
        self._file.close()


@contextmanager
def resumable(
    folder: Path,
    configuration: dict[str, str],
    resume: bool,
    start_over: bool,
    unit: str,
    how_to_start_over: str,
) -> Iterator[UnfinishedRun]:
    """The unfinished run in ``folder`` (see UnfinishedRun) while the block lasts.

    With ``resume``, a folder left by a run of the same ``configuration`` and the same
    versions of this program and of OMPL is continued (a folder of another is refused,
    naming the settings that differ); without it, an existing folder is refused unless
    ``start_over``, which deletes it. When the block ends without an exception the folder
    is deleted: its results are in the outputs by then. Otherwise it is kept if it holds a
    result, and a KeyboardInterrupt or GridplanTaskError is raised again with a note of
    how many ``unit``s are kept there and that ``--resume`` continues;
    ``how_to_start_over`` ("pass --force") completes the refusals' messages.
    """
    configuration = {
        "gridplan version": version("gridplan-ompl"),
        "OMPL version": version("ompl"),
        **configuration,
    }
    if folder.exists() and not resume and start_over:
        shutil.rmtree(folder)
    if folder.exists():
        if not resume:
            raise GridplanInputError(
                f"folder {folder} holds an unfinished run; pass --resume to continue it, "
                f"or {how_to_start_over} to start over"
            )
        _check_configuration(folder, configuration, how_to_start_over)
    else:
        _create(folder, configuration)
    try:
        kept, whole = _read_results(folder / RESULTS_FILE)
    except pickle.UnpicklingError as err:
        raise GridplanInputError(f"{folder}: {err}; {how_to_start_over} to start over") from None
    run = UnfinishedRun(folder, kept, whole)
    try:
        yield run
    except BaseException as error:
        run.close()
        if run.count == 0:
            shutil.rmtree(folder, ignore_errors=True)
            raise
        note = (
            f"the results of {_counted(run.count, unit)} are kept in {folder}: the same "
            "command with --resume continues from there"
        )
        if isinstance(error, KeyboardInterrupt):
            raise KeyboardInterrupt(note) from None
        if isinstance(error, GridplanTaskError):
            raise GridplanTaskError(f"{error}; {note}") from None
        raise
    run.close()
    shutil.rmtree(folder)


def _counted(count: int, unit: str) -> str:
    if count == 1:
        return f"1 {unit}"
    return f"{count} {unit[:-1]}ies" if unit.endswith("y") else f"{count} {unit}s"


def _create(folder: Path, configuration: dict[str, str]) -> None:
    """The folder with its configuration, made whole beside it and then moved in place."""
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        making = Path(tempfile.mkdtemp(prefix=f"{folder.name}.", dir=folder.parent))
    except OSError as err:
        raise GridplanInputError(f"cannot write into {folder.parent}: {err}") from None
    (making / RUN_FILE).write_text(json.dumps(configuration, indent=1) + "\n")
    making.rename(folder)


def _check_configuration(folder: Path, configuration: dict[str, str], start_over: str) -> None:
    """GridplanInputError unless ``folder`` was started with ``configuration``."""
    try:
        started = json.loads((folder / RUN_FILE).read_text())
    except (OSError, ValueError):
        raise GridplanInputError(
            f"folder {folder} holds no readable {RUN_FILE}, so it is not an unfinished run "
            f"of this program; {start_over} to start over"
        ) from None
    differences = [
        f"{name}: {started.get(name, '(none)')} there, {value} here"
        for name, value in configuration.items()
        if started.get(name) != value
    ]
    if differences:
        raise GridplanInputError(
            f"folder {folder} holds an unfinished run of other settings "
            f"({'; '.join(differences)}); resume it with the settings it was started with, "
            f"or {start_over} to start over"
        )


def unfinished_results(folder: Path) -> list[Any]:
    """The results an unfinished run left in ``folder`` (see UnfinishedRun), in the order
    they arrived."""
    return _read_results(folder / RESULTS_FILE)[0]


def _read_results(path: Path) -> tuple[list[Any], int]:
    """The whole results in ``path``, in order, and the length of the file they fill: a
    result cut short at its end (a crash while it was written) is left out.
    UnpicklingError for a whole result that this program cannot read back."""
    data = path.read_bytes() if path.exists() else b""
    results: list[Any] = []
    at = 0
    while at + _HEADER.size <= len(data):
        length, crc = _HEADER.unpack_from(data, at)
        payload = data[at + _HEADER.size : at + _HEADER.size + length]
        if len(payload) < length or zlib.crc32(payload) != crc:
            break
        try:
            results.append(pickle.loads(payload))
        except Exception as err:
            raise pickle.UnpicklingError(
                f"it holds a result this program cannot read ({err!r})"
            ) from None
        at += _HEADER.size + length
    return results, at
