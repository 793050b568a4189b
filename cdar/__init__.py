"""cdar: cooperative dual-arm tabletop rearrangement.

The pure core (no files, no Hydra, no global state):

* :mod:`cdar.model` - table, reach strips, arrangements, feasibility
* :mod:`cdar.dependency` - dependency graph, monotone test, SCCs
* :mod:`cdar.generators` - random / ordered / TRLB instances from parameters and a seed
* :mod:`cdar.plan` - actions, plans, plan metrics
* :mod:`cdar.validate` - the rules of the ``cdar-plan/1`` format
* :mod:`cdar.planners` - planners behind one interface, found by name

The edges: :mod:`cdar.formats` (JSON files), :mod:`cdar.viz` (pictures),
:mod:`cdar.results` (parquet rows), :mod:`cdar.run` (the Hydra CLI),
:mod:`cdar.sweeps` (grids of jobs in parallel; ``python -m cdar.sweep`` is :mod:`cdar.sweeps.cli`).
"""

__version__ = "0.1.0"
