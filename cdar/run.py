"""``python -m cdar.run``: one job (instance -> planner -> validated plan -> result row).

The Hydra edge of cdar. The job composes ``cdar/conf/config.yaml`` (typed by
:mod:`cdar.config`), builds the instance and the planner from their
``_target_`` nodes, plans, and writes into its output folder
(``runs/<date>/<time>/`` by default):

* ``instance.json`` (``cdar-instance/1``),
* ``plan.json`` (``cdar-plan/1``, only when the planner succeeded: every such
  plan has passed the validator),
* ``result.parquet`` (one row, :data:`cdar.results.RESULT_SCHEMA`; with an
  executor, the execution columns of the validated plan's execution),
* ``instance.png`` and ``plan.png`` with ``viz=true``, ``replay.html`` (the interactive replay of
  :mod:`cdar.view`) with ``viz=html``, all three with ``viz=all``,

and prints a one-line summary. A planner that fails or runs out of budget is a
recorded result (exit code 0, ``status`` in the row); a planner that raises
is recorded as ``status="error"`` with the traceback in the job's log (exit
code 1 for a single job, so the crash is not missed); bad input (an infeasible
instance file, an impossible density, a bad budget, an override that Hydra cannot
compose...) prints ``error: ...``
and exits with code 2 without writing any of the files above (in a ``-m``
multirun it writes a ``status="error"`` row instead, so the other jobs go on).
Ctrl-C while planning records a ``status="interrupted"`` row, prints the summary
line and exits with code 130. The ``cdar`` loggers' INFO lines (a running
planner's heartbeat, every 5 s) go to the job's ``run.log``, and with
``verbose=true`` to stderr too.

Examples::

    python -m cdar.run
    python -m cdar.run instance.n=30 instance.density=0.4 planner=greedy
    python -m cdar.run instance=trlb instance.density=0.4 instance.n=20
    python -m cdar.run instance=file instance.path=fig2_left viz=true
    python -m cdar.run instance.n=40 executor=kinematic viz=html
    python -m cdar.run planner=greedy executor=kinematic executor.video=run.gif
    python -m cdar.run planner=file plan.path=runs/<date>/<time>/plan.json instance=file instance.path=...
"""

from __future__ import annotations

import logging
import os
import sys
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from cdar.errors import INTERRUPTED, CdarError, InstanceError, MissingExtraError, first_line, report_error

try:
    import hydra
    from hydra.core.hydra_config import HydraConfig
    from hydra.errors import HydraException, InstantiationException
    from hydra.types import RunMode
    from omegaconf import DictConfig, OmegaConf
    from omegaconf.errors import MissingMandatoryValue, OmegaConfBaseException
except ModuleNotFoundError as exc:  # the core installed alone: name the extra, not a bare "No module"
    raise MissingExtraError(exc.name, "cli") from None

from cdar.config import composition_problem, register_configs
from cdar.executors.base import NO_EXECUTOR
from cdar.model import instance_problems
from cdar.planners.base import PlanResult
from cdar.resources import CONF_DIR
from cdar.status import Status

log = logging.getLogger("cdar.run")


register_configs()


def build(node: DictConfig, what: str, **overrides: Any) -> Any:
    """``hydra.utils.instantiate(node)``, re-raising a cdar input error as itself (one line)."""
    try:
        return hydra.utils.instantiate(node, _convert_="all", **overrides)
    except MissingMandatoryValue as exc:
        raise CdarError(f"{exc.full_key} is missing: add {exc.full_key}=VALUE") from None
    except InstantiationException as exc:
        cause: BaseException | None = exc
        while cause is not None:
            if isinstance(cause, CdarError):
                raise cause from None
            cause = cause.__cause__ or cause.__context__
        raise CdarError(first_line(f"cannot build the {what}: {exc}")) from None


