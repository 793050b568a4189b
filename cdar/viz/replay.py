"""The interactive replay of one plan, or of two plans of one instance on a shared clock (plotly).

:func:`replay_figure` turns one or two :class:`~cdar.viz.motion.Motion` into three plotly figures
(plain JSON-ready dicts) that the page draws one above the other:

* ``table``: per plan a top view of the table (reach strips, start rings, goal discs, the numbered
  discs, both arms as capsules, a disc in a buffer outlined, a yielding arm in yellow, a clock);
* ``timeline``: one timeline with a row per arm and plan (a bar per action, coloured as in
  :func:`cdar.viz.figures.draw_plan_timeline`, the yields underlined, a cursor at the current
  time), the time slider and play / pause;
* ``steps``: the step-by-action slider ("after action 12 ...").

The clock is the timeline's: its animation frames, one at every instant where something happens
(each arm's bends, lifts, hand-overs, set-downs) and on an even grid between them, are moved by
plotly's own time slider, play / pause buttons and animation. The page's script (``replay.js``)
passes each frame shown on to the other two figures: the table gets the traces that change at that
instant, the step-by-action slider the last step at or before it; moving that slider, or clicking a
timeline bar, shows the frame of that set-down. So both sliders, the clocks and the cursor always
show one instant. Actions that end at one instant share a step, so every step shows another instant.

Why this way (measured in headless Chromium with ``benchmarks/replay.py`` and CPU profiles of
slider clicks, 2 cores at load 2 to 6). Every plotly call on a figure first re-derives the defaults
of everything in it (each trace, each slider step) and re-computes every trace, then re-plots the
traces it names; a frame without plotly's full redraw is its fastest update. ``Plotly.restyle``
re-plots the whole figure (50-90 ms a call for the table), a frame with a full redraw takes 400-800
ms, scattergl traces are not animatable (their frames would need that redraw), and moving a slider
with ``Plotly.relayout`` takes 80 ms. So a slider follows the clock through frames of its own
figure, which plotly's sliders track at no cost: the step-by-action slider, which must stop at the
last set-down before the clock, has a figure of its own with one empty frame per step. A table
trace is sent only when it differs from the one shown. What a click still costs is mostly the
table's: re-plotting the numbered discs (plotly re-renders every number of a trace it re-plots,
about 16 ms of the side-by-side page's median at load 3) and the browser's re-layout of those
numbers; the timeline and both sliders alone answer a side-by-side click in 24 ms (median, load 6).
Plotly re-plots only the traces a frame names and drops from an axes pair the traces of a kind it
names none of: each table update names every plan's clock, each timeline frame its bars.

Disc sizes are in screen pixels (plotly markers), so the table's axes are drawn at a fixed scale
(:data:`TABLE_PX` wide, no zoom) and every disc is exactly its radius on the table.

:func:`replay_page` wraps the figure, the side panel (the rows' metrics and certificate, the
dependency graph) and the plotly bundle into one self-contained HTML page.

Example
-------
>>> from cdar.catalog import load_instance_file
>>> from cdar.planners.mchs import MchsPlanner
>>> from cdar.viz.motion import motion_from_timeline
>>> inst = load_instance_file("fig2_left")
>>> fig = replay_figure([motion_from_timeline(inst, MchsPlanner(time_limit=10).solve(inst).plan)])
>>> [t["name"] for t in fig["table"]["data"]][2:4], len(fig["timeline"]["frames"]) > 10
(['discs', 'arm 0'], True)
"""

from __future__ import annotations

import base64
import bisect
import gzip
import html
import json
import math
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from cdar.dependency import cyclic_components, dependency_graph
from cdar.errors import MissingExtraError
from cdar.executors.geometry import capsule_outline
from cdar.model import Instance
from cdar.viz.figures import (
    ARM_COLORS,
    GOAL_COLOR,
    HELD_COLOR,
    KIND_COLORS,
    KIND_LABELS,
    START_COLOR,
    YIELD_COLOR,
    action_kind,
)
from cdar.viz.motion import Motion

#: Width in screen pixels of one table view (one plan), and of each of two side by side.
TABLE_PX = 640
PAIR_TABLE_PX = 520
#: Screen pixels of one timeline row.
ROW_PX = 34
#: Frames on the even grid between the event frames (the slider's resolution when nothing happens).
GRID_FRAMES = 200
#: Milliseconds per frame when playing.
PLAY_MS = 40
#: Decimals kept in the page: 0.1 mm for positions, 1 ms for times.
POS_DECIMALS, TIME_DECIMALS = 4, 3

