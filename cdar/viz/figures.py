"""Pictures of instances, dependency graphs and plans (matplotlib).

Every function draws on a :class:`matplotlib.figure.Figure` built directly,
never through pyplot, so nothing here touches the global backend or opens a
window; :func:`save_figure` is the one function that writes a file. A drawing
function given ``ax`` draws on it and returns that axis' figure; given none it
makes a figure of its own.

The instance picture follows Fig. 2[Left] of the paper: start discs green,
goal discs orange, arm 0's reach bound a red dashed line and arm 1's a blue
one. Discs carry their object index ``i`` (0-based, as in the files), the
paper's ``O_i`` / ``G_i``.

Example
-------
>>> from cdar.model import Instance, strip_reach
>>> inst = Instance(0.9, 0.6, 0.05, strip_reach(0.9, 0.3),
...                 start=[[0.1, 0.1], [0.8, 0.5]], goal=[[0.8, 0.1], [0.1, 0.5]])
>>> fig = instance_figure(inst)
>>> len(fig.axes)
2
"""

from __future__ import annotations

import io
import math
from itertools import islice
from typing import Optional

import networkx as nx
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Rectangle
from matplotlib.ticker import MaxNLocator

from cdar.dependency import cyclic_components, dependency_graph
from cdar.errors import CdarError
from cdar.formats import PathLike, atomic_write_bytes
from cdar.model import Instance
from cdar.plan import Action, Plan, plan_metrics

__all__ = [
    "draw_arrangement",
    "draw_instance",
    "draw_dependency_graph",
    "instance_figure",
    "action_kind",
    "count_cycles",
    "draw_plan_timeline",
    "save_figure",
]

START_COLOR = "#3a9d3a"
GOAL_COLOR = "#f28e1c"
#: Arm 0 red, arm 1 blue: the colours of the reach lines in the paper's Fig. 2.
ARM_COLORS = ("#d62728", "#1f77b4")
CYCLE_COLOR = "#d62728"
KIND_COLORS = {"goal": "#59a14f", "buffer": "#b07aa1", "handoff": "#edc948"}
KIND_LABELS = {"goal": "direct to goal", "buffer": "to a buffer", "handoff": "handoff"}
INVALID_COLOR = "#d62728"
#: An arm that is giving way to the other, and a disc in an arm's gripper (animations and replays).
YIELD_COLOR = "#f2c70f"
HELD_COLOR = "#9467bd"
BAR_HEIGHT = 0.62

#: Disc styles of :func:`draw_arrangement`: starts solid, goals translucent and outlined.
DISC_STYLES = {
    "start": dict(facecolor=START_COLOR, edgecolor="#1f5f1f", alpha=0.85, linewidth=0.8, zorder=2),
    "goal": dict(facecolor=GOAL_COLOR + "55", edgecolor="#b35c00", linewidth=1.3, zorder=3),
}
LABEL_COLORS = {"start": "white", "goal": "#7a3e00"}

PNG_DPI = 120
#: Cap on the cycles counted for a title: simple cycles can be exponentially many.
MAX_CYCLES_COUNTED = 100
_MIN_FONT, _MAX_FONT = 4.0, 11.0
#: Average glyph width of a digit in DejaVu Sans, as a fraction of the font size.
_GLYPH_WIDTH = 0.64


# -- shared helpers ----------------------------------------------------------
def _root_figure(ax: Axes) -> Figure:
    # ``ax.figure`` may be a SubFigure; its ``.figure`` is the root (and a Figure's is itself).
    return ax.figure.figure


def _points_per_unit(ax: Axes, xspan: float, yspan: float) -> float:
    """Typographic points per data unit of an equal-aspect axis showing ``xspan x yspan``.

    Read from the axis box before layout; constrained layout only shrinks it,
    so fonts sized from this estimate are scaled down by the caller's margin.
    """
    box = ax.bbox
    dpi = ax.figure.dpi
    return 72.0 * min(box.width / dpi / xspan, box.height / dpi / yspan)


def _fit_font(width_pts: float, text: str, cap: float = _MAX_FONT) -> float:
    """Largest font size (capped) at which ``text`` fits in ``width_pts`` points."""
    return min(cap, width_pts / (_GLYPH_WIDTH * max(1, len(text)) + 0.3))


def _new_axes(figsize: tuple[float, float]) -> Axes:
    fig = Figure(figsize=figsize, layout="constrained")
    return fig.add_subplot()


