"""Tests of cdar.viz: what each picture contains, and the PNG it saves."""

from __future__ import annotations

import math
import os

import matplotlib.pyplot as plt
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch

from cdar import viz
from cdar.errors import CdarError
from cdar.model import Instance, strip_reach
from cdar.plan import Action, Plan, plan_metrics

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def inst() -> Instance:
    """Four objects on a 1.0 x 0.6 table, rho = 0.3: 0 and 1 swap (a 2-cycle), 2 needs a handoff."""
    start = [[0.45, 0.3], [0.55, 0.3], [0.1, 0.1], [0.8, 0.5]]
    goal = [[0.55, 0.3], [0.45, 0.3], [0.85, 0.1], [0.8, 0.25]]
    return Instance(1.0, 0.6, 0.05, strip_reach(1.0, 0.3), start, goal, meta={"density": 0.05}).checked()


@pytest.fixture
def plan(inst) -> Plan:
    """Three steps: the coordinated swap, a buffer move and the handoff, then 3 from its buffer."""
    s, g = inst.start, inst.goal
    buffer = (0.8, 0.4)
    return Plan(
        "steps",
        (
            Action(0, (0,), tuple(s[0]), tuple(g[0]), 0, 1),
            Action(1, (1,), tuple(s[1]), tuple(g[1]), 0, 1),
            Action(3, (1,), tuple(s[3]), buffer, 1, 2),
            Action(2, (0, 1), tuple(s[2]), tuple(g[2]), 2, 3),
            Action(3, (1,), buffer, tuple(g[3]), 3, 4),
        ),
    )


def circles(ax) -> list[Circle]:
    return [p for p in ax.patches if isinstance(p, Circle)]


def gid_patches(ax, gid: str) -> list:
    return [p for p in ax.patches if p.get_gid() == gid]


def line(ax, gid: str):
    (found,) = [ln for ln in ax.lines if ln.get_gid() == gid]
    return found


def rendered(fig: Figure):
    """Draw ``fig`` on an Agg canvas (no pyplot) and return its renderer."""
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


# -- instance ------------------------------------------------------------------
def test_draw_instance_has_two_discs_per_object_at_their_poses(inst):
    fig = viz.draw_instance(inst)
    assert isinstance(fig, Figure) and len(fig.axes) == 1
    ax = fig.axes[0]
    discs = {c.get_gid(): c for c in circles(ax)}
    assert len(discs) == 2 * inst.n
    for i in range(inst.n):
        assert discs[f"start-{i}"].center == pytest.approx(tuple(inst.start[i]))
        assert discs[f"goal-{i}"].center == pytest.approx(tuple(inst.goal[i]))
        assert discs[f"goal-{i}"].radius == inst.radius
    # Starts solid green, goals translucent: the paper's Fig. 2 colour code.
    assert discs["start-0"].get_facecolor()[:3] == pytest.approx(to_rgba(viz.START_COLOR)[:3])
    assert discs["goal-0"].get_facecolor()[3] < 0.5


def test_draw_instance_reach_lines_follow_fig2(inst):
    ax = viz.draw_instance(inst).axes[0]
    red, blue = line(ax, "reach-0"), line(ax, "reach-1")
    assert list(red.get_xdata()) == [inst.reach[0][1]] * 2
    assert list(blue.get_xdata()) == [inst.reach[1][0]] * 2
    assert red.get_linestyle() == blue.get_linestyle() == "--"
    assert to_rgba(red.get_color()) == to_rgba(viz.ARM_COLORS[0])
    assert to_rgba(blue.get_color()) == to_rgba(viz.ARM_COLORS[1])
    # The arm bases stand outside the table, arm 0 on the left, arm 1 on the right.
    assert line(ax, "base-0").get_xdata()[0] < 0 < inst.width < line(ax, "base-1").get_xdata()[0]


def test_draw_instance_title_legend_and_labels(inst):
    ax = viz.draw_instance(inst).axes[0]
    assert ax.get_title() == "n = 4, D = 0.05, ρ = 0.3"
    assert ax.get_legend() is not None and ax.get_aspect() == 1.0
    assert sorted(t.get_text() for t in ax.texts if t.get_text().isdigit()) == sorted([str(i) for i in range(4)] * 2)
    bare = viz.draw_instance(Instance(1.0, 0.6, 0.05, inst.reach, inst.start, inst.goal), labels=False).axes[0]
    assert "D =" not in bare.get_title()
    assert not [t for t in bare.texts if t.get_text().isdigit()]


