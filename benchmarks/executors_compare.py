"""Kinematic vs PyBullet executor with the calibrated UR5e parameters (the motion-time agreement target).

    python benchmarks/executors_compare.py            # markdown report on stdout
    python benchmarks/executors_compare.py --write    # ... and into benchmarks/README.md

The target: "With the calibrated parameters (fc=ur5e), the kinematic
executor's motion time (execution time minus the fixed pick/place/handoff
durations) is within 25% of PyBullet's on the same plans, and both rank MCHS,
Split and Greedy the same way on the benchmark cells."

Cells: ordered-goal instances (:func:`cdar.generators.random_instance`, default
tables) at rho = 0.5 with D in {0.2, 0.3} and n in {10, 20}, plus one rho = 1
cell (D = 0.3, n = 10); seeds 0-4 in every cell. Each instance is planned
with MCHS, Split and Greedy (``time_limit`` 30 s each); every valid plan is
executed once by ``executor=kinematic_ur5e`` (the kinematic executor calibrated
by benchmarks/calibrate_executors.py) and once by ``executor=pybullet``,
both built from the project's composed Hydra config with ``fc=ur5e``, so both
read cdar/conf/fc/ur5e.yaml (no number of it is copied here).

Fixed durations and motion time (what is subtracted)
    Per arm ``k`` and per plan, with the calibrated ``t_grasp``, ``t_release``
    and ``t_handoff`` of cdar/conf/fc/ur5e.yaml, each counted once per arm-action::

        F_k = t_grasp   * (pick-n-places by k + handoffs k gives)      # picks by k
            + t_release * (pick-n-places by k + handoffs k receives)   # places by k
            + t_handoff * (handoffs k gives or receives)               # exchanges k takes part in

    (a handoff therefore charges ``t_handoff`` to both of its arms, as the FC
    model has both holding for that span). The *motion time* of an execution is
    ``T - max(F_0, F_1)``: its execution time ``T`` minus the fixed durations
    of the arm that has the most of them (for a one-arm plan, exactly that
    arm's fixed time; subtracting ``F_0 + F_1`` would count the two arms'
    parallel operations twice). The same ``F_k`` is subtracted from both
    executors' times, so the motion-time ratio compares the time spent
    travelling, carrying, waiting and yielding.

    The kinematic executor spends exactly these durations on its operations
    (it takes them from the FC model). The PyBullet executor does not read
    them: its gripper closes or opens for its own ``grip_time`` (0.3 s by
    default, shorter than the calibrated t_grasp) and its descents and ascents are
    motions; cdar/conf/fc/ur5e.yaml's ``t_grasp`` / ``t_release`` are the mean
    descend + grip + ascend spans and ``t_handoff`` the mean receiver approach
    + exchange (plus the handoff carries' climb) measured on PyBullet by
    benchmarks/calibrate_executors.py. So for
    PyBullet the subtracted ``F_k`` is the calibrated (mean) value, not the
    run's own spans; the column "PB own fixed / calibrated" is the ratio of the
    same spans read from the run's ``meta["op_log"]`` (summed over both arms)
    to ``F_0 + F_1``, to show how far that approximation is off.

Two diagnostic columns (not the target's measure, which is the one above):
"FC (no conflicts) motion / PB" is the FC makespan under cdar/conf/fc/ur5e.yaml
(= the kinematic executor with conflicts off) minus ``max(F_0, F_1)``, over
PyBullet's motion time: the part of the gap that is not yielding. "kin / PB,
PB own fixed" subtracts from PyBullet's time its own spans (per arm, the
larger of the two) instead of the calibrated ones.

Reported per cell and planner, over the plans whose two executions both
succeeded: medians of the kinematic and PyBullet execution and motion times,
the median ratio kinematic / PyBullet motion time and the share of plans with
that ratio within 0.75-1.25, the mean conflict proportions. Per cell: the
planners ranked by mean execution time (over the seeds where all three
planners' plans executed successfully on both executors) for each executor,
and whether the two rankings agree.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from pathlib import Path

from hydra import compose, initialize_config_dir
from machine import machine_line

from cdar.formats import atomic_write_bytes
from cdar.generators import random_instance
from cdar.resources import CONF_DIR
from cdar.run import build
from cdar.timing import fc_makespan

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "benchmarks" / "README.md"
SECTION = "### Kinematic vs PyBullet (fc=ur5e)"
PLANNERS = ("mchs", "split", "greedy")
#: (rho, D, n) cells; the last is the rho = 1 cell (0.6 x 0.6 table, Fig. 10).
CELLS = [(0.5, 0.2, 10), (0.5, 0.2, 20), (0.5, 0.3, 10), (0.5, 0.3, 20), (1.0, 0.3, 10)]
SEEDS = range(5)
TIME_LIMIT = 30.0
WITHIN = 0.25


def compose_cfg(*overrides: str):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name="config", overrides=["fc=ur5e", *overrides])


def fixed_durations(plan, fc) -> tuple[float, float]:
    """``(F_0, F_1)``: each arm's calibrated pick, place and exchange seconds (see the module text).

    >>> from cdar.plan import Action, Plan
    >>> from cdar.timing import FCParams
    >>> fc = FCParams(1.0, 1.0, 2.0, 0.5)
    >>> plan = Plan("steps", (Action(0, (0,), (0, 0), (1, 1), 0, 1), Action(1, (0, 1), (0, 0), (1, 1), 1, 2)))
    >>> fixed_durations(plan, fc)   # arm 0: 2 picks, 1 place, 1 exchange; arm 1: 1 place, 1 exchange
    (4.5, 2.5)
    """
    out = [0.0, 0.0]
    for a in plan.actions:
        give, take = a.arms[0], a.arms[-1]
        out[give] += fc.t_grasp
        out[take] += fc.t_release
        if a.is_handoff:
            out[give] += fc.t_handoff
            out[take] += fc.t_handoff
    return out[0], out[1]


def op_spans(op_log, k: int) -> list[tuple[str, float]]:
    """Arm ``k``'s fixed spans in one PyBullet run's ``op_log``: ``(label, seconds)`` in order.

    A pick or a place spans its descend, grip and ascend; an exchange the
    receiver's last approach and the exchange grip (the giver's part of an
    exchange is not a span of its own there, so it is not counted).

    >>> log = [(0, "descend", 0, 1.0, 1.1, 0, 0), (0, "pick", 0, 1.1, 1.4, 0, 0), (0, "ascend", 0, 1.4, 1.5, 0, 0)]
    >>> [(label, round(s, 9)) for label, s in op_spans(log, 0)]
    [('pick', 0.5)]
    """
    log = [e for e in op_log if e[0] == k]
    out = []
    for j, (_, label, _, _, t1, _, _) in enumerate(log):
        if label in ("pick", "place") and 0 < j < len(log) - 1:
            out.append((label, log[j + 1][4] - log[j - 1][3]))
        elif label == "exchange" and j > 0:
            out.append((label, t1 - log[j - 1][3]))
    return out


def pybullet_own_fixed(op_log) -> tuple[float, float]:
    """Per arm: the sum of its own fixed spans (:func:`op_spans`) in one run's ``op_log`` (s)."""
    return (sum(s for _, s in op_spans(op_log, 0)), sum(s for _, s in op_spans(op_log, 1)))