def _table_figsize(instance: Instance, width: float = 6.4) -> tuple[float, float]:
    # The axis shows the table plus the margins of _table_axes (1.18 W x 1.08 H) across the
    # width less ~0.6 in of tick labels; 1.6 in more hold a two-line title and the legend.
    aspect = instance.height / instance.width if instance.width > 0 else 1.0
    return width, float(np.clip((width - 0.6) * aspect * 1.08 / 1.18 + 1.6, 3.0, 12.0))


def _table_axes(instance: Instance, ax: Axes, table: bool = True) -> float:
    """Fix limits and aspect to the table, draw it (if ``table``); return points per data unit."""
    W, H = instance.width, instance.height
    if table:
        ax.add_patch(
            Rectangle((0, 0), W, H, facecolor="#f7f4ee", edgecolor="#555555", linewidth=1.2, zorder=0, gid="table")
        )
    else:
        ax.set_xticks([])
        ax.set_yticks([])
    # Margins leave room for the arm bases beside the left and right edges.
    mx, my = 0.09 * W, 0.04 * H
    ax.set_xlim(-mx, W + mx)
    ax.set_ylim(-my, H + my)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=7)
    return _points_per_unit(ax, W + 2 * mx, H + 2 * my)


def _disc_font(instance: Instance, ppu: float, text: str) -> float:
    # 0.8 of the diameter wide, 0.8 of the radius tall (so a label fits in half a disc when
    # shifted by _label_shifts); 0.85: margin for constrained layout shrinking the axis later.
    r_pts = instance.radius * ppu * 0.85
    return max(_MIN_FONT, _fit_font(1.6 * r_pts, text, min(_MAX_FONT, 0.8 * r_pts)))


def _label_shifts(instance: Instance) -> tuple[np.ndarray, np.ndarray]:
    """Label offsets ``(n, 2)`` for the start and the goal discs that keep their labels apart.

    Where a start disc and another object's goal disc nearly coincide (centres
    closer than ``1.2 r``, about the width of a two-digit label, as in a swap)
    both labels move ``0.45 r`` away from each other along the line of centres
    (start up, goal down when the centres coincide); elsewhere labels stay centred.
    """
    s, g, r = instance.start, instance.goal, instance.radius
    diff = s[:, None, :] - g[None, :, :]
    dist = np.hypot(diff[..., 0], diff[..., 1])
    close = dist < 1.2 * r
    # An object at its own goal shows the same label twice: leave those centred.
    np.fill_diagonal(close, False)
    safe = np.where(dist > 1e-3 * r, dist, np.inf)[..., None]
    away = np.where(dist[..., None] > 1e-3 * r, diff / safe, np.array([0.0, 1.0]))
    away = away * close[..., None]
    return 0.45 * r * _unit(away.sum(axis=1)), -0.45 * r * _unit(away.sum(axis=0))


def _unit(v: np.ndarray) -> np.ndarray:
    """Rows of ``v`` scaled to length 1 (zero rows stay zero)."""
    norm = np.hypot(v[:, 0], v[:, 1])[:, None]
    return np.divide(v, norm, out=np.zeros_like(v), where=norm > 0)


# -- instance ----------------------------------------------------------------
def draw_arrangement(
    instance: Instance,
    positions: np.ndarray,
    ax: Axes,
    kind: str = "start",
    labels: bool = True,
    fontsize: Optional[float] = None,
    label_offsets: Optional[np.ndarray] = None,
) -> list[Circle]:
    """Draw one disc of ``instance.radius`` per row of ``positions`` on ``ax``.

    ``kind`` picks the style (``"start"`` or ``"goal"``, see ``DISC_STYLES``);
    disc ``i`` gets ``gid = f"{kind}-{i}"`` and, with ``labels``, the text ``i``,
    moved by ``label_offsets[i]`` (data units) if given. Returns the circles, in
    object order.

    >>> from cdar.model import Instance
    >>> inst = Instance(1.0, 1.0, 0.1, ((0, 1), (0, 1)), [[0.2, 0.2]], [[0.8, 0.8]])
    >>> ax = Figure().add_subplot()
    >>> [c.get_gid() for c in draw_arrangement(inst, inst.goal, ax, "goal")]
    ['goal-0']
    """
    if kind not in DISC_STYLES:
        raise CdarError(f"unknown disc style {kind!r}: expected one of {sorted(DISC_STYLES)}")
    pts = np.asarray(positions, dtype=float).reshape(-1, 2)
    shift = np.zeros_like(pts) if label_offsets is None else np.asarray(label_offsets, dtype=float).reshape(-1, 2)
    circles = []
    for i, (x, y) in enumerate(pts):
        circle = Circle((x, y), instance.radius, gid=f"{kind}-{i}", **DISC_STYLES[kind])
        ax.add_patch(circle)
        circles.append(circle)
        if labels:
            size = fontsize if fontsize is not None else 8.0
            ax.text(
                x + shift[i, 0],
                y + shift[i, 1],
                str(i),
                ha="center",
                va="center",
                fontsize=size,
                color=LABEL_COLORS[kind],
                zorder=4,
                clip_on=True,
            )
    return circles


