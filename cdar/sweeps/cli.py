"""``python -m cdar.sweep experiment=NAME``: run a grid of jobs in parallel into one parquet table.

The Hydra edge of the sweeps. It composes ``cdar/conf/sweep.yaml`` with the chosen
``cdar/conf/experiment/NAME.yaml``, expands the experiment's grid into job configs
(each one a full ``cdar/conf/config.yaml`` job, composed and type-checked as
``python -m cdar.run`` would), and runs them with joblib through
:mod:`cdar.sweeps.runner`: every job is :func:`cdar.run.run_job`, in a watched
child process. Rows land in ``<out>/results.parquet`` (see
:mod:`cdar.sweeps.store`), rewritten atomically as jobs finish; a re-run skips
the jobs already there (same config, same cdar sources).

Command line: ``key=value`` overrides. Keys of :class:`cdar.config.SweepConf`
(``n_jobs``, ``backend``, ``scheduler``, ``out``, ``retry_failed``,
``progress``, ``grace``...), ``experiment=...``, ``experiment.*`` and
``hydra.*`` configure the sweep; any other override (``executor=none``,
``planner.time_limit=5``) is applied to every job.

Examples::

    python -m cdar.sweep experiment=fig8_small
    python -m cdar.sweep experiment=fig8 n_jobs=2 out=runs/fig8
    python -m cdar.sweep experiment=fig8_small executor=none 'experiment.grid.instance.n=[6]'
    python -m cdar.sweep experiment=fig8 backend=dask scheduler=tcp://10.0.0.5:8786

Options: ``--help``; ``--cfg job`` (the first job's composed config) or
``--cfg sweep`` (the sweep's settings), ``--info`` (where the configs come
from, what every job gets, the job count and the grid), nothing run; ``-sc install=bash`` (or
``zsh``) prints Hydra's tab completion for the ``cdar-sweep`` script, to
``eval`` in the shell.

Exit codes: 0 when every job has a row (whatever its status); 2 for bad input
(unknown experiment or grid key, a results path that is not a cdar table, a
scheduler that does not answer) with a one-line ``error: ...`` and nothing
written, and for a sweep folder that stops taking writes (disk full, read-only)
with a one-line ``error: ...`` and every row stored so far kept; 130 after Ctrl-C.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import os
import sys
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator, Mapping, Optional, Sequence

from cdar.errors import INTERRUPTED, CdarError, MissingExtraError, first_line, report_error

try:
    import pyarrow as pa
    import pyarrow.compute as pc
    from hydra import compose, initialize_config_dir
    from hydra.errors import HydraException
    from omegaconf import DictConfig, OmegaConf, open_dict
    from omegaconf.errors import OmegaConfBaseException
except ModuleNotFoundError as exc:  # the core installed alone: name the extra, not a bare "No module"
    raise MissingExtraError(exc.name, "cli") from None

from cdar import results
from cdar.config import SweepConf, composition_problem, config_options, register_configs
from cdar.resources import CONF_DIR
from cdar.sweeps import grid as gridlib
from cdar.sweeps import store as storelib
from cdar.sweeps.runner import Job, Progress, run_jobs

#: Columns that differ between two runs of the same job (clocks and places), for comparisons.
TIMING_COLUMNS = ("created", "plan_time", "plan_cpu", "wall_time", "run_dir", "exec_wall_time")

register_configs()


class SweepError(CdarError):
    """A sweep that cannot start: unknown experiment, bad grid, unreachable scheduler..."""


def sweep_job(config: dict, out_dir: str) -> dict:
    """The job of a sweep: :func:`cdar.run.run_job` on a resolved job config (the same code as ``cdar.run``)."""
    from cdar.run import run_job

    return run_job(OmegaConf.create(config), Path(out_dir))


def _warm_up() -> None:
    """Import what a job needs and fill the code-version cache once per worker process.

    The runner calls it before forking a job's child: otherwise every child would pay
    the imports and the ``git`` calls again (0.4 s a job against 0.03 s of real work
    for a small instance), since nothing a child loads survives it.
    """
    import importlib
    import pkgutil

    import cdar.planners
    from cdar import run  # noqa: F401 - hydra, instantiate, the result row

    for mod in (
        "cdar.formats",
        "cdar.dependency",
        "cdar.timing",
        "cdar.generators",
        "cdar.catalog",
        "cdar.validate",
        "cdar.executors",
    ):
        importlib.import_module(mod)
    for info in pkgutil.iter_modules(cdar.planners.__path__):
        importlib.import_module(f"cdar.planners.{info.name}")
    results.code_version()
    results.rows_parquet([results.empty_row()])  # pyarrow imports pandas on its first table


sweep_job.warm_up = _warm_up  # type: ignore[attr-defined]


@dataclass
class SweepPlan:
    """A composed sweep: its settings, its jobs (deduplicated), and the schema of its table."""

    name: str
    settings: dict
    jobs: list
    schema: pa.Schema
    out: Path
    axes: dict = field(default_factory=dict)  # the experiment's grid axes, in order
    overrides: list = field(default_factory=list)  # applied to every job: the experiment's, then the command line's


def split_args(args: Sequence[str]) -> tuple[list[str], list[str]]:
    """(overrides of the sweep config, overrides of every job).

    >>> split_args(["experiment=fig8", "n_jobs=2", "executor=none", "experiment.grid.instance.n=[6]", "planner.seed=1"])
    (['experiment=fig8', 'n_jobs=2', 'experiment.grid.instance.n=[6]'], ['executor=none', 'planner.seed=1'])
    >>> split_args(["experiment.grid.instance.seed=range(0,4)"])[0]
    ['experiment.grid.instance.seed="range(0,4)"']
    """
    sweep_keys = {f.name for f in dataclasses.fields(SweepConf)} | {"hydra"}
    mine, jobs = [], []
    for a in args:
        key = gridlib.override_key(a).split(".", 1)[0].split("/", 1)[0]
        if key == "experiment" and a.split("=", 1)[1].startswith("range("):
            a = '{}="{}"'.format(*a.split("=", 1))  # a grid axis, not a Hydra sweep of the sweep config
        (mine if key in sweep_keys else jobs).append(a)
    return mine, jobs


def _is_group(key: str) -> bool:
    return (CONF_DIR / key.replace(".", "/")).is_dir()


def prepare(args: Sequence[str]) -> SweepPlan:
    """Compose the sweep and every job config from command-line overrides (raises SweepError)."""
    sweep_args, job_args = split_args(args)
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3", job_name="cdar_sweep"):
        try:
            cfg = compose(config_name="sweep", overrides=sweep_args)
        # ValueError: OmegaConf reading a key below a list as a list index (experiment.grid.cases.n=1)
        except (HydraException, OmegaConfBaseException, ValueError) as exc:
            line = composition_problem(exc)
            if line.startswith(("unknown experiment", "no experiment given")):
                raise SweepError(line) from None
            raise SweepError(f"bad sweep option: {line}") from None
        try:
            settings = OmegaConf.to_container(cfg, resolve=True, throw_on_missing=True)
        except OmegaConfBaseException as exc:
            raise SweepError(f"incomplete sweep or experiment config: {composition_problem(exc)}") from None
        if settings["n_jobs"] == 0 or settings["grace"] < 0 or settings["flush_every"] < 0:
            raise SweepError("n_jobs must not be 0 (-1: all cores), grace and flush_every must be >= 0")
        exp = settings.pop("experiment")
        name = exp["name"]
        axes = gridlib.grid_axes(exp.get("grid") or {})
        base = gridlib.merge_overrides(exp.get("overrides") or [], job_args)
        keys = gridlib.axis_keys(axes)
        clash = sorted(set(keys) & {gridlib.override_key(o) for o in base})
        if clash:
            raise SweepError(f"experiment {name}: {clash[0]} is both a grid axis and an override")
        group_axes = [k for k in keys if _is_group(k)]
        value_axes = [k for k in keys if k not in group_axes]
        jobs = _compose_jobs(name, axes, group_axes, value_axes, base, exp.get("timeout"), settings)
    out = Path(settings["out"] or Path("runs") / "sweeps" / name)
    flats = [j.columns for j in jobs]
    types = storelib.config_types(flats)
    schema = storelib.sweep_schema(types)
    taken = set(results.RESULT_SCHEMA.names) | {f.name for f in storelib.SWEEP_FIELDS}
    code_hash = gridlib.code_fingerprint()
    for j in jobs:
        cols = {k: v for k, v in storelib.config_columns(j.columns, types).items() if k not in taken}
        j.columns = {"experiment": name, "job_key": j.key, "code_hash": code_hash, "job_index": j.index, **cols}
        j.out_dir = str(out / "jobs" / j.key)
    return SweepPlan(name=name, settings=settings, jobs=jobs, schema=schema, out=out, axes=axes, overrides=base)


def _compose_jobs(
    name: str, axes: dict, group_axes: list, value_axes: list, base: list, timeout: Optional[float], settings: dict
) -> list[Job]:
    """One Job per grid point; configs are composed once per combination of group options."""
    cache: dict[tuple, tuple[DictConfig, dict]] = {}
    code_hash = gridlib.code_fingerprint()
    jobs: list[Job] = []
    seen: set[str] = set()
    try:
        points = gridlib.expand(axes)
    except gridlib.GridError as exc:
        raise SweepError(f"experiment {name}: {exc}") from None
    for index, point in enumerate(points):
        groups = tuple(f"{k}={point[k]}" for k in group_axes if k in point)
        if groups not in cache:
            try:
                c = compose(config_name="config", overrides=[*base, *groups], return_hydra_config=True)
            except (HydraException, OmegaConfBaseException) as exc:
                raise SweepError(
                    f"experiment {name}: cannot compose a job with {[*base, *groups]}: {composition_problem(exc)}"
                ) from None
            choices = dict(c.hydra.runtime.choices)
            with open_dict(c):
                del c["hydra"]
            cache[groups] = (c, choices)
        c, choices = cache[groups]
        c = copy.deepcopy(c)
        for k in value_axes:
            if k not in point:  # a key that only some points of a points axis set
                continue
            try:
                OmegaConf.update(c, k, point[k], merge=True)
            except OmegaConfBaseException as exc:
                raise SweepError(
                    f"experiment {name}: bad grid key {k!r} (value {point[k]!r}): {composition_problem(exc)}"
                ) from None
        try:
            plain = OmegaConf.to_container(c, resolve=True)
        except OmegaConfBaseException as exc:
            raise SweepError(f"experiment {name}: job {point} does not resolve: {composition_problem(exc)}") from None
        key = gridlib.job_key(plain, code_hash)
        if key in seen:
            continue  # two grid points that make the same job: one job, one row
        seen.add(key)
        budget = timeout if timeout is not None else float(plain["planner"]["time_limit"]) + settings["grace"]
        jobs.append(
            Job(
                index=index,
                key=key,
                config=plain,
                out_dir="",
                columns=gridlib.flatten(plain),
                choices={"planner": choices.get("planner"), "executor": choices.get("executor")},
                timeout=budget,
            )
        )
    if not jobs:
        raise SweepError(f"experiment {name} has no jobs")
    return jobs


def _dask_client(address: Optional[str], timeout: float, n_jobs: int = -1):
    """A client of the scheduler at ``address``, or of an in-process cluster of ``n_jobs`` workers for ``local``.

    The local cluster belongs to the client: closing the client shuts it down.
    """
    if not address:
        raise SweepError("backend=dask needs scheduler=ADDRESS (e.g. tcp://127.0.0.1:8786) or scheduler=local")
    try:
        from dask.distributed import Client
    except ImportError:
        raise SweepError("backend=dask needs the 'distributed' package (pip install 'cdar[dask]')") from None
    if address == "local":
        workers = n_jobs if n_jobs > 0 else (os.cpu_count() or 1)
        return Client(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    try:
        return Client(address, timeout=f"{timeout}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise SweepError(f"the dask scheduler at {address} does not answer ({first_line(exc)})") from None


def run(plan: SweepPlan, job_fn=sweep_job) -> dict[str, Any]:
    """Run the jobs of ``plan`` not already in its table; return a summary (counts, path, seconds)."""
    started = time.perf_counter()
    s = plan.settings
    st = storelib.SweepStore(plan.out)
    st.check()  # a folder holding something else: fail before touching anything
    if s["backend"] not in ("loky", "threading", "multiprocessing", "dask", "submitit"):
        raise SweepError(f"unknown backend {s['backend']!r} (loky, threading, multiprocessing, dask, submitit)")
    client = _dask_client(s["scheduler"], s["scheduler_timeout"], s["n_jobs"]) if s["backend"] == "dask" else None
    lock = st.lock()  # one sweep at a time per folder: two would overwrite each other's rows
    try:
        plans_problem = st.plans_problem()
        existing = st.load_results([j.key for j in plan.jobs], plan.schema, say=_note)
        old_stale = storelib.read_results(st.stale)
        kept, stale = _split_stored(existing, old_stale, {j.key for j in plan.jobs}, s["retry_failed"], plan.schema)
        kept = _drop_damaged(st, kept)
        if stale is not None:
            st.write_stale(stale)
        if existing is not None or kept.num_rows:
            st.write(kept)
        done = set(kept.column("job_key").to_pylist())
        todo = [j for j in plan.jobs if j.key not in done]
        rows: list[dict] = []
        progress = Progress(len(todo), enabled=s["progress"], desc=plan.name)
        last_flush = time.perf_counter()

        def flush() -> pa.Table:
            table = storelib.merge_tables([kept, pa.Table.from_pylist(rows, schema=plan.schema)], plan.schema)
            table = table.sort_by("job_index")
            st.write(table)
            return table

        try:
            if s["backend"] == "submitit":
                from cdar.sweeps import slurm

                rows_in = slurm.run_jobs(job_fn, todo, plan.out / "submitit", s["cluster"], s["slurm"], progress)
            else:
                rows_in = run_jobs(job_fn, todo, n_jobs=s["n_jobs"], backend=s["backend"], progress=progress)
            for row in rows_in:
                st.write_job_row(row, plan.schema)
                rows.append(row)
                if time.perf_counter() - last_flush >= s["flush_every"]:  # not a rewrite per job of a big sweep
                    flush()
                    last_flush = time.perf_counter()
        except BaseException:  # Ctrl-C, or a folder that stopped taking writes: keep every finished row
            progress.close()
            # The rows are in jobs/ already; the table gets them too if the folder still takes a write (when
            # it does not, the first error is the one to report, and the next run rebuilds the table).
            with contextlib.suppress(storelib.FolderWriteError):
                flush()
            raise
        progress.close()
        table = flush()
        n_plans = st.write_plans(table)
        if plans_problem is not None and existing is not None:
            _note(f"{st.plans}: {plans_problem}; rebuilt from {st.jobs} ({n_plans} plans)")
    finally:
        lock.close()
        if client is not None:
            client.close()
    counts = Counter(table.column("status").to_pylist())
    return {
        "experiment": plan.name,
        "jobs": len(plan.jobs),
        "ran": len(todo),
        "skipped": len(plan.jobs) - len(todo),
        "status": dict(counts),
        "plans": n_plans,
        "results": str(st.results),
        "seconds": time.perf_counter() - started,
    }


def _note(line: str) -> None:
    """A line about the sweep folder itself (a table rebuilt, jobs run again), on stderr beside the progress bar."""
    print(line, file=sys.stderr)


def _drop_damaged(st: storelib.SweepStore, kept: pa.Table) -> pa.Table:
    """``kept`` without the rows whose job files do not check (they run again); one line says how many."""
    damage = {
        key: why
        for key, status in zip(kept.column("job_key").to_pylist(), kept.column("status").to_pylist())
        if (why := st.job_damage(key, status))
    }
    if not damage:
        return kept
    first = next(iter(damage.values()))
    jobs = "1 stored job has" if len(damage) == 1 else f"{len(damage)} stored jobs have"
    _note(f"{jobs} damaged files and will run again ({first})")
    mask = pa.array([k not in damage for k in kept.column("job_key").to_pylist()], type=pa.bool_())
    return kept.filter(mask)


def _split_stored(
    existing: Optional[pa.Table], stale: Optional[pa.Table], wanted: set, retry_failed: bool, schema: pa.Schema
) -> tuple[pa.Table, Optional[pa.Table]]:
    """(stored rows this sweep reuses, the new stale table or None if unchanged).

    A stored row is reused when its key is a job of this sweep (same config, same code), from
    the results or from the stale rows (a grid shrunk, then grown again); other rows go to
    stale. With ``retry_failed``, error and timeout rows are not reused (they go to stale too).
    """

    def reusable(t: pa.Table) -> list[bool]:
        return [
            k in wanted and not (retry_failed and st in ("error", "timeout"))
            for k, st in zip(t.column("job_key").to_pylist(), t.column("status").to_pylist())
        ]

    parts, leftover, changed = [], [], False
    for t, is_stale in ((stale, True), (existing, False)):  # results last: their row of a key wins
        if t is None:
            continue
        mask = pa.array(reusable(t), type=pa.bool_())
        parts.append(t.filter(mask))
        leftover.append(t.filter(pc.invert(mask)))
        # the stale table changes when rows leave the results or stale rows come back
        changed |= (parts[-1].num_rows > 0) if is_stale else (leftover[-1].num_rows > 0)
    kept = storelib.merge_tables(parts, schema)
    last = {k: i for i, k in enumerate(kept.column("job_key").to_pylist())}  # one row per job
    if len(last) != kept.num_rows:
        kept = kept.take(sorted(last.values()))
    return kept.sort_by("job_index"), (storelib.merge_tables(leftover, schema) if changed else None)


def dry_run_lines(plan: SweepPlan) -> list[str]:
    """What running ``plan`` would do: its job count, how many its table already holds, and its grid.

    The jobs counted as done are those a run would reuse (the same rule as :func:`run`).
    """
    st = storelib.SweepStore(plan.out)
    st.check()
    keys = [j.key for j in plan.jobs]
    existing = st.load_results(keys, plan.schema, say=lambda line: None)  # what a run would start from
    stale = storelib.read_results(st.stale)
    kept, _ = _split_stored(existing, stale, {j.key for j in plan.jobs}, plan.settings["retry_failed"], plan.schema)
    width = max((len(k) for k in plan.axes), default=0)
    return [
        f"{plan.name}: {len(plan.jobs)} jobs, {kept.num_rows} already done -> {st.results}",
        *(f"  {k:<{width}}  {_axis_text(v)}" for k, v in plan.axes.items()),
    ]


def info_lines(plan: SweepPlan) -> list[str]:
    """``--info``: where the sweep's configs come from, what every job gets, its code version and its grid."""
    return [
        f"configs: {CONF_DIR} (sweep.yaml, experiment/{plan.name}.yaml on the search path, config.yaml per job)",
        f"experiments: {', '.join(config_options('experiment'))}",
        f"every job: {' '.join(plan.overrides) or 'no overrides'}",
        f"code hash: {plan.jobs[0].columns['code_hash']} (part of each job's key)",
        *dry_run_lines(plan),
    ]


