"""Draw the 300 random cases of the ``bench_mchs_random300`` experiment and write them into its YAML.

    python benchmarks/random300.py            # (re)write cdar/conf/experiment/bench_mchs_random300.yaml
    python benchmarks/random300.py --check    # exit 1 when the committed YAML is not what this script draws

The cases are drawn once, here, so the experiment itself is declarative: its grid is an axis
of 300 points (``instance.cases``) crossed with the planners. Each case: n uniform on 3..25,
D uniform on [0.05, 0.55] (3 decimals), rho uniform over {0, 0.2, 0.5, 0.8, 1}, goal ordered
or random, an instance seed uniform on 0..9999; a case the generator cannot realise (an
ordered goal has a maximum density) is drawn again.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

YAML = Path(__file__).resolve().parent.parent / "cdar" / "conf" / "experiment" / "bench_mchs_random300.yaml"

HEADER = """\
# 300 random instances, MCHS against Greedy and Split, 30 s per planner: how often is an MCHS
# success longer than a Greedy or Split success on the same instance? Report: analysis/bench.py.
# The cases below are written by `python benchmarks/random300.py` (seed 0): edit that script, not them.
defaults:
  - base_experiment

name: bench_mchs_random300
description: MCHS, Greedy and Split on 300 random instances (seed 0), 30 s
overrides: [executor=none, planner.time_limit=30]
grid:
  planner: [mchs, greedy, split]
  instance:
    cases:
"""


def random_cases(count: int = 300, seed: int = 0) -> list[dict]:
    """``count`` instance parameter sets (keys of ``instance=generated``), drawn with ``seed``.

    >>> random_cases(2)
    [{'n': 22, 'density': 0.185, 'overlap': 0.8, 'goal': 'ordered', 'seed': 409}, {'n': 4, 'density': 0.457, 'overlap': 0.0, 'goal': 'random', 'seed': 9127}]
    """  # noqa: E501 - a doctest's expected output is one line
    from cdar.errors import GenerationError
    from cdar.generators import random_instance

    rng = np.random.default_rng(seed)
    out: list[dict] = []
    while len(out) < count:
        case = {
            "n": int(rng.integers(3, 26)),
            "density": round(float(rng.uniform(0.05, 0.55)), 3),
            "overlap": float(rng.choice([0.0, 0.2, 0.5, 0.8, 1.0])),
            "goal": str(rng.choice(["ordered", "random"])),
            "seed": int(rng.integers(0, 10_000)),
        }
        try:  # keep to what the generator can realise
            random_instance(**case)
        except GenerationError:
            continue
        out.append(case)
    return out


def yaml_text(cases: list[dict]) -> str:
    """The experiment's YAML: the header, then one flow mapping per case.

    >>> print(yaml_text([{"n": 4, "density": 0.2, "overlap": 1.0, "goal": "ordered", "seed": 7}]).splitlines()[-1])
          - {n: 4, density: 0.2, overlap: 1.0, goal: ordered, seed: 7}
    """
    lines = [
        "      - {" + ", ".join(f"{k}: {v!r}" if isinstance(v, float) else f"{k}: {v}" for k, v in c.items()) + "}"
        for c in cases
    ]
    return HEADER + "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare with the committed YAML instead of writing it")
    args = ap.parse_args(argv)
    text = yaml_text(random_cases())
    if args.check:
        if not YAML.is_file() or YAML.read_text() != text:
            print(f"{YAML} is not what benchmarks/random300.py draws: run it without --check", file=sys.stderr)
            return 1
        print(f"{YAML}: the 300 cases match")
        return 0
    YAML.write_text(text)
    print(f"wrote {YAML}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
