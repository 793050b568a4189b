"""Calibrate the kinematic executor to the PyBullet executor (fc=ur5e): fit on some seeds, score on the others.

    python benchmarks/calibrate_executors.py            # plan, simulate (cached), fit, score: report on stdout
    python benchmarks/calibrate_executors.py --write    # ... and write cdar/conf/fc/ur5e.yaml,
                                                        # cdar/conf/executor/kinematic_ur5e.yaml, the
                                                        # README section and its figure
    python benchmarks/calibrate_executors.py --quick    # one seed of one cell (a smoke run; never --write)
    python benchmarks/calibrate_executors.py --check executor=kinematic_ur5e   # score one config (a line)
    PYTHONPATH=../other python benchmarks/calibrate_executors.py --check executor=kinematic
                                                        # ... of another checkout, on the same plans

The experiment
    Instances: ordered goals (:func:`cdar.generators.random_instance`, default
    tables) in the cells :data:`CELLS` (rho, D, n), seeds :data:`FIT_SEEDS` to
    fit and :data:`HELD_OUT` to score (and :data:`HELD_OUT_2`, a second held-out
    set, to show how far the score moves with the seeds drawn). Plans: :data:`PLANNERS` (``single``,
    arm 0 alone, only where arm 0 reaches the whole table: rho = 1), each with
    a :data:`TIME_LIMIT` budget. Ground truth: each valid plan executed once by
    ``executor=pybullet`` built from the composed config with ``fc=ur5e``
    (its motions follow its own joint and tool-speed limits; it reads the FC
    model only for the order of each arm's actions, the rest and the handoff
    points, so its executions do not depend on the numbers being fitted).
    Plans and PyBullet results are cached in ``benchmarks/out/calibrate_executors/``
    (keyed by the cell, seed and planner and by a digest of the PyBullet
    executor's code), so a re-fit does not re-plan or re-simulate; plans are kept as
    they were made (delete ``plans/`` there to plan anew with changed planners).

What is fitted
    The FC parameters of cdar/conf/fc/ur5e.yaml (``speed``, ``t_grasp``,
    ``t_release``, ``t_handoff``, ``t_move`` and ``rest_margin``) and the
    kinematic executor's conflict parameters (``arm_radius``, ``clearance``,
    ``resume_time``, and whether its arms have a wrist disc: ``wrist_back``,
    ``wrist_side``) in cdar/conf/executor/kinematic_ur5e.yaml, the best of
    :data:`GRID` on the fit seeds; see :func:`fit_geometry`.

How far the fit's choice matters
    Every configuration of :data:`GRID` is scored on both held-out sets too
    (:func:`spread`): the range of the share over the configurations and how
    well the ranks on one set of seeds predict those on another.

What is scored, on the held-out plans whose PyBullet execution succeeded
    * per plan, the ratio kinematic / PyBullet execution time (both: simulated
      seconds until both arms are back at rest): the target is within ±10 % on
      at least 90 % of the plans, the single-arm plans included;
    * per (rho, n) cell, the mean conflict proportion (both executors:
      :func:`cdar.executors.base.conflict_proportion`, the arms' yielding
      seconds over twice the execution time): the target is within 0.03;
    * the kinematic executor's wall time on the same plans, with the calibrated
      and with its default conflict parameters (``--check`` times another
      checkout's on the same plans).
"""

from __future__ import annotations

import argparse
import ast
import hashlib
import itertools
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path

import matplotlib
import numpy as np
import pandas as pd
import yaml
from executors_compare import SECTION as COMPARE_SECTION
from executors_compare import compose_cfg, op_spans, write_section
from machine import machine_line
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from cdar.executors.geometry import TOP_VIEW_WRIST
from cdar.executors.kinematic import KinematicExecutor
from cdar.executors.pybullet_exec import CARRY_HEIGHT
from cdar.formats import atomic_write_bytes, plan_from_dict, plan_to_dict
from cdar.generators import random_instance
from cdar.model import rest_points
from cdar.resources import CONF_DIR
from cdar.run import build
from cdar.sweeps.stats import mean_ci
from cdar.timing import FCParams
from cdar.viz import save_figure
from cdar.viz.style import DOUBLE_COLUMN, RC, SCREEN_DPI, planner_style, rho_color

