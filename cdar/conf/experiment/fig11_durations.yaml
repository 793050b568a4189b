# How Fig. 11's execution-time saving depends on the FC durations: the fig11 grid (rho = 1, dual-arm
# MCHS vs the single-arm optimum, executed by the kinematic executor) under four timings, and under
# the UR5e timing with the calibrated conflicts, each row tagged. The planners do not read the FC
# model or the executor, so every timing executes the same plans.
#   paper      t_grasp = t_release = t_handoff = t_d at 0.5 m/s (the paper's metric, Sec. VI; fc=default)
#   ur5e       the durations and speed measured on the PyBullet UR5e arms (fc=ur5e)
#   durations  the UR5e durations at the paper's 0.5 m/s: what the durations change alone
#   speed      the paper's durations (t_d of the 0.6 m square at 0.5 m/s = sqrt(0.72) / 0.5 s) at the
#              UR5e speed: what the speed changes alone
#   calibrated the UR5e timing executed with the conflicts calibrated to PyBullet too
#              (executor=kinematic_ur5e: the arms' shapes and yielding fitted by
#              benchmarks/calibrate_executors.py)
# With the paper's metric a change of speed alone (t_d follows it) scales every time alike and leaves
# every ratio as it is; `speed` keeps the paper's durations in seconds instead.
# Report: python analysis/durations.py RESULTS OUT_DIR
defaults:
  - base_experiment

name: fig11_durations
description: rho = 1, dual-arm MCHS vs single-arm under the paper's and the UR5e durations (Fig. 11)
overrides: [planner.time_limit=60]
grid:
  # instances first and the timing last, so a sweep stopped early holds whole instances
  instance:
    overlap: [1.0]
    density: [0.3]
    n: [10, 15, 20, 25, 30]
    seed: range(0, 20)
  planner: [mchs, single]
  timing:
    - {tag: paper, executor: kinematic, fc: default}
    - {tag: ur5e, executor: kinematic, fc: ur5e}
    - {tag: durations, executor: kinematic, fc: ur5e, fc.speed: 0.5}
    - {tag: speed, executor: kinematic, fc: ur5e, fc.t_grasp: 1.6971, fc.t_release: 1.6971, fc.t_handoff: 1.6971}
    - {tag: calibrated, executor: kinematic_ur5e, fc: ur5e}