def test_swapped_labels_are_moved_apart(inst):
    ax = viz.draw_instance(inst).axes[0]
    # Start 0 sits where goal 1 is: the two labels must not be drawn at one point.
    texts = [t for t in ax.texts if t.get_text() in ("0", "1")]
    spots = {tuple(np.round(t.get_position(), 9)) for t in texts}
    assert len(spots) == 4
    start0 = next(t for t in texts if t.get_text() == "0" and t.get_color() == viz.LABEL_COLORS["start"])
    goal1 = next(t for t in texts if t.get_text() == "1" and t.get_color() == viz.LABEL_COLORS["goal"])
    assert math.dist(start0.get_position(), goal1.get_position()) == pytest.approx(0.9 * inst.radius)


def test_object_at_its_goal_keeps_centred_labels():
    at_goal = Instance(1.0, 0.6, 0.05, strip_reach(1.0, 0.3), [[0.5, 0.3]], [[0.5, 0.3]])
    ax = viz.draw_instance(at_goal).axes[0]
    assert [tuple(t.get_position()) for t in ax.texts if t.get_text() == "0"] == [(0.5, 0.3)] * 2


def test_sixty_object_labels_fit_inside_their_discs():
    # A 10 x 6 grid at spacing 2.2r: the density of the paper's denser instances.
    r = 0.04
    xy = [[r * (1.1 + 2.2 * i), r * (1.1 + 2.2 * j)] for j in range(6) for i in range(10)]
    big = Instance(2.2 * r * 10, 2.2 * r * 6, r, strip_reach(2.2 * r * 10, 0.5), xy, xy[::-1])
    fig = viz.draw_instance(big)
    renderer = rendered(fig)
    ax = fig.axes[0]
    disc_px = ax.transData.transform([(0, 0), (2 * r, 0)])
    diameter = disc_px[1, 0] - disc_px[0, 0]
    labels = [t for t in ax.texts if t.get_text().isdigit()]
    assert len(labels) == 120
    assert all(t.get_fontsize() >= 4 for t in labels)
    assert max(t.get_window_extent(renderer).width for t in labels) < diameter


def test_draw_instance_on_a_given_axis_returns_its_root_figure(inst):
    fig = Figure()
    ax = fig.subfigures(1, 2)[1].subplots()
    assert viz.draw_instance(inst, ax=ax) is fig
    assert len(circles(ax)) == 2 * inst.n


def test_draw_arrangement_rejects_unknown_style(inst):
    with pytest.raises(CdarError, match="unknown disc style 'buffer'"):
        viz.draw_arrangement(inst, inst.start, Figure().add_subplot(), "buffer")


# -- dependency graph ---------------------------------------------------------
def test_dependency_graph_nodes_at_starts_and_cycle_highlighted(inst):
    ax = viz.draw_dependency_graph(inst).axes[0]
    (nodes,) = [c for c in ax.collections if c.get_gid() == "nodes"]
    assert np.allclose(nodes.get_offsets(), inst.start)
    colors = [tuple(c) for c in nodes.get_facecolors()]
    assert colors[0] == colors[1] == to_rgba(viz.CYCLE_COLOR)
    assert colors[2] == colors[3] == to_rgba(viz.START_COLOR)
    assert sum(isinstance(p, FancyArrowPatch) for p in ax.patches) == 2
    assert ax.get_title() == ("dependency graph: non-monotone, 2 arcs\n1 cyclic component, 1 cycle")


def test_dependency_graph_of_a_monotone_instance(inst):
    # Goal 1 now overlaps start 0 only: one arc, no cycle.
    mono = Instance(1.0, 0.6, 0.05, inst.reach, [[0.45, 0.3], [0.8, 0.5]], [[0.2, 0.3], [0.5, 0.3]])
    ax = viz.draw_dependency_graph(mono).axes[0]
    assert ax.get_title() == "dependency graph: monotone (acyclic), 1 arc"
    assert sum(isinstance(p, FancyArrowPatch) for p in ax.patches) == 1


def test_spring_layout_is_deterministic_and_on_the_table(inst):
    def offsets():
        ax = viz.draw_dependency_graph(inst, layout="spring").axes[0]
        return next(c for c in ax.collections if c.get_gid() == "nodes").get_offsets()

    first = offsets()
    assert np.array_equal(first, offsets())
    assert (first >= 0).all() and (first[:, 0] <= inst.width).all() and (first[:, 1] <= inst.height).all()
    with pytest.raises(CdarError, match="unknown graph layout 'circle'"):
        viz.draw_dependency_graph(inst, layout="circle")


def test_count_cycles_is_capped():
    import networkx as nx

    complete = nx.complete_graph(6, create_using=nx.DiGraph)
    assert viz.count_cycles(complete, cap=10) == 10
    assert viz.count_cycles(nx.DiGraph([(0, 1), (1, 2)])) == 0