#: Disc colours by state, in the order of the disc codes of :func:`_disc_codes`.
DISC_COLORS = (START_COLOR, HELD_COLOR, KIND_COLORS["buffer"], "#c8640a")
DISC_STATES = ("on the table", "held by an arm", "in a buffer", "at its goal")
DISC_OUTLINES = ("#333333", "#333333", "#5c2d6e", "#333333")
#: Screen pixels of the outline of a disc in a buffer (others: 0.8).
BUFFER_OUTLINE = 3.5
TABLE_FILL = "#f7f4ee"
#: Points of each half-circle of an arm's capsule outline.
CAPSULE_POINTS = 6


@dataclass(frozen=True)
class _Panel:
    """Where one plan is drawn: its axes' names and its row numbers on the timeline."""

    motion: Motion
    label: str  # "" for a single plan, "A" / "B" side by side
    xaxis: str
    yaxis: str
    rows: tuple[int, int]

    def name(self, what: str) -> str:
        return f"{what} {self.label}".strip()


def _r(values: Any, decimals: int = POS_DECIMALS) -> Any:
    """``values`` (a number or nested sequence) as plain, rounded Python floats for the page."""
    return np.round(np.asarray(values, dtype=float), decimals).tolist()


def _time_name(t: float) -> str:
    return f"{t:.{TIME_DECIMALS}f}"


def frame_times(motions: Sequence[Motion], grid: int = GRID_FRAMES) -> list[float]:
    """The instants of the frames: every event of every motion, and an even grid from 0 to the last end.

    Times closer than 1 ms are one frame (the page's clock resolution).

    >>> from types import SimpleNamespace
    >>> m = SimpleNamespace(end_time=2.0, event_times=lambda: [0.0, 0.5, 1.0004, 2.0])
    >>> frame_times([m], grid=3)
    [0.0, 0.5, 1.0, 2.0]
    """
    end = max(m.end_time for m in motions)
    times = [round(float(t), TIME_DECIMALS) for m in motions for t in m.event_times()]
    times += [round(float(t), TIME_DECIMALS) for t in np.linspace(0.0, end, max(2, grid))]
    return sorted(set(times))


def _disc_codes(motion: Motion, t: float, positions: np.ndarray) -> list[int]:
    """Each disc's state at ``t`` as an index of :data:`DISC_COLORS` (start, held, buffer, goal)."""
    inst = motion.instance
    codes = []
    for i in range(inst.n):
        if motion.holder(i, t) is not None:
            codes.append(1)
        elif np.hypot(*(positions[i] - inst.goal[i])) <= inst.tol:
            codes.append(3)
        elif np.hypot(*(positions[i] - inst.start[i])) <= inst.tol:
            codes.append(0)
        else:
            codes.append(2)
    return codes


def _table_ranges(motion: Motion) -> tuple[list[float], list[float]]:
    inst = motion.instance
    mx = max(-min(b[0] for b in motion.bases), max(b[0] for b in motion.bases) - inst.width, 0.0)
    mx += motion.arm_radius + 0.02
    my = 0.05 * inst.height
    return [-mx, inst.width + mx], [-my, inst.height + my]


def _static_shapes(panel: _Panel) -> list[dict]:
    """The table and both reach strips (tinted, with their bounds dashed) as layout shapes."""
    inst = panel.motion.instance
    ref = {"xref": panel.xaxis.replace("axis", ""), "yref": panel.yaxis.replace("axis", ""), "layer": "below"}
    shapes = [dict(type="rect", x0=0, y0=0, x1=inst.width, y1=inst.height, fillcolor=TABLE_FILL, **ref)]
    shapes[0]["line"] = {"color": "#555555", "width": 1.2}
    for k in (0, 1):
        a, b = inst.reach[k]
        shapes.append(dict(type="rect", x0=a, x1=b, y0=0, y1=inst.height, fillcolor=ARM_COLORS[k], opacity=0.06, **ref))
        shapes[-1]["line"] = {"width": 0}
        bound = b if k == 0 else a  # the strip's inner edge: the other arm's side
        line = {"color": ARM_COLORS[k], "dash": "dash", "width": 1.4}
        shapes.append(dict(type="line", x0=bound, x1=bound, y0=0, y1=inst.height, line=line, **ref))
    return shapes


