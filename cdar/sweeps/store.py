"""The sweep table: its pyarrow schema, resuming, atomic writes, and the plans table (no Hydra).

A sweep folder holds

* ``results.parquet`` - one row per job: the sweep columns (:data:`SWEEP_FIELDS`), every
  column of :data:`cdar.results.RESULT_SCHEMA`, then every config value as its own column,
  flattened (``instance.n``, ``planner.time_limit``...). Rewritten atomically as jobs finish.
* ``plans.parquet`` - ``job_key``, ``planner`` and the ``cdar-plan/1`` JSON of every successful job.
* ``stale.parquet`` - rows of earlier runs that no job of the current sweep has (other code or
  another grid): moved there, never deleted.
* ``jobs/<job_key>/`` - each job's own files (``instance.json``, ``plan.json``, ``result.parquet``).
  Its ``result.parquet`` is the job's sweep row (timeouts and crashes included, with ``wall_time``):
  the tables above are derived from these folders, and rebuilt from them when missing or damaged.
  A job's files enter a table only when they check (:meth:`SweepStore.job_damage`); a damaged job
  runs again.

The column types are fixed before any job runs (config columns from the composed configs), so
a sweep whose first job failed still collects.

>>> flats = [{"instance.n": 10, "planner.time_limit": 5}, {"instance.n": 20, "planner.time_limit": 2.5}]
>>> schema = sweep_schema(config_types(flats))
>>> schema.field("instance.n").type, schema.field("planner.time_limit").type, schema.names[:2]
(DataType(int64), DataType(double), ['experiment', 'job_key'])
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Optional

import pyarrow as pa
import pyarrow.parquet as pq

from cdar import results
from cdar.errors import CdarError, first_line
from cdar.formats import atomic_write_bytes

SWEEP_FIELDS = [
    results.unit_field("experiment", pa.string()),
    results.unit_field("job_key", pa.string()),  # hash of the resolved job config and of the cdar sources
    results.unit_field("code_hash", pa.string()),  # cdar.sweeps.grid.code_fingerprint() of the code that ran the job
    results.unit_field("job_index", pa.int64()),  # position of the job in the expanded grid
    results.unit_field("wall_time", pa.float64(), "s"),  # the whole job (instance, planning, execution, files)
]

PLANS_SCHEMA = pa.schema([("job_key", pa.string()), ("planner", pa.string()), ("plan", pa.string())])


class ResultsError(CdarError):
    """A results path that exists but is not a cdar sweep table."""


class DamagedTable(ResultsError):
    """A table file that cannot be read at all (truncated, garbled): in a sweep folder, rebuilt from ``jobs/``."""


class FolderWriteError(ResultsError):
    """The sweep folder refused a write (disk full, read-only, no permission). Every write is atomic, so what
    the folder held before stays whole; the sweep stops, and a re-run goes on from the stored rows."""


def _type_of(values: Iterable[Any]) -> pa.DataType:
    kinds = {type(v) for v in values if v is not None}
    if not kinds:
        return pa.string()
    if kinds == {bool}:
        return pa.bool_()
    if kinds == {int}:
        return pa.int64()
    if kinds <= {int, float}:
        return pa.float64()
    return pa.string()


def config_types(flat_configs: list[Mapping[str, Any]]) -> dict[str, pa.DataType]:
    """A column type for each flattened config key over all jobs (lists and mixed kinds: JSON text)."""
    keys: dict[str, None] = {}
    for c in flat_configs:
        keys.update(dict.fromkeys(c))
    return {k: _type_of(c.get(k) for c in flat_configs) for k in keys}


def config_columns(flat: Mapping[str, Any], types: Mapping[str, pa.DataType]) -> dict[str, Any]:
    """The config values of one job converted to their column types (text columns hold JSON for lists)."""
    out = {}
    for k, t in types.items():
        v = flat.get(k)
        if v is not None and t == pa.string() and not isinstance(v, str):
            v = json.dumps(v, sort_keys=True, default=str)
        elif v is not None and t == pa.float64():
            v = float(v)
        out[k] = v
    return out


def sweep_schema(types: Mapping[str, pa.DataType]) -> pa.Schema:
    """Sweep columns, then the result row's (with their units), then the config columns not already among them."""
    fields = [*SWEEP_FIELDS, *results.RESULT_SCHEMA]
    taken = {f.name for f in fields}
    fields += [pa.field(k, t) for k, t in types.items() if k not in taken]
    return pa.schema(fields)


def read_results(path: str | Path) -> Optional[pa.Table]:
    """The rows of an existing sweep table, None when there is none; anything else is a ResultsError."""
    p = Path(path)
    if not p.exists():
        return None
    if not p.is_file():
        raise ResultsError(f"{p} exists and is not a file")
    try:
        table = pq.read_table(p)
    except (pa.ArrowException, OSError) as exc:
        raise DamagedTable(f"{p} is not a parquet file ({first_line(exc)})") from None
    missing = [n for n in ("job_key", "code_hash", "status", "config") if n not in table.column_names]
    if missing:
        raise ResultsError(f"{p} is not a cdar sweep table (no column {', '.join(missing)})")
    return table


