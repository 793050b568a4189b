"""Exhaustive search over the repertoire, the reference the schedulers and bounds are tested against."""

from collections import deque

from cdar.planners.actions import Problem, successors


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