def _panel_traces(panel: _Panel, ppm: float, t: float) -> tuple[list[dict], list[dict]]:
    """The table view's traces: (static ones, changing ones at time ``t``)."""
    m, inst = panel.motion, panel.motion.instance
    d = 2 * inst.radius * ppm
    ax = {"xaxis": panel.xaxis.replace("axis", ""), "yaxis": panel.yaxis.replace("axis", ""), "showlegend": False}
    labels = [str(i) for i in range(inst.n)]
    start, goal = np.asarray(inst.start), np.asarray(inst.goal)
    # Start poses as rings, goals as translucent numbered discs: where each object begins and must end.
    static = [
        dict(
            type="scatter",
            name=panel.name(what),
            x=_r(poses[:, 0]),
            y=_r(poses[:, 1]),
            text=labels,
            hovertemplate=f"{what[:-1]} of %{{text}}<extra></extra>",
            **style,
            **ax,
        )
        for what, poses, style in (
            (
                "starts",
                start,
                {"mode": "markers", "marker": {"size": d, "color": "rgba(0,0,0,0)", "line": {"color": START_COLOR}}},
            ),
            (
                "goals",
                goal,
                {
                    "mode": "markers+text",
                    "textfont": {"color": "#7a3e00", "size": max(7.0, min(11.0, 0.45 * d))},
                    "marker": {"size": d, "color": GOAL_COLOR + "44", "line": {"color": "#b35c00"}},
                },
            ),
        )
    ]
    for trace in static:
        trace["marker"]["line"]["width"] = 1.2
    dynamic = [
        dict(
            type="scatter",
            name=panel.name("discs"),
            mode="markers+text",
            text=labels,
            textfont={"color": "white", "size": max(7.0, min(12.0, 0.5 * d))},
            marker={
                "size": d,
                "cmin": 0,
                "cmax": len(DISC_COLORS) - 1,
                "colorscale": [[j / (len(DISC_COLORS) - 1), c] for j, c in enumerate(DISC_COLORS)],
                "line": {
                    "cmin": 0,
                    "cmax": len(DISC_COLORS) - 1,
                    "colorscale": [[j / (len(DISC_COLORS) - 1), c] for j, c in enumerate(DISC_OUTLINES)],
                },
            },
            hovertemplate="object %{text}<extra></extra>",
            **ax,
        ),
        *(
            dict(
                type="scatter",
                name=panel.name(f"arm {k}"),
                mode="lines",
                fill="toself",
                line={"color": ARM_COLORS[k], "width": 1.2},
                opacity=0.6,
                hoverinfo="skip",
                **ax,
            )
            for k in (0, 1)
        ),
        dict(
            type="scatter",
            name=panel.name("yielding"),
            mode="text",
            x=[m.bases[0][0], m.bases[1][0]],
            y=[inst.height * 0.99] * 2,
            textposition="bottom center",
            textfont={"color": "#7a5c00", "size": 11},
            hoverinfo="skip",
            **ax,
        ),
        dict(
            type="scatter",
            name=panel.name("clock"),
            mode="text",
            x=[0.0],
            y=[inst.height * 1.035],
            textposition="middle right",
            textfont={"size": 13, "color": "#222222"},
            hoverinfo="skip",
            **ax,
        ),
    ]
    for trace, update in zip(dynamic, _panel_state(panel, ppm, t)):
        _merge(trace, update)
    return static, dynamic


def _merge(target: dict, update: Mapping[str, Any]) -> None:
    """Merge ``update`` into ``target`` key by key, nested dicts too (as plotly merges a frame into a trace).

    >>> trace = {"marker": {"size": 9, "line": {"width": 1}}}
    >>> _merge(trace, {"marker": {"line": {"color": "red"}}})
    >>> trace
    {'marker': {'size': 9, 'line': {'width': 1, 'color': 'red'}}}
    """
    for key, value in update.items():
        if isinstance(value, Mapping) and isinstance(target.get(key), dict):
            _merge(target[key], value)
        else:
            target[key] = value


def _panel_state(panel: _Panel, ppm: float, t: float) -> list[dict]:
    """The changing attributes of the table view's dynamic traces at ``t`` (same order as they are made)."""
    m = panel.motion
    pos = m.object_positions(t)
    codes = _disc_codes(m, t, pos)
    # A disc in a buffer gets a thick outline: occupied buffers stand out while they are occupied.
    widths = [BUFFER_OUTLINE if c == 2 else 0.8 for c in codes]
    out = [
        {"x": _r(pos[:, 0]), "y": _r(pos[:, 1]), "marker": {"color": codes, "line": {"color": codes, "width": widths}}}
    ]
    flags = []
    for k in (0, 1):
        outline = capsule_outline(m.bases[k], m.arm_position(k, t), m.arm_radius, n=CAPSULE_POINTS)
        yielding = m.yielding(k, t)
        flags.append("yielding" if yielding else "")
        color = YIELD_COLOR if yielding else ARM_COLORS[k]
        out.append({"x": _r(outline[:, 0]), "y": _r(outline[:, 1]), "fillcolor": color, "line": {"color": color}})
    out.append({"text": flags})
    label = f"{panel.label}: " if panel.label else ""
    out.append({"text": [f"{label}t = {t:.2f} s of {m.end_time:.1f} s ({m.source})"]})
    return out


