"""The index page of a sweep: one table row per job, sortable and filterable, linking to each job's replay.

:func:`index_page` writes plain HTML (no plotting library: a table needs none); its short script
(``sweep_index.js``) sorts by a clicked column and filters by the planner, n, D, rho and status
selectors. A job without a replay shows the command that makes one.

Example
-------
>>> page = index_page("fig8", [{"job_key": "k1", "planner": "mchs", "n": 10, "density": 0.3, "overlap": 0.5,
...                             "seed": 0, "status": "success", "mc_makespan": 6}], {"k1": "jobs/k1/replay.html"},
...                   "runs/sweeps/fig8")
>>> '<a href="jobs/k1/replay.html">replay</a>' in page, page.count("<select")
(True, 5)
"""

from __future__ import annotations

import html
import math
from importlib import resources
from typing import Any, Mapping, Sequence

#: The table's columns: (heading, row key, format, filter selector). Missing or null cells are blank.
COLUMNS = (
    ("planner", "planner", "{}", True),
    ("n", "n", "{}", True),
    ("D", "density", "{:.2f}", True),
    ("rho", "overlap", "{:.2f}", True),
    ("seed", "seed", "{}", False),
    ("status", "status", "{}", True),
    ("steps", "mc_makespan", "{}", False),
    ("lower bound", "mc_lower_bound", "{}", False),
    ("gap", "gap", "{:.3f}", False),
    ("fall-back", "fallback_used", "{}", False),
    ("FC (s)", "fc_makespan", "{:.1f}", False),
    ("exec (s)", "exec_time", "{:.1f}", False),
    ("conflict", "conflict_proportion", "{:.3f}", False),
    ("actions", "n_actions", "{}", False),
    ("buffers", "buffer_moves", "{}", False),
    ("handoffs", "handoffs", "{}", False),
    ("plan time (s)", "plan_time", "{:.3f}", False),
)


def cell(row: Mapping[str, Any], key: str, fmt: str) -> str:
    """The text of one cell: ``fmt`` applied to the row's value, blank for a missing or null one.

    >>> cell({"gap": 1.0833}, "gap", "{:.3f}"), cell({"gap": None}, "gap", "{:.3f}"), cell({}, "seed", "{}")
    ('1.083', '', '')
    """
    value = row.get(key)
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    return fmt.format(value)


def index_page(title: str, rows: Sequence[Mapping[str, Any]], replays: Mapping[str, str], folder: str) -> str:
    """The sweep's index page: ``rows`` (sweep rows), ``replays`` job key -> replay link (relative to the page)."""
    head = "".join(f'<th data-col="{j}">{html.escape(h)}</th>' for j, (h, *_rest) in enumerate(COLUMNS))
    body = []
    for row in rows:
        cells = "".join(
            f'<td data-sort="{html.escape(str(row.get(key) if row.get(key) is not None else ""))}">'
            f"{html.escape(cell(row, key, fmt))}</td>"
            for _, key, fmt, _ in COLUMNS
        )
        key = str(row.get("job_key", ""))
        if key in replays:
            link = f'<a href="{html.escape(replays[key])}">replay</a>'
        elif row.get("status") == "success":
            link = f"<code>python -m cdar.view {html.escape(folder)}/jobs/{html.escape(key)}</code>"
        else:
            link = html.escape(str(row.get("message") or ""))[:120]
        body.append(f"<tr>{cells}<td>{link}</td></tr>")
    filters = "".join(
        f'<label>{html.escape(h)} <select data-col="{j}"><option value="">all</option>'
        + "".join(
            f'<option value="{html.escape(v)}">{html.escape(v)}</option>'
            for v in sorted({cell(r, key, fmt) for r in rows}, key=_order)
        )
        + "</select></label>"
        for j, (h, key, fmt, selectable) in enumerate(COLUMNS)
        if selectable
    )
    script = resources.files("cdar.viz").joinpath("sweep_index.js").read_text()
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>
body {{ font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 12px; color: #222; font-size: 13px; }}
h1 {{ font-size: 17px; margin: 0 0 6px 0; }}
.filters label {{ margin-right: 14px; }}
table {{ border-collapse: collapse; margin-top: 10px; }}
th {{ cursor: pointer; background: #f0f0f0; position: sticky; top: 0; }}
th, td {{ border-bottom: 1px solid #ddd; padding: 3px 8px; text-align: right; }}
td:last-child, th:last-child {{ text-align: left; }}
th.asc::after {{ content: " ▲"; }} th.desc::after {{ content: " ▼"; }}
</style></head>
<body>
<h1>{html.escape(title)}</h1>
<p>{len(rows)} jobs; <span id="shown">{len(rows)}</span> shown. Click a heading to sort.</p>
<div class="filters">{filters}</div>
<table id="jobs"><thead><tr>{head}<th>replay</th></tr></thead>
<tbody>{"".join(body)}</tbody></table>
<script>{script}</script>
</body></html>
"""


def _order(text: str) -> tuple:
    """Numbers in numeric order, before words, blanks last."""
    try:
        return (0, float(text), "")
    except ValueError:
        return (1 if text else 2, 0.0, text)