def _draw_reach(instance: Instance, ax: Axes) -> None:
    """The two reach bounds (as Fig. 2), the shared strip shaded, the arm bases."""
    W, H = instance.width, instance.height
    (_, b0), (a1, _) = instance.reach
    if a1 < b0:
        ax.add_patch(
            Rectangle(
                (max(a1, 0.0), 0),
                min(b0, W) - max(a1, 0.0),
                H,
                facecolor="#999999",
                alpha=0.12,
                linewidth=0,
                zorder=1,
                gid="shared-strip",
            )
        )
    for arm, x in ((0, b0), (1, a1)):
        ax.add_line(
            Line2D([x, x], [0, H], color=ARM_COLORS[arm], linestyle="--", linewidth=1.6, zorder=5, gid=f"reach-{arm}")
        )
    for arm, x in ((0, -0.045 * W), (1, 1.045 * W)):
        ax.plot(
            [x], [H / 2], marker="s", markersize=11, color=ARM_COLORS[arm], clip_on=False, zorder=5, gid=f"base-{arm}"
        )
        ax.text(
            x,
            H / 2 - 0.06 * H,
            f"arm {arm}",
            ha="center",
            va="top",
            fontsize=7,
            color=ARM_COLORS[arm],
            rotation=90,
            clip_on=False,
        )


def _instance_title(instance: Instance) -> str:
    parts = [f"n = {instance.n}"]
    density = instance.meta.get("density")
    if isinstance(density, (int, float)):
        parts.append(f"D = {density:g}")
    parts.append(f"ρ = {instance.overlap:.3g}")
    return ", ".join(parts)


def _instance_legend(ax: Axes) -> None:
    handles = [
        Line2D(
            [],
            [],
            marker="o",
            linestyle="",
            markersize=9,
            markerfacecolor=START_COLOR,
            markeredgecolor="#1f5f1f",
            label="start $O_i$",
        ),
        Line2D(
            [],
            [],
            marker="o",
            linestyle="",
            markersize=9,
            markerfacecolor=GOAL_COLOR + "55",
            markeredgecolor="#b35c00",
            label="goal $G_i$",
        ),
        Line2D([], [], color=ARM_COLORS[0], linestyle="--", label="arm 0 reach bound"),
        Line2D([], [], color=ARM_COLORS[1], linestyle="--", label="arm 1 reach bound"),
        Line2D([], [], marker="s", linestyle="", color=ARM_COLORS[0], label="arm 0 base"),
        Line2D([], [], marker="s", linestyle="", color=ARM_COLORS[1], label="arm 1 base"),
    ]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.06), ncol=3, fontsize=7.5, frameon=False)


def draw_instance(instance: Instance, ax: Optional[Axes] = None, labels: bool = True) -> Figure:
    """Top view of ``instance``: table, start and goal discs, reach bounds, arm bases.

    Start discs are green, goal discs translucent orange; arm 0's right reach
    bound ``x = reach[0][1]`` is red dashed, arm 1's left bound
    ``x = reach[1][0]`` blue dashed, as in the paper's Fig. 2. Label font sizes
    follow the disc radius so 60 objects stay legible.

    >>> from cdar.model import Instance
    >>> inst = Instance(1.0, 1.0, 0.1, ((0, 0.6), (0.4, 1)), [[0.2, 0.2]], [[0.8, 0.8]])
    >>> fig = draw_instance(inst)
    >>> sum(isinstance(p, Circle) for p in fig.axes[0].patches)
    2
    """
    ax = ax if ax is not None else _new_axes(_table_figsize(instance))
    ppu = _table_axes(instance, ax)
    font = _disc_font(instance, ppu, str(max(instance.n - 1, 0)))
    start_shift, goal_shift = _label_shifts(instance)
    draw_arrangement(instance, instance.start, ax, "start", labels, font, start_shift)
    draw_arrangement(instance, instance.goal, ax, "goal", labels, font, goal_shift)
    _draw_reach(instance, ax)
    _instance_legend(ax)
    ax.set_title(_instance_title(instance), fontsize=10)
    return _root_figure(ax)