def _axis_text(values: list) -> str:
    """An axis in the dry-run listing: its values, or for a points axis their count and keys.

    >>> _axis_text([1, 2]), _axis_text([{"instance.n": 4, "instance.seed": 1}, {"instance.n": 5}])
    ('1, 2', '2 points of instance.n, instance.seed')
    """
    if values and isinstance(values[0], Mapping):
        return f"{len(values)} points of {', '.join(gridlib.axis_keys({'': values}))}"
    return ", ".join(map(str, values))


def cfg_text(plan: SweepPlan, which: str) -> str:
    """YAML of the sweep's settings (``sweep``) or of its first job's composed config (``job``)."""
    if which == "sweep":
        return OmegaConf.to_yaml({**plan.settings, "experiment": plan.name, "jobs": len(plan.jobs)})
    return f"# {plan.name}: job 1 of {len(plan.jobs)}\n" + OmegaConf.to_yaml(plan.jobs[0].config)


def help_text() -> str:
    """``--help``: the module's usage, the experiments there are, and the sweep's own keys with their defaults."""
    keys = [f"  {f.name}={f.default}" for f in dataclasses.fields(SweepConf) if f.name != "experiment"]
    return "\n".join(
        [
            __doc__.strip(),
            "",
            "Experiments (experiment=NAME): " + ", ".join(config_options("experiment")),
            "",
            "Sweep keys:",
            *keys,
        ]
    )


