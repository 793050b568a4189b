"""Typed schemas of the run configuration, registered in Hydra's ConfigStore.

Each swappable part has a config group under ``cdar/conf/`` whose YAML options
extend one of these dataclasses (``defaults: [base_<name>]``), so a misspelt
key or a wrongly typed value fails at start with Hydra's own message. Every
node names the object it builds with ``_target_``; the core functions behind
them know nothing of Hydra.

Groups:

* ``instance``: ``generated`` (random start, ordered or random goal), ``trlb``
  (the vendored TRLB arrangements), ``file`` (a ``cdar-instance/1`` file or a
  named file of ``cdar/instances/``);
* ``planner``: one option per registered planner (``mchs``, ``fchs``,
  ``single``, ``split``, ``greedy``);
* ``executor``: ``none`` (stop at the validated plan), ``kinematic`` (the
  top-view model of :mod:`cdar.executors.kinematic`), ``pybullet`` (two UR5e
  arms in PyBullet);
* ``fc``: the FC time model's parameters, ``default`` (the paper's) or
  ``ur5e`` (measured on the PyBullet arms by ``benchmarks/calibrate_ur5e.py``).
* ``experiment`` (of ``cdar/conf/sweep.yaml``, for :mod:`cdar.sweeps.cli`): grids of jobs, e.g. the paper's figures.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING


@dataclass
class GeneratedInstanceConf:
    """A random start and an ordered (or random) goal: :func:`cdar.generators.random_instance`."""

    _target_: str = "cdar.generators.random_instance"
    n: int = 10
    density: float = 0.3
    overlap: float = 0.5
    seed: int = 0
    goal: str = "ordered"  # "ordered" (rows and columns, paper Fig. 6) or "random"
    width: Optional[float] = None  # None: 0.9 m for rho < 1, 0.6 m for rho = 1 (paper Fig. 10)
    height: Optional[float] = None  # None: 0.6 m
    min_gap: float = 0.002  # metres between generated discs, so physics does not push neighbours


@dataclass
class TrlbInstanceConf:
    """Start file ``k`` and goal file ``k + 1`` of a TRLB cell: :func:`cdar.generators.trlb_instance`."""

    _target_: str = "cdar.generators.trlb_instance"
    density: float = 0.3
    n: int = 10
    k: int = 0
    size: float = 0.6  # side of the square table in metres
    overlap: float = 1.0


@dataclass
class FileInstanceConf:
    """A ``cdar-instance/1`` file or a named one of ``cdar/instances/``: :func:`cdar.catalog.load_instance_file`."""

    _target_: str = "cdar.catalog.load_instance_file"
    path: str = MISSING


@dataclass
class GreedyPlannerConf:
    """The nearest-object greedy baseline: :class:`cdar.planners.greedy.GreedyPlanner`."""

    _target_: str = "cdar.planners.greedy.GreedyPlanner"
    time_limit: float = 300.0  # seconds, as in the paper's experiments (Sec. VI)
    max_nodes: Optional[int] = None
    max_steps: Optional[int] = None  # None: 20 n + 20
    buffer_samples: int = 200
    seed: int = 0
    rest_margin: float = 0.1


@dataclass
class SearchPlannerConf:
    """Shared keys of the arrangement-space planners (MCHS, single-arm, Split)."""

    _target_: str = MISSING
    time_limit: float = 300.0  # seconds, as in the paper's experiments (Sec. VI)
    max_nodes: Optional[int] = None  # deterministic expansion budget: reproducible on any machine
    max_states: int = 2_000_000  # memory bound on stored search states
    buffer_samples: int = 400  # random candidates per buffer before the grid sweep
    seed: int = 0  # buffer sampling and the fall-back search
    fallback: bool = True  # bi-directional search when a buffer finds no pose
    weight: float = 1.0  # search priority g + weight * h: plans at most weight x the model's optimum
    anytime: bool = False  # decreasing weights until the time limit; the best plan found


@dataclass
class MchsPlannerConf(SearchPlannerConf):
    """MCHS with lazy buffers: :class:`cdar.planners.mchs.MchsPlanner`."""

    _target_: str = "cdar.planners.mchs.MchsPlanner"


@dataclass
class SinglePlannerConf(SearchPlannerConf):
    """The single-arm optimum (rho = 1 only): :class:`cdar.planners.single.SinglePlanner`."""

    _target_: str = "cdar.planners.single.SinglePlanner"


@dataclass
class SplitPlannerConf(SearchPlannerConf):
    """Single-MCHS-Split: :class:`cdar.planners.split.SplitPlanner`."""

    _target_: str = "cdar.planners.split.SplitPlanner"


@dataclass
class FchsPlannerConf(SearchPlannerConf):
    """FCHS (best-first search for the FC makespan) with lazy buffers: :class:`cdar.planners.fchs.FchsPlanner`."""

    _target_: str = "cdar.planners.fchs.FchsPlanner"
    # The FC model FCHS optimises: by default the run's own `fc` node, so the search and the
    # result row's FC makespan speak of the same robot.
    fc: Any = "${fc}"
    # Weights of buffer occupancy in successive attempts (see cdar.planners.fchs.STAY_WEIGHTS).
    stay_weights: list = field(default_factory=lambda: [0.01, 0.1, 1.0])


@dataclass
class NoExecutorConf:
    """No execution: the run stops at the validated plan."""

    name: str = "none"


@dataclass
class KinematicExecutorConf:
    """The top-view kinematic executor: :class:`cdar.executors.kinematic.KinematicExecutor`."""

    _target_: str = "cdar.executors.kinematic.KinematicExecutor"
    name: str = "kinematic"
    fc: Any = "${fc}"  # the run's FC model: the executor moves at its speed and durations
    conflicts: bool = True  # false: the arms ignore each other (execution time = FC makespan)
    dt: float = 0.01  # seconds between conflict-check samples (see cdar.executors.kinematic)
    arm_radius: float = 0.045  # metres: half-width of an arm's top-view capsule
    clearance: float = 0.01  # metres kept between the arms
    video: Optional[str] = None  # a GIF path (relative: inside the job's folder)
    video_frames: int = 120
    video_fps: int = 10


@dataclass
class FilePlannerConf:
    """A ``cdar-plan/1`` file made elsewhere: :class:`cdar.planners.file.FilePlanner`."""

    _target_: str = "cdar.planners.file.FilePlanner"
    path: Optional[str] = "${plan.path}"
    time_limit: float = 300.0
    max_nodes: Optional[int] = None


@dataclass
class PlanSourceConf:
    """``plan.path``: the plan file that ``planner=file`` executes."""

    path: Optional[str] = None


@dataclass
class PybulletExecutorConf:
    """Two UR5e arms in PyBullet: :class:`cdar.executors.pybullet_exec.PybulletExecutor`."""

    _target_: str = "cdar.executors.pybullet_exec.PybulletExecutor"
    name: str = "pybullet"
    fc: Any = "${fc}"  # the run's FC model: execution order, rest and handoff points
    gui: bool = False  # True: a PyBullet window to watch (needs a display)
    video: Optional[str] = None  # PATH.gif: an animation rendered headless with TinyRenderer
    video_fps: float = 4.0
    video_width: int = 320
    video_height: int = 240
    object_height: float = 0.06  # metres
    object_mass: float = 0.1  # kg
    tolerance: float = 0.005  # metres: success when every object ends this close to its goal
    physics_dt: float = 0.004166666666666667  # 1/240 s, PyBullet's default step
    solver_iterations: int = 10
    base_offset: float = 0.17  # metres between a table edge and the arm's base axis
    base_height: float = 0.1  # metres of pedestal above the table top
    grip_time: float = 0.3  # seconds to grip or release (suction)
    tcp_speed: float = 1.0  # m/s cap on the tool point (UR5e typical TCP speed)
    joint_speed_deg: float = 180.0  # deg/s per joint (UR5e maximum)
    check_every: int = 6  # physics steps between arm-arm conflict checks
    lookahead: float = 0.3  # seconds ahead that the conflict check looks
    safety_margin: float = 0.03  # metres between the arms below which they are in conflict
    ik_tolerance: float = 0.001  # metres: IK residual above which a target is unreachable
    time_limit: Optional[float] = None  # simulated seconds; None: 3 x FC makespan + 60
    wall_limit: float = 600.0  # real seconds


@dataclass
class FCConf:
    """The FC (full cost) time model: :class:`cdar.timing.FCParams` (durations None = t_d)."""

    _target_: str = "cdar.timing.FCParams"
    speed: float = 0.5  # m/s of the end-effector; see cdar.timing.DEFAULT_SPEED for the source
    t_grasp: Optional[float] = None  # None: t_d, the time to cross the table's diagonal (paper, Sec. VI)
    t_release: Optional[float] = None
    t_handoff: Optional[float] = None
    rest_margin: float = 0.1  # metres between a table edge and the arm's rest point
    handoff_point: Optional[list] = None  # [x, y]; None: centre of the shared strip at mid height


@dataclass
class RunConf:
    """One job of ``python -m cdar.run``."""

    instance: Any = MISSING
    planner: Any = MISSING
    executor: Any = MISSING
    fc: FCConf = field(default_factory=FCConf)
    plan: PlanSourceConf = field(default_factory=PlanSourceConf)  # planner=file reads plan.path
    viz: bool = False  # save instance.png and plan.png beside the plan
    tag: str = ""  # free text copied into the result row


@dataclass
class ExperimentConf:
    """A grid of ``cdar.run`` jobs, run by ``python -m cdar.sweep experiment=NAME`` (:mod:`cdar.sweep`)."""

    name: str = MISSING
    description: str = ""
    # Hydra overrides of every job (e.g. executor=kinematic, planner.time_limit=60).
    overrides: list = field(default_factory=list)
    # Axes: nested keys of the job config (or a group name) -> a list or "range(a, b)".
    grid: dict = field(default_factory=dict)
    # Watchdog seconds per job; None: planner.time_limit + the sweep's `grace`.
    timeout: Optional[float] = None


@dataclass
class SweepConf:
    """``python -m cdar.sweep``: how to run an experiment's jobs and where their table goes."""

    experiment: Any = MISSING
    n_jobs: int = -1  # joblib: -1 = all cores
    backend: str = "loky"  # a joblib backend: loky, threading, dask
    scheduler: Optional[str] = None  # dask scheduler address (backend=dask), e.g. tcp://host:8786
    scheduler_timeout: float = 10.0  # seconds to wait for the scheduler to answer
    out: Optional[str] = None  # the sweep folder; None: runs/sweeps/<experiment name>
    retry_failed: bool = False  # re-run jobs whose stored row says error or timeout
    progress: bool = True  # a progress bar on stderr
    grace: float = 60.0  # seconds a job may run past planner.time_limit (instance, execution, files)
    flush_every: float = 1.0  # seconds between rewrites of results.parquet (a kill loses at most this much)


def register_configs() -> None:
    """Register the schemas (idempotent; called by the Hydra edges before composing)."""
    cs = ConfigStore.instance()
    cs.store(name="base_run", node=RunConf)
    cs.store(group="instance", name="base_generated", node=GeneratedInstanceConf)
    cs.store(group="instance", name="base_trlb", node=TrlbInstanceConf)
    cs.store(group="instance", name="base_file", node=FileInstanceConf)
    cs.store(group="planner", name="base_greedy", node=GreedyPlannerConf)
    cs.store(group="planner", name="base_mchs", node=MchsPlannerConf)
    cs.store(group="planner", name="base_single", node=SinglePlannerConf)
    cs.store(group="planner", name="base_split", node=SplitPlannerConf)
    cs.store(group="planner", name="base_fchs", node=FchsPlannerConf)
    cs.store(group="executor", name="base_none", node=NoExecutorConf)
    cs.store(group="executor", name="base_kinematic", node=KinematicExecutorConf)
    cs.store(group="planner", name="base_file", node=FilePlannerConf)
    cs.store(group="executor", name="base_pybullet", node=PybulletExecutorConf)
    cs.store(name="base_sweep", node=SweepConf)
    cs.store(group="experiment", name="base_experiment", node=ExperimentConf)
