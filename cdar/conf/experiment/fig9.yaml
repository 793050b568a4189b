# Paper Fig. 9 (Sec. VI): MCHS at D = 0.3 as the overlap ratio rho varies (steps, execution
# time, conflict proportion). The paper's text does not list its rho values; these span [0, 1],
# from its no-overlap case (CDRN, rho = 0) to its full-overlap case (CDRF, rho = 1).
# Every rho is compared on the one 0.9 x 0.6 m table: the arms move with rho, not the table
# (cdar.model.arm_mounts: beside the left and right edges up to rho = 0.55, beside the long edges
# beyond). The table is named for every job because the default table of rho = 1 is the 0.6 m
# square of Figs. 10 and 11; for rho < 1 it is the default, so those instances are unchanged.
defaults:
  - base_experiment

name: fig9
description: MCHS over rho at D = 0.3 (paper Fig. 9)
overrides: [executor=kinematic, planner.time_limit=60, instance.width=0.9, instance.height=0.6]
grid:
  planner: [mchs]
  instance:
    overlap: [0.0, 0.2, 0.35, 0.5, 0.65, 0.8, 1.0]
    density: [0.3]
    n: [10, 15, 20, 25, 30]
    seed: range(0, 20)