# -- dependency graph ------------------------------------------------------
def count_cycles(graph: nx.DiGraph, cap: int = MAX_CYCLES_COUNTED) -> int:
    """Number of simple cycles of ``graph``, counting at most ``cap``.

    >>> count_cycles(nx.DiGraph([(0, 1), (1, 0), (1, 2), (2, 1)]))
    2
    """
    return sum(1 for _ in islice(nx.simple_cycles(graph), cap))


def _graph_positions(instance: Instance, graph: nx.DiGraph, layout: str) -> dict[int, np.ndarray]:
    if layout == "start":
        return {i: instance.start[i] for i in graph.nodes}
    if layout == "spring":
        # Seeded so the same instance always gives the same picture; k twice networkx's default
        # spacing so components do not collapse; stretched onto the table box, less a margin.
        k = 2.0 / math.sqrt(max(graph.number_of_nodes(), 1))
        layout_pos = nx.spring_layout(graph, k=k, seed=0)
        if len(layout_pos) < 2:
            return {i: np.array([instance.width / 2, instance.height / 2]) for i in layout_pos}
        xy = np.array([layout_pos[i] for i in graph.nodes])
        lo, span = xy.min(axis=0), np.maximum(np.ptp(xy, axis=0), 1e-12)
        box = np.array([instance.width, instance.height])
        xy = box * (0.06 + 0.88 * (xy - lo) / span)
        return dict(zip(graph.nodes, xy))
    raise CdarError(f"unknown graph layout {layout!r}: expected 'start' or 'spring'")


def _count(k: int, noun: str, capped: bool = False) -> str:
    """``"1 arc"``, ``"2 arcs"``, ``"100+ cycles"``."""
    return f"{k}{'+' * capped} {noun}{'s' * (k != 1 or capped)}"


def _graph_title(graph: nx.DiGraph, cyclic: list[list[int]]) -> str:
    arcs = _count(graph.number_of_edges(), "arc")
    if not cyclic:
        return f"dependency graph: monotone (acyclic), {arcs}"
    cycles = count_cycles(graph)
    return (
        f"dependency graph: non-monotone, {arcs}\n{_count(len(cyclic), 'cyclic component')}, "
        f"{_count(cycles, 'cycle', capped=cycles >= MAX_CYCLES_COUNTED)}"
    )


