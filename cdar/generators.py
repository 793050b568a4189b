"""Instances from parameters and a seed: random starts, ordered or random goals, TRLB data.

A generated instance is fixed by ``n``, the density ``D = n*pi*r^2 / (W*H)``
(the radius ``r`` is derived from it), the overlap ratio ``rho`` of the reach
strips (:func:`cdar.model.strip_reach`), the goal kind and a seed. The same
parameters give the same instance on every machine: all randomness comes from
one ``numpy.random.default_rng(seed)``.

Generated arrangements keep a clearance ``min_gap`` between discs (centre
distance ``>= 2r + min_gap``) so that a physics engine does not push
neighbours apart when the scene is loaded; it is recorded in ``meta.min_gap``.

Random arrangements come from random sequential insertion at low density;
above it (rejection sampling jams near D = 0.5) overlapping random centres are
pushed apart and then shaken by hard-disc Monte Carlo moves; if that jams too,
``n`` random sites of a hexagonal-ish row lattice with room for at least ``n``
discs are shaken instead. Beyond that lattice's capacity
(:func:`max_random_density`) generation is refused. An ordered goal is a
centred grid (:func:`ordered_arrangement`), whose own limit is
:func:`max_ordered_density`.

Example
-------
>>> inst = random_instance(n=12, density=0.4, overlap=0.5, seed=3)
>>> inst.n, (inst.width, inst.height), inst.meta["goal"], inst.min_gap
(12, (0.9, 0.6), 'ordered', 0.002)
>>> from cdar.model import instance_problems
>>> instance_problems(inst)
[]
"""

from __future__ import annotations

import inspect
import json
import math
from importlib import resources
from numbers import Integral, Real
from pathlib import Path
from typing import Any, Mapping, Optional, Union

import numpy as np

from cdar.errors import FormatError, GenerationError
from cdar.model import Instance, strip_reach

#: Default clearance between generated discs, metres: a project default, enough for a
#: physics engine not to push touching neighbours apart.
DEFAULT_MIN_GAP = 0.002
#: Goal kinds of :func:`random_instance`.
GOALS = ("ordered", "random")
#: Square table of the CDRF experiments, metres (paper, Sec. VI and Fig. 10: 0.6 m sides).
CDRF_TABLE = (0.6, 0.6)
#: Table for partial or no overlap, metres: a project default; the paper gives no size
#: for rho < 1.
STRIP_TABLE = (0.9, 0.6)
#: Random sequential insertion is tried below this effective density
#: ``n*pi*(r + gap/2)^2 / (W*H)``; it jams well before 0.547, its limit in the plane.
_INSERTION_DENSITY = 0.35
#: Candidates drawn per batch, and batches per disc, in random sequential insertion.
_INSERTION_BATCH, _INSERTION_BATCHES = 32, 16
#: Overlap removal: attempts from fresh uniform positions, iterations per attempt, and
#: how much farther apart than ``2r + gap`` it pushes (measured: n = 10..60 at D = 0.6
#: converge in ~20-100 iterations; a few percent of starts jam and are retried).
_PUSH_ATTEMPTS, _PUSH_ITERATIONS, _PUSH_INFLATION = 3, 400, 1.03
#: Hard-disc Monte Carlo sweeps after overlap removal (spreads the pairs it leaves
#: near contact) and from a lattice start (the fallback, which keeps more order).
_POLISH_SWEEPS, _LATTICE_SWEEPS = 50, 300
#: Target acceptance rate of the Monte Carlo step-size adaptation.
_ACCEPTANCE = 0.35


# -- parameters -----------------------------------------------------------------
def default_table(overlap: float) -> tuple[float, float]:
    """The default ``(width, height)`` in metres for overlap ratio ``rho``.

    0.6 x 0.6 for full overlap (the CDRF table of the paper's Fig. 10), else
    0.9 x 0.6.

    >>> default_table(1.0), default_table(0.3)
    ((0.6, 0.6), (0.9, 0.6))
    """
    _check_overlap(overlap)
    return CDRF_TABLE if overlap == 1.0 else STRIP_TABLE


def radius_for_density(n: int, density: float, width: float, height: float) -> float:
    """The disc radius ``r`` with ``n * pi * r^2 / (width * height) == density``.

    >>> round(radius_for_density(10, 0.5, 1.0, 1.0), 6)
    0.126157
    """
    return math.sqrt(density * width * height / (n * math.pi))