ROOT = Path(__file__).resolve().parent.parent
CACHE = ROOT / "benchmarks" / "out" / "calibrate_executors"
#: (rho, D, n) cells; rho = 1 is the 0.6 x 0.6 table (paper, Fig. 10), where ``single`` plans too.
CELLS = [(rho, D, n) for rho in (0.0, 0.5, 1.0) for D in (0.2, 0.3) for n in (10, 20)]
FIT_SEEDS = range(0, 5)
HELD_OUT = range(5, 10)
#: A second held-out set of the same cells, scored on the same terms: how far the share moves with
#: the seeds drawn (the target is judged on :data:`HELD_OUT`).
HELD_OUT_2 = range(10, 15)
PLANNERS = ("mchs", "split", "greedy", "single")
TIME_LIMIT = 10.0
#: The kinematic executor's conflict parameters tried in the fit (every combination, the wrist's two
#: offsets together: both 0, no wrist disc, or :data:`~cdar.executors.geometry.TOP_VIEW_WRIST`).
GRID = {
    "arm_radius": (0.035, 0.045),
    "clearance": (0.02, 0.025, 0.03),
    "resume_time": (0.15, 0.2, 0.3),
    "wrist_back": (0.0, TOP_VIEW_WRIST[0]),
    "wrist_side": (0.0, TOP_VIEW_WRIST[1]),
}
#: Rest margins tried for the moves from and to rest (m, see :func:`measure_fc`).
REST_MARGINS = np.round(np.arange(0.0, 0.4001, 0.005), 3)
WITHIN, SHARE, CP_WITHIN = 0.10, 0.90, 0.03
#: The FC parameters measured and written, and how close to the file's a measured one is kept as it was.
FC_KEYS = ("speed", "t_grasp", "t_release", "t_handoff", "rest_margin")
FC_KEEP = 0.0002
#: PyBullet against itself: the held-out plans again with the grip 10 ms longer, a change that
#: should lengthen each execution by about 1 % (one grip per pick, place and exchange).
PERTURBED = ("executor.grip_time=0.31",)
README = ROOT / "benchmarks" / "README.md"
#: The figure of the held-out agreement, written with --write and shown in the README section.
FIGURE = ROOT / "benchmarks" / "figures" / "calibration.png"
SECTION = "### Kinematic calibrated to PyBullet (fc=ur5e)"
FC_FILE = CONF_DIR / "fc" / "ur5e.yaml"
EXECUTOR_FILE = CONF_DIR / "executor" / "kinematic_ur5e.yaml"
COMMAND = "python benchmarks/calibrate_executors.py --write"


def pybullet_digest() -> str:
    """A digest of the PyBullet executor's code: cached executions are redone when it changes.

    Made from each module's syntax tree without its docstrings, so that a change of
    wording (docstrings, comments) keeps the cache.
    """
    h = hashlib.sha256()
    pkg = ROOT / "cdar" / "executors"
    for path in sorted([pkg / "pybullet_exec.py", pkg / "ur5e.py", *(pkg / "pybullet_sim").glob("*.py")]):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            body = getattr(node, "body", None)
            if isinstance(body, list) and body and isinstance(body[0], ast.Expr):
                if isinstance(body[0].value, ast.Constant) and isinstance(body[0].value.value, str):
                    node.body = body[1:] or [ast.Pass()]
        h.update(path.name.encode() + ast.dump(tree).encode())
    return h.hexdigest()[:12]


def _applies(planner: str, rho: float) -> bool:
    return planner != "single" or rho == 1.0


def collect(cells, seeds, pybullet=(), log=sys.stderr) -> list[dict]:
    """Plan every (cell, seed, planner) and execute each valid plan in PyBullet, through the cache.

    Each record: the key (rho, D, n, seed, planner), the plan (a dict of
    :func:`cdar.formats.plan_to_dict`, or None with the planner's status) and
    PyBullet's result (execution time, yielding per arm, conflict proportion,
    success and message, wall time, the log of moves and grips). ``pybullet``:
    overrides of the PyBullet executor's config (e.g. ``executor.grip_time=0.31``),
    cached apart.
    """
    digest = pybullet_digest() + "".join(f"_{o.split('.', 1)[-1]}" for o in pybullet)
    planners, pyb = {}, None
    records = []
    for rho, D, n in cells:
        for seed in seeds:
            inst = None
            for name in PLANNERS:
                if not _applies(name, rho):
                    continue
                key = f"rho{rho:g}_D{D:g}_n{n}_s{seed}_{name}"
                plan_file, pb_file = CACHE / "plans" / f"{key}.json", CACHE / f"pybullet-{digest}" / f"{key}.json"
                rec = dict(rho=rho, D=D, n=n, seed=seed, planner=name)
                if plan_file.exists():
                    rec.update(json.loads(plan_file.read_text()))
                else:
                    inst = inst or random_instance(n=n, density=D, overlap=rho, seed=seed, goal="ordered")
                    if name not in planners:
                        cfg = compose_cfg(f"planner={name}", f"planner.time_limit={TIME_LIMIT}")
                        planners[name] = build(cfg.planner, "planner")
                    res = planners[name].solve(inst)
                    rec.update(
                        status=str(res.status),
                        plan_time=res.plan_time,
                        plan=None if res.plan is None else plan_to_dict(res.plan),
                    )
                    atomic_write_bytes(
                        plan_file,
                        json.dumps({k: rec[k] for k in ("status", "plan_time", "plan")}).encode(),
                    )
                if rec["plan"] is not None:
                    if pb_file.exists():
                        rec["pb"] = json.loads(pb_file.read_text())
                    else:
                        inst = inst or random_instance(n=n, density=D, overlap=rho, seed=seed, goal="ordered")
                        if pyb is None:
                            pyb = build(compose_cfg("executor=pybullet", *pybullet).executor, "executor")
                        r = pyb.execute(inst, plan_from_dict(rec["plan"]))
                        rec["pb"] = dict(
                            success=r.success,
                            message=r.message,
                            T=r.execution_time,
                            yielding=list(r.yielding),
                            cp=r.conflict_proportion,
                            n_yields=r.n_yields,
                            wall=r.wall_time,
                            op_log=r.meta["op_log"],
                        )
                        atomic_write_bytes(pb_file, json.dumps(rec["pb"]).encode())
                    print(
                        f"{key}: PyBullet T {rec['pb']['T']:.2f} s cp {rec['pb']['cp']:.3f}"
                        f"{'' if rec['pb']['success'] else ' FAILED: ' + rec['pb']['message']}",
                        file=log,
                        flush=True,
                    )
                else:
                    print(f"{key}: no plan ({rec['status']})", file=log, flush=True)
                records.append(rec)
    return records


