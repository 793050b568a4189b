"""The viewer without a browser: the motion it replays, the pages it writes, and its bad input."""

from __future__ import annotations

import html
import json
import math
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from cdar.executors.kinematic import KinematicExecutor
from cdar.formats import load_instance, load_plan
from cdar.view import main
from cdar.viz.motion import motion_from_timeline, motion_from_trace
from cdar.viz.replay import frame_times, replay_figure

PAGES = ("replay.html", "compare.html", "index.html")


def _figure(page: str) -> dict:
    found = re.search(r'<script type="application/json" id="replay-figure">(.*?)</script>', page, flags=re.S)
    return json.loads(found.group(1).replace("<\\/", "</"))


def _motions(folder):
    inst, plan = load_instance(folder / "instance.json"), load_plan(folder / "plan.json")
    _, trace = KinematicExecutor().run(inst, plan)
    return inst, plan, [motion_from_timeline(inst, plan), motion_from_trace(plan, trace)]


def test_every_action_lifts_its_object_at_from_and_sets_it_down_at_to_in_both_sources(view_folders):
    inst, plan, motions = _motions(view_folders["mchs"])
    for m in motions:
        assert [(a.object, a.arms, a.from_, a.to) for a in m.plan.actions] == [
            (a.object, a.arms, a.from_, a.to) for a in plan.actions
        ]
        for a in m.plan.actions:
            assert np.allclose(m.object_positions(a.start - 1e-9)[a.object], a.from_)
            assert m.holder(a.object, (a.start + a.end) / 2) in a.arms
            assert np.allclose(m.object_positions(a.end)[a.object], a.to)
        for k in (0, 1):  # both start and end at the FC rest point (the FC motion's bases), in front of the base
            assert np.allclose(m.arm_position(k, 0.0), motions[0].bases[k])
            assert np.allclose(m.arm_position(k, m.end_time), motions[0].bases[k])
        assert np.allclose(m.object_positions(m.end_time), inst.goal)
    fc, kin = motions
    assert not any(fc.yields) and any(kin.yields)  # the kinematic execution of this plan has the arms yield


def test_frames_include_every_set_down_and_the_action_slider_steps_on_them(view_folders):
    _, _, motions = _motions(view_folders["mchs"])
    fig = replay_figure([motions[1]])
    timeline, table, steps = fig["timeline"], fig["table"], fig["steps"]
    names = [f["name"] for f in timeline["frames"]]
    assert names == sorted(names, key=float) and len(set(names)) == len(names)
    for a in motions[1].plan.actions:
        assert f"{a.end:.3f}" in names
    (time_slider,) = timeline["layout"]["sliders"]
    assert [s["args"][0][0] for s in time_slider["steps"]] == names
    (action_slider,) = steps["layout"]["sliders"]
    ends = [f"{t:.3f}" for t in sorted({round(a.end, 3) for a in motions[1].plan.actions})]
    assert [s["value"] for s in action_slider["steps"]] == ["0.000", *ends]  # the start, then one step per instant
    assert len(frame_times(motions)) >= len(names)
    # Per frame: the step it is at or after, and the state of each changing trace of the table.
    assert len(steps["frame_steps"]) == len(table["frame_states"]) == len(names)
    step_times = [float(s["value"]) for s in action_slider["steps"]] + [math.inf]
    for name, k in zip(names, steps["frame_steps"]):
        assert step_times[k] <= float(name) < step_times[k + 1]
    for j, trace in enumerate(table["dynamic"]):
        shown = [table["states"][j][row[j]] for row in table["frame_states"]]
        if table["data"][trace]["name"] == "discs":
            last = names.index(f"{motions[1].end_time:.3f}")
            assert np.allclose(
                np.column_stack([shown[last]["x"], shown[last]["y"]]), motions[1].instance.goal, atol=1e-4
            )


def test_a_run_folder_gets_one_self_contained_replay(view_folders, capsys):
    run = view_folders["mchs"]
    assert main([str(run)]) == 0
    assert capsys.readouterr().out.startswith(f"wrote {run / 'replay.html'}")
    page = (run / "replay.html").read_text()
    assert len(page.encode()) < 5e6
    # Nothing to fetch: no script or style from elsewhere, the bundle inside.
    assert not re.search(r"<(script|link)[^>]*(src|href)=", page)
    assert 'id="plotly-gz"' in page
    fig = _figure(page)
    names = [t["name"] for part in ("table", "timeline") for t in fig[part]["data"]]
    assert {"discs", "arm 0", "arm 1", "goals", "starts", "now"} <= set(names)
    assert "kinematic execution" in page and "MC lower bound" in page and "gap (makespan / bound)" in page
    assert "search stopped by its budget" in page  # the row's stopped column, False for this finished search


def test_the_fc_option_replays_the_fc_timeline_of_a_kinematic_job(view_folders, tmp_path):
    out = tmp_path / "fc.html"
    assert main([str(view_folders["mchs"]), "--fc", "--out", str(out)]) == 0
    page = html.unescape(out.read_text())
    assert "on the plan's FC timeline" in page and "kinematic execution (" not in page


