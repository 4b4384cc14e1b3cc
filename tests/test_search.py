import itertools
import random
from collections import deque

import pytest

from planlearn.search import astar, find_loop, lazy_astar

# ---- A* on a toy grid -------------------------------------------------------------------------------

GRID = [
    "S...........",
    "............",
    "....####....",
    ".......#....",
    ".......#....",
    ".......#...G",
]


def _cells(ch: str) -> tuple[int, int]:
    return next((r, c) for r, row in enumerate(GRID) for c, x in enumerate(row) if x == ch)


def _grid_successors(cell):
    r, c = cell
    for name, (dr, dc) in {"N": (-1, 0), "S": (1, 0), "W": (0, -1), "E": (0, 1)}.items():
        rr, cc = r + dr, c + dc
        if 0 <= rr < len(GRID) and 0 <= cc < len(GRID[0]) and GRID[rr][cc] != "#":
            yield name, (rr, cc), 1.0


def _bfs_distance(start, goal) -> int:
    dist = {start: 0}
    todo = deque([start])
    while todo:
        cell = todo.popleft()
        for _, nxt, _ in _grid_successors(cell):
            if nxt not in dist:
                dist[nxt] = dist[cell] + 1
                todo.append(nxt)
    return dist[goal]


def test_astar_finds_a_shortest_path_on_a_grid():
    start, goal = _cells("S"), _cells("G")
    manhattan = lambda cell: abs(cell[0] - goal[0]) + abs(cell[1] - goal[1])  # noqa: E731
    result = astar(start, _grid_successors, manhattan, lambda cell: cell == goal)
    assert result.found
    assert result.cost == len(result.actions) == _bfs_distance(start, goal)
    assert result.path[0] == start and result.path[-1] == goal
    for a, b in itertools.pairwise(result.path):  # consecutive cells are neighbours, never walls
        assert abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1 and GRID[b[0]][b[1]] != "#"
    # The heuristic pays: a zero heuristic (Dijkstra) expands more nodes for the same cost.
    blind = astar(start, _grid_successors, lambda cell: 0.0, lambda cell: cell == goal)
    assert blind.cost == result.cost and blind.expanded > result.expanded


def test_astar_reports_budget_and_exhaustion():
    start, goal = _cells("S"), _cells("G")
    result = astar(start, _grid_successors, lambda c: 0.0, lambda c: c == goal, budget=5)
    assert result.status == "budget" and result.expanded == 5 and not result.found
    walled = astar(start, _grid_successors, lambda c: 0.0, lambda c: c == (2, 4))  # a wall cell
    assert walled.status == "exhausted" and walled.path == ()


def test_astar_stops_when_asked_and_keeps_its_best_partial_path():
    start, goal = _cells("S"), _cells("G")
    asked = []

    def stop() -> bool:  # a deadline that passes after four expansions
        asked.append(1)
        return len(asked) > 4

    manhattan = lambda c: abs(c[0] - goal[0]) + abs(c[1] - goal[1])  # noqa: E731
    result = astar(start, _grid_successors, manhattan, lambda c: c == goal, stop=stop)
    assert result.status == "stopped" and result.expanded == 4 and not result.found
    assert result.partial_actions and result.partial_path[-1] != start
    never = astar(start, _grid_successors, manhattan, lambda c: c == goal, stop=lambda: False)
    assert never.found and never.cost == _bfs_distance(start, goal)


def test_a_failed_astar_keeps_the_path_to_the_node_nearest_the_goal():
    start, goal = _cells("S"), _cells("G")

    def manhattan(c):
        return abs(c[0] - goal[0]) + abs(c[1] - goal[1])

    capped = astar(start, _grid_successors, manhattan, lambda c: c == goal, budget=3)
    assert capped.status == "budget" and capped.actions == ()
    generated_h = min(manhattan(s) for s in capped.partial_path)
    assert capped.partial_path[0] == start and manhattan(capped.partial_path[-1]) == generated_h < manhattan(start)
    assert len(capped.partial_actions) == len(capped.partial_path) - 1

    def to_wall(c):
        return abs(c[0] - 2) + abs(c[1] - 4)

    walled = astar(start, _grid_successors, to_wall, lambda c: c == (2, 4))  # a wall cell: the nearest is beside
    assert walled.status == "exhausted" and to_wall(walled.partial_path[-1]) == 1
    found = astar(start, _grid_successors, manhattan, lambda c: c == goal)
    assert found.found and found.partial_actions == ()


