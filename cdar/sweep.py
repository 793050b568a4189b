"""``python -m cdar.sweep``: the sweep's command line, defined in :mod:`cdar.sweeps.cli`."""

from cdar.sweeps.cli import console

if __name__ == "__main__":
    console()
