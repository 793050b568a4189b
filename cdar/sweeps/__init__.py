"""Sweeps: many jobs of :func:`cdar.run.run_job` over a grid, in parallel, into one parquet table.

These parts know nothing of Hydra:

* :mod:`cdar.sweeps.grid` - grid axes to job points, flattened config columns, job keys, code fingerprint
* :mod:`cdar.sweeps.runner` - one job under a watchdog (a forked child with a deadline), many jobs through joblib
* :mod:`cdar.sweeps.store` - the sweep table's pyarrow schema, resuming, atomic writes, the plans table
* :mod:`cdar.sweeps.figures` - the aggregation and plots behind the notebooks of ``analysis/``
* :mod:`cdar.sweeps.stats` - bootstrap intervals, two groups compared per cell (paired and unpaired)
* :mod:`cdar.sweeps.claims` - the paper's claims of Sec. VI per experiment and cell (``analysis/claims.py``)
* :mod:`cdar.sweeps.bench` - the tables of the benchmark grids (``analysis/bench.py``): root bound, code versions

and these two are the Hydra edges:

* :mod:`cdar.sweeps.cli` - ``python -m cdar.sweep`` / ``cdar-sweep``: composes an experiment's jobs and runs them
* :mod:`cdar.sweeps.collect` - the Hydra callback that gathers a ``cdar.run -m`` multirun into one table
"""
