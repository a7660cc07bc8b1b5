"""Batches of runs: a sweep file expanded into runs, each run in its own process, one summary.

- :mod:`.sweep`: the sweep file (``base``, ``grid``, ``runs``, ``fixed``, ``quick``, ``timeout_s``),
  validated and expanded into runs with stable ids; every run's config is validated up front.
- :mod:`.engine`: runs them on a local thread pool (each thread waits on one worker process) or on a
  dask ``distributed`` cluster, resumes an interrupted batch, writes ``DIR/summary.csv``.
- :mod:`.worker`: ``python -m sumo_cfs.batch.worker BASE OUT OVERRIDES_JSON``, one run.
"""