def test_instance_figure_has_both_panels(inst):
    fig = viz.instance_figure(inst)
    left, right = fig.axes
    assert len(circles(left)) == 2 * inst.n
    assert right.get_title().startswith("dependency graph")


# -- plan timeline ----------------------------------------------------------
def test_timeline_has_one_bar_per_busy_interval(inst, plan):
    fig = viz.draw_plan_timeline(inst, plan)
    assert isinstance(fig, Figure) and len(fig.axes) == 1
    ax = fig.axes[0]
    bars = gid_patches(ax, "busy")
    assert len(bars) == sum(len(a.arms) for a in plan.actions) == 6
    assert [t.get_text() for t in ax.get_yticklabels()] == ["arm 0", "arm 1"]
    assert ax.get_xlabel() == "step"
    assert all(float(x).is_integer() for x in ax.get_xticks())
    assert ax.get_legend() is not None
    assert ax.get_title() == "MC makespan 4, 5 actions, 1 buffer move, 1 handoff"


def test_timeline_bars_are_coloured_by_kind_and_handoffs_use_both_rows(inst, plan):
    ax = viz.draw_plan_timeline(inst, plan).axes[0]
    bars = gid_patches(ax, "busy")
    by_color = {}
    for b in bars:
        by_color.setdefault(to_rgba(b.get_facecolor()), []).append((b.get_x(), b.get_y() + b.get_height() / 2))
    handoff = sorted(by_color[to_rgba(viz.KIND_COLORS["handoff"])])
    assert handoff == [(2, 0), (2, 1)]  # step 2, both arm rows (arm 0 on row 0)
    assert by_color[to_rgba(viz.KIND_COLORS["buffer"])] == [(1, 1)]
    assert len(by_color[to_rgba(viz.KIND_COLORS["goal"])]) == 3


def test_timeline_seconds_plan_hatches_the_exchange(inst):
    s, g = inst.start, inst.goal
    fc = Plan("seconds", (Action(2, (0, 1), tuple(s[2]), tuple(g[2]), 0.5, 4.0, exchange=(1.5, 2.5)),))
    ax = viz.draw_plan_timeline(inst, fc).axes[0]
    bars = sorted(gid_patches(ax, "busy"), key=lambda b: b.get_y())
    spans = [(b.get_x(), b.get_x() + b.get_width()) for b in bars]
    assert spans == [pytest.approx(fc.actions[0].busy_interval(0)), pytest.approx(fc.actions[0].busy_interval(1))]
    hatches = gid_patches(ax, "exchange")
    assert len(hatches) == 2 and all(h.get_x() == 1.5 and h.get_width() == 1.0 for h in hatches)
    assert ax.get_xlabel() == "time [s]"
    assert ax.get_title().startswith("last set-down 4 s, 1 action, 0 buffer moves, 1 handoff")


def test_empty_plan_says_no_actions(inst):
    ax = viz.draw_plan_timeline(inst, Plan("steps", ())).axes[0]
    assert not gid_patches(ax, "busy")
    assert [t.get_text() for t in ax.texts] == ["no actions"]
    assert ax.get_legend() is None


def test_invalid_plan_still_draws_and_marks_its_faults(inst):
    s, g = inst.start, inst.goal
    bad = Plan(
        "steps",
        (
            Action(0, (0,), tuple(s[0]), tuple(g[0]), 0, 2),
            Action(1, (0,), tuple(s[1]), tuple(g[1]), 1, 2),  # overlaps the one above on arm 0
            Action(9, (2,), (0.5, 0.5), (0.5, 0.5), 3, 1),  # unknown object, unknown arm, end < start
            Action(3, (1,), tuple(s[3]), tuple(g[3]), 0, 1),  # fine
        ),
    )
    ax = viz.draw_plan_timeline(inst, bad).axes[0]
    bars = gid_patches(ax, "busy")
    assert len(bars) == 4
    assert [t.get_text() for t in ax.get_yticklabels()] == ["arm 0", "arm 1", "arm 2"]
    red = [b for b in bars if to_rgba(b.get_edgecolor())[:3] == to_rgba(viz.INVALID_COLOR)[:3]]
    assert len(red) == 3


