# The default job of `python -m cdar.run`: a small generated instance planned by MCHS.
# Every key is typed by cdar/config.py; override any of them on the command line,
# e.g. `python -m cdar.run instance.n=30 instance.density=0.4 planner=greedy`.
defaults:
  - base_run
  - instance: generated
  - planner: mchs
  - executor: none
  - fc: default
  - _self_

viz: false
tag: ""
# verbose=true: the cdar loggers' INFO lines (a running planner's heartbeat every 5 s) on stderr;
# they always go to the job's run.log.
verbose: false
# planner=file executes the cdar-plan/1 file plan.path (made elsewhere).
plan:
  path: null

# The FC (full cost) time model of cdar/timing.py is the `fc` group: cdar/conf/fc/default.yaml
# (the paper's durations), or fc=ur5e (measured on the PyBullet UR5e arms).

hydra:
  run:
    # runs/ is the output root (ignored by git); one folder per job.
    dir: runs/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}
  sweep:
    dir: runs/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
  # The console shows warnings and errors only, on stderr (stdout is the summary line); verbose=true
  # lowers it to INFO (cdar/run.py). run.log keeps every INFO line either way.
  job_logging:
    handlers:
      console:
        stream: ext://sys.stderr
        level: WARNING
  # `-m` multiruns end with one results.parquet in the sweep folder (cdar/sweeps/collect.py).
  callbacks:
    collect:
      _target_: cdar.sweeps.collect.CollectResults
