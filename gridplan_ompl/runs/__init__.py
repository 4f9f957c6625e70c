"""Running many queries: one after another or in chunks on Dask (queries), the Dask
cluster they run on (cluster), and output folders written all or nothing (staging)."""
