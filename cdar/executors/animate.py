"""Animate a plan in one call: execute it with the kinematic executor and write the GIF of the execution.

The drawing is :func:`cdar.viz.animate.write_animation`.

Example
-------
>>> import os, tempfile
>>> from PIL import Image
>>> from cdar.catalog import load_instance_file
>>> from cdar.planners.mchs import MchsPlanner
>>> inst = load_instance_file("fig2_left")
>>> folder = tempfile.TemporaryDirectory()
>>> path = os.path.join(folder.name, "run.gif")
>>> res = animate_plan(inst, MchsPlanner(time_limit=10).solve(inst).plan, path, frames=4)
>>> res.success, Image.open(path).n_frames
(True, 4)
>>> folder.cleanup()
"""

from __future__ import annotations

from typing import Optional

from cdar.executors.base import ExecutionResult
from cdar.executors.kinematic import KinematicExecutor
from cdar.formats import PathLike
from cdar.model import Instance
from cdar.plan import Plan
from cdar.timing import FCParams
from cdar.viz.animate import write_animation


def animate_plan(
    instance: Instance,
    plan: Plan,
    path: PathLike,
    fc: Optional[FCParams] = None,
    frames: int = 120,
    fps: int = 10,
    **executor_options,
) -> ExecutionResult:
    """Execute ``plan`` with the kinematic executor and write its GIF to ``path``; return the result."""
    result, trace = KinematicExecutor(fc=fc, **executor_options).run(instance, plan)
    write_animation(trace, path, frames=frames, fps=fps)
    return result
