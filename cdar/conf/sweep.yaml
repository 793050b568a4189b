# `python -m cdar.sweep experiment=NAME [key=value ...]`: run the grid of jobs of
# cdar/conf/experiment/NAME.yaml in parallel into one parquet table (cdar/sweeps/cli.py).
# Keys typed by SweepConf in cdar/config.py; any override that is not one of them
# (e.g. executor=none, planner.time_limit=5) is applied to every job.
defaults:
  - base_sweep
  - experiment: ???
  - _self_

n_jobs: -1
backend: loky
scheduler: null
scheduler_timeout: 10.0
out: null
retry_failed: false
progress: true
grace: 60.0
flush_every: 1.0
dry_run: false
cluster: null
slurm: {}