def test_non_finite_times_are_left_out_but_flagged(inst):
    s, g = inst.start, inst.goal
    odd = Plan(
        "seconds",
        (
            Action(0, (0,), tuple(s[0]), tuple(g[0]), float("nan"), 1.0),
            Action(3, (1,), tuple(s[3]), tuple(g[3]), 0.0, 2.0),
        ),
    )
    ax = viz.draw_plan_timeline(inst, odd).axes[0]
    assert len(gid_patches(ax, "busy")) == 1 and ax.get_xlim() == (0.0, 2.0)
    assert "invalid (overlap, end <= start)" in [t.get_text() for t in ax.get_legend().get_texts()]


def test_handoff_to_a_buffer_is_labelled_on_both_rows(inst):
    s = inst.start
    plan = Plan("steps", (Action(2, (0, 1), tuple(s[2]), (0.9, 0.5), 0, 1),))
    ax = viz.draw_plan_timeline(inst, plan).axes[0]
    assert sorted((t.get_text(), t.get_position()[1]) for t in ax.texts) == [("2→B", 0), ("2→B", 1)]


def test_faulty_bars_treat_busy_intervals_as_half_open():
    bars = [
        (0, 0.0, 1.0, "goal", "0"),
        (0, 1.0, 2.0, "goal", "1"),
        (1, 0.0, 1.5, "goal", "2"),
        (1, 1.0, 2.0, "goal", "3"),
        (0, 3.0, 3.0, "goal", "4"),
    ]
    assert viz._faulty_bars(bars) == {2, 3, 4}


def test_action_kind_uses_the_goal_tolerance(inst):
    g = inst.goal[3]
    near = (g[0] + 0.5 * inst.tol, g[1])
    far = (g[0] + 10 * inst.tol, g[1])
    assert viz.action_kind(inst, Action(3, (1,), (0.8, 0.5), near, 0, 1)) == "goal"
    assert viz.action_kind(inst, Action(3, (1,), (0.8, 0.5), far, 0, 1)) == "buffer"
    assert viz.action_kind(inst, Action(3, (0, 1), (0.8, 0.5), far, 0, 1)) == "handoff"


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 4), st.booleans(), st.booleans()), max_size=6))
def test_buffer_kinds_agree_with_plan_metrics(moves):
    # Object 4 does not exist: plan_metrics counts it as a buffer move, and so must the picture.
    inst = Instance(
        1.0,
        1.0,
        0.05,
        strip_reach(1.0, 0.5),
        [[0.2, 0.2], [0.4, 0.4], [0.6, 0.6], [0.8, 0.8]],
        [[0.8, 0.2], [0.6, 0.4], [0.4, 0.6], [0.2, 0.8]],
    )
    actions = tuple(
        Action(
            i,
            (0, 1) if handoff else (0,),
            (0.1, 0.1),
            tuple(inst.goal[i]) if to_goal and i < inst.n else (0.5, 0.1),
            t,
            t + 1,
        )
        for t, (i, handoff, to_goal) in enumerate(moves)
    )
    p = Plan("steps", actions)
    assert sum(viz._to_buffer(inst, a) for a in actions) == plan_metrics(inst, p).buffer_moves
    ax = viz.draw_plan_timeline(inst, p).axes[0]
    buffer_bars = [
        b for b in gid_patches(ax, "busy") if to_rgba(b.get_facecolor()) == to_rgba(viz.KIND_COLORS["buffer"])
    ]
    assert len(buffer_bars) == sum(1 for a in actions if not a.is_handoff and viz._to_buffer(inst, a))
    assert len(gid_patches(ax, "busy")) == sum(len(a.arms) for a in actions)


# -- output -------------------------------------------------------------------
def test_save_figure_writes_a_png_atomically(tmp_path, inst, plan):
    target = tmp_path / "new" / "timeline.png"
    viz.save_figure(viz.draw_plan_timeline(inst, plan), target)
    data = target.read_bytes()
    assert data.startswith(PNG_SIGNATURE) and len(data) > 1000
    assert os.listdir(target.parent) == ["timeline.png"]


def test_save_figure_leaves_the_old_file_when_rendering_fails(tmp_path, inst, monkeypatch):
    target = tmp_path / "pic.png"
    target.write_bytes(b"old")
    fig = viz.draw_instance(inst)

    def broken(*args, **kwargs):
        raise RuntimeError("renderer failed")

    monkeypatch.setattr(fig, "savefig", broken)
    with pytest.raises(RuntimeError):
        viz.save_figure(fig, target)
    assert target.read_bytes() == b"old" and os.listdir(tmp_path) == ["pic.png"]


def test_drawing_leaves_no_pyplot_figures(inst, plan):
    before = plt.get_fignums()
    viz.instance_figure(inst)
    viz.draw_dependency_graph(inst, layout="spring")
    viz.draw_plan_timeline(inst, plan)
    assert plt.get_fignums() == before
