"""The animation of a kinematic execution: a top-view GIF of the arms carrying out a plan.

:func:`write_animation` draws a :class:`~cdar.executors.trace.KinematicTrace`
frame by frame (matplotlib, written with its Pillow writer): the table, the
reach bounds (arm 0 red, arm 1 blue, as in :mod:`cdar.viz.figures`), the goal
poses as outlines, the discs where they are at that instant (carried ones at
their arm's end-effector), and both arms as their top-view capsules, an arm
that is yielding drawn in yellow with a "yielding" label. The file is written
atomically (a temporary file in the same folder, then a rename).

The trace is the only thing read from the executor, so this module does not
import the executor (which imports this one to write its ``video``);
:func:`cdar.executors.animate.animate_plan` executes a plan and animates it in one call.
"""

from __future__ import annotations

import numpy as np
from matplotlib.animation import PillowWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Polygon, Rectangle

from cdar.executors.geometry import capsule_outline, wrist_points
from cdar.executors.trace import KinematicTrace
from cdar.formats import PathLike, atomic_path
from cdar.viz.figures import ARM_COLORS, DISC_STYLES, HELD_COLOR, START_COLOR, YIELD_COLOR, draw_arrangement


def frame_times(trace: KinematicTrace, frames: int) -> np.ndarray:
    """``frames`` instants from 0 to the end of the execution (both ends included).

    >>> from types import SimpleNamespace
    >>> frame_times(SimpleNamespace(end_time=10.0), 3).tolist()
    [0.0, 5.0, 10.0]
    """
    return np.linspace(0.0, float(trace.end_time), max(1, int(frames)))


def view_extent(trace: KinematicTrace) -> tuple[float, float, float, float]:
    """``(x0, x1, y0, y1)`` of the animation's view: the table and both arm bases (beside the left and
    right edges, or the front and back ones), with room for the arms' width."""
    inst = trace.instance
    pad = trace.arm_radius + 0.02
    xs = [0.0, inst.width, *(b[0] for b in trace.bases)]
    ys = [0.0, inst.height, *(b[1] for b in trace.bases)]
    return min(xs) - pad, max(xs) + pad, min(ys) - pad, max(ys) + pad


def write_animation(trace: KinematicTrace, path: PathLike, frames: int = 120, fps: int = 10, dpi: int = 80) -> None:
    """Write the GIF of ``trace`` to ``path`` atomically (``frames`` evenly spaced instants, ``fps``)."""
    inst = trace.instance
    W, H = inst.width, inst.height
    x0, x1, y0, y1 = view_extent(trace)
    fig = Figure(figsize=(6.4, max(3.0, 6.4 * (y1 - y0 + 0.1) / (x1 - x0 + 0.1))), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.add_patch(Rectangle((0, 0), W, H, facecolor="#f7f4ee", edgecolor="#555555", linewidth=1.2, zorder=0))
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=7)
    (_, b0), (a1, _) = inst.reach
    for arm, x in ((0, b0), (1, a1)):
        ax.add_line(Line2D([x, x], [0, H], color=ARM_COLORS[arm], linestyle="--", linewidth=1.4, zorder=1))
    draw_arrangement(inst, inst.goal, ax, "goal", labels=False)
    discs = [Circle((x, y), inst.radius, **DISC_STYLES["start"]) for x, y in inst.start]
    for c in discs:
        ax.add_patch(c)
    arms, tools, wrists = [], [], []
    for k in (0, 1):
        poly = Polygon(
            np.zeros((3, 2)),
            closed=True,
            facecolor=ARM_COLORS[k],
            alpha=0.45,
            edgecolor=ARM_COLORS[k],
            linewidth=1.2,
            zorder=6,
        )
        tool = Circle((0, 0), trace.tool_radius, facecolor="none", edgecolor=ARM_COLORS[k], linewidth=1.2, zorder=7)
        ax.add_patch(poly)
        ax.add_patch(tool)
        if trace.wrist is not None:
            wrists.append(Circle((0, 0), trace.arm_radius, facecolor=ARM_COLORS[k], alpha=0.45, zorder=6))
            ax.add_patch(wrists[-1])
        ax.plot([trace.bases[k][0]], [trace.bases[k][1]], marker="s", markersize=9, color=ARM_COLORS[k], zorder=8)
        arms.append(poly)
        tools.append(tool)
    labels = [
        ax.text(trace.bases[k][0], H * 0.98, "", ha="center", va="top", fontsize=7, color="#7a5c00", zorder=9)
        for k in (0, 1)
    ]
    title = ax.set_title("", fontsize=9)
    times = frame_times(trace, frames)
    ee = [trace.arm_positions(k, times) for k in (0, 1)]

    with atomic_path(path, suffix=".gif") as tmp:  # a killed run leaves no half-written GIF
        writer = PillowWriter(fps=int(fps))
        with writer.saving(fig, tmp, dpi):
            for j, t in enumerate(times):
                for i, p in enumerate(trace.object_positions(float(t))):
                    discs[i].center = (float(p[0]), float(p[1]))
                    discs[i].set_facecolor(START_COLOR if _resting(trace, i, float(t)) else HELD_COLOR)
                n_yield = 0
                for k in (0, 1):
                    yielding = trace.yielding_at(k, float(t))
                    n_yield += yielding
                    arms[k].set_xy(capsule_outline(trace.bases[k], ee[k][j], trace.arm_radius))
                    arms[k].set_facecolor(YIELD_COLOR if yielding else ARM_COLORS[k])
                    arms[k].set_alpha(0.8 if yielding else 0.45)
                    tools[k].center = (float(ee[k][j][0]), float(ee[k][j][1]))
                    if wrists:
                        wx, wy = wrist_points(trace.bases[k], ee[k][j][0], ee[k][j][1], trace.wrist)
                        wrists[k].center = (float(wx), float(wy))
                    labels[k].set_text("yielding" if yielding else "")
                title.set_text(f"t = {t:6.1f} s of {trace.end_time:.1f} s" + ("   (yielding)" if n_yield else ""))
                writer.grab_frame()


def _resting(trace: KinematicTrace, i: int, t: float) -> bool:
    """Whether object ``i`` rests on the table at ``t`` (not lifted, or set down since)."""
    state = True
    for te, what, _ in trace.objects[i]:
        if te > t:
            break
        state = what == "place"
    return state