def _timeline_traces(panels: Sequence[_Panel], frame_of: Mapping[float, str]) -> tuple[list[dict], dict]:
    """The timeline's bars (one trace per kind of action), yield marks, and the cursor trace."""
    traces: list[dict] = []
    by_kind: dict[str, dict[str, list]] = {}
    for p in panels:
        inst, plan = p.motion.instance, p.motion.plan
        for bar in p.motion.bars:
            a = plan.actions[bar.action]
            kind = action_kind(inst, a)
            dest = "goal" if kind == "goal" else ("a buffer" if kind == "buffer" else "handoff")
            b = by_kind.setdefault(kind, {"x": [], "y": [], "base": [], "customdata": [], "hovertext": []})
            b["x"].append(round(bar.t1 - bar.t0, TIME_DECIMALS))
            b["base"].append(round(bar.t0, TIME_DECIMALS))
            b["y"].append(p.rows[bar.arm])
            b["customdata"].append([frame_of[round(a.end, TIME_DECIMALS)], bar.action])
            b["hovertext"].append(
                f"{p.name('action')} {bar.action}: object {a.object} to {dest}, arm {bar.arm}, "
                f"{bar.t0:.1f}-{bar.t1:.1f} s (click: jump to its set-down at {a.end:.1f} s)"
            )
    for kind in ("goal", "buffer", "handoff"):
        if kind in by_kind:
            traces.append(
                dict(
                    type="bar",
                    orientation="h",
                    name=KIND_LABELS[kind],
                    marker={"color": KIND_COLORS[kind], "line": {"color": "#333333", "width": 0.6}},
                    width=0.6,
                    hoverinfo="text",
                    **by_kind[kind],
                )
            )
    ys, xs = [], []
    for p in panels:
        for k in (0, 1):
            for t0, t1 in p.motion.yields[k]:
                xs += [round(t0, TIME_DECIMALS), round(t1, TIME_DECIMALS), None]
                ys += [p.rows[k] - 0.38] * 2 + [None]
    if xs:
        traces.append(
            dict(
                type="scatter",
                mode="lines",
                name="yielding",
                x=xs,
                y=ys,
                line={"color": YIELD_COLOR, "width": 5},
                hoverinfo="skip",
            )
        )
    top = max(r for p in panels for r in p.rows)
    cursor = dict(
        type="scatter",
        mode="lines",
        name="now",
        x=[0.0, 0.0],
        y=[-0.6, top + 0.6],
        line={"color": "#222222", "width": 1.5},
        showlegend=False,
        hoverinfo="skip",
    )
    return traces, cursor


def _deduplicated(updates: Sequence[Sequence[dict]]) -> tuple[list[list[dict]], list[list[int]]]:
    """Per trace, its distinct updates; per frame, the index of each trace's update among them.

    >>> _deduplicated([[{"x": 1}, {"t": "a"}], [{"x": 2}, {"t": "a"}], [{"x": 1}, {"t": "a"}]])
    ([[{'x': 1}, {'x': 2}], [{'t': 'a'}]], [[0, 0], [1, 0], [0, 0]])
    """
    states: list[list[dict]] = [[] for _ in updates[0]] if updates else []
    seen: list[dict[str, int]] = [{} for _ in states]
    frames = []
    for frame in updates:
        row = []
        for j, update in enumerate(frame):
            key = json.dumps(update, sort_keys=True)
            if key not in seen[j]:
                seen[j][key] = len(states[j])
                states[j].append(update)
            row.append(seen[j][key])
        frames.append(row)
    return states, frames


def _action_steps(panels: Sequence[_Panel]) -> list[tuple[float, str]]:
    """The step-by-action slider's steps: the start, then each instant where an action ends, in time order.

    Actions that end at one instant (side by side, often one of each plan) share a step, so every
    step shows another frame. Each step is (time, label).
    """
    ends: dict[float, list[str]] = {}
    for p in panels:
        inst = p.motion.instance
        for i, a in enumerate(p.motion.plan.actions):
            kind = action_kind(inst, a)
            dest = {"goal": "its goal", "buffer": "a buffer"}.get(kind, "a handoff")
            ends.setdefault(round(a.end, TIME_DECIMALS), []).append(
                f"{p.name('action')} {i} (object {a.object} to {dest})"
            )
    steps = [(0.0, "nothing: the start (t = 0 s)")]
    steps += [(t, f"{' and '.join(what)}, set down at {t:.1f} s") for t, what in sorted(ends.items()) if t > 0]
    return steps


