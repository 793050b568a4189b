# FC parameters measured on the PyBullet UR5e arms (executor=pybullet, default settings)
# by `python benchmarks/calibrate_ur5e.py` (12 single-object plans, seed 0:
# 12 picks, 12 places, 4 handoffs, 1.97 m of level
# moves at carry height; 33.4 s simulated in 2.2 s).
# speed: horizontal length / time of level travel and carry moves; t_grasp: descend + grip +
# ascend; t_release: descend + release + ascend; t_handoff: the receiver's last approach + exchange.
speed: 0.9572
t_grasp: 0.6469
t_release: 0.6674
t_handoff: 0.3167
