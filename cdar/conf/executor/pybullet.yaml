# Two UR5e arms in PyBullet (cdar/executors/pybullet_exec.py): headless by default,
# gui=true to watch, video=PATH.gif for an animation. Executes the plan in the order of
# the run's FC timeline (fc: ${fc}).
defaults:
  - base_pybullet

name: pybullet
fc: ${fc}
gui: false
video: null