def run_job(cfg: DictConfig, out_dir: Path) -> dict[str, Any]:
    """Run one job and write its files into ``out_dir``; return its result row.

    Everything is computed before anything is written, so bad input leaves no file behind.
    """

    from cdar import formats, results
    from cdar.timing import fc_schedule

    pictures, replay = viz_outputs(cfg.viz)
    instance = build(cfg.instance, "instance")
    problems = instance_problems(instance)
    if problems:
        raise InstanceError(problems[0])
    planner = build(cfg.planner, "planner")
    fc = build(cfg.fc, "FC time model")
    fc.resolve(instance)  # a handoff point outside a reach region is bad input: fail before planning

    started = time.perf_counter()
    try:
        result = planner.solve(instance)
    except KeyboardInterrupt:  # Ctrl-C: the job's row says so, rather than a traceback and no files
        result = PlanResult(
            planner=getattr(planner, "name", type(planner).__name__),
            status=Status.INTERRUPTED,
            message="interrupted (SIGINT) while planning",
            plan=None,
            plan_time=time.perf_counter() - started,
            nodes=0,
        )
    except CdarError:
        raise  # bad input for this planner (e.g. `single` on a partial-reach table): a clean error
    except Exception as exc:  # a planner bug becomes a recorded "error" row, not a lost job
        log.exception("planner %s raised", type(planner).__name__)
        result = PlanResult(
            planner=getattr(planner, "name", type(planner).__name__),
            status=Status.ERROR,
            message=first_line(f"{type(exc).__name__}: {exc}"),
            plan=None,
            plan_time=float("nan"),
            nodes=0,
        )

    fc_makespan = None
    if result.plan is not None:
        fc_makespan = fc_schedule(instance, result.plan, fc)[1]
    execution = _execute(cfg, instance, result.plan, out_dir)

    version, rev = results.code_version()
    row = results.make_row(
        created=datetime.now(timezone.utc).isoformat(timespec="seconds"),
        cdar_version=version,
        git_rev=rev,
        run_dir=str(out_dir),
        tag=cfg.get("tag", ""),
        executor=str(cfg.executor.get("name", NO_EXECUTOR)),
        fc_makespan=fc_makespan,
        config=results.config_json(OmegaConf.to_container(cfg, resolve=True)),
        **results.instance_columns(instance),
        **results.planner_columns(result),
        **execution,
    )

    # Serialise everything first: a failure here leaves no file behind, and the
    # writes below are atomic one by one.
    files = {"instance.json": formats.json_bytes(formats.instance_to_dict(instance))}
    if result.plan is not None:
        files["plan.json"] = formats.json_bytes(formats.plan_to_dict(result.plan))
    if pictures:
        try:
            from cdar import viz
        except ModuleNotFoundError as exc:
            raise MissingExtraError(exc.name, "viz") from None

        files["instance.png"] = viz.figure_png(viz.instance_figure(instance))
        if result.plan is not None:
            files["plan.png"] = viz.figure_png(viz.draw_plan_timeline(instance, result.plan))
    if replay and result.plan is not None:
        from cdar.view import job_replay_html  # raises MissingExtraError without the viz extra

        files["replay.html"] = job_replay_html(instance, result.plan, row, str(out_dir)).encode()
    files["result.parquet"] = results.rows_parquet([row])
    _write_files(out_dir, files)
    return row


def _write_files(out_dir: Path, files: dict[str, bytes]) -> None:
    """Write each file into ``out_dir`` atomically, or none of them.

    A folder that refuses a write (disk full, read-only, no permission) is a one-line
    :class:`~cdar.errors.CdarError` naming the folder, the file and the problem; the files this call
    had already written are removed, so the folder holds no job that looks finished but is not.
    """
    from cdar import formats

    written = []
    try:
        for name, data in files.items():
            formats.atomic_write_bytes(out_dir / name, data)
            written.append(out_dir / name)
    except OSError as exc:
        for path in written:
            path.unlink(missing_ok=True)
        raise CdarError(f"cannot write to the job folder {out_dir}: {exc.strerror or exc} ({name})") from None


def viz_outputs(value: Any) -> tuple[bool, bool]:
    """What ``viz=`` asks for: (the PNG pictures, the HTML replay).

    >>> viz_outputs(False), viz_outputs(True), viz_outputs("html"), viz_outputs("all")
    ((False, False), (True, False), (False, True), (True, True))
    """
    choices = {False: (False, False), True: (True, False), "html": (False, True), "all": (True, True)}
    key = value.lower() if isinstance(value, str) else value
    key = {"false": False, "true": True, "png": True}.get(key, key) if isinstance(key, str) else key
    if not isinstance(key, (bool, str)) or key not in choices:
        raise CdarError(f"viz={value} must be false, true (instance.png and plan.png), html (replay.html) or all")
    return choices[key]


#: Executor keys that name files the execution writes (a relative path is inside the job's folder).
OUTPUT_PATHS = ("video", "storyboard")


def _execute(cfg: DictConfig, instance: Any, plan: Any, out_dir: Path) -> dict[str, Any]:
    """Execute a successful plan with the configured executor: the row's execution columns.

    ``executor=none`` or no plan: no columns (they stay null). A relative
    ``executor.video`` or ``executor.storyboard`` path is put inside the job's folder. A plan the
    executor refuses is bad input (raised); an executor that crashes is recorded as a failed
    execution with the exception as its message.
    """
    name = str(cfg.executor.get("name", NO_EXECUTOR))
    if plan is None or name == NO_EXECUTOR:
        return {}
    from cdar.executors.base import result_columns

    overrides = {}
    for key in OUTPUT_PATHS:
        value = cfg.executor.get(key)
        if value:
            path = Path(str(value)).expanduser()
            overrides[key] = str(path if path.is_absolute() else out_dir / path)
    executor = build(cfg.executor, "executor", **overrides)
    try:
        return result_columns(executor.execute(instance, plan))
    except CdarError:
        raise
    except Exception as exc:  # an executor bug: a failed execution in the row, not a lost job
        log.exception("executor %s raised", name)
        return {"exec_success": False, "exec_message": first_line(f"{type(exc).__name__}: {exc}")}