def key_of(rec: dict) -> tuple:
    return (rec["rho"], rec["D"], rec["n"], rec["seed"], rec["planner"])


def instance_of(rec: dict):
    return random_instance(n=rec["n"], density=rec["D"], overlap=rec["rho"], seed=rec["seed"], goal="ordered")


def simulated(records) -> list[dict]:
    """The records with a plan that PyBullet executed successfully (the ground truth)."""
    return [r for r in records if r["plan"] is not None and r["pb"]["success"]]


# -- the FC parameters, from PyBullet's log of moves and grips ---------------------------------
def measure_fc(records) -> dict:
    """The FC parameters of the PyBullet arms, measured on the runs' ``op_log`` (fit seeds).

    * ``speed``: total horizontal length / total time of the level moves at carry
      height between table points (travel empty and carry loaded);
    * ``t_grasp`` / ``t_release``: mean descend + grip + ascend of the picks and
      of the places (:func:`executors_compare.op_spans`);
    * ``t_handoff``: mean receiver's last approach + exchange grip, plus what the
      two carries of a handoff take beyond their horizontal length at ``speed``
      (they climb to the handoff height and come down again), so that the
      chain lift - handoff - set-down lasts as long as in PyBullet;
    * ``rest_margin``: the margin whose FC rest points (:func:`cdar.model.rest_points`)
      make ``distance / speed`` fit, least squares, the first move of each arm
      from its rest pose and its return to it (joint-space moves in PyBullet,
      whose time is not proportional to the distance: the margin is an
      equivalent distance, not where PyBullet's tool rests).
    """
    level_len = level_time = 0.0
    spans: dict[str, list[float]] = {"pick": [], "place": [], "exchange": []}
    carries, rests = [], []  # handoff carries: (seconds, horizontal m); rest moves: (seconds, instance, arm, point)
    for rec in records:
        inst, plan = instance_of(rec), plan_from_dict(rec["plan"])
        log = rec["pb"]["op_log"]

        def on_table(q, inst=inst) -> bool:
            return 0.0 <= q[0] <= inst.width and 0.0 <= q[1] <= inst.height

        for k in (0, 1):
            mine = [e for e in log if e[0] == k]
            for j, (_, label, i, t0, t1, p0, p1) in enumerate(mine):
                flat = float(np.hypot(p1[0] - p0[0], p1[1] - p0[1]))
                level = all(abs(q[2] - CARRY_HEIGHT) < 1e-3 for q in (p0, p1))
                if label in ("travel", "carry") and on_table(p0) and on_table(p1) and level and t1 > t0:
                    level_len += flat
                    level_time += t1 - t0
                if label == "carry" and plan.actions[i].is_handoff and on_table(p0) and on_table(p1):
                    carries.append((t1 - t0, flat))
                if (j == 0 and label == "travel" and not on_table(p0)) or (j == len(mine) - 1 and label == "return"):
                    rests.append((t1 - t0, inst, k, p1 if label == "travel" else p0))
            for label, span in op_spans(log, k):
                spans[label].append(span)
    speed = level_len / level_time
    extra = statistics.mean(t - d / speed for t, d in carries) if carries else 0.0
    t_handoff = statistics.mean(spans["exchange"]) + 2.0 * extra

    def rest_error(m: float) -> float:
        err = 0.0
        for t, inst, k, q in rests:
            home = rest_points(inst, m)[k]
            err += (t - math.hypot(q[0] - home[0], q[1] - home[1]) / speed) ** 2
        return err

    margin = float(min(REST_MARGINS, key=rest_error))
    return {
        "speed": round(speed, 4),
        "t_grasp": round(statistics.mean(spans["pick"]), 4),
        "t_release": round(statistics.mean(spans["place"]), 4),
        "t_handoff": round(t_handoff, 4),
        "rest_margin": margin,
        "counts": {
            "level moves": level_len,
            "picks": len(spans["pick"]),
            "places": len(spans["place"]),
            "handoffs": len(spans["exchange"]),
            "rest moves": len(rests),
        },
    }


def fc_params(fc: dict) -> FCParams:
    return FCParams(**{k: v for k, v in fc.items() if k != "counts"})


# -- the kinematic executor against PyBullet ---------------------------------------------------
def execute(records, fc: FCParams, geometry: dict) -> list[dict]:
    """Each record's plan executed by the kinematic executor with ``fc`` and ``geometry``."""
    ex = KinematicExecutor(fc=fc, **geometry)
    out = []
    for rec in records:
        res = ex.execute(instance_of(rec), plan_from_dict(rec["plan"]))
        out.append(
            dict(
                T=res.execution_time,
                cp=res.conflict_proportion,
                ok=res.success,
                message=res.message,
                wall=res.wall_time,
            )
        )
    return out