def test_two_run_folders_of_one_instance_side_by_side(view_folders, tmp_path):
    out = tmp_path / "pair.html"
    assert main([str(view_folders["mchs"]), str(view_folders["greedy"]), "--out", str(out)]) == 0
    page = html.unescape(out.read_text())
    fig = _figure(out.read_text())
    names = {t["name"] for t in fig["table"]["data"]}
    assert {"discs A", "discs B", "arm 0 A", "arm 1 B", "clock A", "clock B"} <= names
    assert "A: mchs vs B: greedy" in page and ("The plans share their first" in page or "At once:" in page)
    assert len(page.encode()) < 5e6


def test_a_sweep_folder_gets_an_index_and_a_replay_per_successful_job(view_folders, capsys):
    sweep = view_folders["sweep"]
    assert main([str(sweep)]) == 0
    assert capsys.readouterr().out.strip() == f"wrote {sweep / 'index.html'} (2 replays)"
    index = (sweep / "index.html").read_text()
    assert index.count('">replay</a>') == 2 and "time limit" in index
    for key in ("mchs", "greedy"):
        page = (sweep / "jobs" / key / "replay.html").read_text()
        assert '<script src="../../plotly.min.js"></script>' in page
    assert (sweep / "plotly.min.js").stat().st_size > 1e6


def test_the_index_alone_shows_the_command_that_makes_a_replay(view_folders, tmp_path):
    sweep = tmp_path / "sweep"
    shutil.copytree(view_folders["sweep"], sweep)
    for page in sweep.glob("jobs/*/replay.html"):
        page.unlink()
    assert main([str(sweep), "--index-only"]) == 0
    index = (sweep / "index.html").read_text()
    assert f"python -m cdar.view {sweep}/jobs/mchs" in index and not list(sweep.glob("jobs/*/replay.html"))


def _refused(capsys, args, needle, folders):
    assert main([str(a) for a in args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and needle in err[0], err
    for folder in folders:
        assert not any((folder / name).exists() for name in PAGES)


def test_bad_input_is_one_line_and_writes_nothing(view_folders, tmp_path, capsys):
    no_plan = tmp_path / "no_plan"
    shutil.copytree(view_folders["greedy"], no_plan)
    (no_plan / "plan.json").unlink()
    for name in PAGES:
        (no_plan / name).unlink(missing_ok=True)
    _refused(capsys, [no_plan], "no plan.json to replay (the job's status: success)", [no_plan])

    foreign = tmp_path / "foreign"
    shutil.copytree(view_folders["greedy"], foreign)
    (foreign / "plan.json").write_bytes((view_folders["other"] / "plan.json").read_bytes())
    for name in PAGES:
        (foreign / name).unlink(missing_ok=True)
    _refused(capsys, [foreign], f"{foreign / 'plan.json'}: not a plan of {foreign / 'instance.json'}: rule", [foreign])

    pair = [tmp_path / "a", tmp_path / "b"]
    shutil.copytree(view_folders["greedy"], pair[0])
    shutil.copytree(view_folders["other"], pair[1])
    for folder in pair:
        for name in PAGES:
            (folder / name).unlink(missing_ok=True)
    _refused(capsys, pair, f"{pair[0]} and {pair[1]} are plans of different instances (their starts differ)", pair)

    _refused(capsys, [tmp_path / "missing"], "missing: no such folder", [])
    _refused(capsys, [tmp_path], "no instance.json (not a run folder) and no results.parquet (not a sweep", [tmp_path])
    _refused(capsys, [no_plan, foreign, tmp_path], "not 3 folders", [])


def test_the_command_line_refuses_without_a_traceback(view_folders, tmp_path, module_cli):
    proc = module_cli(
        "cdar.view", str(view_folders["greedy"]), str(view_folders["other"]), "--out", str(tmp_path / "x")
    )
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip().endswith("are plans of different instances (their starts differ)")
    assert not (tmp_path / "x").exists()


@pytest.mark.slow
def test_cdar_run_viz_html_writes_the_replay_beside_the_plan(cli, tmp_path):
    proc, out = cli(tmp_path, "instance.n=6", "executor=kinematic", "viz=html")
    assert proc.returncode == 0, proc.stderr
    assert {"instance.json", "plan.json", "result.parquet", "replay.html"} <= {p.name for p in out.iterdir()}
    assert not (out / "instance.png").exists()
    assert "kinematic execution" in (out / "replay.html").read_text()


def test_a_bad_viz_value_is_bad_input(cli, tmp_path):
    proc, out = cli(tmp_path, "viz=gif")
    assert proc.returncode == 2 and proc.stderr.strip().startswith("error: viz=gif must be false, true")
    assert not (out / "instance.json").exists()


def test_viz_html_without_plotly_is_a_one_line_error_that_writes_nothing(tmp_path):
    out = tmp_path / "out"
    code = (
        "import sys; sys.modules['plotly'] = None  # as if plotly were not installed\n"
        f"sys.argv = ['cdar-run', 'viz=html', 'instance.n=5', 'hydra.run.dir={out}']\n"
        "from cdar.run import main\nmain()\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.strip() == "error: plotly is not installed: it comes with pip install 'cdar[viz]'"
    assert not list(out.glob("*.json")) and not (out / "replay.html").exists()
