"""Test helpers shared by several subjects: OMPL problems on arrays, map files, spaces,
OMPL's own demos, Dask faults and a pseudo-terminal."""
