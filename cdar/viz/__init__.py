"""Pictures: of instances, dependency graphs and plans (:mod:`cdar.viz.figures`), and of executions
(:mod:`cdar.viz.animate`, a GIF of a kinematic execution).

The names of :mod:`cdar.viz.figures` are importable from ``cdar.viz``.
"""

from typing import Any

from cdar.viz import figures
from cdar.viz.figures import (
    ARM_COLORS,
    BAR_HEIGHT,
    CYCLE_COLOR,
    DISC_STYLES,
    GOAL_COLOR,
    INVALID_COLOR,
    KIND_COLORS,
    KIND_LABELS,
    LABEL_COLORS,
    MAX_CYCLES_COUNTED,
    PNG_DPI,
    START_COLOR,
    action_kind,
    count_cycles,
    draw_arrangement,
    draw_dependency_graph,
    draw_instance,
    draw_plan_timeline,
    figure_png,
    instance_figure,
    save_figure,
)

__all__ = [
    "ARM_COLORS",
    "BAR_HEIGHT",
    "CYCLE_COLOR",
    "DISC_STYLES",
    "GOAL_COLOR",
    "INVALID_COLOR",
    "KIND_COLORS",
    "KIND_LABELS",
    "LABEL_COLORS",
    "MAX_CYCLES_COUNTED",
    "PNG_DPI",
    "START_COLOR",
    "action_kind",
    "count_cycles",
    "draw_arrangement",
    "draw_dependency_graph",
    "draw_instance",
    "draw_plan_timeline",
    "figure_png",
    "instance_figure",
    "save_figure",
]


def __getattr__(name: str) -> Any:
    """The figures module's other names (its helpers), for code that reaches them through ``cdar.viz``."""
    try:
        return getattr(figures, name)
    except AttributeError:
        raise AttributeError(f"module 'cdar.viz' has no attribute {name!r}") from None
