"""Exhaustive search over the repertoire, the reference the schedulers and bounds are tested against."""

from collections import deque

from cdar.dependency import cyclic_components, dependency_graph
from cdar.generators import random_instance
from cdar.planners.actions import Problem, successors


def has_cycle_or_crossing(inst) -> bool:
    """Whether ``inst`` has a dependency cycle or an object no single arm can carry to its goal."""
    prob = Problem.from_instance(inst)
    crossing = any(not (prob.start_mask[i] & prob.goal_mask[i]) for i in range(inst.n))
    return bool(cyclic_components(dependency_graph(inst))) or crossing


def small_instances(per_rho: int, sizes, density: float, seed0: int, keep=lambda inst: True) -> list:
    """``(rho, instance)`` pairs: ``per_rho`` random-goal instances at rho 0, 0.5 and 1 with n cycling
    through ``sizes``, each with a cycle or a crossing object and passing ``keep``."""
    out = []
    for rho in (0.0, 0.5, 1.0):
        seed, found = 0, 0
        while found < per_rho:
            inst = random_instance(
                n=sizes[seed % len(sizes)], density=density, overlap=rho, seed=seed0 + seed, goal="random"
            )
            seed += 1
            if has_cycle_or_crossing(inst) and keep(inst):
                out.append((rho, inst))
                found += 1
    return out


def bfs_optimum(prob: Problem) -> dict:
    """Exact remaining step counts to the goal for every state reachable from the start (BFS)."""
    start, goal = prob.start_state(), prob.goal_state()
    depth, order, edges = {start: 0}, [start], {}
    queue = deque([start])
    while queue:
        s = queue.popleft()
        edges[s] = [nxt for _, nxt in successors(prob, s)]
        for nxt in edges[s]:
            if nxt not in depth:
                depth[nxt] = depth[s] + 1
                order.append(nxt)
                queue.append(nxt)
    # Distances to the goal by value iteration over the reachable graph (unit costs).
    to_goal = {goal: 0} if goal in depth else {}
    changed = True
    while changed:
        changed = False
        for s in reversed(order):
            best = min((to_goal[t] + 1 for t in edges[s] if t in to_goal), default=None)
            if best is not None and (s not in to_goal or best < to_goal[s]):
                to_goal[s] = best
                changed = True
    return to_goal