def test_a_partial_rank_chooses_where_a_failed_search_stops_without_changing_the_search():
    start, goal = _cells("S"), _cells("G")

    def manhattan(c):
        return abs(c[0] - goal[0]) + abs(c[1] - goal[1])

    plain = astar(start, _grid_successors, manhattan, lambda c: c == goal, budget=6)
    assert plain.partial_path[-1] == (5, 1)  # down the left column, then along the bottom row: least h
    off_edge = astar(start, _grid_successors, manhattan, lambda c: c == goal, budget=6,
                     partial_rank=lambda c, h: h + (100.0 if c[0] == 5 else 0.0))  # fmt: skip
    assert off_edge.expanded == plain.expanded and off_edge.status == plain.status  # the same search
    assert off_edge.partial_path[-1] == (4, 1)  # the nearest generated cell off the bottom row


# ---- lazy A* on the same grid ---------------------------------------------------------------------


def _manhattan_to(goal):
    return lambda c: abs(c[0] - goal[0]) + abs(c[1] - goal[1])


class _LazyGrid:
    """The grid as a lazy problem: every move is an action; applying one (counted) gives the cell or None."""

    def __init__(self, goal, traps=frozenset()):
        self.h, self.traps, self.applied = _manhattan_to(goal), traps, []

    def actions(self, cell):
        # the estimate of a child: the heuristic where the move would lead if nothing were in the way (cheap, and
        # never above the child's own heuristic, so the search stays optimal)
        r, c = cell
        moves = {"N": (r - 1, c), "S": (r + 1, c), "W": (r, c - 1), "E": (r, c + 1)}
        return [(name, 1.0, float(self.h(target))) for name, target in moves.items()]

    def apply(self, cell, name):
        self.applied.append((cell, name))
        for move, nxt, _ in _grid_successors(cell):
            if move == name:
                return None if nxt in self.traps else nxt
        return None  # off the grid or into a wall: the action fails


def test_lazy_astar_finds_a_shortest_path_and_applies_fewer_actions_than_astar_generates():
    start, goal = _cells("S"), _cells("G")
    grid = _LazyGrid(goal)
    result = lazy_astar(start, grid.actions, grid.apply, grid.h, lambda c: c == goal)
    assert result.found and result.cost == len(result.actions) == _bfs_distance(start, goal)
    for a, b in itertools.pairwise(result.path):
        assert abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1 and GRID[b[0]][b[1]] != "#"
    generated = []

    def counting(cell):
        for move in _grid_successors(cell):
            generated.append(move)
            yield move

    eager = astar(start, counting, grid.h, lambda c: c == goal)
    assert eager.cost == result.cost
    assert len(grid.applied) < len(generated)  # deferred: siblings beaten by a child are never applied


def test_lazy_astar_prunes_failing_actions_and_counts_its_budget_in_applications():
    start, goal = _cells("S"), _cells("G")
    traps = frozenset({(0, c) for c in range(3, 12)})  # the top row past column 2 fails
    grid = _LazyGrid(goal, traps)
    result = lazy_astar(start, grid.actions, grid.apply, grid.h, lambda c: c == goal)
    assert result.found and not traps.intersection(result.path)
    assert result.cost == _bfs_distance(start, goal)  # a shortest path avoids the top row anyway
    capped = _LazyGrid(goal)
    short = lazy_astar(start, capped.actions, capped.apply, lambda c: 0.0, lambda c: c == goal, budget=5)
    assert short.status == "budget" and len(capped.applied) == 5 and not short.found
    dear = _LazyGrid(goal)  # each application costs two units of the caller's budget
    halved = lazy_astar(start, dear.actions, dear.apply, lambda c: 0.0, lambda c: c == goal, budget=6,
                        spent=lambda: 2 * len(dear.applied))  # fmt: skip
    assert halved.status == "budget" and len(dear.applied) == 3
    walled = _LazyGrid((2, 4))
    none = lazy_astar(start, walled.actions, walled.apply, walled.h, lambda c: c == (2, 4))  # a wall cell
    assert none.status == "exhausted" and walled.h(none.partial_path[-1]) == 1


