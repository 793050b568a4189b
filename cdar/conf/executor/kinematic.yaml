# The kinematic executor (cdar/executors/kinematic.py): a fast top-view model of two arms
# carrying out the plan on the FC model's timeline, with priority-based yielding (paper, Sec. VI).
# executor.video=run.gif writes an animation of the execution into the job's folder.
# Keys and defaults: the constructor of cdar.executors.kinematic.KinematicExecutor, and `name`.
defaults:
  - base_kinematic

fc: ${fc}  # the run's FC model: the executor moves at its speed and durations