def draw_dependency_graph(instance: Instance, ax: Optional[Axes] = None, layout: str = "start") -> Figure:
    """The dependency graph (:func:`cdar.dependency.dependency_graph`) of ``instance``.

    Nodes sit at the start positions on the table (``layout="start"``) or
    on a seeded spring layout without the table (``"spring"``); an arc
    ``i -> j`` means goal ``i`` overlaps start ``j``. Nodes and arcs inside
    cyclic components are red; the title says whether the instance is
    monotone and how many cycles it has (counted up to ``MAX_CYCLES_COUNTED``).

    >>> from cdar.model import Instance
    >>> inst = Instance(1.0, 1.0, 0.1, ((0, 1), (0, 1)), [[0.2, 0.5], [0.5, 0.5]], [[0.5, 0.5], [0.2, 0.5]])
    >>> draw_dependency_graph(inst).axes[0].get_title().startswith("dependency graph: non-monotone")
    True
    """
    ax = ax if ax is not None else _new_axes(_table_figsize(instance))
    graph = dependency_graph(instance)
    cyclic = cyclic_components(graph)
    component = {i: k for k, comp in enumerate(cyclic) for i in comp}
    pos = _graph_positions(instance, graph, layout)
    ppu = _table_axes(instance, ax, table=layout == "start")
    # Nodes a little smaller than the discs, so arcs between touching discs stay visible.
    diameter = float(np.clip(0.6 * 2 * instance.radius * ppu, 7.0, 26.0))
    nodes = list(graph.nodes)
    if nodes:
        colors = [CYCLE_COLOR if i in component else START_COLOR for i in nodes]
        drawn = nx.draw_networkx_nodes(
            graph,
            pos,
            nodelist=nodes,
            node_size=diameter**2,
            node_color=colors,
            edgecolors="#333333",
            linewidths=0.6,
            ax=ax,
        )
        drawn.set_gid("nodes")
        drawn.set_zorder(3)
        nx.draw_networkx_labels(
            graph,
            pos,
            font_size=max(_MIN_FONT, _fit_font(0.85 * diameter, str(nodes[-1]), 9.0)),
            font_color="white",
            ax=ax,
        )
    edges = list(graph.edges)
    if edges:
        # An arc lies on a cycle iff both ends are in the same cyclic component.
        cyc = [component.get(i, -1) == component.get(j, -2) for i, j in edges]
        # Curved arcs: the two arcs of a 2-cycle would otherwise lie on top of each other.
        nx.draw_networkx_edges(
            graph,
            pos,
            edgelist=edges,
            ax=ax,
            node_size=diameter**2,
            edge_color=[CYCLE_COLOR if c else "#666666" for c in cyc],
            width=[1.6 if c else 0.9 for c in cyc],
            arrowsize=10,
            connectionstyle="arc3,rad=0.15",
            arrows=True,
        )
    if layout == "start":
        # networkx hides the ticks; table coordinates are worth keeping.
        ax.tick_params(left=True, bottom=True, labelleft=True, labelbottom=True)
    handles = [
        Line2D([], [], marker="o", linestyle="", markersize=8, markerfacecolor=c, markeredgecolor="#333333", label=lab)
        for c, lab in ((CYCLE_COLOR, "in a cycle"), (START_COLOR, "not in a cycle"))
    ]
    ax.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.06),
        ncol=2,
        fontsize=7.5,
        frameon=False,
        title="arc i → j: goal i overlaps start j",
        title_fontsize=7.5,
    )
    ax.set_title(_graph_title(graph, cyclic), fontsize=10)
    return _root_figure(ax)


def instance_figure(instance: Instance) -> Figure:
    """The instance picture and its dependency graph, side by side.

    >>> from cdar.model import Instance
    >>> inst = Instance(1.0, 1.0, 0.1, ((0, 1), (0, 1)), [[0.2, 0.2]], [[0.8, 0.8]])
    >>> [ax.get_title()[:5] for ax in instance_figure(inst).axes]
    ['n = 1', 'depen']
    """
    w, h = _table_figsize(instance)
    fig = Figure(figsize=(2 * w, h), layout="constrained")
    left, right = fig.subplots(1, 2)
    draw_instance(instance, ax=left)
    draw_dependency_graph(instance, ax=right)
    return fig


# -- plan timeline ---------------------------------------------------------
def action_kind(instance: Instance, action: Action) -> str:
    """``"handoff"`` for a two-arm action, else ``"buffer"`` or ``"goal"`` by where it sets down.

    A move is a buffer move when ``to`` is farther than ``instance.tol`` from
    the object's goal (as :func:`cdar.plan.plan_metrics` counts them; an object
    index outside the instance counts as a buffer move too).

    >>> from cdar.model import Instance
    >>> inst = Instance(1.0, 1.0, 0.1, ((0, 1), (0, 1)), [[0.2, 0.2]], [[0.8, 0.8]])
    >>> action_kind(inst, Action(0, (0,), (0.2, 0.2), (0.5, 0.5), 0, 1))
    'buffer'
    """
    if action.is_handoff:
        return "handoff"
    return "buffer" if _to_buffer(instance, action) else "goal"


def _to_buffer(instance: Instance, action: Action) -> bool:
    if not 0 <= action.object < instance.n:
        return True
    gx, gy = instance.goal[action.object]
    return math.hypot(action.to[0] - gx, action.to[1] - gy) > instance.tol


def _plan_rows(plan: Plan) -> list[int]:
    # Arms 0 and 1 always get a row; an invalid plan naming other arms gets rows for them too.
    return sorted({0, 1} | {int(k) for a in plan.actions for k in a.arms})


def _plan_title(instance: Instance, plan: Plan) -> str:
    m = plan_metrics(instance, plan)
    span = f"MC makespan {m.mc_makespan}" if plan.clock == "steps" else f"last set-down {plan.makespan:.3g} s"
    head = f"{plan.meta['planner']}: " if isinstance(plan.meta.get("planner"), str) else ""
    return (
        f"{head}{span}, {_count(m.n_actions, 'action')}, {_count(m.buffer_moves, 'buffer move')}, "
        f"{_count(m.handoffs, 'handoff')}"
    )