def run(cells, seeds, log=sys.stderr) -> list[dict]:
    cfg_k = compose_cfg("executor=kinematic_ur5e")
    cfg_p = compose_cfg("executor=pybullet")
    kin, pyb = build(cfg_k.executor, "executor"), build(cfg_p.executor, "executor")
    fc = kin.fc
    planners = {
        p: build(compose_cfg(f"planner={p}", f"planner.time_limit={TIME_LIMIT}").planner, "planner") for p in PLANNERS
    }
    rows = []
    for rho, D, n in cells:
        for seed in seeds:
            inst = random_instance(n=n, density=D, overlap=rho, seed=seed, goal="ordered")
            for name, planner in planners.items():
                row = dict(rho=rho, D=D, n=n, seed=seed, planner=name)
                res = planner.solve(inst)
                row["plan_time"] = res.plan_time
                if res.plan is None:
                    row["status"] = res.status
                    rows.append(row)
                    print(f"rho={rho} D={D} n={n} seed={seed} {name}: no plan ({res.status})", file=log, flush=True)
                    continue
                plan = res.plan
                f0, f1 = fixed_durations(plan, fc)
                rk, rp = kin.execute(inst, plan), pyb.execute(inst, plan)
                own = pybullet_own_fixed(rp.meta["op_log"])
                row.update(
                    status="ok",
                    actions=len(plan.actions),
                    handoffs=sum(a.is_handoff for a in plan.actions),
                    F=(f0, f1),
                    k_ok=rk.success,
                    k_msg=rk.message,
                    p_ok=rp.success,
                    p_msg=rp.message,
                    k_T=rk.execution_time,
                    p_T=rp.execution_time,
                    k_M=rk.execution_time - max(f0, f1),
                    p_M=rp.execution_time - max(f0, f1),
                    k_cp=rk.conflict_proportion,
                    p_cp=rp.conflict_proportion,
                    p_own=sum(own) / (f0 + f1) if f0 + f1 > 0 else math.nan,
                    p_M_own=rp.execution_time - max(own),
                    fc_M=fc_makespan(inst, plan, fc) - max(f0, f1),
                    k_wall=rk.wall_time,
                    p_wall=rp.wall_time,
                    p_contact=rp.meta["arm_contact_time"],
                    k_contact=rk.meta["contact_time"],
                )
                rows.append(row)
                print(
                    f"rho={rho} D={D} n={n} seed={seed} {name}: T kin {rk.execution_time:.1f} pb "
                    f"{rp.execution_time:.1f}; M kin {row['k_M']:.1f} pb {row['p_M']:.1f}"
                    f"{'' if rk.success else ' KIN FAILED: ' + rk.message}"
                    f"{'' if rp.success else ' PB FAILED: ' + rp.message} "
                    f"(plan {res.plan_time:.1f} s, pb wall {rp.wall_time:.1f} s)",
                    file=log,
                    flush=True,
                )
    return rows