def replay_figure(motions: Sequence[Motion], labels: Sequence[str] = ("A", "B")) -> dict[str, Any]:
    """The replay of one motion, or of two side by side on one clock, as three plotly figure dicts.

    ``table``: the table views (one per plan), with ``dynamic`` (the indices of their changing
    traces), ``clocks`` (those of the clocks), ``states`` (per changing trace, its distinct updates)
    and ``frame_states`` (per frame of the timeline, which of them it shows). ``timeline``: the
    per-arm timeline with the time slider, play / pause, and one plotly frame per instant (the
    cursor). ``steps``: the step-by-action slider, with one frame per step and ``frame_steps`` (per
    frame of the timeline, the step it is at or after).
    Two motions must be of one instance (the caller checks). Traces are named (``discs``, ``arm 0``,
    ``now``..., with `` A`` / `` B`` side by side) so the page and its tests can find them.
    """
    if len(motions) not in (1, 2):
        raise ValueError(f"a replay shows one or two plans, not {len(motions)}")
    pair = len(motions) == 2
    width_px = PAIR_TABLE_PX if pair else TABLE_PX
    gap_px, margin = 30, {"l": 50, "r": 20}
    xr, yr = _table_ranges(motions[0])
    ppm = width_px / (xr[1] - xr[0])
    table_h = ppm * (yr[1] - yr[0])
    rows = 2 * len(motions)
    timeline_h = ROW_PX * rows + 30
    plot_w = len(motions) * width_px + (gap_px if pair else 0)
    width = plot_w + margin["l"] + margin["r"]
    fixed = {"width": width, "autosize": False, "plot_bgcolor": "white", "dragmode": False}

    panels = []
    for j, m in enumerate(motions):
        label = labels[j] if pair else ""
        xa, ya = ("xaxis", "yaxis") if j == 0 else ("xaxis2", "yaxis2")
        panels.append(_Panel(m, label, xa, ya, (rows - 1 - 2 * j, rows - 2 - 2 * j)))
    times = frame_times(motions)
    frame_of = {t: _time_name(t) for t in times}

    # The table views: their static traces, then their changing ones, whose updates the page sends itself.
    table: dict[str, Any] = {
        "layout": {**fixed, "height": round(table_h) + 55, "margin": {**margin, "t": 30, "b": 25}, "shapes": []},
        "data": [],
        "dynamic": [],
    }
    table["layout"]["showlegend"] = False
    for j, p in enumerate(panels):
        x0 = j * (width_px + gap_px) / plot_w
        axis = {"range": xr, "fixedrange": True, "zeroline": False, "showgrid": False, "tickfont": {"size": 9}}
        table["layout"][p.xaxis] = {
            **axis,
            "domain": [x0, x0 + width_px / plot_w],
            "anchor": p.yaxis.replace("axis", ""),
        }
        table["layout"][p.yaxis] = {**axis, "range": yr, "domain": [0.0, 1.0], "anchor": p.xaxis.replace("axis", "")}
        table["layout"]["shapes"] += _static_shapes(p)
        static, dynamic = _panel_traces(p, ppm, 0.0)
        table["data"] += static
        table["dynamic"] += list(range(len(table["data"]), len(table["data"]) + len(dynamic)))
        table["data"] += dynamic
    table["clocks"] = [j for j, t in enumerate(table["data"]) if t["name"].startswith("clock")]
    table["states"], table["frame_states"] = _deduplicated(
        [[u for p in panels for u in _panel_state(p, ppm, t)] for t in times]
    )

    # The timeline, the time slider and play / pause: plotly's own frames, one per instant.
    end = max(m.end_time for m in motions)
    row_names = [""] * rows
    for p in panels:
        for k in (0, 1):
            row_names[p.rows[k]] = p.name(f"arm {k}")
    below = 120  # pixels under the timeline's axes: its ticks and title, then the time slider and the buttons
    plot_h = timeline_h + below
    bars, cursor = _timeline_traces(panels, frame_of)
    timeline_layout = {
        **fixed,
        "height": plot_h + 40,
        "margin": {**margin, "t": 30, "b": 10},
        "hovermode": "closest",
        "barmode": "overlay",
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom"},
        "xaxis": {
            "domain": [0, 1],
            "range": [0, end * 1.01 if end > 0 else 1],
            "title": {"text": "time (s), click an action to jump to its set-down", "font": {"size": 11}},
            "fixedrange": True,
        },
        "yaxis": {
            "domain": [below / plot_h, 1.0],
            "range": [-0.6, rows - 0.4],
            "tickvals": list(range(rows)),
            "ticktext": row_names,
            "fixedrange": True,
        },
        "sliders": [_time_slider(times, frame_of, (below - 60) / plot_h)],
        "updatemenus": [_play_buttons((below - 60) / plot_h)],
    }
    # A frame names the bars too, with nothing to change: plotly re-plots only the traces a frame names
    # and drops from their axes the traces of another kind (bars) that it is not given.
    bar_idx = [j for j, t in enumerate(bars) if t["type"] == "bar"]
    timeline = {
        "data": bars + [cursor],
        "layout": timeline_layout,
        "frames": [
            {"name": frame_of[t], "data": [{"x": [t, t]}] + [{}] * len(bar_idx), "traces": [len(bars)] + bar_idx}
            for t in times
        ],
    }

    # Step by action: a slider that follows the clock (the page moves it through its empty frames).
    steps = _action_steps(panels)
    step_times = [t for t, _ in steps]
    slider = _action_slider(steps, frame_of)
    steps_fig = {
        "data": [],
        "layout": {
            **fixed,
            "height": 70,
            "margin": {**margin, "t": 0, "b": 0},
            "xaxis": {"visible": False, "fixedrange": True},
            "yaxis": {"visible": False, "fixedrange": True},
            "sliders": [slider],
        },
        "frames": [{"name": str(k), "data": [], "traces": []} for k in range(len(steps))],
        "frame_steps": [bisect.bisect_right(step_times, t) - 1 for t in times],
    }
    return {"table": table, "timeline": timeline, "steps": steps_fig}


