"""``python -m cdar.view``: interactive replays in the browser, written as HTML files that need no server.

* ``python -m cdar.view RUN_DIR`` writes ``RUN_DIR/replay.html`` from the job's ``instance.json``
  and ``plan.json`` (and its ``result.parquet`` for the side panel): the table with the discs and
  both arms, a time slider, step by action, play / pause, the per-arm timeline, the dependency
  graph and the row's metrics and certificate (:mod:`cdar.viz.replay`). One file, the plotly
  bundle inside it: it opens offline, and can be attached to a paper's supplementary material.
* ``python -m cdar.view RUN_A RUN_B`` writes ``RUN_A/compare.html``: two plans of one instance side
  by side on one clock, and where they first differ (both as executed when both jobs ran the
  kinematic executor, else both on their FC timelines).
* ``python -m cdar.view SWEEP_DIR`` writes ``SWEEP_DIR/index.html``, the sweep's rows (sortable,
  filterable by planner, n, D, rho and status), and a replay for every successful job
  (``jobs/<key>/replay.html``, sharing one ``plotly.min.js`` at the sweep's top); ``--index-only``
  writes the index alone, whose rows then show the command that makes a job's replay.

The arms move as in the job's kinematic execution when it ran one (run again from the job's
config: the executor is deterministic), else on the plan's FC timeline (a step plan is timed
through :mod:`cdar.timing` with the job's ``fc`` parameters); ``--fc`` asks for the FC timeline.

Bad input (a missing folder, a folder without a plan, a plan that is not valid for the folder's
instance, two plans of different instances) prints one ``error: ...`` line, exits with status 2
and writes nothing. ``cdar.run viz=html`` writes the same ``replay.html`` as the job ends.

Examples::

    python -m cdar.view runs/2026-12-16/10-00-00-000000
    python -m cdar.view runs/a runs/b --out compare.html
    python -m cdar.view runs/sweeps/fig8_small --index-only
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence

from cdar.errors import CdarError, MissingExtraError, report_error
from cdar.formats import atomic_write_bytes, instance_to_dict, load_instance, load_plan
from cdar.model import Instance
from cdar.plan import Plan, plan_metrics
from cdar.timing import FCParams, fc_makespan
from cdar.validate import validate_plan

try:
    import pyarrow.parquet as pq

    from cdar.viz.motion import Motion, motion_from_timeline, motion_from_trace
    from cdar.viz.replay import plotly_bundle, replay_figure, replay_page
    from cdar.viz.sweep_index import index_page
except ModuleNotFoundError as exc:  # pyarrow comes with cli, plotly and matplotlib with viz
    raise MissingExtraError(exc.name, "cli" if exc.name and exc.name.startswith("pyarrow") else "viz") from None

#: The file names the viewer writes.
REPLAY, COMPARE, INDEX, PLOTLY_JS = "replay.html", "compare.html", "index.html", "plotly.min.js"


class ViewError(CdarError):
    """A folder the viewer cannot show (no plan, a plan of another instance, not a run or sweep folder)."""


@dataclass(frozen=True)
class RunFolder:
    """One job's files: its instance, its (validated) plan and its result row (``{}`` without one)."""

    path: Path
    instance: Instance
    plan: Plan
    row: Mapping[str, Any]


def read_row(folder: Path) -> dict[str, Any]:
    """The job's result row from ``folder/result.parquet`` (``{}`` when there is none or it is unreadable)."""
    try:
        rows = pq.read_table(folder / "result.parquet").to_pylist()
    except (OSError, ValueError):  # a missing or damaged row: the replay needs only the two JSON files
        return {}
    return dict(rows[0]) if len(rows) == 1 else {}


