"""Test helpers shared by several subjects: OMPL problems on arrays, map files, spaces,
Dask faults and a pseudo-terminal."""