def _step(name: str, label: str) -> dict:
    """A slider step that shows frame ``name`` at once.

    Without a redraw: plotly then re-plots only the frame's traces (a full redraw of the figure, its
    sliders' hundreds of steps included, takes several hundred milliseconds for 40 objects).
    """
    opts = {"mode": "immediate", "frame": {"duration": 0, "redraw": False}, "transition": {"duration": 0}}
    return {"method": "animate", "label": label, "args": [[name], opts]}


def _time_slider(times: Sequence[float], frame_of: Mapping[float, str], y: float) -> dict:
    return {
        "name": "time",
        "steps": [{**_step(frame_of[t], f"{t:.2f}"), "value": frame_of[t]} for t in times],
        "active": 0,
        "x": 0.24,
        "len": 0.76,
        "y": y,
        "yanchor": "top",
        "pad": {"t": 0, "b": 0},
        "ticklen": 0,
        "minorticklen": 0,
        "font": {"color": "rgba(0,0,0,0)"},  # one label per frame would overlap: the current value says the time
        "currentvalue": {"prefix": "time: ", "suffix": " s", "font": {"size": 12, "color": "#222"}, "xanchor": "left"},
    }


def _action_slider(steps: Sequence[tuple[float, str]], frame_of: Mapping[float, str]) -> dict:
    """Step by action: one step per instant where actions end, its ``value`` the timeline frame it shows.

    A step names its own (empty) frame, so that showing that frame moves the slider there; it
    does not execute it: the page moves the clock to the step's ``value`` instead.
    """
    return {
        "name": "action",
        "steps": [
            {**_step(str(k), label), "value": frame_of[t], "execute": False} for k, (t, label) in enumerate(steps)
        ],
        "active": 0,
        "x": 0.0,
        "len": 1.0,
        "y": 1.0,
        "yanchor": "top",
        "pad": {"t": 0, "b": 0},
        "ticklen": 4,
        "minorticklen": 0,
        "font": {"color": "rgba(0,0,0,0)"},
        "currentvalue": {"prefix": "step by action: after ", "font": {"size": 12, "color": "#222"}, "xanchor": "left"},
    }


def _play_buttons(y: float) -> dict:
    play = {"frame": {"duration": PLAY_MS, "redraw": False}, "fromcurrent": True, "transition": {"duration": 0}}
    pause = {"mode": "immediate", "frame": {"duration": 0, "redraw": False}, "transition": {"duration": 0}}
    return {
        "type": "buttons",
        "direction": "left",
        "showactive": False,
        "x": 0.0,
        "y": y,
        "xanchor": "left",
        "yanchor": "top",
        "pad": {"t": 18},
        "buttons": [
            {"label": "▶ play", "method": "animate", "args": [None, play]},
            {"label": "❚❚ pause", "method": "animate", "args": [[None], pause]},
        ],
    }


