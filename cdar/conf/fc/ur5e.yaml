# FC parameters of the PyBullet UR5e arms (executor=pybullet, default settings), measured by
# `python benchmarks/calibrate_executors.py --write` on the PyBullet runs of its fit seeds (200 plans: 3227 picks,
# 3227 places, 451 handoffs, 1385.9 m of level moves, 755 moves from and to rest).
# speed: horizontal length / time of level travel and carry moves; t_grasp: descend + grip + ascend;
# t_release: descend + release + ascend; t_handoff: the receiver's last approach + exchange, plus the
# two handoff carries' climb and descent; rest_margin: the rest points' margin that fits PyBullet's
# joint-space moves from and to rest (an equivalent distance; see the script's measure_fc).
speed: 0.9711
t_grasp: 0.5506
t_release: 0.5359
t_handoff: 0.3865
rest_margin: 0.295
