"""The package's exception types: bad input (files, coordinates, options), and a task of a
run on a Dask cluster that failed."""


class GridplanInputError(ValueError):
    """Input that cannot be planned with: the message names the file or value and the fix."""


class GridplanTaskError(RuntimeError):
    """A task of a run on a Dask cluster raised, or its worker died: the message names the
    task and says why."""