def load_run(path: str | Path) -> RunFolder:
    """Read a run folder (or a sweep's job folder); a :class:`ViewError` says why it cannot be replayed."""
    folder = Path(path)
    if not folder.is_dir():
        raise ViewError(f"{path}: {'is not a folder' if folder.exists() else 'no such folder'}")
    if not (folder / "instance.json").is_file():
        raise ViewError(f"{path}: no instance.json (not a run folder) and no results.parquet (not a sweep folder)")
    row = read_row(folder)
    if not (folder / "plan.json").is_file():
        status = f" (the job's status: {row['status']})" if row.get("status") else ""
        raise ViewError(f"{path}: no plan.json to replay{status}")
    instance = load_instance(folder / "instance.json")
    plan = load_plan(folder / "plan.json")
    report = validate_plan(instance, plan)
    if not report.ok:
        raise ViewError(f"{folder / 'plan.json'}: not a plan of {folder / 'instance.json'}: {report.summary()}")
    return RunFolder(folder, instance, plan, row)


def instance_difference(a: Instance, b: Instance) -> Optional[str]:
    """What differs between two instances (None: the same table, reach, radius, starts and goals).

    >>> from cdar.model import Instance
    >>> a = Instance(1.0, 1.0, 0.1, ((0, 1), (0, 1)), [[0.2, 0.2]], [[0.8, 0.8]])
    >>> b = Instance(1.0, 1.0, 0.1, ((0, 1), (0, 1)), [[0.2, 0.2]], [[0.7, 0.8]])
    >>> instance_difference(a, a), instance_difference(a, b)
    (None, 'goals')
    """
    da, db = instance_to_dict(a), instance_to_dict(b)
    names = {"workspace": "tables", "radius": "radii", "reach": "reach strips", "start": "starts", "goal": "goals"}
    return next((names[key] for key in names if da[key] != db[key]), None)


def fc_params(row: Mapping[str, Any]) -> FCParams:
    """The FC parameters of the job's config (its ``fc`` node), the defaults without one.

    >>> fc_params({"config": '{"fc": {"_target_": "cdar.timing.FCParams", "speed": 0.8}}'}).speed, fc_params({}).speed
    (0.8, 0.5)
    """
    node = _config(row).get("fc") or {}
    names = {f.name for f in dataclasses.fields(FCParams)}
    return FCParams(**{k: v for k, v in node.items() if k in names})


def _config(row: Mapping[str, Any]) -> dict[str, Any]:
    try:
        cfg = json.loads(row.get("config") or "{}")
    except json.JSONDecodeError:
        return {}
    return cfg if isinstance(cfg, dict) else {}


def run_motion(instance: Instance, plan: Plan, row: Mapping[str, Any], fc_only: bool = False) -> tuple[Motion, str]:
    """The motion to replay for a job, and a sentence saying where it comes from.

    The job's kinematic execution when its row names one (run again with the job's executor
    settings), else the FC timeline with the job's FC parameters.
    """
    fc = fc_params(row)
    executor = row.get("executor")
    if executor == "kinematic" and not fc_only:
        from cdar.executors.kinematic import KinematicExecutor

        node = _config(row).get("executor") or {}
        options = {k: node[k] for k in ("conflicts", "dt", "arm_radius", "clearance") if k in node}
        result, trace = KinematicExecutor(fc=fc, **options).run(instance, plan)
        recorded = row.get("exec_time")
        same = recorded is None or abs(recorded - result.execution_time) < 1e-6
        note = f"The arms move as in the job's kinematic execution ({result.execution_time:.1f} s"
        note += ")." if same else f"; the job recorded {recorded:.1f} s with other code)."
        return motion_from_trace(plan, trace), note
    note = "The arms move on the plan's FC timeline (cdar.timing"
    note += ", the step plan timed with the job's FC parameters)" if plan.clock == "steps" else ")"
    if executor not in (None, "none", "kinematic"):
        note += f"; the job's {executor} execution is not replayed"
    return motion_from_timeline(instance, plan, fc), note + "."


def summary_row(run: RunFolder, label: str = "") -> dict[str, Any]:
    """The side panel's row: the job's result row, or the plan's own metrics when the folder has none."""
    from cdar import results

    row = {**results.instance_columns(run.instance), **dict(run.row)}
    if not run.row:
        row.update(plan_metrics(run.instance, run.plan).as_dict())
        row["planner"] = run.plan.meta.get("planner", "plan.json")
        row["fc_makespan"] = fc_makespan(run.instance, run.plan)
    row["label"] = label
    return row