def test_lazy_astar_stops_when_asked_and_keeps_its_best_partial_path_by_rank():
    start, goal = _cells("S"), _cells("G")
    grid = _LazyGrid(goal)
    asked = []

    def stop() -> bool:  # a deadline that passes after four applications
        asked.append(1)
        return len(asked) > 4

    stopped = lazy_astar(start, grid.actions, grid.apply, grid.h, lambda c: c == goal, stop=stop)
    assert stopped.status == "stopped" and len(grid.applied) == 4 and not stopped.found
    assert stopped.partial_actions and stopped.partial_path[-1] != start
    plain = lazy_astar(start, grid.actions, grid.apply, grid.h, lambda c: c == goal, budget=12)
    ranked = lazy_astar(start, grid.actions, grid.apply, grid.h, lambda c: c == goal, budget=12,
                        partial_rank=lambda c, h: h + (100.0 if c == plain.partial_path[-1] else 0.0))  # fmt: skip
    assert ranked.expanded == plain.expanded and ranked.status == plain.status == "budget"  # the same search
    assert ranked.partial_path[-1] != plain.partial_path[-1]


def test_lazy_astar_skips_actions_queued_by_a_node_since_reached_more_cheaply():
    """An inconsistent estimate (as a weighted A* has) expands A at g = 5 before B reaches it at g = 2; the action
    A queued at g = 5 is then never applied, since A at g = 2 queued the same one."""
    edges = {"S": [("A", 5.0), ("B", 1.0)], "B": [("A", 1.0)], "A": [("C", 1.0)], "C": [("G", 30.0)]}
    estimate = {"C": 20.0}  # per action target: A's move to C looks dear until taken
    h = {"B": 10.0}
    applied: list[tuple[str, str]] = []

    def actions(s: str) -> list[tuple[str, float, float]]:
        return [(t, cost, estimate.get(t, 0.0)) for t, cost in edges.get(s, [])]

    def apply(s: str, t: str) -> str:
        applied.append((s, t))
        return t

    result = lazy_astar("S", actions, apply, lambda s: h.get(s, 0.0), lambda s: s == "G")
    assert result.found and tuple(result.actions) == ("B", "A", "C", "G") and result.cost == 33.0
    assert applied.count(("A", "C")) == 1, "A's action applied once, from its cheaper copy"


# ---- loop search ------------------------------------------------------------------------------------


def _graph_successors(graph):
    return lambda s: sorted(graph.get(s, {}).items())


def _algorithm_1_as_printed(start, graph, forward, max_depth):
    """A direct transcription of the paper's Algorithm 1: no backtracking of state, plan or visited."""
    plan, visited = [], []

    def find_plan(state, depth):
        if depth == 0:
            return False
        if state in visited:
            return any(a in forward for a in plan)
        visited.append(state)
        for action in sorted({a for edges in graph.values() for a in edges}):
            if action in graph.get(state, {}):
                state = graph[state][action]
                plan.append(action)
                if find_plan(state, depth - 1):
                    return True
        return False

    return find_plan(start, max_depth), plan


def _replay(start, graph, actions):
    states = [start]
    for a in actions:
        states.append(graph[states[-1]][a])
    return states


def test_backtracking_fixes_algorithm_1():
    # 0 -b-> 2 -b-> 3 (dead end), 2 -f-> 0 (forward). The printed algorithm keeps the failed "b" in the
    # plan and applies "f" to the dead end's state: it returns b, b, f, which cannot be executed.
    graph = {0: {"b": 2}, 2: {"b": 3, "f": 0}}
    ok, naive_plan = _algorithm_1_as_printed(0, graph, {"f"}, 8)
    assert ok and naive_plan == ["b", "b", "f"]
    with pytest.raises(KeyError):
        _replay(0, graph, naive_plan)
    for iterative in (False, True):
        found = find_loop(0, _graph_successors(graph), lambda a: a == "f", 8, iterative=iterative).found
        assert found is not None and found.actions == ("b", "f") and found.loop_start == 0
        assert list(found.states) == _replay(0, graph, found.actions)


