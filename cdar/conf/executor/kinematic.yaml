# The kinematic executor (cdar/executors/kinematic.py): a fast top-view model of two arms
# carrying out the plan on the FC model's timeline, with priority-based yielding (paper, Sec. VI).
# executor.video=run.gif writes an animation of the execution into the job's folder.
defaults:
  - base_kinematic

name: kinematic
fc: ${fc}
conflicts: true
dt: 0.01
arm_radius: 0.045
clearance: 0.01
video: null
video_frames: 120
video_fps: 10