def dependency_figure(instance: Instance) -> dict[str, Any]:
    """The dependency graph on the table as a small plotly figure: arc ``i -> j`` when goal ``i`` overlaps start ``j``.

    Nodes sit at the starts; nodes and arcs inside a cycle are red.

    >>> from cdar.catalog import load_instance_file
    >>> fig = dependency_figure(load_instance_file("fig2_left"))
    >>> fig["data"][0]["name"], len(fig["layout"]["annotations"]) > 0
    ('objects', True)
    """
    graph = dependency_graph(instance)
    cyclic = {i: c for c, comp in enumerate(cyclic_components(graph)) for i in comp}
    start = np.asarray(instance.start, dtype=float)
    arrows = []
    for i, j in graph.edges:
        on_cycle = cyclic.get(i, -1) == cyclic.get(j, -2)
        arrows.append(
            dict(
                x=float(start[j, 0]),
                y=float(start[j, 1]),
                ax=float(start[i, 0]),
                ay=float(start[i, 1]),
                xref="x",
                yref="y",
                axref="x",
                ayref="y",
                showarrow=True,
                arrowhead=3,
                arrowsize=1,
                arrowwidth=1.6 if on_cycle else 0.9,
                arrowcolor="#d62728" if on_cycle else "#777777",
                standoff=6,
                startstandoff=6,
                text="",
            )
        )
    n_cycles = len(cyclic_components(graph))
    title = "monotone (no cycle)" if not n_cycles else f"{n_cycles} cyclic component{'s' * (n_cycles > 1)}"
    W, H = instance.width, instance.height
    width = 320
    height = round(width * (H + 0.1 * H) / (W + 0.1 * W)) + 60
    return {
        "data": [
            dict(
                type="scatter",
                name="objects",
                x=_r(start[:, 0]),
                y=_r(start[:, 1]),
                mode="markers+text",
                text=[str(i) for i in range(instance.n)],
                textfont={"color": "white", "size": 8},
                marker={"size": 13, "color": ["#d62728" if i in cyclic else START_COLOR for i in range(instance.n)]},
                hovertemplate="object %{text}<extra></extra>",
            )
        ],
        "layout": {
            "width": width,
            "height": height,
            "autosize": False,
            "margin": {"l": 10, "r": 10, "t": 40, "b": 10},
            "title": {
                "text": f"dependency graph: {title}<br><sub>arc i → j: goal i overlaps start j</sub>",
                "font": {"size": 12},
            },
            "xaxis": {"range": [-0.05 * W, 1.05 * W], "visible": False, "fixedrange": True},
            "yaxis": {"range": [-0.05 * H, 1.05 * H], "visible": False, "fixedrange": True},
            "annotations": arrows,
            "plot_bgcolor": TABLE_FILL,
            "showlegend": False,
        },
    }


# -- the page ---------------------------------------------------------------------------------------------
#: Rows of the side panel: (label, result column, format); a column the row lacks or that is null is left out.
METRIC_ROWS = (
    ("planner", "planner", "{}"),
    ("status", "status", "{}"),
    ("objects", "n", "{}"),
    ("density D", "density", "{:.2f}"),
    ("overlap rho", "overlap", "{:.2f}"),
    ("seed", "seed", "{}"),
    ("MC makespan (steps)", "mc_makespan", "{}"),
    ("MC lower bound (steps)", "mc_lower_bound", "{}"),
    ("gap (makespan / bound)", "gap", "{:.3f}"),
    ("optimal in its model", "model_optimal", "{}"),
    ("bound factor", "bound_factor", "{:.3f}"),
    ("fall-back used", "fallback_used", "{}"),
    ("FC makespan (s)", "fc_makespan", "{:.1f}"),
    ("FC lower bound (s)", "fc_lower_bound", "{:.1f}"),
    ("actions", "n_actions", "{}"),
    ("buffer moves", "buffer_moves", "{}"),
    ("handoffs", "handoffs", "{}"),
    ("plan time (s)", "plan_time", "{:.3f}"),
    ("search stopped by its budget", "stopped", "{}"),
    ("executor", "executor", "{}"),
    ("execution time (s)", "exec_time", "{:.1f}"),
    ("conflict proportion", "conflict_proportion", "{:.3f}"),
    ("yields", "n_yields", "{}"),
)


