"""Where the package's own data lives: the Hydra configs and the named instance files.

Both ship inside the package (a wheel holds them as package data), so the
command-line tools work from any folder, with an editable install or a wheel.
Resolved with :mod:`importlib.resources`; cdar is installed as plain files
(setuptools never zips it), so each is a real folder that Hydra can read.

>>> (CONF_DIR / "config.yaml").is_file(), (INSTANCES_DIR / "fig2_left.json").is_file()
(True, True)
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

_PACKAGE = Path(str(resources.files("cdar")))

#: The Hydra config folder (``cdar/conf``): one group per swappable part, plus ``config.yaml`` and ``sweep.yaml``.
CONF_DIR = _PACKAGE / "conf"

#: The named instance files (``cdar/instances``): the paper's worked examples and small fixed sets.
INSTANCES_DIR = _PACKAGE / "instances"
