"""How big a 40-object replay is, and how fast it answers its sliders, in headless Chromium.

Plans one generated instance (n = 40, D = 0.3, rho = 0.5, seed 0) with MCHS (executed by the
kinematic executor) and with Greedy, writes the replay of the MCHS job and the side-by-side page of
both (``cdar.view``), opens each in headless Chromium (Debian's, through selenium, as the browser
tests do) and clicks slider steps: every step of the step-by-action slider and 40 steps of the time
slider spread over the plan. A step's latency runs from the mouse press (a capture-phase listener)
to plotly's ``plotly_animated`` event (the figure is updated) and to the paint after it (a task
queued from the next animation frame: the redrawn figure is on screen). Prints a Markdown table for
benchmarks/README.md, with the machine and its load.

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

from browser import chromium, open_page, slider_count  # noqa: E402
from selenium.webdriver.common.action_chains import ActionChains  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402

from cdar.view import main as view  # noqa: E402

JOB = ("instance.n=40", "instance.density=0.3", "instance.overlap=0.5", "instance.seed=0", "planner.time_limit=60")
TIME_STEPS = int(os.environ.get("BENCH_TIME_STEPS", 40))

LISTEN = """
window.__latencies = [];
window.__updated = [];
document.addEventListener('mousedown', () => { window.__down = performance.now(); }, true);
document.getElementById('replay').on('plotly_animated', () => {
  const t0 = window.__down;
  window.__down = undefined;
  if (t0 === undefined) return;
  window.__updated.push(performance.now() - t0);
  // The next animation frame paints the redrawn figure; a task queued from it runs after that paint.
  requestAnimationFrame(() => setTimeout(() => window.__latencies.push(performance.now() - t0), 0));
});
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
    clicks = [(1, j) for j in range(1, slider_count(driver, 1))]
    n_time = slider_count(driver, 0)
    clicks += [(0, int(j)) for j in np.linspace(1, n_time - 1, TIME_STEPS)]
    ticks = {s: groups[s].find_elements(By.CSS_SELECTOR, ".slider-tick-rect") for s in (0, 1)}
    for slider, step in clicks:
        ActionChains(driver).move_to_element(ticks[slider][step]).click().perform()
        time.sleep(0.05)
    time.sleep(0.3)
    lat = np.array(driver.execute_script("return window.__latencies"))
    updated = np.array(driver.execute_script("return window.__updated"))
    frames = driver.execute_script("return document.getElementById('replay')._transitionData._frames.length")
    return {
        "size": page.stat().st_size,
        "frames": frames,
        "load": load,
        "clicks": len(clicks),
        "answered": len(lat),
        "median": float(np.median(lat)),
        "p90": float(np.percentile(lat, 90)),
        "max": float(lat.max()),
        "updated": float(np.median(updated)),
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
        "| page | size (MB) | frames | open (s) | slider clicks answered | figure updated, median (ms) "
        "| on screen, median / p90 / max (ms) |"
    )
    print("|---|---|---|---|---|---|---|")
    for name, r in results.items():
        print(
            f"| {name} | {r['size'] / 1e6:.2f} | {r['frames']} | {r['load']:.1f} | {r['answered']}/{r['clicks']} "
            f"| {r['updated']:.0f} | {r['median']:.0f} / {r['p90']:.0f} / {r['max']:.0f} |"
        )


if __name__ == "__main__":
    main()
