"""The pages in a real browser: headless Chromium (Debian's, driven by selenium) opens the replays.

Each test opens a page written by ``cdar.view`` and checks what the page itself shows: no console
error, the slider puts each disc where the plan sets it down, the side-by-side page shows both
plans, the sweep index sorts, filters and links, and every screenshot has something drawn. With
``CDAR_SCREENSHOTS=DIR`` the screenshots are also saved in DIR (the README's pictures:
``CDAR_SCREENSHOTS=docs/images python -m pytest -m browser``).
"""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

import numpy as np
import pytest
from browser import (
    chromium,
    click_slider_step,
    console_errors,
    drawn_label_position,
    open_page,
    page_state,
    png_colours,
    slider_count,
)
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import Select, WebDriverWait

from cdar.formats import load_instance, load_plan
from cdar.view import fc_params, load_run, main, pair_motions, run_motion
from cdar.viz.replay import TABLE_PX

pytestmark = pytest.mark.browser

ACTION_SLIDER = 1
LABEL = re.compile(r"action (?:([AB]) )?(\d+) \(object (\d+) ")


@pytest.fixture(scope="module")
def driver():
    with chromium() as d:
        yield d


def _screenshot(driver, name: str, tmp_path: Path) -> bytes:
    """A screenshot of the page, checked to show a drawing, and kept in ``$CDAR_SCREENSHOTS`` when set."""
    png = driver.get_screenshot_as_png()
    colours, inked = png_colours(png)
    assert colours > 50 and inked > 0.01, (colours, inked)
    for folder in (tmp_path, os.environ.get("CDAR_SCREENSHOTS")):
        if folder:
            Path(folder).mkdir(parents=True, exist_ok=True)
            (Path(folder) / name).write_bytes(png)
    return png


def _open_replay(driver, run: Path) -> Path:
    """Open the run folder's replay (written first if an earlier test has not); return the folder."""
    if not (run / "replay.html").exists():
        assert main([str(run)]) == 0
    open_page(driver, run / "replay.html")
    return run


def _step_to(driver, step: int) -> tuple[str, int, int]:
    """Click the action slider's step; return the plan label, action and object its label names."""
    click_slider_step(driver, ACTION_SLIDER, step)
    label = page_state(driver)["sliders"][ACTION_SLIDER]["label"]
    found = LABEL.search(label)
    assert found, label
    return found.group(1) or "", int(found.group(2)), int(found.group(3))


