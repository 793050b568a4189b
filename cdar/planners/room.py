"""Buffer room: which grid poses a buffered object can still take, known while the schedule is searched.

A scheduler over arrangement states (:mod:`cdar.planners.actions`) decides
*when* an object sits in a buffer of class ``B0``, ``B1`` or ``BS``; this
module tells it *whether a pose exists* for that whole stay. Poses are the
points of a fixed grid (:class:`RoomGrid`) over the table, of pitch
``max(ROOM_PITCH * r, sqrt(W H / ROOM_POINTS))``; a set of poses is a Python
``int`` used as a bitmask over the grid (bit ``k`` = grid point ``k``), so
sets are intersected with one ``&``.

A buffer of object ``i`` occupies its pose over the closed interval
``[a, b]`` (set down at ``a``, lifted at ``b``; :mod:`cdar.planners.buffers`).
Over that interval it must keep ``2r + min_gap`` from

* the start of every object still at its start at ``a`` (objects only leave
  their starts, so these are exactly the starts occupied during the stay),
* the goal of every object at its goal by ``b`` (goals only fill),

and lie in its class's region: the reach of arm 0, of arm 1, or of both (the
shared strip), inside the table. So the free set of a stay is::

    region(class) - starts occupied at a - goals filled by b

which a search carries per buffered object and shrinks when a goal fills
(:meth:`BufferRoom.step`); a successor in which some buffered object's set
becomes empty has no pose for that stay on the grid and is not generated.
Buffers resting at the same time exclude one another too: a successor in
which two buffered objects' sets admit no pair of poses that keep the
clearance (:meth:`BufferRoom.pair_packable`), or in which three or more
admit no joint choice (:meth:`BufferRoom.packable`, which gives up without
pruning after a bounded effort), is not expanded either. Both
prunings are sound: a schedule whose buffers can all be placed on the grid
is never pruned. They are not complete (a stay's pose must also suit the
buffers that come and go during it), so poses are chosen for all stays
together afterwards (:func:`place_stays`).

Example
-------
>>> from cdar.catalog import load_instance_file
>>> from cdar.planners.actions import Problem, S, B0, Move
>>> inst = load_instance_file("fig2_right")
>>> prob = Problem.from_instance(inst)
>>> room = BufferRoom(inst)
>>> start = prob.start_state()
>>> key = room.step(start, (Move(2, (0,), S, B0),), start[:2] + (B0,) + start[3:])
>>> key is not None and key[inst.n] > 0     # object 2's free poses in arm 0's reach
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np

from cdar.model import Instance
from cdar.planners.actions import B0, B1, BS, G, Move, S, State, Step
from cdar.planners.buffers import TimedMove, occupancy_times

#: Grid pitch as a fraction of the radius; the pitch grows when the table would need more points.
ROOM_PITCH = 0.25
#: Most grid points over the table (a bitmask of this many bits is still cheap to intersect).
ROOM_POINTS = 6000
#: Failed choices remembered per level of the placement searches (each later choice is compared
#: with all of them).
MAX_FAILED = 64

#: A search key of a room search: a state's statuses, then one free-pose mask per buffered object
#: in object order (:class:`BufferRoom`); a :data:`~cdar.planners.actions.State` when none is buffered.
RoomKey = tuple[int, ...]


def mask_of(flags: np.ndarray) -> int:
    """The bitmask of a boolean array (bit ``k`` set where ``flags[k]``).

    >>> mask_of(np.array([True, False, True]))
    5
    """
    flags = np.asarray(flags, dtype=bool)
    return int.from_bytes(np.packbits(flags, bitorder="little").tobytes(), "little")


def indices_of(mask: int, size: int) -> np.ndarray:
    """The set bits of ``mask`` (below ``size``), ascending.

    >>> indices_of(5, 3).tolist()
    [0, 2]
    """
    nbytes = (size + 7) // 8
    raw = np.frombuffer(mask.to_bytes(nbytes, "little"), dtype=np.uint8)
    return np.flatnonzero(np.unpackbits(raw, bitorder="little")[:size])


class RoomGrid:
    """The candidate buffer poses of an instance's table and their disc-clearance masks.

    ``points[k]`` is grid point ``k`` (centres keep ``r`` from the table's
    edges); ``clearance`` is ``2r + min_gap``, the least distance between two
    discs' centres that lazy allocation keeps.
    """

    def __init__(self, instance: Instance):
        r = instance.radius
        self.instance = instance
        self.clearance = 2.0 * r + instance.min_gap
        lo_x, hi_x, lo_y, hi_y = r, instance.width - r, r, instance.height - r
        self.pitch = max(ROOM_PITCH * r, math.sqrt(max(hi_x - lo_x, 0) * max(hi_y - lo_y, 0) / ROOM_POINTS))
        xs = lo_x + self.pitch * np.arange(int(np.floor((hi_x - lo_x) / self.pitch + 1e-9)) + 1)
        ys = lo_y + self.pitch * np.arange(int(np.floor((hi_y - lo_y) / self.pitch + 1e-9)) + 1)
        # Centre the lattice in the free rectangle, so both edges get the same margin.
        xs += (hi_x - xs[-1]) / 2 if len(xs) else 0.0
        ys += (hi_y - ys[-1]) / 2 if len(ys) else 0.0
        gx, gy = np.meshgrid(xs, ys)
        self.points = np.column_stack([gx.ravel(), gy.ravel()])
        self.size = len(self.points)
        self.shape = (len(ys), len(xs))  # point k is row k // len(xs), column k % len(xs)
        # Caches of what depends on the grid alone, shared by every BufferRoom of the grid: the near
        # mask of each grid point, and whether sets of poses can be chosen apart.
        self._near: dict[int, int] = {}
        self.packed: dict[tuple[int, ...], bool] = {}

    def near(self, centres: np.ndarray) -> list[int]:
        """For each centre, the mask of grid points closer than ``clearance`` to it."""
        centres = np.asarray(centres, dtype=float).reshape(-1, 2)
        out: list[int] = []
        for c in centres:
            d = np.hypot(self.points[:, 0] - c[0], self.points[:, 1] - c[1])
            out.append(mask_of(d < self.clearance))
        return out

    def near_point(self, k: int) -> int:
        """The mask of grid points closer than ``clearance`` to grid point ``k`` (cached).

        The same as ``near(points[k])``: the distances are computed for the
        points of a window around ``k`` only, as every point outside it is
        more than a pitch farther than the clearance.
        """
        hit = self._near.get(k)
        if hit is not None:
            return hit
        rows, cols = self.shape
        row, col = divmod(k, cols)
        reach = int(self.clearance / self.pitch) + 2 if self.pitch > 0 else max(rows, cols)
        r0, r1 = max(row - reach, 0), min(row + reach + 1, rows)
        c0, c1 = max(col - reach, 0), min(col + reach + 1, cols)
        window = self.points.reshape(rows, cols, 2)[r0:r1, c0:c1]
        x, y = self.points[k]
        close = np.hypot(window[..., 0] - x, window[..., 1] - y) < self.clearance
        flags = np.zeros((r1 - r0, cols), dtype=bool)
        flags[:, c0:c1] = close
        hit = self._near[k] = mask_of(flags.ravel()) << (r0 * cols)
        return hit

    def in_reach(self, arms: Sequence[int]) -> int:
        """The mask of grid points every arm of ``arms`` reaches."""
        ok = np.ones(self.size, dtype=bool)
        for arm in arms:
            a, b = self.instance.reach[arm]
            ok &= (self.points[:, 0] >= a) & (self.points[:, 0] <= b)
        return mask_of(ok)


class BufferRoom:
    """Per-object start and goal covers and per-class regions of one (sub-)instance on its grid.

    Search keys: the state's statuses followed by one free-pose mask per
    buffered object, in object order (:meth:`step` builds them). Two keys
    with the same statuses but different masks are different search states:
    a stay that began while more starts were occupied has fewer poses.
    """

    def __init__(self, instance: Instance, grid: Optional[RoomGrid] = None):
        self.grid = grid or RoomGrid(instance)
        self.n = instance.n
        self.start_cover = tuple(self.grid.near(instance.start))
        self.goal_cover = tuple(self.grid.near(instance.goal))
        region = {B0: self.grid.in_reach((0,)), B1: self.grid.in_reach((1,)), BS: self.grid.in_reach((0, 1))}
        self.region = (0, 0, region[B0], region[B1], region[BS])  # indexed by status
        self._packable = self.grid.packed
        self._occupied: dict[State, int] = {}
        self._buffered: dict[State, list[int]] = {}
        self._witness: dict[RoomKey, dict[int, int]] = {}  # see resting_ok
        # (key, the key it was stepped from, its masks, the masks that differ from that key's): the
        # last key :meth:`step` built, which a search tests with :meth:`resting_ok` next
        self._last: Optional[tuple[RoomKey, RoomKey, dict[int, int], dict[int, int]]] = None

    def near_point(self, k: int) -> int:
        """The mask of grid points closer than the clearance to grid point ``k`` (cached)."""
        return self.grid.near_point(k)

    def resting_ok(self, key: RoomKey, before: Optional[RoomKey] = None) -> bool:
        """Whether the buffers resting in ``key`` admit poses apart (pairs, then jointly).

        The end-of-step test that :meth:`step` leaves out. ``before`` is the key the step
        came from: then only the sets that differ from its own are tested
        against the others (the rest were, when they last changed).

        A key that passes keeps a *witness* when one is found cheaply: a
        point of each set, all apart. A child's witness starts from its
        parent's (the points still in their sets) and chooses the missing
        points greedily; when that succeeds the tests are not needed (a
        witness proves them), and otherwise they decide.
        """
        if len(key) <= self.n + 1:
            return True
        last = self._last
        if last is not None and last[0] is key and last[1] is before:
            now, changed = last[2], last[3]
        else:
            now = self.masks(key)
            old = self.masks(before) if before is not None and len(before) > self.n else {}
            changed = {i: m for i, m in now.items() if old.get(i) != m}
        seed = self._witness.get(before) if before is not None else None
        witness = self._greedy_witness(now, seed)
        if witness is not None:
            if len(self._witness) < 200_000:
                self._witness[key] = witness
            return True
        return not changed or self._apart(changed, now)

    def _greedy_witness(self, sets: dict[int, int], seed: Optional[dict[int, int]]) -> Optional[dict[int, int]]:
        """``{object: grid point}``, a point of each of ``sets`` with all points apart, or None if not found greedily.

        The points of ``seed`` (a witness of other sets, points apart) that
        lie in their object's set are kept; each other set, smallest first,
        takes its lowest point apart from those chosen.
        """
        near = self.grid.near_point
        chosen: dict[int, int] = {}
        free = -1  # the points apart from every point chosen so far
        missing: list[tuple[int, int]] = []
        for i, m in sets.items():
            p = None if seed is None else seed.get(i)
            if p is not None and m >> p & 1:
                chosen[i] = p
                free &= ~near(p)
            else:
                missing.append((m.bit_count(), i))
        if len(missing) > 1:
            missing.sort()
        for _, i in missing:
            cand = sets[i] & free
            if not cand:
                return None
            p = (cand & -cand).bit_length() - 1
            chosen[i] = p
            free &= ~near(p)
        return chosen

    def _apart(self, changed: dict[int, int], group: dict[int, int]) -> bool:
        """Whether the sets of ``group`` that changed (``changed``) still admit poses apart from the others.

        Pairs first, then the whole group jointly when it has three or more
        sets (two pockets for three discs); the joint test gives up, without
        pruning, after a bounded effort.
        """
        pair = self.pair_packable
        for i, a in changed.items():
            for j, b in group.items():
                if i != j and not pair(a, b):
                    return False
        if len(group) >= 3:
            return self.packable(list(group.values()))
        return True

    def pair_packable(self, a: int, b: int) -> bool:
        """Whether a point of ``a`` and a point of ``b`` lie at least the clearance apart (cached).

        >>> from cdar.catalog import load_instance_file
        >>> room = BufferRoom(load_instance_file("fig2_right"))
        >>> room.pair_packable(1, 1), room.pair_packable(1, 1 << (room.grid.size - 1))
        (False, True)
        """
        if a > b:
            a, b = b, a
        key = (a, b)
        hit = self._packable.get(key)
        if hit is not None:
            return hit
        small, other = (a, b) if a.bit_count() <= b.bit_count() else (b, a)
        near = self.near_point
        ok = False
        m = small
        while m:
            low = m & -m
            m ^= low
            if other & ~near(low.bit_length() - 1):
                ok = True
                break
        if len(self._packable) < 500_000:
            self._packable[key] = ok
        return ok

    def packable(self, masks: Sequence[int], max_nodes: int = 2000) -> bool:
        """Whether one grid point can be chosen in each of ``masks``, all at least the clearance apart.

        Depth-first from the smallest set, down to two sets left (then
        :meth:`pair_packable`). It answers True when it finds such a choice,
        False when it proves none exists, and True when it gives up after
        ``max_nodes`` choices (those of the sets it meets for the first time,
        above the last two): the search uses it to prune, and only a proof may
        prune. The decided answers are cached by the sets, those of the sets
        left after each choice too.

        >>> from cdar.catalog import load_instance_file
        >>> room = BufferRoom(load_instance_file("fig2_right"))
        >>> k = 0
        >>> room.packable([1 << k, 1 << k]), room.packable([1 << k])
        (False, True)
        """
        return all(masks) and (len(masks) < 2 or self._packed(list(masks), [max_nodes]))

    def _packed(self, rest: list[int], budget: list[int]) -> bool:
        """:meth:`packable` of two or more sets, with the choices left in ``budget[0]`` (methods, not
        closures: recursive closures form reference cycles that only the cyclic collector frees)."""
        if len(rest) == 2:
            return self.pair_packable(rest[0], rest[1])  # exact, and cached
        sub = tuple(sorted(rest))
        cache = self._packable
        hit = cache.get(sub)
        if hit is not None:
            return hit
        ok = self._choose(rest, budget)
        # Decided answers (a choice found, or none proved) are remembered for every caller: the
        # sets left after a choice recur across states; an answer of a search given up is not.
        if (budget[0] >= 0 or not ok) and len(cache) < 200_000:
            cache[sub] = ok
        return ok

    def _choose(self, rest: list[int], budget: list[int]) -> bool:
        """One level of :meth:`_packed`: each point of the smallest set in turn, the others cut by it."""
        near = self.near_point
        rest = sorted(rest, key=int.bit_count)
        first, others = rest[0], rest[1:]
        failed: list[list[int]] = []  # what earlier choices left the others, none of which worked
        m = first
        while m:
            low = m & -m
            m ^= low
            budget[0] -= 1
            if budget[0] < 0:
                return True  # undecided: do not prune
            cut = ~near(low.bit_length() - 1)
            nxt = [o & cut for o in others]
            if not all(nxt):
                continue
            # A choice that leaves every other set no larger than a failed choice did fails too.
            if failed and any(all(a & b == a for a, b in zip(nxt, f)) for f in failed):
                continue
            if self._packed(nxt, budget):
                return True
            failed.append(nxt)
        return False

    def occupied(self, statuses: State) -> int:
        """Grid points too close to a start still occupied or a goal already filled in ``statuses`` (cached)."""
        hit = self._occupied.get(statuses)
        if hit is not None:
            return hit
        occ = 0
        sc, gc = self.start_cover, self.goal_cover
        for k, st in enumerate(statuses):
            if st == S:
                occ |= sc[k]
            elif st == G:
                occ |= gc[k]
        if len(self._occupied) < 200_000:
            self._occupied[statuses] = occ
        return occ

    def masks(self, key: RoomKey) -> dict[int, int]:
        """``{object: free-pose mask}`` of the buffered objects of a search key."""
        n = self.n
        statuses = key[:n]
        buffered = self._buffered.get(statuses)
        if buffered is None:
            buffered = [i for i, st in enumerate(statuses) if st >= B0]
            if len(self._buffered) < 200_000:
                self._buffered[statuses] = buffered
        return dict(zip(buffered, key[n:]))

    def root(self, statuses: State) -> Optional[RoomKey]:
        """The key of a state whose buffered objects (if any) have just been set down, or None without room."""
        masks: list[int] = []
        for st in statuses:
            if st >= B0:
                m = self.region[st] & ~self.occupied(statuses)  # cached
                if not m:
                    return None
                masks.append(m)
        return tuple(statuses) + tuple(masks)

    def step(self, key: RoomKey, step: Step, nxt: State, old: Optional[dict[int, int]] = None) -> Optional[RoomKey]:
        """The key after ``step`` leads from ``key``'s statuses to ``nxt``; None if a stay loses its last pose.

        Objects leaving a buffer drop their masks; every object staying in a
        buffer loses the poses near each goal the step fills (set down at the
        step's end, while the buffer is still occupied); an object entering a
        buffer gets its region minus every start still occupied and every goal
        filled after the step (objects lifted in the step have left their
        starts before it is set down). ``old`` is ``masks(key)`` when the
        caller has it (one expansion steps from one key many times).
        Whether the buffers resting after the step admit poses apart is left
        to :meth:`resting_ok`, which a search calls only on the states it
        expands (most generated states never are).
        """
        n = self.n
        if old is None:
            old = self.masks(key) if len(key) > n else {}
        filled = 0
        entering: list[Move] = []
        moved = 0  # bit i: object i moves in the step
        goal_cover = self.goal_cover
        for m in step:
            o, dst = m.object, m.dst
            moved |= 1 << o
            if dst == G:
                filled |= goal_cover[o]
            elif dst >= B0:
                entering.append(m)
        out: dict[int, int] = {}
        changed: list[int] = []
        leaving: dict[int, int] = {}
        for i, mask in old.items():
            if moved >> i & 1:
                leaving[-1 - i] = mask  # keys apart from the objects still resting
                continue
            if filled and mask & filled:
                mask &= ~filled
                if not mask:
                    return None
                changed.append(i)
            out[i] = mask
        # Buffers resting together need poses apart; their sets only shrink while they stay, so a
        # set of them that admits no choice of poses now never will. At the step's start the objects
        # leaving a buffer rest beside the others, whose sets shrank by the goals this step fills
        # (at its end the entering ones rest beside them: resting_ok).
        diff = {i: out[i] for i in changed}
        if diff and leaving and not self._apart(diff, {**out, **leaving}):
            return None
        if entering:
            occ = self.occupied(nxt)
            region = self.region
            for m in entering:
                mask = region[m.dst] & ~occ
                if not mask:
                    return None
                out[m.object] = mask
                if old.get(m.object) != mask:
                    diff[m.object] = mask
            order = sorted(out)
            out = {i: out[i] for i in order}
            built = nxt + tuple(out.values())
        elif not out:
            return nxt
        else:
            built = nxt + tuple(out.values())  # the staying objects, in object order as in ``old``
        self._last = (built, key, out, diff)
        return built


@dataclass(frozen=True)
class Stay:
    """One buffer stay of a timed schedule: ``object`` rests in class ``cls`` over ``[t_in, t_out]``.

    ``free`` is its free-pose mask on the grid (region minus the starts and
    goals occupied during the stay); ``frm`` and ``to`` are where it comes from
    and goes next (for the detour it costs).
    """

    object: int
    cls: int
    t_in: float
    t_out: float
    free: int
    frm: Optional[tuple[float, ...]]
    to: tuple[float, ...]


def schedule_stays(instance: Instance, room: BufferRoom, moves: Sequence[TimedMove]) -> list[Stay]:
    """The buffer stays of timed primitive ``moves`` (:class:`~cdar.planners.buffers.TimedMove`) with free masks.

    A stay's mask is its region minus every start whose object is lifted at
    or after the set-down instant and every goal set down at or before the
    lift instant (the closed-interval rule of lazy allocation).
    """
    moves = sorted(moves, key=lambda m: (m.start, m.end, m.object))
    n = instance.n
    lift, fill = occupancy_times(moves, instance.start, instance.goal, instance.tol)
    stays: list[Stay] = []
    for idx, m in enumerate(moves):
        if m.dst < B0:
            continue
        nxt = next((x for x in moves[idx + 1 :] if x.object == m.object), None)
        t_in, t_out = m.end, (math.inf if nxt is None else nxt.start)
        occ = 0
        for k in range(n):
            if k == m.object:
                continue
            if lift[k] >= t_in:
                occ |= room.start_cover[k]
            if fill[k] <= t_out:
                occ |= room.goal_cover[k]
        frm = tuple(instance.start[m.object]) if m.src == S else None
        to = tuple(instance.goal[m.object])
        stays.append(Stay(m.object, m.dst, t_in, t_out, room.region[m.dst] & ~occ, frm, to))
    return stays


class Placement(dict[tuple[int, float], tuple[float, float]]):
    """``{(object, t_in): pose}`` for every stay placed; ``failed`` is the stay that found no pose (or None)."""

    failed: Optional[Stay] = None


def place_stays(
    room: BufferRoom, stays: Sequence[Stay], max_nodes: int = 5000, check: Optional[Callable[[], None]] = None
) -> Placement:
    """Grid poses for all ``stays`` at once: each in its free set, apart from every stay it overlaps in time.

    Depth-first over the stays in order of set-down, each trying its free
    points in order of detour (from where it comes from to where it goes),
    with forward checking: a choice removes the points near it from the
    free sets of the later stays whose closed intervals meet its own, and is
    undone when one of them empties. Exhaustive up to ``max_nodes`` choices;
    ``check`` (a budget check) is called every 64 of them. On failure,
    ``failed`` names the stay whose choices ran out most often (the one a
    repair should avoid).

    >>> from cdar.catalog import load_instance_file
    >>> inst = load_instance_file("fig2_right")
    >>> room = BufferRoom(inst)
    >>> s = Stay(2, B0, 1, 2, room.region[B0] & ~room.occupied((S,) * 5), tuple(inst.start[2]), tuple(inst.goal[2]))
    >>> placed = place_stays(room, [s])
    >>> placed.failed is None and len(placed) == 1
    True
    """
    grid = room.grid
    pts = grid.points
    stays_o = sorted(stays, key=lambda s: (s.t_in, s.object))
    ranked: list[list[int]] = []
    for s in stays_o:
        idx = indices_of(s.free, grid.size)
        if len(idx):
            cost = np.hypot(*(pts[idx] - np.asarray(s.to)).T)
            if s.frm is not None:
                cost = cost + np.hypot(*(pts[idx] - np.asarray(s.frm)).T)
            idx = idx[np.argsort(cost, kind="stable")]
        ranked.append([int(p) for p in idx])
    count = len(stays_o)
    later = [
        [j for j in range(k + 1, count) if stays_o[j].t_in <= stays_o[k].t_out and stays_o[k].t_in <= stays_o[j].t_out]
        for k in range(count)
    ]
    chosen: list[Optional[int]] = [None] * count
    misses = [0] * count
    nodes = [0]

    def dfs(k: int, domains: list[int]) -> bool:
        if k == count:
            return True
        dom = domains[k]
        failed: list[list[int]] = []  # the later stays' sets that earlier choices left, none of which worked
        for p in ranked[k]:
            if not dom >> p & 1:
                continue
            nodes[0] += 1
            if nodes[0] > max_nodes:
                break
            if check is not None and not nodes[0] & 63:
                check()
            cut = ~room.near_point(p)
            new = domains
            ok = True
            if later[k]:
                new = list(domains)
                for j in later[k]:
                    new[j] &= cut
                    if not new[j]:
                        ok = False
                        misses[j] += 1
                        break
                if ok:
                    left = [new[j] for j in later[k]]
                    # A choice that leaves every later set no larger than a failed choice did fails too.
                    if any(all(a & b == a for a, b in zip(left, f)) for f in failed):
                        continue
            if ok and dfs(k + 1, new):
                chosen[k] = p
                return True
            if ok and later[k] and len(failed) < MAX_FAILED:
                failed.append([new[j] for j in later[k]])
        misses[k] += 1
        return False

    out = Placement()
    if dfs(0, [s.free for s in stays_o]):
        for s, p in zip(stays_o, chosen):
            out[(s.object, s.t_in)] = (float(pts[p][0]), float(pts[p][1]))
    else:
        out.failed = stays_o[int(np.argmax(misses))]
    return out
