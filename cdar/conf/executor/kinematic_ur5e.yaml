# The kinematic executor calibrated to the PyBullet UR5e arms: its conflict parameters as fitted by
# `python benchmarks/calibrate_executors.py --write` on 200 plans of its fit seeds (use with fc=ur5e, whose durations
# the same script measures). arm_radius and clearance: the top-view capsules and the gap kept between
# them; resume_time: the dwell of a yielding arm before it re-approaches (PyBullet's yielding arm
# waits until its way is clear by 1.5 margins and comes back via carry height); wrist_back and
# wrist_side: where the disc of the wrist is (0: none), from the UR5e's forward kinematics.
# Keys and defaults: the constructor of cdar.executors.kinematic.KinematicExecutor, and `name`.
defaults:
  - base_kinematic

fc: ${fc}  # the run's FC model: the executor moves at its speed and durations
arm_radius: 0.045
clearance: 0.025
resume_time: 0.2
wrist_back: 0.13
wrist_side: 0.1