def agreement(records, kin) -> dict:
    """Per plan the ratio kinematic / PyBullet execution time; per (rho, n) cell the mean conflict proportions.

    A plan agrees when the ratio is within ±:data:`WITHIN` and the kinematic execution
    succeeded (a kinematic execution with the arms touching counts as disagreeing).
    """
    ratios = [k["T"] / r["pb"]["T"] for r, k in zip(records, kin)]
    agree = [abs(x - 1.0) <= WITHIN and k["ok"] for x, k in zip(ratios, kin)]
    cells = {}
    for rho, n in sorted({(r["rho"], r["n"]) for r in records}):
        idx = [j for j, r in enumerate(records) if (r["rho"], r["n"]) == (rho, n)]
        kin_cp = statistics.mean(kin[j]["cp"] for j in idx)
        pb_cp = statistics.mean(records[j]["pb"]["cp"] for j in idx)
        cells[(rho, n)] = dict(plans=len(idx), kin=kin_cp, pb=pb_cp, diff=kin_cp - pb_cp)
    single = [a for a, r in zip(agree, records) if r["planner"] == "single"]
    return dict(
        ratios=ratios,
        agree=agree,
        share=sum(agree) / len(agree) if agree else math.nan,
        single=(sum(single), len(single)),
        cells=cells,
        cp_ok=all(abs(c["diff"]) <= CP_WITHIN for c in cells.values()),
        worst_cp=max((abs(c["diff"]) for c in cells.values()), default=math.nan),
    )


def fit_geometry(records, fc: FCParams, log=sys.stderr) -> tuple[dict, list]:
    """The conflict parameters of :data:`GRID` that fit PyBullet best on ``records`` (the fit seeds).

    Best: every (rho, n) cell's mean conflict proportion within ±:data:`CP_WITHIN`
    if any combination manages it, then the largest share of plans agreeing
    (:func:`agreement`), then the smallest worst cell difference.
    """
    tried = []
    for values in itertools.product(*GRID.values()):
        geometry = dict(zip(GRID, values))
        if (geometry["wrist_back"], geometry["wrist_side"]) not in ((0.0, 0.0), TOP_VIEW_WRIST):
            continue
        a = agreement(records, execute(records, fc, geometry))
        tried.append((geometry, a))
        print(
            f"fit {geometry}: {sum(a['agree'])}/{len(a['agree'])} within ±{WITHIN:.0%}, worst cell conflict "
            f"difference {a['worst_cp']:.3f}",
            file=log,
            flush=True,
        )
    best = min(tried, key=lambda ga: (not ga[1]["cp_ok"], -ga[1]["share"], ga[1]["worst_cp"]))
    return best[0], tried


def spread(tried, fc: FCParams, seed_sets: dict, log=sys.stderr) -> list[dict]:
    """Each configuration the fit tried (``tried``: :func:`fit_geometry`'s), scored on every set of
    ``seed_sets`` (a name: the records of those seeds): how far the choice among the grid's
    configurations moves the share on seeds the fit did not see.

    One dict per configuration: the configuration, and per set the number of plans agreeing.
    """
    out = []
    for geometry, on_fit in tried:
        row = {"geometry": geometry, "fit": sum(on_fit["agree"])}
        for name, records in seed_sets.items():
            row[name] = sum(agreement(records, execute(records, fc, geometry))["agree"])
        print(f"spread {geometry}: " + ", ".join(f"{k} {row[k]}" for k in ("fit", *seed_sets)), file=log, flush=True)
        out.append(row)
    return out


def spread_report(rows: list[dict], geometry: dict, counts: dict) -> list[str]:
    """The report's paragraph on :func:`spread`: per wrist setting, the range of each set's share over
    the configurations and the rank correlation (Spearman) of the sets' shares; the fitted and the best
    held-out configuration. ``counts``: each set's number of plans (``fit`` and those of ``rows``)."""
    names = {
        "fit": f"fit seeds {FIT_SEEDS.start}-{FIT_SEEDS.stop - 1}",
        "held-out": f"held-out {HELD_OUT.start}-{HELD_OUT.stop - 1}",
        "second": f"seeds {HELD_OUT_2.start}-{HELD_OUT_2.stop - 1}",
    }
    short = {"fit": "fit", "held-out": "held-out", "second": f"{HELD_OUT_2.start}-{HELD_OUT_2.stop - 1}"}
    df = pd.DataFrame([{k: r[k] for k in names} for r in rows])
    wrist = np.array([r["geometry"]["wrist_back"] > 0 for r in rows])
    pairs = list(itertools.combinations(names, 2))
    table = [
        "| configurations | "
        + " | ".join(f"{names[k]} (of {counts[k]})" for k in names)
        + " | "
        + " | ".join(f"rank correlation {short[a]} / {short[b]}" for a, b in pairs)
        + " |",
        "|---|" + "---:|" * (len(names) + len(pairs)),
    ]
    for label, mask in (("all", np.ones_like(wrist)), ("with the wrist disc", wrist), ("without it", ~wrist)):
        part = df[mask]
        corr = part.corr(method="spearman")
        table.append(
            f"| {label} ({len(part)}) | "
            + " | ".join(f"{part[k].min()}-{part[k].max()} (sd {part[k].std():.1f})" for k in names)
            + " | "
            + " | ".join(f"{corr.loc[a, b]:.2f}" for a, b in pairs)
            + " |"
        )
    best = max(rows, key=lambda r: r["held-out"])
    chosen = next(r for r in rows if r["geometry"] == geometry)
    return [
        f"How far the choice of the configuration moves the share: each of the {len(rows)} configurations of "
        "the grid scored on the fit seeds and on both held-out sets (plans within ±10%; sd: standard deviation "
        "over the configurations):",
        "",
        *table,
        "",
        f"The fitted configuration: {chosen['fit']}, {chosen['held-out']} and {chosen['second']}. The best on the "
        f"held-out seeds: {best['held-out']} ("
        + ", ".join(f"{k} {v}" for k, v in best["geometry"].items())
        + f"; {best['fit']} on the fit seeds, {best['second']} on seeds {HELD_OUT_2.start}-{HELD_OUT_2.stop - 1}). "
        "Where the rank correlation between two sets is near 0, which of those configurations is best is a "
        "draw of the seeds, and a difference of a few plans between them is not a difference of the model.",
        "",
    ]


