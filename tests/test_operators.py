"""selected_successors against successors() filtered: same children, same order and steps, same later."""

import math
import random

import pytest

from cdar.generators import random_instance
from cdar.planners.actions import BS, G, Move, Problem, S, successors
from cdar.planners.heuristic import contribution_table, h_of_counts
from cdar.planners.operators import OperatorTable, selected_successors


def one_arm_h(c0, c1, cs):
    return c0 + c1 + cs


def counts_of(table, state):
    c = [0, 0, 0]
    for i, st in enumerate(state):
        for k in range(3):
            c[k] += table[i][st][k]
    return tuple(c)


def children(prob, table, state, counts):
    """Every (step, next_state, child_counts) of successors(), counts updated from the step."""
    out = []
    for step, nxt in successors(prob, state):
        c = list(counts)
        for m in step:
            a, b = table[m.object][m.src], table[m.object][m.dst]
            for k in range(3):
                c[k] += b[k] - a[k]
        out.append((step, nxt, tuple(c)))
    return out


def reference(all_children, keep, f_of):
    kept = [ch for ch in all_children if keep(*ch[2])]
    later = min((f_of(*ch[2]) for ch in all_children if not keep(*ch[2])), default=math.inf)
    return kept, later


def walk_states(prob, length, rng):
    """The states of a random walk over successors() from the start (stops at a dead end)."""
    state, out = prob.start_state(), []
    for depth in range(length):
        out.append((depth, state))
        nxt = [s for _, s in successors(prob, state)]
        if not nxt:
            break
        state = rng.choice(nxt)
    return out


def criteria(g, h, f):
    """(keep, f_of, predicate): partial-expansion thresholds around f (as predicates and as numbers),
    weighted f, and predicates that are not thresholds."""
    plain = lambda c0, c1, cs: g + 1 + h(c0, c1, cs)  # noqa: E731
    weighted = lambda c0, c1, cs: g + 1 + 1.5 * h(c0, c1, cs)  # noqa: E731
    out = []
    for f_of, bounds in (
        (plain, (f - 1, f, f + 1, f + 2, f + 4)),
        (weighted, (g + 1.5 * (f - g), g + 1.5 * (f - g) + 1.5)),
    ):
        for t in bounds:
            pred = lambda *c, t=t, f_of=f_of: f_of(*c) <= t  # noqa: E731
            out += [(pred, f_of, pred), (t, f_of, pred)]
    for pred in (
        (lambda *c: True),
        (lambda *c: False),
        # not monotone in f: kept classes scattered among left-out ones
        (lambda c0, c1, cs: (3 * c0 + c1 + 2 * cs) % 3 == 0),
    ):
        out.append((pred, plain, pred))
    return out


CONFIGS = [
    (n, density, rho, goal, arms)
    for n, density in ((4, 0.2), (8, 0.5), (12, 0.3), (20, 0.4), (30, 0.25), (40, 0.4))
    for rho in (0.0, 0.5, 1.0)
    for goal in ("ordered", "random")
    for arms in ((0, 1), (0,))
]


@pytest.mark.parametrize("n,density,rho,goal,arms", CONFIGS)
def test_matches_filtered_successors(n, density, rho, goal, arms):
    seed = 7 * n + int(10 * rho) + (goal == "random")
    prob = Problem.from_instance(random_instance(n, density, rho, seed=seed, goal=goal), arms=arms)
    table = contribution_table(prob)
    h = h_of_counts if len(arms) == 2 else one_arm_h
    ops = OperatorTable(prob, table)
    rng = random.Random(seed)
    checked = 0
    for depth, state in walk_states(prob, 14 if n < 30 else 8, rng):
        counts = counts_of(table, state)
        every = children(prob, table, state, counts)
        for _step, nxt, c in every:
            assert c == counts_of(table, nxt)  # a child's counts depend on its state alone
        f = depth + h(*counts)
        for keep, f_of, pred in criteria(depth, h, f):
            expected = reference(every, pred, f_of)
            assert ops.select(state, counts, keep, f_of) == expected
            assert selected_successors(prob, state, table, counts, keep, f_of) == expected
            checked += 1
    assert checked > 0


def test_keep_all_is_successors():
    prob = Problem.from_instance(random_instance(25, 0.45, 0.5, seed=3, goal="random"))
    table = contribution_table(prob)
    for _, state in walk_states(prob, 10, random.Random(3)):
        counts = counts_of(table, state)
        kept, later = selected_successors(prob, state, table, counts, lambda *c: True, lambda *c: 0)
        assert [(step, nxt) for step, nxt, _ in kept] == list(successors(prob, state))
        assert later == math.inf