def test_loop_without_forward_action_is_rejected():
    # 0 <-> 1 is a loop of non-forward actions; the forward loop 2 -> 3 -> 2 is further away.
    graph = {0: {"a": 1, "go": 2}, 1: {"a": 0}, 2: {"w": 3}, 3: {"f": 2}}
    result = find_loop(0, _graph_successors(graph), lambda a: a == "f", 10, iterative=False)
    assert result.rejected >= 1
    assert result.found is not None
    assert result.found.prefix == ("go",) and result.found.loop == ("w", "f")
    only_walking_on_the_spot = {0: {"a": 1}, 1: {"a": 0}}
    none = find_loop(0, _graph_successors(only_walking_on_the_spot), lambda a: a == "f", 10)
    assert none.found is None and none.rejected > 0 and not none.budget_exhausted


def test_a_loop_is_a_return_to_the_current_path_not_to_any_visited_state():
    # 1 is visited on the branch via "a", then reached again via "b" -> 2 -> 1: not a loop on that path.
    graph = {0: {"a": 1, "b": 2}, 1: {"x": 4}, 2: {"f": 1}, 4: {}}
    result = find_loop(0, _graph_successors(graph), lambda a: a == "f", 10, iterative=False)
    assert result.found is None


def test_depth_bound_is_respected():
    ring = {i: {"f" if i == 5 else "s": (i + 1) % 6} for i in range(6)}  # one forward loop of 6 actions
    assert find_loop(0, _graph_successors(ring), lambda a: a == "f", 5).found is None
    found = find_loop(0, _graph_successors(ring), lambda a: a == "f", 6).found
    assert found is not None and len(found.actions) == 6
    # With a tail: prefix + loop together count against the bound.
    tail = {10: {"t": 11}, 11: {"t": 0}, **ring}
    assert find_loop(10, _graph_successors(tail), lambda a: a == "f", 7).found is None
    found = find_loop(10, _graph_successors(tail), lambda a: a == "f", 8).found
    assert found is not None and found.prefix == ("t", "t") and len(found.loop) == 6


def test_iterative_deepening_returns_a_shortest_plan():
    # Depth-first in successor order finds the long loop via "a" first; iterative deepening the short one.
    graph = {0: {"a": 1, "b": 5}, 1: {"s": 2}, 2: {"s": 3}, 3: {"f": 0}, 5: {"f": 0}}
    dfs = find_loop(0, _graph_successors(graph), lambda a: a == "f", 10, iterative=False).found
    ids = find_loop(0, _graph_successors(graph), lambda a: a == "f", 10).found
    assert dfs is not None and dfs.actions == ("a", "s", "s", "f")
    assert ids is not None and ids.actions == ("b", "f")


def test_search_budget_is_reported():
    graph = {i: {"a": (i + 1) % 50} for i in range(50)}
    result = find_loop(0, _graph_successors(graph), lambda a: False, 60, budget=100)
    assert result.found is None and result.budget_exhausted


def _brute_force_has_loop(start, graph, forward, max_depth) -> bool:
    """Every simple path, no pruning: the reference for the memoised search."""

    def walk(path, actions):
        for a, t in sorted(graph.get(path[-1], {}).items()):
            if t in path:
                if any(x in forward for x in (*actions[path.index(t) :], a)):
                    return True
            elif len(actions) + 1 < max_depth and walk((*path, t), (*actions, a)):
                return True
        return False

    return walk((start,), ())


def test_memoised_search_agrees_with_brute_force_on_random_graphs():
    rng = random.Random(7)
    for _ in range(400):
        n = rng.randint(3, 7)
        graph = {s: {a: rng.randrange(n) for a in "abcf" if rng.random() < 0.35} for s in range(n)}
        depth = rng.randint(2, 7)
        expected = _brute_force_has_loop(0, graph, {"f"}, depth)
        for iterative in (False, True):
            result = find_loop(0, _graph_successors(graph), lambda a: a == "f", depth, iterative=iterative)
            assert (result.found is not None) == expected, (graph, depth, iterative)
            if result.found is not None:
                found = result.found
                assert len(found.actions) <= depth
                assert list(found.states) == _replay(0, graph, found.actions)
                assert found.states[-1] == found.states[found.loop_start]
                assert len(set(found.states[:-1])) == len(found.states) - 1  # a simple path, then the return
                assert "f" in found.loop
