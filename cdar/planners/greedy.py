"""The Greedy baseline of the paper (Sec. VI): nearest-object greedy with concrete buffers.

The paper defines it in two sentences: "Each arm prioritizes the manipulations
moving objects from buffers to goals. When there is no such manipulation
available, the arm will choose the object closest to the current end-effector
position." The rules below make that a planner; they are the baseline's
definition in cdar.

The plan is a ``clock="steps"`` plan: in each step ``[t, t+1]`` each arm does at
most one action, a pick-n-place of its own or one handoff together with the
other arm. Every object moved in a step is lifted at ``t`` and set down at
``t+1``, so a set-down avoids every disc that stays on the table during the
step and the other set-down of the step, but may use the space of an object
lifted in the same step. Buffer poses are concrete (sampled here, no lazy
allocation). Objects at their goals are never moved again.

End-effectors
    Arm 0 starts at its rest point ``(-rest_margin, H/2)``, arm 1 at
    ``(W + rest_margin, H/2)``. After a pick-n-place an arm is at its place
    pose; after a handoff the giver is at the handoff point (centre of the
    shared strip, the dividing line ``x = reach[0][1]`` for rho = 0, at
    ``y = H/2``) and the receiver at the place pose.

Turns
    In each step the arms choose in turn, arm 0 then arm 1 on even steps and
    arm 1 then arm 0 on odd steps (so neither is favoured). Each takes the first
    available option of:

    1. *buffer -> goal*: an object in a buffer whose goal is free and which this
       arm can move directly (it reaches both poses), nearest to its end-effector;
    2. *direct to goal*: any object not at its goal that this arm reaches at its
       current pose and at its goal, goal free, nearest to the end-effector;
    3. *handoff*: if the other arm is still free this step, an object that no
       single arm can take from its current pose to its goal (current pose
       reached only by one arm, goal only by the other), goal free, nearest to
       the end-effector; both arms are then used;
    4. *clear a blocker*: among the objects ``a`` not at goal whose goal is
       blocked by a disc on the table (nearest to the end-effector first), one
       blocker ``b`` of ``a``'s goal that this arm reaches (nearest first) is
       moved. When ``b`` is ``a``'s only blocker and the other arm is free and
       reaches ``a`` and ``a``'s goal, the arms cooperate in this step (the
       paper's coordinated pick-n-place):

       - *swap*: if ``b``'s goal is blocked by nothing but ``a`` and this arm
         reaches it, this arm takes ``b`` to its goal while the other arm takes
         ``a`` to its goal, a 2-cycle solved in one step. Swaps are looked for
         over all pairs ``(a, b)`` before any buffer is sampled;
       - otherwise ``b`` goes to a buffer pose (below), which may then use the
         pose ``a`` vacates; if it does, the other arm takes ``a`` to its goal in
         the same step.

       Buffer poses are sampled uniformly inside this arm's reach (batches of
       ``buffer_samples``, a new batch only when no sample of the last one is
       free for any pair, at most ``SAMPLE_BATCHES`` batches; rng seeded by
       ``seed``). A sample is free when it keeps the instance's min gap
       (``instance.min_gap``) to every disc that stays on the table and to the
       other set-down of the step, and does not overlap ``a``'s goal. Among the
       free samples of the first pair that has any, it prefers, in this order,
       those overlapping no unfilled goal (``b``'s own goal excepted: ``b``
       vacates it when it leaves), then those where an arm that reaches ``b``'s
       goal can pick it later, then the one nearest ``b``'s goal;
    5. *idle*.

    "Goal free" means the goal overlaps no disc that stays on the table during
    this step (an object lifted this step by the other arm does not count) and
    not the other arm's set-down of this step.

Crossing
    Objects whose start and goal no single arm reaches go by handoff; blockers
    may relay through a buffer in the shared strip (for rho > 0 the second
    preference of rule 4 parks a blocker whose goal is on the other side in the
    shared strip; for rho = 0 it crosses later by handoff).

Termination
    A step cap (``max_steps``, default ``20 n + 20``) ends the run with status
    ``"failure"`` ("step cap of N reached with M objects not at goal"), and so
    does a step in which no arm can act ("stalled at step t: ..."). Each step
    either moves an object or ends the run, so the planner always terminates.

Limits
    Without look-ahead the greedy can fill the free space and leave a cycle
    that no arm can break, which ends in a stall. Measured on generated
    instances (ordered goals, 10 seeds per cell): D <= 0.3 (n = 5..40) and
    CDRF up to D = 0.5 succeed in 97-100%; with rho < 1, D = 0.4 succeeds for
    n = 9..30 but in ~50% for n <= 8 (huge discs) and 10-50% for n = 40, and
    D = 0.5 in 20-30%. On random instances (random start and goal; n = 5..30,
    D spread over [0.1, 0.5], rho in {0, 0.3, 0.5, 1}) it succeeds in 97-98%
    (three sets of 100); the same set with ordered goals gives 92%.

Example
-------
>>> from cdar.model import Instance, strip_reach
>>> inst = Instance(0.9, 0.6, 0.05, strip_reach(0.9, 1.0),
...                 start=[[0.2, 0.3], [0.3, 0.3]], goal=[[0.3, 0.3], [0.2, 0.3]])
>>> result = GreedyPlanner().solve(inst)
>>> result.status, [(a.object, a.arms, a.start) for a in result.plan.actions]
('success', [(0, (0,), 0), (1, (1,), 0)])
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from cdar.errors import PlannerError
from cdar.model import Instance, rest_points
from cdar.model import default_handoff_point as handoff_point
from cdar.plan import Action, Plan
from cdar.planners.base import FAILURE, SUCCESS, Budget, Outcome, Planner, register

Point = tuple[float, float]

#: Batches of ``buffer_samples`` poses an arm draws in one clearing turn before it idles.
SAMPLE_BATCHES = 10


def _pairwise_dist(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``D[i, j] = |p_i - q_j|`` for ``(m, 2)`` and ``(k, 2)`` arrays."""
    d = p[:, None, :] - q[None, :, :]
    dist: np.ndarray = np.hypot(d[..., 0], d[..., 1])
    return dist