def _med(xs) -> str:
    return f"{statistics.median(xs):.1f}" if xs else "–"


def report(rows, cells, seeds) -> tuple[str, dict]:
    lines = [
        "| rho | D | n | planner | plans | both ok | kin T (s) | PB T (s) | kin motion (s) | PB motion (s) "
        "| motion kin / PB (median) | within ±25% | conflict kin | conflict PB | PB own fixed / calibrated "
        "| FC (no conflicts) motion / PB | kin / PB, PB own fixed (within ±25%) |",
        "|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    rank_lines = [
        "| rho | D | n | seeds (all 3 planners ok) | kinematic ranking (mean T, s) "
        "| PyBullet ranking (mean T, s) | agree |",
        "|---:|---:|---:|---|---|---|---|",
    ]
    all_ratios, all_own, row_medians, agree_cells, failures = [], [], [], 0, []
    for rho, D, n in cells:
        cell = [r for r in rows if (r["rho"], r["D"], r["n"]) == (rho, D, n)]
        for p in PLANNERS:
            rs = [r for r in cell if r["planner"] == p]
            planned = [r for r in rs if r["status"] == "ok"]
            good = [r for r in planned if r["k_ok"] and r["p_ok"]]
            failures += [r for r in planned if not (r["k_ok"] and r["p_ok"])]
            ratios = [r["k_M"] / r["p_M"] for r in good]
            all_ratios += ratios
            if ratios:
                row_medians.append(statistics.median(ratios))
            within = sum(abs(x - 1) <= WITHIN for x in ratios)
            own_ratios = [r["k_M"] / r["p_M_own"] for r in good]
            own_within = sum(abs(x - 1) <= WITHIN for x in own_ratios)
            all_own += own_ratios
            lines.append(
                f"| {rho:g} | {D:g} | {n} | {p} | {len(planned)}/{len(rs)} | {len(good)} "
                f"| {_med([r['k_T'] for r in good])} | {_med([r['p_T'] for r in good])} "
                f"| {_med([r['k_M'] for r in good])} | {_med([r['p_M'] for r in good])} "
                f"| {statistics.median(ratios):.2f} | {within}/{len(good)} "
                f"| {statistics.mean(r['k_cp'] for r in good):.3f} | {statistics.mean(r['p_cp'] for r in good):.3f} "
                f"| {statistics.median(r['p_own'] for r in good):.2f} "
                f"| {statistics.median(r['fc_M'] / r['p_M'] for r in good):.2f} "
                f"| {statistics.median(r['k_M'] / r['p_M_own'] for r in good):.2f} ({own_within}/{len(good)}) |"
                if good
                else f"| {rho:g} | {D:g} | {n} | {p} | {len(planned)}/{len(rs)} | 0 |" + " – |" * 11
            )
        common = [
            s
            for s in seeds
            if all(
                any(
                    r["planner"] == p and r["seed"] == s and r["status"] == "ok" and r["k_ok"] and r["p_ok"]
                    for r in cell
                )
                for p in PLANNERS
            )
        ]
        ranks = []
        for key in ("k_T", "p_T"):
            means = (
                {
                    p: statistics.mean(r[key] for r in cell if r["planner"] == p and r["seed"] in common)
                    for p in PLANNERS
                }
                if common
                else {}
            )
            order = sorted(means, key=means.get)
            ranks.append((order, means))
        agree = bool(common) and ranks[0][0] == ranks[1][0]
        agree_cells += agree
        fmt = lambda o, m: " < ".join(f"{p} ({m[p]:.1f})" for p in o) if o else "–"  # noqa: E731
        rank_lines.append(
            f"| {rho:g} | {D:g} | {n} | {', '.join(map(str, common)) or 'none'} "
            f"| {fmt(*ranks[0])} | {fmt(*ranks[1])} | {'yes' if agree else 'no'} |"
        )
    within_all = sum(abs(x - 1) <= WITHIN for x in all_ratios)
    good_all = [r for r in rows if r["status"] == "ok" and r["k_ok"] and r["p_ok"]]
    half = [r for r in good_all if r["rho"] == 0.5]
    summary = dict(
        n_plans=len(all_ratios),
        within=within_all,
        median_ratio=statistics.median(all_ratios) if all_ratios else math.nan,
        min_ratio=min(all_ratios, default=math.nan),
        max_ratio=max(all_ratios, default=math.nan),
        agree=agree_cells,
        cells=len(cells),
        failures=failures,
        rows=len(row_medians),
        rows_within=sum(abs(x - 1) <= WITHIN for x in row_medians),
        own_within=sum(abs(x - 1) <= WITHIN for x in all_own),
        own_median=statistics.median(all_own) if all_own else math.nan,
        own_frac=statistics.median(r["p_own"] for r in good_all) if good_all else math.nan,
        fc_median=statistics.median(r["fc_M"] / r["p_M"] for r in good_all) if good_all else math.nan,
        cp_k=statistics.mean(r["k_cp"] for r in half) if half else math.nan,
        cp_p=statistics.mean(r["p_cp"] for r in half) if half else math.nan,
    )
    text = (
        "\n".join(lines)
        + "\n\nRanking of the planners by mean execution time (lower first):\n\n"
        + "\n".join(rank_lines)
        + "\n"
    )
    return text, summary