def summary_line(row: dict[str, Any]) -> str:
    """The one-line summary printed after a job (``gap``: makespan over its lower bound; ``fallback`` when used).

    >>> from cdar.results import make_row
    >>> print(summary_line(make_row(planner="mchs", status="success", n=10, density=0.3, overlap=0.5, plan_time=0.25,
    ...                             mc_makespan=13, gap=13 / 12, fallback_used=True, n_actions=14, buffer_moves=4,
    ...                             handoffs=2, run_dir="runs/x")))
    mchs: success  n=10 D=0.30 rho=0.50  steps=13 gap=1.08 fallback actions=14 buffers=4 handoffs=2  plan 0.250 s  -> runs/x
    """  # noqa: E501 - a doctest's expected output is one line
    parts = [f"{row['planner']}: {row['status']}", f"n={row['n']} D={row['density']:.2f} rho={row['overlap']:.2f}"]
    if row["status"] == Status.SUCCESS:
        steps = f"steps={row['mc_makespan']} " if row["mc_makespan"] is not None else ""
        steps += f"gap={row['gap']:.2f} " if row.get("gap") is not None else ""
        steps += "fallback " if row.get("fallback_used") else ""
        steps += f"FC={row['fc_makespan']:.1f}s " if row["fc_makespan"] is not None else ""
        parts.append(f"{steps}actions={row['n_actions']} buffers={row['buffer_moves']} handoffs={row['handoffs']}")
        if row.get("message"):  # a search stopped early that kept its best plan says so
            parts.append(f"({row['message']})")
    else:
        parts.append(f"({row['message']})")
    if row["plan_time"] == row["plan_time"]:  # not NaN
        parts.append(f"plan {row['plan_time']:.3f} s")
    if row.get("exec_success") is not None:
        if row.get("exec_time") is not None:
            parts.append(
                f"{row['executor']} {row['exec_time']:.1f}s conflict {100 * row['conflict_proportion']:.1f}%"
                f" yields={row['n_yields']}" + ("" if row["exec_success"] else f" FAILED ({row['exec_message']})")
            )
        else:
            parts.append(f"{row['executor']} FAILED ({row['exec_message']})")
    parts.append(f"-> {row['run_dir']}")
    return "  ".join(parts)


@hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="config")
def _hydra_main(cfg: DictConfig) -> None:
    out_dir = Path(HydraConfig.get().runtime.output_dir)
    if cfg.verbose:
        _console_level(logging.INFO)
    started = time.perf_counter()
    try:
        row = run_job(cfg, out_dir)
    except KeyboardInterrupt:  # outside the planning (building the instance, writing files): nothing to record
        report_error("interrupted (SIGINT) before the job's row was written")
        sys.exit(INTERRUPTED)
    except CdarError as exc:
        code = report_error(exc)
        if HydraConfig.get().mode == RunMode.MULTIRUN:
            # One bad job of a multirun is an error row (collected by cdar.sweeps.collect), not the end of the others.
            from cdar import results
            from cdar.sweeps.runner import config_row

            choices = HydraConfig.get().runtime.choices
            results.write_rows(
                [config_row(OmegaConf.to_container(cfg, resolve=True), choices, str(out_dir), Status.ERROR, str(exc))],
                out_dir / "result.parquet",
            )
            return
        sys.exit(code)
    print(summary_line(row) + f"  ({time.perf_counter() - started:.2f} s)")
    if row["status"] == Status.INTERRUPTED:
        sys.exit(INTERRUPTED)
    if row["status"] == Status.ERROR and HydraConfig.get().mode == RunMode.RUN:
        sys.exit(1)  # a single job that crashed inside the planner: its row is written, but say so


def _console_level(level: int) -> None:
    """Set the level of the console handler of Hydra's job logging (``hydra.job_logging.handlers.console``)."""
    for handler in logging.getLogger().handlers:
        if handler.get_name() == "console":
            handler.setLevel(level)


def main() -> None:
    """Console entry point (``cdar-run``), same as ``python -m cdar.run``.

    A config Hydra cannot compose (an unknown option, a key the config lacks, a value of the
    wrong type) is reported in one line (:func:`cdar.config.composition_problem`), exit 2, where
    Hydra would print several lines and exit 1; ``HYDRA_FULL_ERROR=1`` still gives its traceback.
    """
    if os.environ.get("HYDRA_FULL_ERROR"):
        _hydra_main()
        return
    # Hydra re-raises what went wrong instead of printing it, so that it comes back here.
    os.environ["HYDRA_FULL_ERROR"] = "1"
    try:
        _hydra_main()
    except (HydraException, OmegaConfBaseException) as exc:
        sys.exit(report_error(composition_problem(exc)))
    finally:
        del os.environ["HYDRA_FULL_ERROR"]


if __name__ == "__main__":
    main()