class _Turn:
    """What one arm sees when it chooses: blocked goals and reach, given the step so far."""

    def __init__(
        self, instance: Instance, pos: np.ndarray, done: np.ndarray, lifted: np.ndarray, setdowns: list[Point]
    ):
        r2 = 2.0 * instance.radius - instance.eps
        staying = ~lifted
        # conflict[i, j]: goal i overlaps disc j, which stays on the table during this step.
        conflict = (_pairwise_dist(instance.goal, pos) < r2) & staying[None, :]
        np.fill_diagonal(conflict, False)
        by_setdown: np.ndarray = np.zeros(instance.n, dtype=bool)
        if setdowns:
            # any over axis 1 of a 2-D array is an array (numpy's stubs also allow a scalar)
            by_setdown = (_pairwise_dist(instance.goal, np.array(setdowns)) < r2).any(axis=1)  # type: ignore[assignment]
        self.lifted = lifted
        self.setdowns = setdowns
        self.conflict = conflict
        self.by_setdown = by_setdown
        self.blocked = conflict.any(axis=1) | by_setdown
        self.active = ~done & ~lifted
        self.pos_mask = instance.reach_masks(pos)
        self.goal_mask = instance.reach_masks(instance.goal)


def _nearest(candidates: np.ndarray, dist: np.ndarray) -> Optional[int]:
    """Index of the nearest candidate (lowest index on a tie), or None."""
    idx = np.flatnonzero(candidates)
    return None if len(idx) == 0 else int(idx[np.argmin(dist[idx])])