def section(text, summary, machine, command, took) -> str:
    s = summary
    met_ratio = s["n_plans"] > 0 and s["within"] == s["n_plans"]
    met_rank = s["agree"] == s["cells"]
    verdict = ("**Target met**" if met_ratio and met_rank else "**Target missed**") + (
        f" (read per plan): the motion-time ratio kinematic / PyBullet is within ±25% on {s['within']} of "
        f"{s['n_plans']} plans (median {s['median_ratio']:.2f}, range {s['min_ratio']:.2f}-{s['max_ratio']:.2f}; "
        f"the per-row medians are within ±25% in {s['rows_within']} of {s['rows']} cell-planner rows), and the "
        f"two executors rank MCHS, Split and Greedy the same way in {s['agree']} of {s['cells']} cells."
    )
    diag = (
        f"Diagnostics, over all {s['n_plans']} plans: with PyBullet's own fixed spans subtracted instead "
        f"of the calibrated ones the ratio is within ±25% on {s['own_within']} (median {s['own_median']:.2f}); "
        f"PyBullet's own fixed spans are {s['own_frac']:.2f} of the calibrated ones (median); the FC makespan "
        f"(kinematic, conflicts off) gives a motion-time ratio of {s['fc_median']:.2f} (median); conflict "
        f"proportion kinematic {s['cp_k']:.3f} vs PyBullet {s['cp_p']:.3f} (means) at rho = 0.5."
    )
    fails = "".join(
        f"\n- failed execution: rho={r['rho']:g} D={r['D']:g} n={r['n']} seed={r['seed']} {r['planner']}: "
        f"{'kinematic: ' + r['k_msg'] if not r['k_ok'] else ''}"
        f"{' PyBullet: ' + r['p_msg'] if not r['p_ok'] else ''}"
        for r in s["failures"]
    )
    return "\n".join(
        [
            SECTION,
            "",
            f"`{command}` (the motion-time agreement target; took {took:.0f} s). Ordered goals, default tables, seeds "
            f"{SEEDS.start}-{SEEDS.stop - 1} per cell; plans by MCHS, Split and Greedy (time limit {TIME_LIMIT:g} s); "
            "each valid plan executed once by `executor=kinematic_ur5e` and once by `executor=pybullet`, both with "
            "`fc=ur5e` (cdar/conf/fc/ur5e.yaml, read through the composed config). *Motion time* = execution time "
            "minus max over the arms of that arm's calibrated fixed durations (t_grasp per pick, t_release per "
            "place, t_handoff per exchange it takes part in; the same figure subtracted for both executors; "
            "see the script's docstring). PyBullet's own grip lasts its `grip_time` (0.3 s), not the calibrated "
            "t_grasp; *PB own fixed / calibrated* is the run's own descend + grip + ascend (and approach + "
            "exchange) spans over the calibrated ones. Medians over the plans whose two executions both "
            "succeeded; conflict proportions are means.",
            "",
            machine,
            "",
            text,
            verdict,
            "",
            diag + fails,
            "",
        ]
    )