def agreement_figure(sets: dict) -> Figure:
    """Per held-out plan, the kinematic / PyBullet execution-time ratio against PyBullet's time, and per
    (rho, n) cell the two executors' mean conflict proportions; ``sets``: a label -> (records, kinematic
    results) of the two held-out sets, the first drawn filled, the second open. The ±10 % and ±0.03 bands
    of the targets are shaded."""
    scored = {label: agreement(records, kin) for label, (records, kin) in sets.items()}
    with matplotlib.rc_context(RC):
        fig = Figure(figsize=(DOUBLE_COLUMN, 0.42 * DOUBLE_COLUMN), layout="constrained")
        ax, bx = fig.subplots(1, 2, width_ratios=(1.6, 1))
        ax.axhspan(1 - WITHIN, 1 + WITHIN, color="0.92", zorder=0)
        ax.axhline(1.0, color="0.6", lw=0.6, zorder=1)
        texts = []
        for (label, (records, _)), fill in zip(sets.items(), (True, False)):
            a = scored[label]
            texts.append(f"{label}: {sum(a['agree'])}/{len(a['agree'])}")
            for planner in PLANNERS:
                idx = [j for j, r in enumerate(records) if r["planner"] == planner]
                style = planner_style(planner)
                colours = [rho_color(records[j]["rho"]) for j in idx]
                ax.scatter(
                    [records[j]["pb"]["T"] for j in idx],
                    [a["ratios"][j] for j in idx],
                    s=10,
                    marker=style["marker"],
                    facecolors=colours if fill else "none",
                    edgecolors=colours,
                    linewidths=0.6,
                    zorder=2,
                )
            cells = a["cells"]
            bx.scatter(
                [c["pb"] for c in cells.values()],
                [c["kin"] for c in cells.values()],
                s=18,
                marker="o",
                facecolors=[rho_color(rho) for rho, _ in cells] if fill else "none",
                edgecolors=[rho_color(rho) for rho, _ in cells],
                linewidths=0.8,
                zorder=2,
            )
        ax.set(
            xlabel="PyBullet execution time (s)",
            ylabel="kinematic / PyBullet",
            title=f"(a) per plan, within ±{WITHIN:.0%}: " + ", ".join(texts),
        )
        top = 1.15 * max(0.1, *(max(c["pb"], c["kin"]) for a in scored.values() for c in a["cells"].values()))
        line = np.array([0.0, top])
        bx.fill_between(line, line - CP_WITHIN, line + CP_WITHIN, color="0.92", zorder=0)
        bx.plot(line, line, color="0.6", lw=0.6, zorder=1)
        bx.set(
            xlim=(0, top),
            ylim=(0, top),
            xlabel="PyBullet",
            ylabel="kinematic",
            title=f"(b) conflict proportion of (rho, n), ±{CP_WITHIN}",
        )
        handles = [
            Line2D([], [], ls="", marker=planner_style(p)["marker"], color="0.3", label=planner_style(p)["label"])
            for p in PLANNERS
        ]
        handles += [Patch(color=rho_color(rho), label=f"rho = {rho:g}") for rho in sorted({c[0] for c in CELLS})]
        handles += [
            Line2D([], [], ls="", marker="o", color="0.3", label=f"filled: {list(sets)[0]}"),
            Line2D([], [], ls="", marker="o", mfc="none", color="0.3", label=f"open: {list(sets)[-1]}"),
        ]
        fig.legend(handles=handles, loc="outside lower center", ncols=5, frameon=False)
    return fig


# -- configuration files ------------------------------------------------------------------------
def fc_yaml(fc: dict, n_plans: int) -> str:
    c = fc["counts"]
    return (
        "# FC parameters of the PyBullet UR5e arms (executor=pybullet, default settings), measured by\n"
        f"# `{COMMAND}` on the PyBullet runs of its fit seeds ({n_plans} plans: {c['picks']} picks,\n"
        f"# {c['places']} places, {c['handoffs']} handoffs, {c['level moves']:.1f} m of level moves, "
        f"{c['rest moves']} moves from and to rest).\n"
        "# speed: horizontal length / time of level travel and carry moves; t_grasp: descend + grip + ascend;\n"
        "# t_release: descend + release + ascend; t_handoff: the receiver's last approach + exchange, plus the\n"
        "# two handoff carries' climb and descent; rest_margin: the rest points' margin that fits PyBullet's\n"
        "# joint-space moves from and to rest (an equivalent distance; see the script's measure_fc).\n"
        + "".join(f"{k}: {fc[k]}\n" for k in FC_KEYS)
    )