def density_for_radius(n: int, radius: float, width: float, height: float) -> float:
    """The density ``n * pi * r^2 / (width * height)`` of ``n`` discs of ``radius``."""
    return n * math.pi * radius * radius / (width * height)


def _check_n(n: Any) -> int:
    if isinstance(n, bool) or not isinstance(n, Integral) or n < 1:
        raise GenerationError(f"number of objects n={n!r} must be an integer >= 1")
    return int(n)


def _check_positive(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value) or not value > 0:
        raise GenerationError(f"{name}={value!r} must be a finite number > 0")
    return float(value)


def _check_overlap(overlap: Any) -> float:
    if isinstance(overlap, bool) or not isinstance(overlap, Real) or not 0.0 <= overlap <= 1.0:
        raise GenerationError(f"overlap ratio rho={overlap!r} must be a number in [0, 1]")
    return float(overlap)


def _check_gap(min_gap: Any) -> float:
    if isinstance(min_gap, bool) or not isinstance(min_gap, Real) or not math.isfinite(min_gap) or min_gap < 0:
        raise GenerationError(f"min_gap={min_gap!r} must be a finite number >= 0")
    return float(min_gap)


def _check_table(width: Any, height: Any) -> tuple[float, float]:
    return _check_positive("table width", width), _check_positive("table height", height)


def _slack(width: float, height: float) -> float:
    # Constructions aim at 2r + gap plus this much, so that rounding never
    # leaves a pair a hair closer than the promised clearance.
    return 1e-12 * max(width, height)


def _table_text(width: float, height: float, min_gap: float) -> str:
    return f"a {width:g} x {height:g} table (min gap {min_gap:g})"


