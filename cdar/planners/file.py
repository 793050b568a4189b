"""The ``file`` planner: a plan made elsewhere, read from a ``cdar-plan/1`` file.

``planner=file plan.path=FILE`` runs (and executes) a plan that another tool
or an earlier job made. The plan is not searched for but still judged: it
must be valid for the instance (:func:`cdar.validate.validate_plan`), else
the job is refused with the validator's message (a :class:`PlanFileError`,
so the command line prints it and exits 2, writing nothing).

Example
-------
>>> import tempfile, os
>>> from cdar.catalog import load_instance_file
>>> from cdar.formats import save_plan
>>> from cdar.planners.mchs import MchsPlanner
>>> inst = load_instance_file("fig2_left")
>>> folder = tempfile.TemporaryDirectory()
>>> path = os.path.join(folder.name, "plan.json")
>>> save_plan(MchsPlanner(time_limit=10).solve(inst).plan, path)
>>> result = FilePlanner(path).solve(inst)
>>> result.planner, result.status, result.metrics["mc_makespan"]
('file', 'success', 2)
>>> folder.cleanup()
"""

from __future__ import annotations

from typing import Optional

from cdar.errors import FormatError, PlannerError
from cdar.formats import load_plan
from cdar.model import Instance
from cdar.planners.base import Budget, Outcome, Planner, register


class PlanFileError(PlannerError):
    """A plan file that is missing, malformed, or invalid for the instance."""


@register
class FilePlanner(Planner):
    """Returns the plan of a ``cdar-plan/1`` file, after checking it against the instance."""

    name = "file"

    def __init__(self, path: Optional[str] = None, time_limit: float = 300.0, max_nodes: Optional[int] = None):
        super().__init__(time_limit, max_nodes)
        if not path:
            raise PlanFileError("planner=file needs a plan file: add plan.path=FILE")
        self.path = str(path)

    def _plan(self, instance: Instance, budget: Budget) -> Outcome:
        from cdar.validate import validate_plan

        try:
            plan = load_plan(self.path)
        except FormatError as exc:
            raise PlanFileError(str(exc)) from None
        report = validate_plan(instance, plan)
        if not report.ok:
            raise PlanFileError(f"{self.path}: plan refused: {report.summary()}")
        return Outcome(plan=plan, stats={"source": self.path})