def write_section(body: str, section: str = SECTION, after: str = "## Executors") -> None:
    """Replace the section titled ``section`` of benchmarks/README.md with ``body``.

    A section runs to the next heading of level 2 or 3. One not there yet is added after
    the section titled ``after`` (a level-2 one: at its end, after its subsections).
    """
    lines = README.read_text().split("\n")
    start = next((i for i, x in enumerate(lines) if x.strip() == section), None)
    if start is None:
        ex = next(i for i, x in enumerate(lines) if x.strip() == after)
        ends = ("## ",) if after.startswith("## ") else ("## ", "### ")
        end = next((i for i in range(ex + 1, len(lines)) if lines[i].startswith(ends)), len(lines))
        start = end
    else:
        end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith(("## ", "### "))), len(lines))
    new = lines[:start] + body.rstrip("\n").split("\n") + [""] + lines[end:]
    atomic_write_bytes(README, "\n".join(new).encode())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help=f"replace the section {SECTION!r} of benchmarks/README.md")
    ap.add_argument("--quick", action="store_true", help="one seed, first cell only (a smoke run; never --write)")
    args = ap.parse_args(argv)
    cells, seeds = (CELLS[:1], range(1)) if args.quick else (CELLS, SEEDS)
    load0 = os.getloadavg()
    started = time.perf_counter()
    rows = run(cells, seeds)
    took = time.perf_counter() - started
    text, summary = report(rows, cells, seeds)
    body = section(
        text, summary, machine_line(load0, os.getloadavg()), "python benchmarks/executors_compare.py --write", took
    )
    sys.stdout.write(body)
    if args.write and not args.quick:
        write_section(body)
        print(f"wrote {README}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
