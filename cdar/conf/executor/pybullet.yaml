# Two UR5e arms in PyBullet (cdar/executors/pybullet_exec.py): headless by default,
# gui=true to watch, video=PATH.gif for an animation. Executes the plan in the order of
# the run's FC timeline.
# Keys and defaults: the constructor of cdar.executors.pybullet_exec.PybulletExecutor, and `name`.
defaults:
  - base_pybullet

fc: ${fc}  # the run's FC model: execution order, rest and handoff points
