"""The machine line of the measurement scripts: where a timing was taken and under what load."""

from __future__ import annotations

import os
import platform


def machine_line(load0, load1) -> str:
    """The machine a benchmark ran on and its load averages (1, 5, 15 min) at start and at end.

    >>> machine_line((0.5, 0.25, 0.0), (1.0, 0.5, 0.25)).endswith("at start 0.5 0.2 0.0, at end 1.0 0.5 0.2")
    True
    """
    return (
        f"machine: {platform.machine()}, {os.cpu_count()} cores (shared with other jobs), "
        f"{platform.python_implementation()} {platform.python_version()}; load average at start "
        f"{' '.join(f'{x:.1f}' for x in load0)}, at end {' '.join(f'{x:.1f}' for x in load1)}"
    )