def shell_completion(command: str) -> int:
    """``-sc install=bash`` (also ``zsh``, ``uninstall=...``) and ``-sc query=bash``: Hydra's shell completion,
    its answers drawn from both configs a sweep command line edits: the sweep's (``experiment=``, ``n_jobs=``...)
    and a job's (``planner=``, ``instance.n=``...). Returns the exit code.

    The installed function completes the ``cdar-sweep`` script (Hydra's completes scripts and ``python FILE.py``,
    not ``python -m``).
    """
    import io

    from hydra.core.global_hydra import GlobalHydra

    what, _, shell = command.partition("=")
    if what not in ("install", "uninstall", "query") or shell not in ("bash", "zsh"):
        return report_error(f"-sc takes install=SHELL, uninstall=SHELL or query=SHELL (bash or zsh), not {command!r}")
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3", job_name="cdar_sweep"):
        app = GlobalHydra.instance().hydra
        assert app is not None
        # zsh completes through bash's function (bashcompinit), so its queries are bash's.
        plugin = app.get_shell_to_plugin_map(app.config_loader)["bash" if what == "query" else shell][0]
        if what != "query":
            getattr(plugin, what)()
            return 0
        line = os.environ.get("COMP_LINE", "")
        head, *done = line.split()
        current = "" if line.endswith(" ") or not done else done.pop()
        # Each config is queried with the overrides that are its own (a job's config has no n_jobs, the
        # sweep's no planner), and the sweep's only with an experiment, which any one provides.
        sweep_words, job_words = split_args(done)
        if not any(w.startswith("experiment=") for w in sweep_words):
            sweep_words.insert(0, f"experiment={config_options('experiment')[0]}")
        words: dict[str, None] = {}
        for config, own in (("sweep", sweep_words), ("config", job_words)):
            comp_line = " ".join([head, *own, current])
            answer = io.StringIO()
            with contextlib.redirect_stdout(answer), _env("COMP_LINE", comp_line):
                plugin.query(config_name=config)
            words.update(dict.fromkeys(answer.getvalue().split()))
    print(" ".join(words))
    return 0