def executor_yaml(geometry: dict, n_plans: int) -> str:
    return (
        "# The kinematic executor calibrated to the PyBullet UR5e arms: its conflict parameters as fitted by\n"
        f"# `{COMMAND}` on {n_plans} plans of its fit seeds (use with fc=ur5e, whose durations\n"
        "# the same script measures). arm_radius and clearance: the top-view capsules and the gap kept between\n"
        "# them; resume_time: the dwell of a yielding arm before it re-approaches (PyBullet's yielding arm\n"
        "# waits until its way is clear by 1.5 margins and comes back via carry height); wrist_back and\n"
        "# wrist_side: where the disc of the wrist is (0: none), from the UR5e's forward kinematics.\n"
        "# Keys and defaults: the constructor of cdar.executors.kinematic.KinematicExecutor, and `name`.\n"
        "defaults:\n  - base_kinematic\n\n"
        "fc: ${fc}  # the run's FC model: the executor moves at its speed and durations\n"
        + "".join(f"{k}: {geometry[k]}\n" for k in GRID)
    )


def kept_fc(fc: dict) -> dict:
    """The measured FC parameters that cdar/conf/fc/ur5e.yaml keeps: those within :data:`FC_KEEP` of its values.

    Re-running the PyBullet executor can move a measured duration by a last
    digit; the file keeps its value then, so that the runs that use it stay
    as they were.
    """
    if not FC_FILE.exists():
        return {}
    known = yaml.safe_load(FC_FILE.read_text()) or {}
    return {
        k: known[k]
        for k in FC_KEYS
        if isinstance(known.get(k), (int, float)) and known[k] != fc[k] and abs(known[k] - fc[k]) <= FC_KEEP
    }


def write_configs(fc: dict, geometry: dict, n_plans: int) -> None:
    written = {**fc, **kept_fc(fc)}
    atomic_write_bytes(FC_FILE, fc_yaml(written, n_plans).encode())
    atomic_write_bytes(EXECUTOR_FILE, executor_yaml(geometry, n_plans).encode())
    # What a run composes with fc=ur5e executor=kinematic_ur5e must be what was written.
    ex = build(compose_cfg("executor=kinematic_ur5e").executor, "executor")
    assert ex.fc == fc_params(written), (ex.fc, written)
    assert all(getattr(ex, k) == v for k, v in geometry.items()), geometry


# -- the report ---------------------------------------------------------------------------------
def _rng(xs) -> str:
    return f"{min(xs):.2f}-{max(xs):.2f}" if xs else "–"


def self_agreement(held, perturbed) -> list:
    """Per held-out plan: PyBullet's execution time with :data:`PERTURBED` over its own (None if that run failed)."""
    again = {key_of(r): r["pb"]["T"] for r in perturbed}
    return [again[key_of(r)] / r["pb"]["T"] if key_of(r) in again else None for r in held]


def second_held_out(held, kin, held2, kin2) -> str:
    """A paragraph: the share on the second held-out set :data:`HELD_OUT_2`, and pooled with the first."""
    a2 = agreement(held2, kin2)
    both = agreement(held + held2, kin + kin2)
    lo2, hi2 = mean_ci([float(x) for x in a2["agree"]])
    lo, hi = mean_ci([float(x) for x in both["agree"]])
    s1, s2 = a2["single"]
    return (
        f"A second held-out set, seeds {HELD_OUT_2.start}-{HELD_OUT_2.stop - 1} of the same cells ({len(held2)} "
        f"plans PyBullet executed): {sum(a2['agree'])} within ±10% ({a2['share']:.1%}, 95% bootstrap interval "
        f"{lo2:.1%}-{hi2:.1%}; single-arm plans {s1} of {s2}), worst (rho, n) cell conflict difference "
        f"{a2['worst_cp']:.3f}. The two held-out sets together: {sum(both['agree'])} of {len(both['agree'])} "
        f"({both['share']:.1%}, {lo:.1%}-{hi:.1%})."
    )