def metrics_rows(row: Mapping[str, Any]) -> list[tuple[str, str]]:
    """The side panel's (label, value) pairs of a result row, in :data:`METRIC_ROWS` order, nulls left out.

    >>> metrics_rows({"planner": "mchs", "gap": 13 / 12, "fallback_used": None})
    [('planner', 'mchs'), ('gap (makespan / bound)', '1.083')]
    """
    out = []
    for label, key, fmt in METRIC_ROWS:
        value = row.get(key)
        if value is None or (isinstance(value, float) and math.isnan(value)):
            continue
        if isinstance(value, bool):
            value = "yes" if value else "no"
            fmt = "{}"
        out.append((label, fmt.format(value)))
    return out


def _metrics_table(rows: Sequence[Mapping[str, Any]], heads: Sequence[str]) -> str:
    pairs = [dict(metrics_rows(r)) for r in rows]
    labels = [label for label, key, _ in METRIC_ROWS if any(label in p for p in pairs)]
    head = "".join(f"<th>{html.escape(h)}</th>" for h in heads)
    body = "".join(
        f"<tr><td>{html.escape(label)}</td>"
        + "".join(f"<td>{html.escape(p.get(label, '-'))}</td>" for p in pairs)
        + "</tr>"
        for label in labels
    )
    return f'<table class="metrics"><thead><tr><th></th>{head}</tr></thead><tbody>{body}</tbody></table>'


@lru_cache(maxsize=1)
def plotly_bundle() -> str:
    """The plotly.js bundle that the installed plotly package ships (the version its figures are written for)."""
    try:
        from plotly.offline import get_plotlyjs
    except ModuleNotFoundError as exc:
        raise MissingExtraError(exc.name, "viz") from None
    return get_plotlyjs()


@lru_cache(maxsize=1)
def _bundle_gzip_b64() -> str:
    # gzip shrinks the 4.8 MB bundle to about 1.4 MB (1.9 MB as base64): the page inflates it with the
    # browser's own DecompressionStream, so a replay stays one file well under the size of the bundle.
    return base64.b64encode(gzip.compress(plotly_bundle().encode(), compresslevel=9, mtime=0)).decode()


def _script(name: str) -> str:
    return resources.files("cdar.viz").joinpath(name).read_text()


def _json_script(element_id: str, doc: Any) -> str:
    text = json.dumps(doc, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    return f'<script type="application/json" id="{element_id}">{text}</script>'


PAGE_STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 12px; color: #222; }
h1 { font-size: 17px; margin: 0 0 4px 0; }
p.note { font-size: 12px; color: #555; margin: 2px 0 8px 0; max-width: 1200px; }
main { display: flex; flex-wrap: wrap; gap: 16px; align-items: flex-start; }
aside { font-size: 12px; }
table.metrics { border-collapse: collapse; margin-bottom: 10px; }
table.metrics td, table.metrics th { border-bottom: 1px solid #ddd; padding: 2px 8px; text-align: left; }
.legend span { display: inline-block; width: 11px; height: 11px; border-radius: 50%; margin: 0 4px 0 10px;
  vertical-align: middle; }
"""


def replay_page(
    figure: Mapping[str, Any],
    instance: Instance,
    rows: Sequence[Mapping[str, Any]],
    title: str,
    notes: Sequence[str] = (),
    plotly_src: Optional[str] = None,
) -> str:
    """The whole HTML page of a replay: ``figure``, the side panel (``rows``' metrics, the dependency graph).

    ``plotly_src``: a relative path to a shared ``plotly.min.js`` (a sweep's replays share one);
    None embeds the bundle, compressed, so the page needs nothing else.
    """
    heads = [r.get("label", "") for r in rows] if len(rows) > 1 else [""]
    legend = "".join(f'<span style="background:{c}"></span>{s}' for c, s in zip(DISC_COLORS, DISC_STATES))
    if plotly_src is None:
        bundle = f'<script type="application/octet-stream" id="plotly-gz">{_bundle_gzip_b64()}</script>'
    else:
        bundle = f'<script src="{html.escape(plotly_src)}"></script>'
    note_html = "".join(f'<p class="note">{html.escape(n)}</p>' for n in notes)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>{PAGE_STYLE}</style></head>
<body>
<h1>{html.escape(title)}</h1>
{note_html}
<p class="note legend">discs: {legend}; a disc in a buffer is outlined thick; a yellow arm is yielding.</p>
<main>
<div id="replay"><div id="replay-table"></div><div id="replay-timeline"></div><div id="replay-steps"></div></div>
<aside>{_metrics_table(rows, heads)}<div id="dependency"></div></aside>
</main>
{bundle}
{_json_script("replay-figure", figure)}
{_json_script("dependency-figure", dependency_figure(instance))}
<script>{_script("replay.js")}</script>
</body></html>
"""