def _time_span(plan: Plan) -> tuple[float, float]:
    times = [t for a in plan.actions for t in (a.start, a.end) if math.isfinite(t)]
    if not times:
        return 0.0, 1.0
    lo, hi = min(0.0, min(times)), max(times)
    return lo, hi if hi > lo else lo + 1.0


def _timeline_figsize(plan: Plan) -> tuple[float, float]:
    if plan.clock == "steps":
        lo, hi = _time_span(plan)
        width = 2.5 + 0.42 * (hi - lo)
    else:
        width = 2.5 + 0.6 * max((sum(1 for a in plan.actions if k in a.arms) for k in _plan_rows(plan)), default=0)
    return float(np.clip(width, 6.0, 16.0)), 1.9 + 0.45 * len(_plan_rows(plan))


def _bars(instance: Instance, plan: Plan) -> list[tuple[int, float, float, str, str]]:
    """One ``(arm, t0, t1, kind, text)`` per busy interval of ``plan``, in action order."""
    bars = []
    for action in plan.actions:
        kind = action_kind(instance, action)
        text = f"{action.object}→B" if kind == "handoff" and _to_buffer(instance, action) else str(action.object)
        for arm in action.arms:
            t0, t1 = action.busy_interval(arm)
            bars.append((int(arm), float(t0), float(t1), kind, text))
    return bars


def _faulty_bars(bars: list[tuple[int, float, float, str, str]]) -> set[int]:
    """Indices of bars that are empty or reversed, or overlap another bar of the same arm."""
    faulty = {i for i, (_, t0, t1, _, _) in enumerate(bars) if not t1 > t0}
    by_arm: dict[int, list[int]] = {}
    for i, bar in enumerate(bars):
        by_arm.setdefault(bar[0], []).append(i)
    for idx in by_arm.values():
        idx.sort(key=lambda i: bars[i][1])
        for prev, cur in zip(idx, idx[1:]):
            # Busy intervals are half-open, so a bar may start where the previous one ends.
            if bars[cur][1] < bars[prev][2]:
                faulty |= {prev, cur}
    return faulty


def _draw_bar(ax: Axes, row: float, t0: float, t1: float, kind: str, faulty: bool) -> None:
    edge, width = (INVALID_COLOR, 2.2) if faulty else ("#333333", 0.7)
    # Faulty bars are translucent so an overlapped bar still shows through.
    ax.barh(
        row,
        t1 - t0,
        left=t0,
        height=BAR_HEIGHT,
        color=KIND_COLORS[kind],
        edgecolor=edge,
        linewidth=width,
        alpha=0.6 if faulty else 1.0,
        zorder=2,
    )[0].set_gid("busy")


def _draw_exchanges(ax: Axes, plan: Plan, row_of: dict[int, int]) -> bool:
    """Hatch the exchange span of every handoff on both arms' rows; True if any was drawn."""
    drawn = False
    for action in plan.actions:
        if action.is_handoff and action.exchange is not None:
            a, b = action.exchange
            for arm in action.arms:
                ax.add_patch(
                    Rectangle(
                        (a, row_of[int(arm)] - BAR_HEIGHT / 2),
                        b - a,
                        BAR_HEIGHT,
                        facecolor="none",
                        edgecolor="#333333",
                        hatch="////",
                        linewidth=0,
                        zorder=3,
                        gid="exchange",
                    )
                )
                drawn = True
    return drawn


