"""Headless Chromium for the browser tests and the replay benchmark: start it, open a page, read the page.

Debian's ``chromium`` and ``chromium-driver`` (``.ci/run`` installs them), driven by selenium. The
flags keep Chromium off the network (no background connections, updates or sync) and out of
the machine's own profile (a fresh ``--user-data-dir`` per browser).
"""

from __future__ import annotations

import shutil
import tempfile
from contextlib import contextmanager
from io import BytesIO
from pathlib import Path
from typing import Any, Iterator

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import WebDriverWait

FLAGS = (
    "--headless",
    "--no-sandbox",  # Chromium refuses to run as root with its sandbox
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)


@contextmanager
def chromium(width: int = 1400, height: int = 1100) -> Iterator[webdriver.Chrome]:
    """A headless Chromium (its console log kept for :func:`console_errors`), quit on leaving."""
    binary = shutil.which("chromium") or "/usr/bin/chromium"
    driver_path = shutil.which("chromedriver") or "/usr/bin/chromedriver"
    with tempfile.TemporaryDirectory(prefix="cdar-chromium-") as profile:
        opts = webdriver.ChromeOptions()
        opts.binary_location = binary
        for flag in (*FLAGS, f"--user-data-dir={profile}", f"--window-size={width},{height}"):
            opts.add_argument(flag)
        opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
        driver = webdriver.Chrome(service=Service(driver_path), options=opts)
        try:
            yield driver
        finally:
            driver.quit()


def open_page(driver: webdriver.Chrome, path: Path, timeout: float = 60) -> None:
    """Load a cdar page and wait until its script says it is drawn (``<body data-ready="true">``)."""
    driver.get(Path(path).resolve().as_uri())
    WebDriverWait(driver, timeout).until(lambda d: d.execute_script("return document.body.dataset.ready") == "true")


#: Page script defining ``figures()`` (the replay's plotly figures, top to bottom) and ``sliders()`` (their
#: sliders in that order: 0 the time slider, 1 step by action).
FIGURES = """
const figures = () => Array.from(document.querySelectorAll('#replay .js-plotly-plot'));
const sliders = () => figures().flatMap(gd => gd._fullLayout.sliders);
"""


def console_errors(driver: webdriver.Chrome) -> list[dict]:
    """The console's errors since the last call (each a selenium log entry)."""
    return [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]


def click_slider_step(driver: webdriver.Chrome, slider: int, step: int) -> None:
    """Click step ``step`` of the replay's slider ``slider`` (0: time, 1: step by action) where it is drawn."""
    groups = driver.find_elements(By.CSS_SELECTOR, "#replay g.slider-group")
    ticks = groups[slider].find_elements(By.CSS_SELECTOR, ".slider-tick-rect")
    ActionChains(driver).move_to_element(ticks[step]).click().perform()


def slider_count(driver: webdriver.Chrome, slider: int) -> int:
    """How many steps slider ``slider`` has."""
    return driver.execute_script(f"{FIGURES} return sliders()[{slider}].steps.length")


def page_state(driver: webdriver.Chrome) -> dict[str, Any]:
    """What the replay shows now: each trace's x, y and text by name, the sliders' current steps, labels and values."""
    return driver.execute_script(
        FIGURES
        + """
        const traces = {};
        for (const gd of figures()) for (const t of gd.data) traces[t.name] = {x: t.x, y: t.y, text: t.text};
        const shown = sliders().map(s => {
            const step = s.steps[s.active];
            return {active: s.active, label: step.label, value: step.value};
        });
        return {traces: traces, sliders: shown};
        """
    )


def drawn_label_position(driver: webdriver.Chrome, trace: str, label: str) -> list[float]:
    """Where the page has drawn the text ``label`` of trace ``trace``, in the data coordinates of its axes."""
    return driver.execute_script(
        FIGURES
        + """
        const [name, label] = arguments;
        const gd = figures().find(g => g.data.some(t => t.name === name));
        const index = gd.data.findIndex(t => t.name === name);
        const trace = gd.data[index];
        const layer = Array.from(gd.querySelectorAll('.scatterlayer .trace')).find(g => g.__data__ &&
            g.__data__[0] && g.__data__[0].trace && g.__data__[0].trace.index === index);
        const text = Array.from(layer.querySelectorAll('.textpoint text')).find(e => e.textContent === label);
        const xa = gd._fullLayout[(trace.xaxis || 'x').replace('x', 'xaxis')];
        const ya = gd._fullLayout[(trace.yaxis || 'y').replace('y', 'yaxis')];
        // The middle of the drawn text, in pixels from the corner of its axes' plotting area.
        const box = text.getBoundingClientRect(), page = gd.getBoundingClientRect();
        const px = box.left + box.width / 2 - page.left - xa._offset;
        const py = box.top + box.height / 2 - page.top - ya._offset;
        return [xa.p2l(px), ya.p2l(py)];
        """,
        trace,
        label,
    )


def png_colours(png: bytes) -> tuple[int, float]:
    """A screenshot's number of distinct colours and the share of its pixels that are not white."""
    import numpy as np
    from PIL import Image

    pixels = np.asarray(Image.open(BytesIO(png)).convert("RGB")).reshape(-1, 3)
    return len(np.unique(pixels, axis=0)), float(np.mean((pixels != 255).any(axis=1)))
