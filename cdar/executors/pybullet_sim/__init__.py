"""The parts of the PyBullet executor (:mod:`cdar.executors.pybullet_exec`), one concern each.

* :mod:`~cdar.executors.pybullet_sim.state`: the cell's heights and margins, an arm's state, a script step;
* :mod:`~cdar.executors.pybullet_sim.scene`: the PyBullet worlds, the table, the objects and the arms;
* :mod:`~cdar.executors.pybullet_sim.motion`: IK in the world frame and time-parametrised joint paths;
* :mod:`~cdar.executors.pybullet_sim.script`: a plan turned into each arm's steps, and grasping;
* :mod:`~cdar.executors.pybullet_sim.conflicts`: the look-ahead checks and who yields to whom;
* :mod:`~cdar.executors.pybullet_sim.stats`: the execution's result (times, pose errors, what went wrong);
* :mod:`~cdar.executors.pybullet_sim.video`: frames rendered headless and the GIF;
* :mod:`~cdar.executors.pybullet_sim.sim`: one execution, the loop that runs the other parts.
"""
