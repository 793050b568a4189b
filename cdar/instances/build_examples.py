"""Rebuild the named instance files of this folder: ``python cdar/instances/build_examples.py``.

The paper's worked examples (Gao and Yu, ``shared/paper``) are drawn, not
tabulated, so they are rebuilt here by hand so that their dependency structure
and reach match the text; ``tests/test_instances.py`` checks each claim below.

* ``fig2_left``  (Fig. 2 [Left], rho = 0.3): arm 0 reaches every start and
  G1, G2; arm 1 reaches every goal and O1, O2; o1 and o2 form a 2-cycle in the
  shared strip, o3 must cross by handoff. Paper: h = 2, 2 steps (swap, then handoff).
* ``fig2_right`` (Fig. 2 [Right], rho = 1, CDRF): a 2-cycle {o1, o2} and a
  3-cycle {o3, o4, o5}. Paper: 3 steps with exactly one buffer move.
* ``fig5_top``   (Fig. 5 [Top], rho = 0.3): o1, o2 form a 2-cycle inside arm 1's
  exclusive region, o3 crosses from arm 0's side. Paper: h = 3, 4 steps with a buffer.

Objects are numbered from 0 in the files (o1 of the paper is object 0).
The small fixed sets under ``tests/`` come from the generators with fixed seeds.
"""

from __future__ import annotations

import numpy as np

from cdar.formats import save_instance
from cdar.generators import random_instance
from cdar.model import Instance, strip_reach
from cdar.resources import INSTANCES_DIR


def fig2_left() -> Instance:
    W, H, r = 1.0, 0.6, 0.05
    start = [[0.44, 0.30], [0.56, 0.30], [0.15, 0.30]]  # O1, O2 shared strip; O3 arm 0 only
    goal = [[0.56, 0.33], [0.44, 0.27], [0.85, 0.30]]  # G1 on O2, G2 on O1 (2-cycle); G3 arm 1 only
    return Instance(
        W,
        H,
        r,
        strip_reach(W, 0.3),
        start,
        goal,
        {"name": "fig2_left", "source": "paper Fig. 2 [Left], rebuilt", "overlap": 0.3},
    )


def fig2_right() -> Instance:
    W = H = 0.6
    r = 0.04
    start = [[0.12, 0.45], [0.24, 0.45]]  # the 2-cycle: G1 on O2, G2 on O1
    goal = [[0.24, 0.48], [0.12, 0.42]]
    # The 3-cycle o3 -> o4 -> o5 -> o3: a triangle of starts, goals on the triangle turned by 145 deg,
    # so goal i lies on the next object's start and clear of the others.
    c, R = np.array([0.40, 0.20]), 0.0577
    ang = np.deg2rad([90.0, 210.0, 330.0])
    tri = c + R * np.c_[np.cos(ang), np.sin(ang)]
    turned = c + R * np.c_[np.cos(ang + np.deg2rad(145.0)), np.sin(ang + np.deg2rad(145.0))]
    start += tri.round(4).tolist()
    goal += turned.round(4).tolist()
    return Instance(
        W,
        H,
        r,
        strip_reach(W, 1.0),
        start,
        goal,
        {"name": "fig2_right", "source": "paper Fig. 2 [Right], rebuilt", "overlap": 1.0},
    )


def fig5_top() -> Instance:
    W, H, r = 1.0, 0.6, 0.05
    start = [[0.78, 0.30], [0.90, 0.30], [0.15, 0.30]]  # O1, O2 arm 1 only; O3 arm 0 only
    goal = [[0.89, 0.34], [0.79, 0.26], [0.82, 0.50]]  # G1 on O2, G2 on O1; G3 arm 1 only, free
    return Instance(
        W,
        H,
        r,
        strip_reach(W, 0.3),
        start,
        goal,
        {"name": "fig5_top", "source": "paper Fig. 5 [Top], rebuilt", "overlap": 0.3},
    )


def small_test_set() -> dict[str, Instance]:
    """Small generated instances with fixed seeds, one per overlap class, for fast tests."""
    out = {}
    for rho in (0.0, 0.5, 1.0):
        for seed in (0, 1):
            out[f"small/n6_rho{rho:g}_s{seed}"] = random_instance(n=6, density=0.3, overlap=rho, seed=seed)
    return out


def main() -> None:
    named = {"fig2_left": fig2_left(), "fig2_right": fig2_right(), "fig5_top": fig5_top(), **small_test_set()}
    for name, inst in named.items():
        inst.checked()
        save_instance(inst, INSTANCES_DIR / f"{name}.json")
        print(f"wrote {name}.json")


if __name__ == "__main__":
    main()