def _title(row: Mapping[str, Any]) -> str:
    return f"{row.get('planner', 'plan')}: n={row['n']} D={row['density']:.2f} rho={row['overlap']:.2f}" + (
        f" seed {row['seed']}" if row.get("seed") is not None else ""
    )


def run_page(run: RunFolder, fc_only: bool = False, plotly_src: Optional[str] = None) -> str:
    """The replay page of one run folder."""
    motion, note = run_motion(run.instance, run.plan, run.row, fc_only)
    return replay_html(run.instance, motion, summary_row(run), f"{run.path}", note, plotly_src)


def replay_html(
    instance: Instance,
    motion: Motion,
    row: Mapping[str, Any],
    where: str,
    note: str,
    plotly_src: Optional[str] = None,
) -> str:
    """The replay page of one motion, titled from its ``row`` (``where``: the job's folder)."""
    title = f"replay: {_title(row)}"
    return replay_page(replay_figure([motion]), instance, [row], title, [f"{where}. {note}"], plotly_src)


def job_replay_html(instance: Instance, plan: Plan, row: Mapping[str, Any], where: str) -> str:
    """The replay page of a job that has just run (``cdar.run viz=html``): its row is in memory."""
    motion, note = run_motion(instance, plan, row)
    return replay_html(instance, motion, {**row, "label": ""}, where, note)


def divergence(a: Motion, b: Motion, labels: Sequence[str] = ("A", "B")) -> str:
    """Where two plans first differ, moves taken in the order of their lifts.

    >>> from cdar.catalog import load_instance_file
    >>> from cdar.planners import get_planner
    >>> inst = load_instance_file("fig2_left")
    >>> m = motion_from_timeline(inst, get_planner("mchs")(time_limit=10).solve(inst).plan)
    >>> divergence(m, m)
    'The two plans make the same 3 moves in the same order.'
    """

    def moves(m: Motion) -> list[tuple]:
        acts = sorted(m.plan.actions, key=lambda x: (x.start, x.end))
        return [(x.object, tuple(x.arms), tuple(round(v, 4) for v in x.to), x) for x in acts]

    ma, mb = moves(a), moves(b)
    same = next((j for j, (x, y) in enumerate(zip(ma, mb)) if x[:3] != y[:3]), min(len(ma), len(mb)))
    if same == len(ma) == len(mb):
        return f"The two plans make the same {same} moves in the same order."

    def what(label: str, m: Motion, seq: list[tuple]) -> str:
        if same >= len(seq):
            return f"{label} has no more moves"
        obj, arms, _, act = seq[same]
        arm = f"handed from arm {arms[0]} to arm {arms[1]}" if len(arms) == 2 else f"arm {arms[0]}"
        dest = "its goal" if plan_metrics(m.instance, Plan("seconds", (act,))).buffer_moves == 0 else "a buffer"
        return f"{label} moves object {obj} to {dest} ({arm}, lifted at {act.start:.1f} s)"

    shared = f"The plans share their first {same} moves (in the order of their lifts); then" if same else "At once:"
    return f"{shared} {what(labels[0], a, ma)} and {what(labels[1], b, mb)}."


def pair_motions(a: RunFolder, b: RunFolder, fc_only: bool = False) -> list[tuple[Motion, str]]:
    """The motions of two run folders, from one source so their clocks compare: both jobs' kinematic
    executions when both ran one, else both FC timelines."""
    both_executed = all(r.row.get("executor") == "kinematic" for r in (a, b))
    return [run_motion(r.instance, r.plan, r.row, fc_only or not both_executed) for r in (a, b)]


def pair_page(a: RunFolder, b: RunFolder, fc_only: bool = False) -> str:
    """The side-by-side page of two run folders (of one instance: the caller has checked)."""
    (ma, na), (mb, nb) = pair_motions(a, b, fc_only)
    rows = [summary_row(a, f"A: {a.path}"), summary_row(b, f"B: {b.path}")]
    title = f"A: {rows[0].get('planner')} vs B: {rows[1].get('planner')} on n={rows[0]['n']}"
    notes = [divergence(ma, mb), f"A is {a.path}. {na}", f"B is {b.path}. {nb}"]
    return replay_page(replay_figure([ma, mb]), a.instance, rows, title, notes)


