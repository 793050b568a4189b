"""A Hydra callback that gathers the rows of a ``-m`` multirun into one ``results.parquet``.

Registered in ``cdar/conf/config.yaml`` (``hydra.callbacks.collect``), so

    python -m cdar.run -m hydra/launcher=joblib planner=greedy,mchs instance.n=10,20 'instance.seed=range(0,5)'

ends with ``<sweep dir>/results.parquet``: every job's one-row ``result.parquet``
stacked, with the multirun job number (``job_num``, from the job's folder) and
every config value as its own column (flattened from the row's ``config`` JSON,
as in :mod:`cdar.sweeps.store`). A job that wrote no row (bad input, exit 2) has
none here either; the callback says how many folders had none.

>>> import tempfile, pathlib
>>> from cdar import results
>>> folder = tempfile.TemporaryDirectory()
>>> d = pathlib.Path(folder.name)
>>> row = results.make_row(status="success", config='{"instance": {"n": 4}}')
>>> results.write_rows([row], d / "0" / "result.parquet")
>>> t = collect_rows(d)
>>> t.num_rows, t.column("instance.n").to_pylist(), t.column("job_num").to_pylist()
(1, [4], [0])
>>> folder.cleanup()
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from cdar import results
from cdar.formats import atomic_write_bytes
from cdar.sweeps import store
from cdar.sweeps.grid import flatten

log = logging.getLogger("cdar.sweeps.collect")


def _job_num(folder: Path) -> int | None:
    try:
        return int(folder.name)
    except ValueError:
        return None


def collect_rows(sweep_dir: str | Path) -> pa.Table:
    """The rows of every ``<sweep_dir>/*/result.parquet``, with ``job_num`` and flattened config columns."""
    base = Path(sweep_dir)
    rows = []
    for f in sorted(
        base.glob("*/result.parquet"),
        key=lambda p: (_job_num(p.parent) is None, _job_num(p.parent) or 0, p.parent.name),
    ):
        for row in pq.read_table(f).to_pylist():
            row["job_num"] = _job_num(f.parent)
            rows.append(row)
    flats = [flatten(json.loads(r["config"])) if r.get("config") else {} for r in rows]
    types = store.config_types(flats)
    taken = set(results.RESULT_SCHEMA.names) | {"job_num"}
    types = {k: t for k, t in types.items() if k not in taken}
    schema = pa.schema([("job_num", pa.int64()), *results.RESULT_SCHEMA, *types.items()])
    for row, flat in zip(rows, flats):
        row.update(store.config_columns(flat, types))
    return pa.Table.from_pylist(rows, schema=schema)


try:
    from hydra.experimental.callback import Callback
except ImportError:  # pragma: no cover - hydra is a dependency of cdar
    Callback = object  # type: ignore[misc,assignment]


class CollectResults(Callback):  # type: ignore[misc]
    """``on_multirun_end``: write ``results.parquet`` (atomically) in the multirun's sweep folder."""

    def on_multirun_end(self, config: Any, **kwargs: Any) -> None:
        sweep_dir = Path(config.hydra.sweep.dir)
        if not sweep_dir.is_dir():
            return
        table = collect_rows(sweep_dir)
        jobs = [p for p in sweep_dir.iterdir() if p.is_dir() and _job_num(p) is not None]
        atomic_write_bytes(sweep_dir / "results.parquet", store.table_bytes(table))
        missing = len(jobs) - table.num_rows
        log.info(
            "collected %d rows into %s%s",
            table.num_rows,
            sweep_dir / "results.parquet",
            f" ({missing} job folders without a row)" if missing > 0 else "",
        )