@register
class GreedyPlanner(Planner):
    """The paper's Greedy baseline (rules in the module docstring); plans on the ``steps`` clock.

    ``max_steps`` caps the plan length (default ``20 n + 20``); ``buffer_samples``
    is the size of one batch of sampled buffer poses; ``seed`` seeds that
    sampling, so the same seed gives the same plan; ``rest_margin`` places the
    arms' rest points beside the table edges. The node budget counts steps; the
    time limit is checked every step and between batches of buffer samples.
    """

    name = "greedy"

    def __init__(
        self,
        time_limit: float = 300.0,
        max_nodes: Optional[int] = None,
        max_steps: Optional[int] = None,
        buffer_samples: int = 200,
        seed: int = 0,
        rest_margin: float = 0.1,
    ):
        super().__init__(time_limit, max_nodes)
        if max_steps is not None and max_steps < 1:
            raise PlannerError(f"max_steps {max_steps} must be >= 1")
        if buffer_samples < 1:
            raise PlannerError(f"buffer_samples {buffer_samples} must be >= 1")
        if not rest_margin >= 0:
            raise PlannerError(f"rest_margin {rest_margin} must be >= 0")
        self.max_steps = max_steps
        self.buffer_samples = int(buffer_samples)
        self.seed = int(seed)
        self.rest_margin = float(rest_margin)

    # -- the run ---------------------------------------------------------------
    def _plan(self, instance: Instance, budget: Budget) -> Outcome:
        instance.checked()
        n = instance.n
        max_steps = self.max_steps if self.max_steps is not None else 20 * n + 20
        rng = np.random.default_rng(self.seed)
        goal = instance.goal
        pos = np.array(instance.start, dtype=float)
        done = np.hypot(*(pos - goal).T) <= instance.tol
        buffered = np.zeros(n, dtype=bool)
        ee = [np.array(p, dtype=float) for p in rest_points(instance, self.rest_margin)]
        hand = np.array(handoff_point(instance))
        actions: list[Action] = []
        stats = {"steps": 0, "buffer_moves": 0, "handoffs": 0}

        t = 0
        while not done.all():
            if t >= max_steps:
                return Outcome(
                    None,
                    FAILURE,
                    f"step cap of {max_steps} reached with {int((~done).sum())} objects not at goal",
                    stats,
                )
            budget.tick()
            moves = self._step(instance, t, pos, done, buffered, ee, rng, budget)
            if not moves:
                left = np.flatnonzero(~done)
                shown = ", ".join(map(str, left[:8].tolist())) + (", ..." if len(left) > 8 else "")
                return Outcome(
                    None,
                    FAILURE,
                    f"stalled at step {t}: no arm can move any of the {len(left)} objects not at goal ({shown})",
                    stats,
                )
            for obj, arms, to in moves:
                actions.append(
                    Action(obj, arms, (float(pos[obj][0]), float(pos[obj][1])), (float(to[0]), float(to[1])), t, t + 1)
                )
                at_goal = bool(np.hypot(*(np.asarray(to) - goal[obj])) <= instance.tol)
                pos[obj] = to
                done[obj] = at_goal
                buffered[obj] = not at_goal
                stats["buffer_moves"] += not at_goal
                if len(arms) == 2:
                    stats["handoffs"] += 1
                    ee[arms[0]], ee[arms[1]] = hand.copy(), np.array(to, dtype=float)
                else:
                    ee[arms[0]] = np.array(to, dtype=float)
            t += 1
            stats["steps"] = t
        return Outcome(Plan("steps", tuple(actions), {"seed": self.seed}), SUCCESS, "", stats)

    def _step(
        self,
        instance: Instance,
        t: int,
        pos: np.ndarray,
        done: np.ndarray,
        buffered: np.ndarray,
        ee: list[np.ndarray],
        rng: np.random.Generator,
        budget: Budget,
    ) -> list[tuple[int, tuple[int, ...], Point]]:
        """The moves of step ``t``: ``(object, arms, to)`` triples, arms choosing in turn."""
        lifted = np.zeros(instance.n, dtype=bool)
        setdowns: list[Point] = []
        free = [True, True]
        moves: list[tuple[int, tuple[int, ...], Point]] = []
        for arm in (0, 1) if t % 2 == 0 else (1, 0):
            if not free[arm]:
                continue
            view = _Turn(instance, pos, done, lifted, setdowns)
            chosen = self._choose(instance, arm, free[1 - arm], view, pos, done, buffered, ee[arm], rng, budget)
            for obj, arms, to in chosen:
                lifted[obj] = True
                setdowns.append(to)
                for k in arms:
                    free[k] = False
            moves += chosen
        return moves

    def _choose(
        self,
        instance: Instance,
        arm: int,
        other_free: bool,
        view: _Turn,
        pos: np.ndarray,
        done: np.ndarray,
        buffered: np.ndarray,
        ee: np.ndarray,
        rng: np.random.Generator,
        budget: Budget,
    ) -> list[tuple[int, tuple[int, ...], Point]]:
        """One arm's choice by rules 1-5 (module docstring): a list of ``(object, arms, to)``.

        Between two batches of buffer samples it checks ``budget``'s time.
        """
        goal = instance.goal
        bit, other = 1 << arm, 1 - arm
        dist = np.hypot(*(pos - ee).T)
        here = (view.pos_mask & bit) != 0
        there = (view.goal_mask & bit) != 0
        direct = view.active & here & there & ~view.blocked
        # Rules 1 and 2: buffer -> goal first, then any object straight to its goal.
        for candidates in (direct & buffered, direct):
            i = _nearest(candidates, dist)
            if i is not None:
                return [(i, (arm,), tuple(goal[i]))]
        # Rule 3: a crossing object, handed from the arm that reaches it to the one that reaches its goal.
        if other_free:
            crossing = view.active & ~view.blocked & ((view.pos_mask & view.goal_mask) == 0)
            i = _nearest(crossing, dist)
            if i is not None:
                giver = 0 if view.pos_mask[i] & 1 else 1
                return [(i, (giver, 1 - giver), tuple(goal[i]))]
        # Rule 4: clear a blocker of the nearest blocked goal this arm can help with.
        stuck = np.flatnonzero(view.active & view.conflict.any(axis=1))
        pairs: list[tuple[int, int]] = []
        for a in stuck[np.argsort(dist[stuck], kind="stable")]:
            blockers = np.flatnonzero(view.conflict[a] & view.active & here)
            pairs += [(int(a), int(b)) for b in blockers[np.argsort(dist[blockers], kind="stable")]]
        if not pairs:
            return []  # rule 5: idle
        for a, b in pairs:
            if self._can_follow(arm, other_free, view, a, b) and self._can_swap(arm, view, a, b):
                return [(b, (arm,), tuple(goal[b])), (a, (other,), tuple(goal[a]))]
        # Dense tables leave little free space: a batch with no free sample for any blocker
        # is redrawn, a bounded number of times, before the arm idles.
        for batch in range(SAMPLE_BATCHES):
            if batch:
                budget.check_time()  # redrawn batches are the longest part of a turn (tens of ms at n = 300)
            samples = _BufferSamples(instance, arm, self.buffer_samples, pos, done, view, rng)
            for a, b in pairs:
                follow = self._can_follow(arm, other_free, view, a, b)
                found = samples.best_for(a, b, vacated=a if follow else None)
                if found is not None:
                    to, uses_vacated = found
                    if uses_vacated:
                        return [(b, (arm,), to), (a, (other,), tuple(goal[a]))]
                    return [(b, (arm,), to)]
        return []  # rule 5: idle

    @staticmethod
    def _can_follow(arm: int, other_free: bool, view: _Turn, a: int, b: int) -> bool:
        """Whether the other arm can take ``a`` to its goal in this step once ``b`` leaves it."""
        other_bit = 1 << (1 - arm)
        return (
            other_free
            and not view.by_setdown[a]
            and bool(view.pos_mask[a] & other_bit)
            and bool(view.goal_mask[a] & other_bit)
            and np.flatnonzero(view.conflict[a]).tolist() == [b]
        )

    @staticmethod
    def _can_swap(arm: int, view: _Turn, a: int, b: int) -> bool:
        """Whether ``arm`` can take ``b`` to its goal when ``a`` is the only disc there (a 2-cycle)."""
        return (
            bool(view.goal_mask[b] >> arm & 1)
            and not view.by_setdown[b]
            and np.flatnonzero(view.conflict[b]).tolist() in ([], [a])
        )