def sweep_rows(folder: Path) -> list[dict[str, Any]]:
    """The rows of a sweep folder: ``results.parquet``, or each job's own row when the table is missing."""
    from cdar.sweeps.store import read_results

    table = read_results(folder / "results.parquet")
    if table is not None:
        return table.to_pylist()
    rows = [read_row(job) for job in sorted((folder / "jobs").iterdir()) if job.is_dir()]
    return [r for r in rows if r]


def write_sweep(folder: Path, index_only: bool, fc_only: bool, say=print) -> int:
    """Write a sweep's index page (and, unless ``index_only``, every successful job's replay); the replay count."""
    rows = sweep_rows(folder)
    replays: dict[str, str] = {}
    if not index_only:
        if any(r.get("status") == "success" for r in rows):
            atomic_write_bytes(folder / PLOTLY_JS, plotly_bundle().encode())
        for r in rows:
            key = str(r.get("job_key"))
            if r.get("status") != "success":
                continue
            try:
                run = load_run(folder / "jobs" / key)
            except CdarError as exc:  # one damaged job does not stop the others' replays
                say(f"{folder / 'jobs' / key}: no replay ({exc})", file=sys.stderr)
                continue
            page = run_page(run, fc_only, plotly_src=f"../../{PLOTLY_JS}")
            atomic_write_bytes(run.path / REPLAY, page.encode())
    for r in rows:
        key = str(r.get("job_key"))
        if (folder / "jobs" / key / REPLAY).is_file():
            replays[key] = f"jobs/{key}/{REPLAY}"
    experiment = next((r.get("experiment") for r in rows if r.get("experiment")), folder.name)
    page = index_page(f"sweep {experiment}: {folder}", rows, replays, str(folder))
    atomic_write_bytes(folder / INDEX, page.encode())
    return len(replays)


def _is_sweep(folder: Path) -> bool:
    return folder.is_dir() and ((folder / "results.parquet").is_file() or (folder / "jobs").is_dir())


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m cdar.view",
        description="Write an interactive replay (HTML, no server needed) of a run folder, two run folders side by "
        "side (one instance, one clock), or a sweep folder's index with a replay per job. "
        "Exit status: 0 written, 2 bad input (nothing written).",
    )
    parser.add_argument("folders", nargs="+", metavar="FOLDER", help="a run folder, two run folders, or a sweep folder")
    parser.add_argument("--out", help=f"the page to write (default: RUN/{REPLAY}, RUN_A/{COMPARE}, SWEEP/{INDEX})")
    parser.add_argument(
        "--fc", action="store_true", help="the FC timeline even when the job ran the kinematic executor"
    )
    parser.add_argument("--index-only", action="store_true", help="a sweep's index page alone, no replays")
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Command line (``cdar-view``); return the exit status."""
    args = _parser().parse_args(argv)
    try:
        folders = [Path(f) for f in args.folders]
        if len(folders) > 2:
            raise ViewError(f"give one or two run folders, or one sweep folder, not {len(folders)} folders")
        if len(folders) == 1 and _is_sweep(folders[0]) and not (folders[0] / "instance.json").exists():
            if args.out:
                raise ViewError("--out is for run folders: a sweep's pages go into its folder")
            count = write_sweep(folders[0], args.index_only, args.fc)
            print(f"wrote {folders[0] / INDEX} ({count} replays)")
            return 0
        runs = [load_run(f) for f in folders]
        if len(runs) == 1:
            out = Path(args.out) if args.out else runs[0].path / REPLAY
            page = run_page(runs[0], args.fc)
        else:
            what = instance_difference(runs[0].instance, runs[1].instance)
            if what is not None:
                raise ViewError(f"{folders[0]} and {folders[1]} are plans of different instances (their {what} differ)")
            out = Path(args.out) if args.out else runs[0].path / COMPARE
            page = pair_page(runs[0], runs[1], args.fc)
        data = page.encode()
        atomic_write_bytes(out, data)
    except CdarError as exc:
        return report_error(exc)
    except OSError as exc:  # an output path that cannot be written
        return report_error(f"{exc.filename}: cannot write ({exc.strerror})")
    print(f"wrote {out} ({len(data) / 1e6:.1f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