def _conform(table: pa.Table, schema: pa.Schema) -> pa.Table:
    """``table`` with each column of ``schema`` cast to its type where they differ (an all-null text
    column of an older run, say, becomes the int column a new override makes of it)."""
    for f in schema:
        i = table.schema.get_field_index(f.name)
        if i < 0 or table.schema.field(i).type == f.type:
            continue
        col = table.column(i)
        if col.null_count == len(col):
            new = pa.nulls(len(col), type=f.type)
        else:
            try:
                new = col.cast(f.type)
            except (pa.ArrowInvalid, pa.ArrowNotImplementedError):
                raise ResultsError(
                    f"column {f.name!r} of the stored table holds {table.schema.field(i).type}, "
                    f"this sweep {f.type}: use another out= folder"
                ) from None
        table = table.set_column(i, f.name, new)
    return table


def merge_tables(tables: list[Optional[pa.Table]], schema: pa.Schema) -> pa.Table:
    """Tables stacked under ``schema`` first (older tables may lack columns, have extra ones, or
    other types for a column that was all null).

    >>> old = pa.table({"job_key": ["a"], "planner.max_nodes": pa.array([None], pa.string())})
    >>> new = pa.schema([("job_key", pa.string()), ("planner.max_nodes", pa.int64())])
    >>> merge_tables([old, pa.table({"job_key": ["b"], "planner.max_nodes": [5]})], new).column(1).to_pylist()
    [None, 5]
    """
    tables = [_conform(t, schema) for t in tables if t is not None]
    if not tables:
        return schema.empty_table()
    return pa.concat_tables([schema.empty_table(), *tables], promote_options="permissive")


def table_bytes(table: pa.Table) -> bytes:
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return sink.getvalue().to_pybytes()