def report(
    held, kin, default_kin, perturbed, fc, geometry, tried, n_fit, machine, took, second=None, spread_rows=None
) -> str:
    a, d = agreement(held, kin), agreement(held, default_kin)
    own = self_agreement(held, perturbed)
    by_rho = [
        "| rho | plans | kinematic within ±10% of PyBullet | PyBullet, grip +10 ms, within ±10% of PyBullet "
        "| its ratio (median, range) |",
        "|---:|---:|---:|---:|---:|",
    ]
    for rho in sorted({r["rho"] for r in held}):
        idx = [j for j, r in enumerate(held) if r["rho"] == rho]
        xs = [own[j] for j in idx if own[j] is not None]
        by_rho.append(
            f"| {rho:g} | {len(idx)} | {sum(a['agree'][j] for j in idx)} "
            f"| {sum(abs(x - 1) <= WITHIN for x in xs)} of {len(xs)} "
            f"| {statistics.median(xs):.3f}, {_rng(xs)} |"
        )
    own_ok = [x for x in own if x is not None]
    noise = (
        f"PyBullet against itself: executed again with a 10 ms longer grip (`{' '.join(PERTURBED)}`, which "
        f"should lengthen each execution by about 1 %), {sum(abs(x - 1) <= WITHIN for x in own_ok)} of the "
        f"{len(own_ok)} held-out plans it executed again take within ±10% of their first time (ratios in the "
        "table above). Where the arms share the table a small change of timing changes who yields when, and "
        "the execution time moves by more than the 1 % the change adds, but seldom by 10 %: PyBullet's own "
        "spread leaves room for the target, and the kinematic executor's misses are its own."
    )
    rows = [
        "| rho | D | n | planner | plans | within ±10% | ratio kin / PB (median) | range "
        "| conflict kin | conflict PB |",
        "|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|",
    ]
    for rho, D, n in CELLS:
        for p in PLANNERS:
            idx = [j for j, r in enumerate(held) if (r["rho"], r["D"], r["n"], r["planner"]) == (rho, D, n, p)]
            if not idx:
                continue
            xs = [a["ratios"][j] for j in idx]
            rows.append(
                f"| {rho:g} | {D:g} | {n} | {p} | {len(idx)} | {sum(a['agree'][j] for j in idx)} "
                f"| {statistics.median(xs):.3f} | {_rng(xs)} | {statistics.mean(kin[j]['cp'] for j in idx):.3f} "
                f"| {statistics.mean(held[j]['pb']['cp'] for j in idx):.3f} |"
            )
    cells = [
        "| rho | n | plans | conflict kin | conflict PB | difference | within ±0.03 |",
        "|---:|---:|---:|---:|---:|---:|---|",
    ]
    for (rho, n), c in a["cells"].items():
        cells.append(
            f"| {rho:g} | {n} | {c['plans']} | {c['kin']:.3f} | {c['pb']:.3f} | {c['diff']:+.3f} "
            f"| {'yes' if abs(c['diff']) <= CP_WITHIN else 'no'} |"
        )
    paper, plain, kept = FCParams(), KinematicExecutor(), kept_fc(fc)
    params = [
        "| parameter | fitted | default (fc=default, executor=kinematic) |",
        "|---|---:|---:|",
        *(
            f"| fc.{k} | {fc[k]}{f' (file: {kept[k]})' if k in kept else ''} "
            f"| {'t_d' if getattr(paper, k) is None else getattr(paper, k)} |"
            for k in FC_KEYS
        ),
        *(f"| executor.{k} | {geometry[k]} | {getattr(plain, k)} |" for k in GRID),
    ]
    if kept:
        params += [
            "",
            f"cdar/conf/fc/ur5e.yaml keeps {', '.join(f'{k} {v}' for k, v in kept.items())}: within {FC_KEEP} s "
            "of what these runs measure, so that the runs that use the file stay as they were.",
        ]
    ranked = sorted(tried, key=lambda ga: (not ga[1]["cp_ok"], -ga[1]["share"], ga[1]["worst_cp"]))
    grid = [
        "| " + " | ".join(GRID) + " | within ±10% (fit seeds) | worst cell conflict difference |",
        "|" + "---:|" * (len(GRID) + 2),
        *(
            "| " + " | ".join(str(g[k]) for k in GRID) + f" | {sum(t['agree'])}/{len(t['agree'])} "
            f"| {t['worst_cp']:.3f} |"
            for g, t in ranked[:5]
        ),
    ]
    met = a["share"] >= SHARE and a["cp_ok"]
    s1, s2 = a["single"]
    walls = [k["wall"] for k in kin]
    dwalls = [k["wall"] for k in default_kin]
    # How far the share could move with other seeds of the same cells: the plans resampled.
    lo, hi = mean_ci([float(x) for x in a["agree"]])
    verdict = (
        f"**{'Target met' if met else 'Target missed'}**: on the {len(held)} held-out plans (seeds "
        f"{HELD_OUT.start}-{HELD_OUT.stop - 1}) the kinematic execution time is within ±10% of PyBullet's on "
        f"{sum(a['agree'])} ({a['share']:.1%}, 95% bootstrap interval over the plans {lo:.1%}-{hi:.1%}; "
        f"target >= 90%; single-arm plans {s1} of {s2}); ratio median "
        f"{statistics.median(a['ratios']):.3f}, range {_rng(a['ratios'])}; the mean conflict proportions of the "
        f"(rho, n) cells differ by at most {a['worst_cp']:.3f} (target 0.03). With the fitted FC parameters but the "
        f"executor's default conflict parameters: {sum(d['agree'])} within ±10% ({d['share']:.1%}), worst cell "
        f"difference {d['worst_cp']:.3f}."
    )
    speed = (
        f"Kinematic executor speed on the held-out plans: {sum(walls):.1f} s wall in all "
        f"(median {statistics.median(walls) * 1000:.0f} ms a plan) with the calibrated parameters, against "
        f"{sum(dwalls):.1f} s (median {statistics.median(dwalls) * 1000:.0f} ms) with the default conflict "
        f"parameters on the same FC timing."
    )
    failed = [(r, k) for r, k in zip(held, kin) if not k["ok"]]
    notes = "".join(
        f"\n- kinematic failed: rho={r['rho']:g} D={r['D']:g} n={r['n']} seed={r['seed']} {r['planner']}: "
        f"{k['message']}"
        for r, k in failed
    )
    return "\n".join(
        [
            SECTION,
            "",
            f"`{COMMAND}` (took {took:.0f} s, PyBullet runs from the cache in benchmarks/out/). Ordered goals, "
            f"default tables (rho = 1: 0.6 x 0.6), cells rho in {{0, 0.5, 1}} x D in {{0.2, 0.3}} x n in "
            f"{{10, 20}}; plans by MCHS, Split, Greedy and, at rho = 1, Single (arm 0 alone), {TIME_LIMIT:g} s "
            f"each; every valid plan executed by `executor=pybullet` (the ground truth) and by the kinematic "
            f"executor. Fitted on seeds {FIT_SEEDS.start}-{FIT_SEEDS.stop - 1} ({n_fit} plans PyBullet executed), "
            f"scored on seeds {HELD_OUT.start}-{HELD_OUT.stop - 1}"
            + (f" (and on seeds {HELD_OUT_2.start}-{HELD_OUT_2.stop - 1}, a second held-out set)" if second else "")
            + ". The FC parameters are measured on PyBullet's "
            "log of moves and grips (`measure_fc`), written to cdar/conf/fc/ur5e.yaml; the conflict parameters "
            "are the best of a grid (`fit_geometry`), written to cdar/conf/executor/kinematic_ur5e.yaml: "
            "`fc=ur5e executor=kinematic_ur5e` runs the calibrated kinematic executor. Execution time: simulated "
            "seconds until both arms are back at rest; conflict proportion: yielding seconds of both arms over "
            "twice the execution time (the same definition in both executors).",
            "",
            machine,
            "",
            *params,
            "",
            "Best conflict parameters of the grid, on the fit seeds:",
            "",
            *grid,
            "",
            "Held-out seeds:",
            "",
            *rows,
            "",
            *cells,
            "",
            *by_rho,
            "",
            *(
                [f"![The kinematic executor against PyBullet on the held-out plans](figures/{FIGURE.name})", ""]
                if second
                else []
            ),
            verdict,
            "",
            *([second_held_out(held, kin, *second), ""] if second else []),
            *(
                spread_report(spread_rows, geometry, {"fit": n_fit, "held-out": len(held), "second": len(second[0])})
                if spread_rows and second
                else []
            ),
            noise,
            "",
            speed + notes,
            "",
        ]
    )