def test_the_slider_puts_each_disc_at_its_actions_to_pose(view_folders, driver, tmp_path):
    run = view_folders["mchs"]
    assert main([str(run)]) == 0
    open_page(driver, run / "replay.html")
    assert console_errors(driver) == []
    plan = load_plan(run / "plan.json")
    motion, _ = run_motion(load_run(run).instance, plan, load_run(run).row)
    steps = slider_count(driver, ACTION_SLIDER)
    assert steps == len(plan.actions) + 1
    xr = driver.execute_script("return document.getElementById('replay-table').layout.xaxis.range")
    pixel = (xr[1] - xr[0]) / TABLE_PX  # metres per screen pixel of the table
    for step in (1, steps - 1, steps // 2):  # the screenshot shows the middle of the plan
        _, action, obj = _step_to(driver, step)
        a = plan.actions[action]
        assert a.object == obj
        state = page_state(driver)
        disc = state["traces"]["discs"]
        assert np.allclose([disc["x"][obj], disc["y"][obj]], a.to, atol=1e-4)
        assert np.allclose(drawn_label_position(driver, "discs", str(obj)), a.to, atol=2 * pixel)
        # The time slider and the clock follow to the action's set-down in the replayed execution.
        end = motion.plan.actions[action].end
        assert abs(float(state["sliders"][0]["label"]) - end) < 0.01
        assert state["traces"]["clock"]["text"][0].startswith(f"t = {end:.2f} s")
        assert np.allclose(state["traces"]["now"]["x"], [end, end], atol=0.01)  # the timeline's cursor
    assert console_errors(driver) == []
    _screenshot(driver, "replay.png", tmp_path)


def test_clicking_an_action_on_the_timeline_jumps_to_its_set_down(view_folders, driver):
    run = _open_replay(driver, view_folders["mchs"])
    bars = driver.find_elements(By.CSS_SELECTOR, "#replay .barlayer .point path")
    assert bars
    ActionChains(driver).move_to_element(bars[len(bars) // 2]).click().perform()
    WebDriverWait(driver, 10).until(lambda d: page_state(d)["sliders"][0]["active"] > 0)
    state = page_state(driver)
    t = float(state["sliders"][0]["label"])
    inst, plan = load_instance(run / "instance.json"), load_plan(run / "plan.json")
    motion, _ = run_motion(inst, plan, load_run(run).row)
    ends = [a.end for a in motion.plan.actions]
    j = int(np.argmin([abs(e - t) for e in ends]))
    assert abs(ends[j] - t) < 0.01  # a set-down
    disc = state["traces"]["discs"]
    a = plan.actions[j]
    assert np.allclose([disc["x"][a.object], disc["y"][a.object]], a.to, atol=1e-4)
    assert console_errors(driver) == []


def test_play_moves_the_clock_and_pause_stops_it(view_folders, driver):
    _open_replay(driver, view_folders["mchs"])
    buttons = driver.find_elements(By.CSS_SELECTOR, "#replay .updatemenu-button")
    buttons[0].click()  # play
    WebDriverWait(driver, 10).until(lambda d: page_state(d)["sliders"][0]["active"] > 5)
    buttons[1].click()  # pause
    time.sleep(0.3)
    paused = page_state(driver)["sliders"][0]["active"]
    time.sleep(0.5)
    assert page_state(driver)["sliders"][0]["active"] == paused
    assert console_errors(driver) == []


def _assert_everything_agrees(driver, ends: list[float]) -> float:
    """The time slider, the clock, the timeline's cursor and step by action show one instant; return it.

    ``ends``: the instants where the replayed plan's actions end, sorted. Step by action is at the
    last of them not after the clock (its step 0 is the start).
    """
    state = page_state(driver)
    time_slider, action_slider = state["sliders"]
    t = float(time_slider["value"])
    assert state["traces"]["clock"]["text"][0].startswith(f"t = {t:.2f} s")
    assert np.allclose(state["traces"]["now"]["x"], [t, t])
    done = [e for e in ends if e <= t]
    assert action_slider["active"] == len(done), (t, action_slider)
    if done:
        assert float(action_slider["value"]) == done[-1] and f"set down at {done[-1]:.1f} s" in action_slider["label"]
    else:
        assert action_slider["label"].startswith("nothing")
    return t


def test_step_by_action_follows_the_time_slider_and_play(view_folders, driver):
    run = _open_replay(driver, view_folders["mchs"])
    motion, _ = run_motion(load_run(run).instance, load_run(run).plan, load_run(run).row)
    ends = sorted({round(a.end, 3) for a in motion.plan.actions})
    n = slider_count(driver, 0)
    for step in (n // 3, 2 * n // 3, 3, n - 1):  # forwards, backwards, to the end
        click_slider_step(driver, 0, step)
        assert page_state(driver)["sliders"][0]["active"] == step
        _assert_everything_agrees(driver, ends)
    click_slider_step(driver, ACTION_SLIDER, 2)  # the other way round: the clock follows step by action
    assert _assert_everything_agrees(driver, ends) == ends[1]
    buttons = driver.find_elements(By.CSS_SELECTOR, "#replay .updatemenu-button")
    buttons[0].click()  # play
    seen = set()
    deadline = time.monotonic() + 20
    while len(seen) < 3 and time.monotonic() < deadline:  # while playing, through three steps by action
        seen.add(page_state(driver)["sliders"][ACTION_SLIDER]["active"])
        _assert_everything_agrees(driver, ends)
    buttons[1].click()  # pause
    assert len(seen) >= 3, seen
    time.sleep(0.3)
    _assert_everything_agrees(driver, ends)
    assert console_errors(driver) == []


def test_the_side_by_side_page_shows_both_plans_on_one_clock(view_folders, driver, tmp_path):
    a, b = view_folders["mchs"], view_folders["greedy"]
    out = tmp_path / "compare.html"
    assert main([str(a), str(b), "--out", str(out)]) == 0
    open_page(driver, out)
    assert console_errors(driver) == []
    runs = [load_run(a), load_run(b)]
    motions = {lab: m for lab, (m, _) in zip("AB", pair_motions(*runs))}
    assert all(m.source == "FC timeline" for m in motions.values())  # B ran no executor: both on the FC model
    for step in (3, slider_count(driver, ACTION_SLIDER) // 2):
        label, action, obj = _step_to(driver, step)
        state = page_state(driver)
        t = motions[label].plan.actions[action].end
        for lab, m in motions.items():
            disc = state["traces"][f"discs {lab}"]
            shown = np.column_stack([disc["x"], disc["y"]])
            assert np.allclose(shown, m.object_positions(round(t, 3)), atol=1e-4), lab
            assert state["traces"][f"clock {lab}"]["text"][0].startswith(f"{lab}: t = {t:.2f} s")
        disc = state["traces"][f"discs {label}"]
        assert np.allclose([disc["x"][obj], disc["y"][obj]], runs["AB".index(label)].plan.actions[action].to, atol=1e-4)
    assert fc_params(runs[0].row).speed == fc_params(runs[1].row).speed
    assert console_errors(driver) == []
    _screenshot(driver, "compare.png", tmp_path)


def test_the_sweep_index_sorts_filters_and_links_to_each_replay(view_folders, driver, tmp_path):
    sweep = view_folders["sweep"]
    assert main([str(sweep)]) == 0
    open_page(driver, sweep / "index.html")
    assert console_errors(driver) == []
    rows = lambda: [r for r in driver.find_elements(By.CSS_SELECTOR, "#jobs tbody tr") if r.is_displayed()]  # noqa: E731
    assert len(rows()) == 3
    Select(driver.find_element(By.CSS_SELECTOR, 'select[data-col="5"]')).select_by_value("success")
    assert len(rows()) == 2 and driver.find_element(By.ID, "shown").text == "2"
    heading = driver.find_element(By.CSS_SELECTOR, 'th[data-col="14"]')  # buffer moves
    heading.click()
    ascending = [int(r.find_elements(By.TAG_NAME, "td")[14].text) for r in rows()]
    heading.click()
    descending = [int(r.find_elements(By.TAG_NAME, "td")[14].text) for r in rows()]
    assert ascending == sorted(ascending) and descending == sorted(ascending, reverse=True)
    _screenshot(driver, "sweep.png", tmp_path)
    Select(driver.find_element(By.CSS_SELECTOR, 'select[data-col="0"]')).select_by_value("greedy")
    assert len(rows()) == 1
    rows()[0].find_element(By.LINK_TEXT, "replay").click()
    WebDriverWait(driver, 60).until(lambda d: d.execute_script("return document.body.dataset.ready") == "true")
    assert driver.current_url.endswith("jobs/greedy/replay.html")
    assert "discs" in page_state(driver)["traces"]
    assert console_errors(driver) == []
