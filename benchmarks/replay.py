"""How big a 40-object replay is, and how fast it answers its sliders, in headless Chromium.

Plans one generated instance (n = 40, D = 0.3, rho = 0.5, seed 0) with MCHS (executed by the
kinematic executor) and with Greedy, writes the replay of the MCHS job and the side-by-side page of
both (``cdar.view``), opens each in headless Chromium (Debian's, through selenium, as the browser
tests do) and clicks slider steps: every step of the step-by-action slider and 40 steps of the time
slider spread over the plan. A click is answered when the replay's plots (the traces: discs,
arms, clock, cursor) change after it. Its latency runs from the mouse press to the last change of
the plots it caused ("plots updated", a MutationObserver), and to the paint that shows it ("on
screen": the press's duration as the browser's Event Timing API reports it, the measure behind
Interaction to Next Paint: from the press to the next paint after its handlers and the animation
frame they asked for, in steps of 8 ms; a press under 16 ms gets no entry and counts as 16 ms;
never less than "plots updated"). Nothing in the measurement depends on how the page draws.
Prints a Markdown table for benchmarks/README.md, with the machine and its load.

    python benchmarks/replay.py            # 2 to 5 minutes on 2 cores (each click is a WebDriver round trip)
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))  # the browser tests' helpers: the same Chromium, the same clicks

from browser import chromium, open_page  # noqa: E402
from selenium.webdriver.common.action_chains import ActionChains  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402

from cdar.view import main as view  # noqa: E402

JOB = ("instance.n=40", "instance.density=0.3", "instance.overlap=0.5", "instance.seed=0", "planner.time_limit=60")
TIME_STEPS = int(os.environ.get("BENCH_TIME_STEPS", 40))

LISTEN = """
window.__presses = [];
window.__timings = [];
// Times from the press's own time stamp (where Event Timing starts too), so input queueing counts.
document.addEventListener('mousedown', (e) => { window.__presses.push({down: e.timeStamp, last: null}); }, true);
const changed = new MutationObserver(() => {
  const press = window.__presses[window.__presses.length - 1];
  if (press) press.last = performance.now();
});
for (const plots of document.querySelectorAll('#replay .cartesianlayer'))
  changed.observe(plots, {subtree: true, childList: true, attributes: true, characterData: true});
new PerformanceObserver((list) => {
  for (const e of list.getEntries()) if (e.name === 'mousedown') window.__timings.push([e.startTime, e.duration]);
}).observe({type: 'event', durationThreshold: 16});
"""
#: Per press: (ms to the last change of the plots it caused or null, ms to the paint per Event Timing or null).
RESULTS = """
return window.__presses.map((p) => {
  const timing = window.__timings.find(([start]) => Math.abs(start - p.down) < 0.5);
  return [p.last === null ? null : p.last - p.down, timing ? timing[1] : null];
});
"""
#: How many frames the page's plotly figures hold (the one that has them).
FRAMES = """
return Math.max(...Array.from(document.querySelectorAll('.js-plotly-plot')).map(
  (gd) => gd._transitionData && gd._transitionData._frames ? gd._transitionData._frames.length : 0));
"""


def _run(out: Path, *overrides: str) -> Path:
    subprocess.run(
        [sys.executable, "-m", "cdar.run", f"hydra.run.dir={out}", *JOB, *overrides],
        check=True,
        capture_output=True,
        text=True,
    )
    return out


def _measure(driver, page: Path) -> dict:
    started = time.perf_counter()
    open_page(driver, page, timeout=120)
    load = time.perf_counter() - started
    driver.execute_script(LISTEN)
    groups = driver.find_elements(By.CSS_SELECTOR, "#replay g.slider-group")
    ticks = {s: groups[s].find_elements(By.CSS_SELECTOR, ".slider-tick-rect") for s in (0, 1)}
    clicks = [(1, j) for j in range(1, len(ticks[1]))]
    clicks += [(0, int(j)) for j in np.linspace(1, len(ticks[0]) - 1, TIME_STEPS)]
    for slider, step in clicks:
        ActionChains(driver).move_to_element(ticks[slider][step]).click().perform()
        time.sleep(0.05)
    time.sleep(0.3)
    presses = driver.execute_script(RESULTS)
    assert len(presses) == len(clicks), (len(presses), len(clicks))
    updated = np.array([last for last, _ in presses if last is not None])
    shown = np.array([max(last, paint or 16.0) for last, paint in presses if last is not None])
    return {
        "size": page.stat().st_size,
        "frames": driver.execute_script(FRAMES),
        "load": load,
        "clicks": len(clicks),
        "answered": len(updated),
        "median": float(np.median(shown)),
        "p90": float(np.percentile(shown, 90)),
        "max": float(shown.max()),
        "updated": float(np.median(updated)),
        "updated_max": float(updated.max()),
    }


def main() -> None:
    with tempfile.TemporaryDirectory(prefix="cdar-replay-bench-") as tmp:
        root = Path(tmp)
        mchs = _run(root / "mchs", "executor=kinematic")
        greedy = _run(root / "greedy", "planner=greedy")
        t0 = time.perf_counter()
        view([str(mchs)])
        write_one = time.perf_counter() - t0
        view([str(mchs), str(greedy)])
        pages = {
            "replay (MCHS, kinematic execution)": mchs / "replay.html",
            "side by side (MCHS vs Greedy)": mchs / "compare.html",
        }
        results = {}
        with chromium() as driver:
            version = driver.capabilities.get("browserVersion", "?")
            for name, page in pages.items():
                results[name] = _measure(driver, page)
    load1, load5, _ = os.getloadavg()
    print(
        f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, Chromium {version} "
        f"(headless), load average {load1:.1f} / {load5:.1f} (1 / 5 min); writing the replay took {write_one:.1f} s\n"
    )
    print(
        "| page | size (MB) | frames | open (s) | slider clicks answered | plots updated, median / max (ms) "
        "| on screen, median / p90 / max (ms) |"
    )
    print("|---|---|---|---|---|---|---|")
    for name, r in results.items():
        print(
            f"| {name} | {r['size'] / 1e6:.2f} | {r['frames']} | {r['load']:.1f} | {r['answered']}/{r['clicks']} "
            f"| {r['updated']:.0f} / {r['updated_max']:.0f} | {r['median']:.0f} / {r['p90']:.0f} / {r['max']:.0f} |"
        )


if __name__ == "__main__":
    main()