@contextlib.contextmanager
def _env(name: str, value: str) -> Iterator[None]:
    """The environment variable ``name`` set to ``value`` within the block, then as it was."""
    old = os.environ.get(name)
    os.environ[name] = value
    try:
        yield
    finally:
        if old is None:
            del os.environ[name]
        else:
            os.environ[name] = old


def summary_line(summary: dict) -> str:
    """The one line printed after a sweep."""
    counts = ", ".join(f"{k} {v}" for k, v in sorted(summary["status"].items()))
    return (
        f"{summary['experiment']}: {summary['jobs']} jobs ({summary['ran']} run, {summary['skipped']} already done): "
        f"{counts} -> {summary['results']} ({summary['seconds']:.1f} s)"
    )


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Console entry point (``cdar-sweep``), same as ``python -m cdar.sweep``; returns the exit code."""
    args = list(sys.argv[1:] if argv is None else argv)
    if any(a in ("-h", "--help") for a in args):
        print(help_text())
        return 0
    if args[:1] in (["-sc"], ["--shell-completion"]):
        return shell_completion(args[1] if len(args) > 1 else "")
    # Run as a script (`python -m cdar.sweeps.cli`) this module is __main__, whose functions joblib
    # would ship by value; the job function of the importable module is shipped by name.
    from cdar.sweeps.cli import sweep_job as job_fn

    info = "--info" in args
    args = [a for a in args if a != "--info"]
    show = None
    if "--cfg" in args:  # as Hydra apps do: print the composed config instead of running
        i = args.index("--cfg")
        show = args[i + 1] if i + 1 < len(args) else ""
        args = args[:i] + args[i + 2 :]
        if show not in ("job", "sweep"):
            print("error: --cfg takes job (the first job's composed config) or sweep (the sweep's)", file=sys.stderr)
            return 2
    try:
        plan = prepare(args)
        if show is not None:
            print(cfg_text(plan, show), end="")
            return 0
        if info:
            print("\n".join(info_lines(plan)))
            return 0
        if plan.settings["dry_run"]:
            print("\n".join(dry_run_lines(plan)))
            return 0
        summary = run(plan, job_fn=job_fn)
    except CdarError as exc:
        return report_error(exc)
    except KeyboardInterrupt:
        print("interrupted: the finished jobs are in the table; run the same command to go on", file=sys.stderr)
        return INTERRUPTED
    print(summary_line(summary))
    return 0


def console() -> None:
    """The ``cdar-sweep`` script and ``python -m cdar.sweep``."""
    sys.exit(main())


if __name__ == "__main__":
    console()