def check(records, overrides) -> str:
    """Agreement with PyBullet and time of the kinematic executor ``fc=ur5e`` + ``overrides`` on ``records`` (a line).

    Run it from another checkout (``PYTHONPATH=../other``) to score that checkout's kinematic
    executor and configs on the same plans and PyBullet runs.
    """
    ex = build(compose_cfg(*overrides).executor, "executor")
    runs = [(instance_of(r), plan_from_dict(r["plan"])) for r in records]
    cpu0, wall0 = time.process_time(), time.perf_counter()
    results = [ex.execute(inst, plan) for inst, plan in runs]
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    a = agreement(records, [dict(T=r.execution_time, cp=r.conflict_proportion, ok=r.success) for r in results])
    return (
        f"fc=ur5e {' '.join(overrides)}: {sum(a['agree'])} of {len(runs)} held-out plans within ±10% "
        f"({a['share']:.1%}), worst (rho, n) cell conflict difference {a['worst_cp']:.3f}; {wall:.1f} s wall, "
        f"{cpu:.1f} s CPU (median {statistics.median(r.wall_time for r in results) * 1000:.0f} ms a plan); "
        f"cdar from {Path(build.__code__.co_filename).parent}"
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="write the two configs and the README section")
    ap.add_argument("--collect", action="store_true", help="only plan and simulate (fill the cache)")
    ap.add_argument("--quick", action="store_true", help="one seed of the first cell (a smoke run; never --write)")
    ap.add_argument(
        "--check",
        nargs="+",
        metavar="OVERRIDE",
        help="only score and time fc=ur5e with these overrides (e.g. executor=kinematic) on the held-out plans",
    )
    args = ap.parse_args(argv)
    load0 = os.getloadavg()
    started = time.perf_counter()
    if args.quick:
        records = simulated(collect(CELLS[:1], range(1)))
        fit, held = records, records
    else:
        records = simulated(collect(CELLS, range(FIT_SEEDS.start, HELD_OUT_2.stop)))
        fit = [r for r in records if r["seed"] in FIT_SEEDS]
        held = [r for r in records if r["seed"] in HELD_OUT]
        held2 = [r for r in records if r["seed"] in HELD_OUT_2]
    if args.collect:
        collect(CELLS, HELD_OUT, PERTURBED)
        return 0
    if args.check:
        print(check(held, args.check))
        return 0
    fc = measure_fc(fit)
    geometry, tried = fit_geometry(fit, fc_params(fc))
    if args.write and not args.quick:
        write_configs(fc, geometry, len(fit))
    kin = execute(held, fc_params(fc), geometry)
    default_kin = execute(held, fc_params(fc), {})
    second = (held2, execute(held2, fc_params(fc), geometry)) if not args.quick else None
    spread_rows = spread(tried, fc_params(fc), {"held-out": held, "second": held2}) if not args.quick else None
    perturbed = simulated(collect(*((CELLS[:1], range(1)) if args.quick else (CELLS, HELD_OUT)), PERTURBED))
    took = time.perf_counter() - started
    machine = machine_line(load0, os.getloadavg())
    body = report(held, kin, default_kin, perturbed, fc, geometry, tried, len(fit), machine, took, second, spread_rows)
    sys.stdout.write(body)
    if args.write and not args.quick:
        sets = {
            f"seeds {HELD_OUT.start}-{HELD_OUT.stop - 1}": (held, kin),
            f"seeds {HELD_OUT_2.start}-{HELD_OUT_2.stop - 1}": second,
        }
        save_figure(agreement_figure(sets), FIGURE, dpi=SCREEN_DPI)
        write_section(body, SECTION, after=COMPARE_SECTION)
        print(f"wrote {FC_FILE}, {EXECUTOR_FILE}, {FIGURE} and {README}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