class _BufferSamples:
    """Buffer poses sampled in one arm's reach for one turn, ranked per blocker by rule 4."""

    def __init__(
        self,
        instance: Instance,
        arm: int,
        count: int,
        pos: np.ndarray,
        done: np.ndarray,
        view: _Turn,
        rng: np.random.Generator,
    ):
        W, H, r = instance.width, instance.height, instance.radius
        a, b = instance.reach[arm]
        self.points = np.column_stack([rng.uniform(max(a, r), min(b, W - r), count), rng.uniform(r, H - r, count)])
        # Buffers keep the generator's clearance from every disc that stays during the step
        # and from the other set-down; the blocker's own vacated pose is subtracted per blocker.
        clear = 2.0 * r + instance.min_gap
        self.clash = (_pairwise_dist(self.points, pos) < clear) & ~view.lifted[None, :]
        self.clashes = self.clash.sum(axis=1)
        if view.setdowns:
            self.clashes += (_pairwise_dist(self.points, np.array(view.setdowns)) < clear).sum(axis=1)
        # Goals of objects lifted to their goal this step are covered by the set-down clash above.
        self.on_goal = (_pairwise_dist(self.points, instance.goal) < 2.0 * r - instance.eps) & ~done[None, :]
        self.on_goals = self.on_goal.sum(axis=1)
        self.mask = instance.reach_masks(self.points)
        self.goal_mask = view.goal_mask
        self.goal = instance.goal

    def best_for(self, a: int, b: int, vacated: Optional[int] = None) -> Optional[tuple[Point, bool]]:
        """The preferred free sample for blocker ``b`` of ``a``'s goal, and whether it needs ``vacated``'s space.

        ``vacated`` is an object lifted in the same step (``a``, going to its
        goal): its pose is free for the set-down. None if no sample is free.
        """
        own = self.clash[:, b].astype(int) + (self.clash[:, vacated] if vacated is not None else 0)
        ok = (self.clashes == own) & ~self.on_goal[:, a]
        idx = np.flatnonzero(ok)
        if len(idx) == 0:
            return None
        on_unfilled = (self.on_goals - self.on_goal[:, b])[idx] > 0
        unreachable_later = (self.mask[idx] & self.goal_mask[b]) == 0
        to_goal = np.hypot(*(self.points[idx] - self.goal[b]).T)
        best = idx[np.lexsort((to_goal, unreachable_later, on_unfilled))[0]]
        uses_vacated = vacated is not None and bool(self.clash[best, vacated])
        return (float(self.points[best][0]), float(self.points[best][1])), uses_vacated
