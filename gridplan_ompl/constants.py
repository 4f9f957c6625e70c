"""Numbers and names that the command line states in its help and other modules act on.

Kept to the standard library, so that ``gridplan --help`` shows them without loading
numpy, OMPL or Dask (see cli/__init__.py); the modules that act on them import them from
here: the queries per chunk (runs/queries.py), how often a task may lose its worker
(runs/cluster.py), the storage formats of a written bag (export/rosbag.py), the
clearance objective's defaults (planners/objectives.py), the switch of the grid cache
(grid/cache.py).
"""

# Queries per chunk: what a lost worker or an interrupted run costs at most (per worker),
# against a task's round trip on a cluster (5 to 12 ms).
CHUNK_QUERIES = 20
# How often a task on a LocalCluster may lose its worker and still be run again (Dask's
# distributed.scheduler.allowed-failures, and its default): the next loss reports it.
ALLOWED_FAILURES = 3
# The storage formats of a rosbag2 bag we write, the default first.
BAG_STORAGES = ("mcap", "sqlite3")
# The environment variable that turns the disk cache of validity grids off (grid/cache.py),
# as the command line's --no-cache does.
NO_CACHE_VARIABLE = "GRIDPLAN_NO_CACHE"
# ClearanceObjective's defaults, Nav2's inflation layer's: the distance (m) from the
# robot's centre within which the cost rises, and how fast it decays with it (1/m).
INFLATION_RADIUS = 0.55
COST_SCALING_FACTOR = 10.0