def test_keep_none_reports_least_f():
    prob = Problem.from_instance(random_instance(20, 0.4, 0.5, seed=1))
    table = contribution_table(prob)
    state = prob.start_state()
    counts = counts_of(table, state)
    f_of = lambda c0, c1, cs: 1 + h_of_counts(c0, c1, cs)  # noqa: E731
    kept, later = selected_successors(prob, state, table, counts, lambda *c: False, f_of)
    assert kept == []
    assert later == min(f_of(*c) for _, _, c in children(prob, table, state, counts))


def test_hand_built_problem_with_handoffs_and_relays():
    # Object 0 starts in arm 0's side and ends in arm 1's; object 1 the reverse; 2 sits on 0's goal.
    prob = Problem(
        n=3, start_mask=(1, 2, 2), goal_mask=(2, 1, 3), blockers=((2,), (), ()), blocking=((), (), (0,)), shared=True
    )
    table = contribution_table(prob)
    for state in [(S, S, S), (BS, S, S), (S, S, G), (BS, G, S)]:
        counts = counts_of(table, state)
        every = children(prob, table, state, counts)
        for t in range(0, 5):
            f_of = lambda *c: 1 + h_of_counts(*c)  # noqa: E731
            keep = lambda *c, t=t, f_of=f_of: f_of(*c) <= t  # noqa: E731
            assert selected_successors(prob, state, table, counts, keep, f_of) == reference(every, keep, f_of)
    handoff = Move(0, (0, 1), S, G)
    kept, _ = selected_successors(prob, (S, S, G), table, counts_of(table, (S, S, G)), lambda *c: True, lambda *c: 0)
    assert any(step == (handoff,) for step, _, _ in kept)
    assert any(m.dst == BS for step, _, _ in kept for m in step)
    assert all(nxt[0] == G for step, nxt, _ in kept if step == (handoff,))


def test_cache_follows_the_problem():
    a = Problem.from_instance(random_instance(10, 0.3, 0.5, seed=0))
    b = Problem.from_instance(random_instance(10, 0.3, 0.5, seed=1))
    for prob in (a, b, a):
        table = contribution_table(prob)
        state = prob.start_state()
        counts = counts_of(table, state)
        got = selected_successors(prob, state, table, counts, lambda *c: True, lambda *c: 0)
        assert got == reference(children(prob, table, state, counts), lambda *c: True, lambda *c: 0)


def test_object_blocking_its_own_goal():
    # Not produced by from_instance (no self-dependency), but a Problem may be built by hand:
    # then a coordinated step moves one object twice and the later move decides the state.
    prob = Problem(n=2, start_mask=(3, 3), goal_mask=(3, 3), blockers=((0,), (0,)), blocking=((0, 1), ()), shared=True)
    table = contribution_table(prob)
    for state in [(S, S), (S, G)]:
        counts = counts_of(table, state)
        every = children(prob, table, state, counts)
        assert any(step[0].object == step[1].object for step, _, _ in every if len(step) == 2)
        for t in range(0, 4):
            f_of = lambda *c: 1 + h_of_counts(*c)  # noqa: E731
            assert selected_successors(prob, state, table, counts, t, f_of) == reference(
                every, lambda *c, t=t, f_of=f_of: f_of(*c) <= t, f_of
            )


@pytest.mark.parametrize(
    "n, density, rho, seed, room",
    [
        (10, 0.4, 0.5, 0, True),
        (20, 0.4, 0.5, 1, True),
        (20, 0.3, 0.5, 2, False),
        (12, 0.45, 1.0, 3, True),
        (15, 0.4, 0.0, 4, False),
    ],
)
def test_astar_with_operator_selection_expands_exactly_what_the_plain_search_expands(n, density, rho, seed, room):
    from cdar.planners.base import Budget
    from cdar.planners.heuristic import CyclePackingBound
    from cdar.planners.room import BufferRoom
    from cdar.planners.search import astar

    inst = random_instance(n=n, density=density, overlap=rho, seed=seed)
    prob = Problem.from_instance(inst)
    runs = [
        astar(
            prob,
            Budget(60),
            cycle_bound=CyclePackingBound(prob),
            room=BufferRoom(inst) if room else None,
            select=select,
        )
        for select in (False, True)
    ]
    (plain, plain_stats), (selected, selected_stats) = runs
    assert selected == plain
    assert selected_stats["expanded"] == plain_stats["expanded"]
    assert selected_stats["generated"] < plain_stats["generated"]