class SweepStore:
    """The files of one sweep folder; every write is atomic (temporary file + rename)."""

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        if self.folder.exists() and not self.folder.is_dir():
            raise ResultsError(f"{self.folder} exists and is not a folder")
        self.results = self.folder / "results.parquet"
        self.plans = self.folder / "plans.parquet"
        self.stale = self.folder / "stale.parquet"
        self.jobs = self.folder / "jobs"

    def check(self) -> None:
        """Raise a ResultsError now if any table of the folder is not a cdar one (before any job runs).

        A table that cannot be read at all is refused only in a folder without ``jobs/``; in a sweep
        folder it is damage, repaired from the jobs' files (:meth:`load_results`, :meth:`write_plans`).
        """
        for table in (self.results, self.stale):
            try:
                read_results(table)
            except DamagedTable:
                if not self.jobs.is_dir() or table == self.stale:
                    raise
        if self.plans_problem() not in (None, "missing") and not self.jobs.is_dir():
            raise ResultsError(f"{self.plans} is not a cdar plans table")

    def plans_problem(self) -> Optional[str]:
        """Why ``plans.parquet`` must be rebuilt (``missing``, or what is wrong with it), None when it is whole."""
        if not self.plans.exists():
            return "missing"
        try:
            names = pq.read_table(self.plans).column_names
        except (pa.ArrowException, OSError) as exc:
            return f"not a parquet file ({first_line(exc)})"
        if "job_key" not in names or "plan" not in names:
            return "not a cdar plans table"
        return None

    def load_results(self, keys: Iterable[str], schema: pa.Schema, say: Callable[[str], None]) -> Optional[pa.Table]:
        """The stored results table (None when there is none); when it is missing or damaged, the rows of
        ``keys`` rebuilt from their job folders (announced through ``say``, one line)."""
        try:
            table = read_results(self.results)
            if table is not None:
                return self._with_newer_job_rows(table, keys, schema, say)
            why = "missing"
        except DamagedTable as exc:
            if not self.jobs.is_dir():
                raise
            why = str(exc).removeprefix(f"{self.results} ")
        rows = [t for t in (self.job_table(key, schema) for key in sorted(keys)) if t is not None]
        if why == "missing" and not rows:
            return None  # a new sweep
        say(f"{self.results}: {why}; rebuilt from {self.jobs} ({len(rows)} rows)")
        return merge_tables(rows, schema)

    def _with_newer_job_rows(
        self, table: pa.Table, keys: Iterable[str], schema: pa.Schema, say: Callable[[str], None]
    ) -> pa.Table:
        """``table`` plus the rows of ``keys`` it lacks that their job folders hold: the rows a sweep stored
        after its last rewrite of the table (it was killed, or the folder refused that rewrite)."""
        if not self.jobs.is_dir():
            return table
        have = set(table.column("job_key").to_pylist())
        rows = [t for t in (self.job_table(k, schema) for k in sorted(set(keys) - have)) if t is not None]
        if not rows:
            return table
        say(f"{self.results}: {len(rows)} row{'s' * (len(rows) != 1)} newer than the table taken from {self.jobs}")
        return merge_tables([table, *rows], schema)

    def job_dir(self, key: str) -> Path:
        return self.jobs / key

    def _write(self, path: Path, data: bytes) -> None:
        """``atomic_write_bytes(path, data)``; an OSError (ENOSPC, EROFS, EACCES...) is a :class:`FolderWriteError`
        naming the folder, the problem and the file."""
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            atomic_write_bytes(path, data)
        except OSError as exc:
            raise self.write_error(exc, path) from None

    def write_error(self, exc: OSError, path: Path) -> FolderWriteError:
        """The one-line error of a write to ``path`` that raised ``exc``.

        >>> import errno
        >>> st = SweepStore("out")
        >>> print(st.write_error(OSError(errno.ENOSPC, "No space left on device"), st.results))
        ... # doctest: +NORMALIZE_WHITESPACE
        cannot write to the sweep folder out: No space left on device (results.parquet); the rows stored so far are
        kept: free space or make the folder writable, then run the same command to go on
        """
        try:
            where = path.relative_to(self.folder)
        except ValueError:
            where = path
        return FolderWriteError(
            f"cannot write to the sweep folder {self.folder}: {exc.strerror or exc} ({where}); "
            "the rows stored so far are kept: free space or make the folder writable, "
            "then run the same command to go on"
        )

    def write_job_row(self, row: Mapping[str, Any], schema: pa.Schema) -> None:
        """Store a job's sweep row in its folder (``jobs/<key>/result.parquet``), the row the tables derive from."""
        path = self.job_dir(str(row["job_key"])) / "result.parquet"
        self._write(path, table_bytes(pa.Table.from_pylist([dict(row)], schema=schema)))

    def job_table(self, key: str, schema: pa.Schema) -> Optional[pa.Table]:
        """The stored row of job ``key`` as a one-row table of ``schema``, None when its files do not check."""
        try:
            table = pq.read_table(self.job_dir(key) / "result.parquet")
        except (pa.ArrowException, OSError):
            return None
        names = table.column_names
        if table.num_rows != 1 or "job_key" not in names or "status" not in names:
            return None
        if table.column("job_key")[0].as_py() != key or self.job_damage(key, table.column("status")[0].as_py()):
            return None
        try:
            return merge_tables([table], schema)
        except ResultsError:
            return None

    def job_damage(self, key: str, status: Optional[str]) -> Optional[str]:
        """What is wrong with the files of job ``key`` whose row says ``status`` (None: nothing).

        A success needs its ``instance.json`` and a ``plan.json`` that is valid for it: the plans table
        and anyone reading a job's plan trust that.
        """
        if status != "success":
            return None
        from cdar.formats import load_instance, load_plan
        from cdar.validate import validate_plan

        folder = self.job_dir(key)
        try:
            report = validate_plan(load_instance(folder / "instance.json"), load_plan(folder / "plan.json"))
        except CdarError as exc:
            return str(exc)
        return None if report.ok else f"{folder / 'plan.json'}: {report.summary()}"

    def write(self, table: pa.Table) -> None:
        self._write(self.results, table_bytes(table))

    def write_stale(self, table: pa.Table) -> None:
        """Write the rows no longer part of the sweep (they are kept, not lost), or remove an empty table."""
        if table.num_rows:
            self._write(self.stale, table_bytes(table))
            return
        try:
            self.stale.unlink(missing_ok=True)
        except OSError as exc:
            raise self.write_error(exc, self.stale) from None

    def lock(self):
        """An exclusive lock of the folder for one sweep (an open file; close it to release)."""
        import fcntl

        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            fh = open(self.folder / ".lock", "a")
        except OSError as exc:
            raise ResultsError(f"cannot write the sweep folder {self.folder}: {exc.strerror}") from None
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            raise ResultsError(f"another sweep is running in {self.folder}") from None
        # temporary files of a write cut short by a kill (the tables themselves are whole)
        for name in ("results", "plans", "stale"):
            for tmp in self.folder.glob(f".{name}.parquet.*.tmp"):
                tmp.unlink(missing_ok=True)
        return fh

    def write_plans(self, table: pa.Table) -> int:
        """Gather the ``plan.json`` of every successful row into ``plans.parquet``; the number of plans."""
        rows = []
        for key, planner, status in zip(
            table.column("job_key").to_pylist(), table.column("planner").to_pylist(), table.column("status").to_pylist()
        ):
            f = self.job_dir(key) / "plan.json"
            if status == "success" and f.is_file():
                rows.append({"job_key": key, "planner": planner, "plan": f.read_text()})
        self._write(self.plans, table_bytes(pa.Table.from_pylist(rows, schema=PLANS_SCHEMA)))
        return len(rows)