def draw_plan_timeline(instance: Instance, plan: Plan, ax: Optional[Axes] = None) -> Figure:
    """Per-arm Gantt chart of ``plan``: one row per arm, one bar per busy interval.

    Bars span :meth:`cdar.plan.Action.busy_interval`, carry the object index
    and are coloured by :func:`action_kind`; a handoff has a bar on both arms'
    rows with its ``exchange`` span (if any) hatched, and a handoff to a buffer
    is labelled ``i→B``. Bars are gid ``"busy"``, hatches ``"exchange"``. The
    plan is drawn as given, so an invalid plan still draws: bars that overlap
    on one arm, or end before they start, get a red outline, arms other
    than 0 and 1 get rows of their own, and intervals with non-finite times
    are left out. An empty plan says "no actions".

    >>> from cdar.model import Instance
    >>> inst = Instance(1.0, 1.0, 0.1, ((0, 1), (0, 1)), [[0.2, 0.2]], [[0.8, 0.8]])
    >>> plan = Plan("steps", (Action(0, (0, 1), (0.2, 0.2), (0.8, 0.8), 0, 1),))
    >>> fig = draw_plan_timeline(inst, plan)
    >>> sum(p.get_gid() == "busy" for p in fig.axes[0].patches)
    2
    """
    ax = ax if ax is not None else _new_axes(_timeline_figsize(plan))
    rows = _plan_rows(plan)
    row_of = {k: r for r, k in enumerate(rows)}
    lo, hi = _time_span(plan)
    ax.set_xlim(lo, hi)
    ax.set_ylim(len(rows) - 0.5, -0.5)  # arm 0 on top
    ax.set_yticks(range(len(rows)), [f"arm {k}" for k in rows])
    for tick, k in zip(ax.get_yticklabels(), rows):
        tick.set_color(ARM_COLORS[k] if 0 <= k < len(ARM_COLORS) else "black")
    # 0.85: margin for constrained layout shrinking the axis after fonts are chosen.
    pts_per_time = ax.bbox.width / ax.figure.dpi * 72.0 / (hi - lo) * 0.85
    bar_pts = BAR_HEIGHT * ax.bbox.height / ax.figure.dpi * 72.0 / len(rows)
    bars = _bars(instance, plan)
    faulty = _faulty_bars(bars)
    for i, (arm, t0, t1, kind, text) in enumerate(bars):
        if not (math.isfinite(t0) and math.isfinite(t1)):
            continue  # nowhere to draw it; it still counts as faulty in the legend
        _draw_bar(ax, row_of[arm], t0, t1, kind, i in faulty)
        font = _fit_font(abs(t1 - t0) * pts_per_time, text, min(10.0, 0.7 * bar_pts))
        if font >= _MIN_FONT:
            ax.text((t0 + t1) / 2, row_of[arm], text, ha="center", va="center", fontsize=font, zorder=4, clip_on=True)
    hatched = _draw_exchanges(ax, plan, row_of)
    _timeline_axes(ax, plan, {b[3] for b in bars}, hatched, bool(faulty))
    ax.set_title(_plan_title(instance, plan), fontsize=10)
    return _root_figure(ax)


def _timeline_axes(ax: Axes, plan: Plan, kinds: set, hatched: bool, faulty: bool) -> None:
    """Axis label, ticks and grid by clock; legend, or "no actions" for an empty plan."""
    if plan.clock == "steps":
        ax.set_xlabel("step")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    else:
        ax.set_xlabel("time [s]")
    ax.grid(axis="x", color="#dddddd", zorder=0)
    ax.set_axisbelow(True)
    if not plan.actions:
        ax.text(
            0.5,
            0.5,
            "no actions",
            transform=ax.transAxes,
            ha="center",
            va="center",
            fontsize=11,
            color="#666666",
            gid="no-actions",
        )
        return
    handles: list = [
        Patch(facecolor=KIND_COLORS[k], edgecolor="#333333", label=KIND_LABELS[k]) for k in KIND_COLORS if k in kinds
    ]
    if hatched:
        handles.append(Patch(facecolor="white", edgecolor="#333333", hatch="////", label="exchange (both hold)"))
    if faulty:
        handles.append(
            Patch(facecolor="white", edgecolor=INVALID_COLOR, linewidth=2, label="invalid (overlap, end <= start)")
        )
    ax.legend(
        handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.28), ncol=len(handles), fontsize=8, frameon=False
    )


# -- output ----------------------------------------------------------------
def figure_png(fig: Figure, dpi: int = PNG_DPI, fmt: str = "png") -> bytes:
    """The bytes of ``fig`` as a PNG (or as ``fmt``, any format of matplotlib's ``savefig``: ``"pdf"``)."""
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi)
    return buf.getvalue()


def save_figure(fig: Figure, path: PathLike, dpi: int = PNG_DPI, fmt: str = "png") -> None:
    """Write ``fig`` as a PNG (or as ``fmt``) at ``path``, atomically (temporary file in the same
    folder, then rename).

    The folder is created if missing; the file is of ``fmt`` whatever its suffix.
    """
    atomic_write_bytes(path, figure_png(fig, dpi, fmt))