# -- ordered goals ----------------------------------------------------------------
def _ordered_radius(n: int, columns: int, width: float, height: float, min_gap: float) -> float:
    """Largest radius for which ``columns`` x ceil(n/columns) rows fit, edge to edge."""
    rows = -(-n // columns)
    # (c - 1)(2r + g) <= W - 2r  <=>  r <= (W - (c - 1) g) / (2c); likewise for rows.
    r = min((width - (columns - 1) * min_gap) / (2 * columns), (height - (rows - 1) * min_gap) / (2 * rows))
    return max(r, 0.0)


def max_ordered_density(n: int, width: float, height: float, min_gap: float = DEFAULT_MIN_GAP) -> float:
    """Highest density at which an ordered goal of ``n`` discs fits the table.

    The goal is a grid of ``c`` columns by ``ceil(n / c)`` rows whose centres
    are ``>= 2r + min_gap`` apart and whose discs stay on the table; the best
    ``c`` is taken.

    >>> round(max_ordered_density(10, 0.9, 0.6, 0.002), 4)
    0.574
    >>> round(max_ordered_density(4, 1.0, 1.0, 0.0), 6)  # 2 x 2 discs of radius 1/4
    0.785398
    """
    n = _check_n(n)
    width, height = _check_table(width, height)
    min_gap = _check_gap(min_gap)
    r = max(_ordered_radius(n, c, width, height, min_gap) for c in range(1, n + 1))
    return density_for_radius(n, r, width, height)


def ordered_arrangement(
    n: int, radius: float, width: float, height: float, min_gap: float = DEFAULT_MIN_GAP
) -> np.ndarray:
    """Centres of ``n`` discs in rows and columns, spread over the table (paper, Fig. 6).

    The column count ``c`` maximises the grid spacing ``s`` (the same along
    both axes); the grid is centred on the table, and a last partial row is
    centred too. Row ``j`` (from ``y`` small to large) holds objects
    ``j*c .. j*c + c - 1``. Raises :class:`GenerationError` when the grid does
    not fit with centre distances ``>= 2r + min_gap``.

    >>> ordered_arrangement(3, 0.1, 1.0, 1.0, 0.0).round(3).tolist()
    [[0.1, 0.1], [0.9, 0.1], [0.5, 0.9]]
    """
    n = _check_n(n)
    radius = _check_positive("radius", radius)
    width, height = _check_table(width, height)
    min_gap = _check_gap(min_gap)
    span_w, span_h = width - 2 * radius, height - 2 * radius
    best = (-1.0, 1, 1)
    for c in range(1, n + 1):
        rows = -(-n // c)
        s = min(span_w / (c - 1) if c > 1 else math.inf, span_h / (rows - 1) if rows > 1 else math.inf)
        if s > best[0]:
            best = (s, c, rows)
    s, c, rows = best
    need = 2 * radius + min_gap
    if span_w < 0 or span_h < 0 or s < need * (1 - 1e-12):
        limit = max_ordered_density(n, width, height, min_gap)
        raise GenerationError(
            f"an ordered grid of n={n} discs of radius {radius:g} does not fit {_table_text(width, height, min_gap)}: "
            f"the ordered-goal limit is density {limit:.4g}"
        )
    if math.isinf(s):  # n == 1
        return np.array([[width / 2, height / 2]])
    y0 = (height - (rows - 1) * s) / 2
    points = []
    for j in range(rows):
        q = min(c, n - j * c)
        x0 = (width - (q - 1) * s) / 2
        points += [(x0 + i * s, y0 + j * s) for i in range(q)]
    # On the binding axis the outer discs touch the edge: keep rounding from putting them a hair over.
    return np.clip(np.array(points, dtype=float), radius, [width - radius, height - radius])


# -- random arrangements ------------------------------------------------------------
def _row_layout(span_w: float, span_h: float, d: float, n: int) -> tuple[int, int, float, float, bool]:
    """Best row lattice of centres in a ``span_w x span_h`` box, spacing ``>= d``.

    ``m`` rows spread evenly over the height (``dy = span_h / (m - 1)``); when
    rows are closer than ``d`` alternate rows are shifted by ``dx / 2`` and
    ``dx`` grows until neighbours in adjacent rows are ``d`` apart, which at
    ``dy = d*sqrt(3)/2`` is the hexagonal packing. Returns
    ``(capacity, m, dx, dy, shifted)`` for the ``m`` of largest capacity.
    """
    if span_w < 0 or span_h < 0:
        return 0, 0, 0.0, 0.0, False
    # Rows i and i+2 are aligned, so 2*dy >= d: at most 2*span_h/d + 1 rows, and no use in more than n.
    m = np.arange(1, max(1, min(n, int(2 * span_h / d) + 1)) + 1)
    with np.errstate(divide="ignore"):
        dy = np.where(m > 1, span_h / np.maximum(m - 1, 1), np.inf)
    shifted = dy < d
    dx = np.where(shifted, np.maximum(d, 2 * np.sqrt(np.maximum(d * d - np.minimum(dy, d) ** 2, 0.0))), d)
    even = np.floor(span_w / dx) + 1
    odd = np.where(shifted, np.where(span_w >= dx / 2, np.floor((span_w - dx / 2) / dx) + 1, 0), even)
    cap = ((m + 1) // 2) * even + (m // 2) * odd
    cap = np.where((m >= 3) & (2 * dy < d), 0, cap)
    i = int(np.argmax(cap))
    return int(cap[i]), int(m[i]), float(dx[i]), float(dy[i]), bool(shifted[i])


def _lattice_capacity(span_w: float, span_h: float, d: float, n: int) -> tuple[int, bool]:
    """Capacity of the better of the two orientations, and whether it is the transposed one."""
    a = _row_layout(span_w, span_h, d, n)[0]
    b = _row_layout(span_h, span_w, d, n)[0]
    return (b, True) if b > a else (a, False)


def _lattice_sites(span_w: float, span_h: float, d: float, n: int) -> np.ndarray:
    """All sites of the best row lattice with spacing ``>= d``, centred in the box."""
    transposed = _lattice_capacity(span_w, span_h, d, n)[1]
    w, h = (span_h, span_w) if transposed else (span_w, span_h)
    _, m, dx, dy, shifted = _row_layout(w, h, d, n)
    pts = []
    for j in range(m):
        off = dx / 2 if shifted and j % 2 else 0.0
        count = int(np.floor((w - off) / dx)) + 1 if w >= off else 0
        y = j * dy if m > 1 else h / 2
        pts += [(off + i * dx, y) for i in range(count)]
    sites = np.array(pts, dtype=float)
    sites[:, 0] += (w - sites[:, 0].max()) / 2
    return sites[:, ::-1].copy() if transposed else sites


def max_random_density(n: int, width: float, height: float, min_gap: float = DEFAULT_MIN_GAP) -> float:
    """Highest density at which :func:`random_arrangement` can place ``n`` discs.

    It is the density of the largest radius for which the generator's row
    lattice holds ``n`` sites ``2r + min_gap`` apart on the table (bisection on
    ``r``; the capacity only falls as ``r`` grows).

    >>> 0.6 < max_random_density(40, 0.9, 0.6) < 0.9069  # hexagonal packing bounds it
    True
    """
    n = _check_n(n)
    width, height = _check_table(width, height)
    min_gap = _check_gap(min_gap)
    t = _slack(width, height)

    def fits(r: float) -> bool:
        return _lattice_capacity(width - 2 * r - 2 * t, height - 2 * r - 2 * t, 2 * r + min_gap + t, n)[0] >= n

    lo, hi = 0.0, min(width, height) / 2  # at r = min(W, H)/2 not even one disc fits the slack
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if fits(mid) else (lo, mid)
    # A hair below the capacity step, so that the radius computed back from this
    # density never lands on the wrong side of it.
    return density_for_radius(n, lo * (1 - 1e-9), width, height)


def _insertion(n: int, lo: np.ndarray, hi: np.ndarray, d: float, rng: np.random.Generator) -> Optional[np.ndarray]:
    """Random sequential insertion with a bounded number of candidates per disc (None when stuck)."""
    pts = np.empty((n, 2))
    d2 = d * d
    for i in range(n):
        for _ in range(_INSERTION_BATCHES):
            cand = rng.uniform(lo, hi, size=(_INSERTION_BATCH, 2))
            if i:
                diff = cand[:, None, :] - pts[None, :i, :]
                ok = np.nonzero(np.einsum("ijk,ijk->ij", diff, diff).min(axis=1) >= d2)[0]
            else:
                ok = np.arange(1)
            if len(ok):
                pts[i] = cand[ok[0]]
                break
        else:
            return None
    return pts


def _separate(pts: np.ndarray, lo: np.ndarray, hi: np.ndarray, d: float) -> Optional[np.ndarray]:
    """Push overlapping discs apart until all centres are ``>= d`` apart (None if it jams).

    Gradient steps on a harmonic overlap energy: each disc moves by half its
    overlap with every neighbour, aiming a little beyond ``d``, then is
    clipped back into the box. Far below jamming this ends in tens of steps.
    """
    n = len(pts)
    target = d * _PUSH_INFLATION
    diag = np.arange(n)
    for _ in range(_PUSH_ITERATIONS):
        diff = pts[:, None, :] - pts[None, :, :]
        dist = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))
        dist[diag, diag] = np.inf
        if dist.min() >= d:  # one disc: the only distance is the inf on the diagonal
            return pts
        push = np.maximum(target - dist, 0.0) / np.maximum(dist, 1e-300)
        pts = np.clip(pts + 0.5 * np.einsum("ij,ijk->ik", push, diff), lo, hi)
    return None


def _shake(
    pts: np.ndarray, lo: np.ndarray, hi: np.ndarray, d: float, rng: np.random.Generator, sweeps: int
) -> np.ndarray:
    """Hard-disc Monte Carlo: ``sweeps`` rounds of simultaneous trial moves of every disc.

    A trial move is kept when it stays in the box and is ``>= d`` from every
    other disc's old *and* trial position, so any mix of kept and refused
    moves stays feasible. The step adapts towards a fixed acceptance rate.
    """
    n = len(pts)
    if n < 2:
        return pts
    d2 = d * d
    step = 0.5 * d
    diag = np.arange(n)
    max_step = float(np.max(hi - lo)) + d
    for _ in range(sweeps):
        trial = pts + rng.uniform(-step, step, size=pts.shape)
        inside = np.all((trial >= lo) & (trial <= hi), axis=1)
        to_old = trial[:, None, :] - pts[None, :, :]
        to_old = np.einsum("ijk,ijk->ij", to_old, to_old)
        to_new = trial[:, None, :] - trial[None, :, :]
        to_new = np.einsum("ijk,ijk->ij", to_new, to_new)
        to_old[diag, diag] = np.inf
        to_new[diag, diag] = np.inf
        ok = inside & (to_old.min(axis=1) >= d2) & (to_new.min(axis=1) >= d2)
        pts[ok] = trial[ok]
        step = min(max_step, max(1e-9 * d, step * (1.15 if ok.mean() > _ACCEPTANCE else 0.87)))
    return pts


def _lattice_start(
    n: int, lo: np.ndarray, hi: np.ndarray, d: float, width: float, height: float, rng: np.random.Generator
) -> np.ndarray:
    """``n`` random sites of the widest-spaced row lattice that still holds ``n`` (the most room to move)."""
    span_w, span_h = hi - lo
    low, high = d, float(np.hypot(span_w, span_h)) + d
    for _ in range(40):
        mid = (low + high) / 2
        low, high = (mid, high) if _lattice_capacity(span_w, span_h, mid, n)[0] >= n else (low, mid)
    sites = _lattice_sites(span_w, span_h, low, n) + lo
    pts = sites[rng.choice(len(sites), size=n, replace=False)]
    for axis, size in ((0, width), (1, height)):
        if rng.random() < 0.5:  # the lattice is not mirror-symmetric; its mirror image is as good
            pts[:, axis] = size - pts[:, axis]
    return pts


def random_arrangement(
    n: int,
    radius: float,
    width: float,
    height: float,
    min_gap: float = DEFAULT_MIN_GAP,
    rng: Union[np.random.Generator, int, None] = None,
) -> np.ndarray:
    """A random feasible arrangement: ``(n, 2)`` centres ``>= 2r + min_gap`` apart, inside the table.

    Three stages, each tried only if the one before fails within its bounds:
    random sequential insertion (below an effective density of 0.35); overlap
    removal from uniform random centres followed by a short hard-disc Monte
    Carlo polish; and, always successful below :func:`max_random_density`,
    ``n`` random sites of a row lattice shaken by longer Monte Carlo. Row
    order is random. ``rng`` is a ``numpy`` Generator or a seed. Raises
    :class:`GenerationError` beyond :func:`max_random_density`.

    >>> pts = random_arrangement(20, 0.05, 0.9, 0.6, 0.002, rng=1)
    >>> pts.shape, bool(pts.min() >= 0.05)
    ((20, 2), True)
    """
    n = _check_n(n)
    radius = _check_positive("radius", radius)
    width, height = _check_table(width, height)
    min_gap = _check_gap(min_gap)
    rng = np.random.default_rng(rng)
    t = _slack(width, height)
    lo = np.array([radius + t, radius + t])
    hi = np.array([width - radius - t, height - radius - t])
    span_w, span_h = hi - lo
    d = 2 * radius + min_gap + t
    if _lattice_capacity(span_w, span_h, d, n)[0] < n:
        density = density_for_radius(n, radius, width, height)
        limit = max_random_density(n, width, height, min_gap)
        raise GenerationError(
            f"density D={density:.4g} exceeds the random-arrangement limit {limit:.4g} for n={n} "
            f"on {_table_text(width, height, min_gap)}"
        )
    pts = None
    if density_for_radius(n, radius + min_gap / 2, width, height) <= _INSERTION_DENSITY:
        pts = _insertion(n, lo, hi, d, rng)
    for _ in range(_PUSH_ATTEMPTS if pts is None else 0):
        pts = _separate(rng.uniform(lo, hi, size=(n, 2)), lo, hi, d)
        if pts is not None:
            pts = _shake(pts, lo, hi, d, rng, _POLISH_SWEEPS)
            break
    if pts is None:
        pts = _shake(_lattice_start(n, lo, hi, d, width, height, rng), lo, hi, d, rng, _LATTICE_SWEEPS)
    return pts[rng.permutation(n)]


# -- instances ----------------------------------------------------------------------
def random_instance(
    n: int,
    density: float,
    overlap: float = 0.5,
    seed: int = 0,
    goal: str = "ordered",
    width: Optional[float] = None,
    height: Optional[float] = None,
    min_gap: float = DEFAULT_MIN_GAP,
) -> Instance:
    """A generated instance: random start, ``"ordered"`` grid or ``"random"`` goal.

    ``width``/``height`` default to :func:`default_table` (metres); the radius
    follows from ``density``; reach is :func:`cdar.model.strip_reach` of
    ``overlap``. Same parameters and seed give the same instance. Raises
    :class:`GenerationError` for bad parameters, for an ordered goal above
    :func:`max_ordered_density` and above :func:`max_random_density`.

    >>> a = random_instance(10, 0.3, 1.0, seed=7, goal="random")
    >>> b = random_instance(10, 0.3, 1.0, seed=7, goal="random")
    >>> bool((a.start == b.start).all() and (a.goal == b.goal).all()), a.width
    (True, 0.6)
    """
    n = _check_n(n)
    density = _check_positive("density D", density)
    overlap = _check_overlap(overlap)
    # The result table stores the seed as int64: a larger one could be planned but not recorded.
    if isinstance(seed, bool) or not isinstance(seed, Integral) or not 0 <= seed < 2**63:
        raise GenerationError(f"seed={seed!r} must be an integer in [0, 2**63 - 1]")
    if goal not in GOALS:
        raise GenerationError(f"unknown goal kind {goal!r}: expected one of {', '.join(GOALS)}")
    dw, dh = default_table(overlap)
    width, height = _check_table(dw if width is None else width, dh if height is None else height)
    min_gap = _check_gap(min_gap)
    radius = radius_for_density(n, density, width, height)
    meta: dict[str, Any] = {
        "generator": "random",
        "n": n,
        "density": density,
        "overlap": overlap,
        "seed": int(seed),
        "goal": goal,
        "min_gap": min_gap,
    }
    rng = np.random.default_rng(int(seed))
    if goal == "ordered":
        limit = max_ordered_density(n, width, height, min_gap)
        meta["max_ordered_density"] = limit
        if density > limit * (1 + 1e-12):
            raise GenerationError(
                f"density D={density:g} exceeds the ordered-goal limit {limit:.4g} for n={n} "
                f"on {_table_text(width, height, min_gap)}"
            )
        goal_pts = ordered_arrangement(n, radius, width, height, min_gap)
        start = random_arrangement(n, radius, width, height, min_gap, rng)
    else:
        start = random_arrangement(n, radius, width, height, min_gap, rng)
        goal_pts = random_arrangement(n, radius, width, height, min_gap, rng)
    return Instance(
        width=width,
        height=height,
        radius=radius,
        reach=strip_reach(width, overlap),
        start=start,
        goal=goal_pts,
        meta=meta,
    )


# -- TRLB data ----------------------------------------------------------------------
#: Arrangements per TRLB cell (cdar/datasets/trlb/README.md): k = 0..19.
TRLB_PER_CELL = 20


def _trlb_root(root: Any):
    if root is None:
        return resources.files("cdar") / "datasets" / "trlb"
    return Path(root)


def _trlb_dirs(base) -> list[tuple[float, int, Any, Any]]:
    """(density, n, D-folder, n-folder) for every cell folder under ``base``."""
    cells = []
    if not base.is_dir():
        return cells
    for ddir in base.iterdir():
        if not (ddir.is_dir() and ddir.name.startswith("D=")):
            continue
        try:
            dens = float(ddir.name[2:])
        except ValueError:
            continue
        for ndir in ddir.iterdir():
            if ndir.is_dir() and ndir.name.startswith("n=") and ndir.name[2:].isdigit():
                cells.append((dens, int(ndir.name[2:]), ddir, ndir))
    return sorted(cells, key=lambda c: (c[0], c[1]))


def trlb_cells(root: Any = None) -> list[tuple[float, int]]:
    """The ``(density, n)`` cells of the TRLB data (packaged, or under ``root``).

    >>> (0.4, 20) in trlb_cells()
    True
    """
    return [(d, n) for d, n, _, _ in _trlb_dirs(_trlb_root(root))]


def _read_trlb(path, label: str) -> dict:
    # The one file read of the generators: packaged benchmark data, not user files.
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise FormatError(f"TRLB file {label} cannot be read as JSON: {exc}") from None
    keys = ("Object_Radius", "Workspace_Width", "Workspace_Height", "point_list")
    if not isinstance(doc, dict) or any(k not in doc for k in keys):
        raise FormatError(f"TRLB file {label} lacks one of the keys {', '.join(keys)}")
    return doc


def trlb_instance(
    density: float, n: int, k: int, size: float = 0.6, overlap: float = 1.0, root: Any = None
) -> Instance:
    """Instance ``k`` of a TRLB cell: arrangement ``k`` is the start, ``k + 1`` the goal.

    The data (``cdar/datasets/trlb/``, or ``root`` laid out the same way:
    ``D=<density>/n=<n>/<k>_<n>_<D>.json``) lives on a 1000 x 1000 square; it
    is scaled to a square table of side ``size`` with reach
    ``strip_reach(size, overlap)``. Object ``i`` is point ``i`` of both files.
    TRLB promises no clearance, so ``meta.min_gap`` is 0.

    >>> inst = trlb_instance(0.3, 10, 0)
    >>> inst.n, inst.width, inst.meta["source"][1]
    (10, 0.6, 'D=0.3/n=10/1_10_0.3.json')
    """
    density = _check_positive("density D", density)
    n = _check_n(n)
    size = _check_positive("table size", size)
    if isinstance(k, bool) or not isinstance(k, Integral) or not 0 <= k <= TRLB_PER_CELL - 2:
        raise GenerationError(
            f"TRLB instance k={k!r} must be an integer in [0, {TRLB_PER_CELL - 2}] "
            f"(file k is the start, file k + 1 the goal)"
        )
    k = int(k)
    reach = strip_reach(size, overlap)
    base = _trlb_root(root)
    cells = _trlb_dirs(base)
    match = [c for c in cells if math.isclose(c[0], density, abs_tol=1e-9) and c[1] == n]
    if not match:
        present = {}
        for d, m, _, _ in cells:
            present.setdefault(d, []).append(str(m))
        listing = "; ".join(f"D={d:g}: n={','.join(ms)}" for d, ms in present.items()) or "none"
        raise GenerationError(f"no TRLB cell D={density:g}, n={n} in {base}; cells present: {listing}")
    _, _, ddir, ndir = match[0]
    d_text = ddir.name[2:]
    names = [f"{ddir.name}/{ndir.name}/{j}_{n}_{d_text}.json" for j in (k, k + 1)]
    docs = []
    for j, name in zip((k, k + 1), names):
        path = ndir / f"{j}_{n}_{d_text}.json"
        if not path.is_file():
            raise GenerationError(f"TRLB file {name} is missing under {base}")
        docs.append(_read_trlb(path, name))
    side = float(docs[0]["Workspace_Width"])
    for doc, name in zip(docs, names):
        if not (
            doc["Workspace_Width"] == doc["Workspace_Height"] == side
            and doc["Object_Radius"] == docs[0]["Object_Radius"]
        ):
            raise FormatError(f"TRLB file {name} is not a {side:g} x {side:g} square with the cell's radius")
        if len(doc["point_list"]) != n:
            raise FormatError(f"TRLB file {name} has {len(doc['point_list'])} points, expected n={n}")
    scale = size / side
    start = np.asarray(docs[0]["point_list"], dtype=float) * scale
    goal = np.asarray(docs[1]["point_list"], dtype=float) * scale
    meta = {
        "generator": "trlb",
        "density": density,
        "n": n,
        "k": k,
        "size": size,
        "overlap": float(overlap),
        "source": names,
        "min_gap": 0.0,
    }
    return Instance(
        width=size,
        height=size,
        radius=float(docs[0]["Object_Radius"]) * scale,
        reach=reach,
        start=start,
        goal=goal,
        meta=meta,
    ).checked()


# -- from a config --------------------------------------------------------------------
GENERATORS = {"random": random_instance, "trlb": trlb_instance}


def instance_from_config(config: Mapping[str, Any]) -> Instance:
    """An instance from a plain mapping: ``generator`` (``"random"`` or ``"trlb"``) plus its keywords.

    This is what a Hydra ``cdar/conf/instance/*.yaml`` node (as a dict) feeds in;
    unknown keys are refused rather than silently ignored.

    >>> instance_from_config({"generator": "random", "n": 8, "density": 0.3, "seed": 2}).meta["seed"]
    2
    """
    params = dict(config)
    kind = params.pop("generator", "random")
    if kind not in GENERATORS:
        raise GenerationError(f"unknown generator {kind!r}: expected one of {', '.join(GENERATORS)}")
    fn = GENERATORS[kind]
    accepted = inspect.signature(fn).parameters
    unknown = sorted(set(params) - set(accepted))
    if unknown:
        raise GenerationError(
            f"generator {kind!r} takes no parameter {', '.join(map(repr, unknown))}; it takes {', '.join(accepted)}"
        )
    try:
        return fn(**params)
    except TypeError as exc:  # a required keyword missing
        raise GenerationError(f"generator {kind!r}: {exc}") from None
