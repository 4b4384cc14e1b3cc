"""The benchmark timer: the shortest of repeated runs, read on an injected clock (no wall-clock assertions)."""

from planlearn.bench.timing import best_of


def test_best_of_is_the_shortest_run() -> None:
    ticks = iter([0.0, 3.0, 10.0, 10.5, 20.0, 22.0])  # runs of 3, 0.5 and 2 time units
    calls: list[int] = []
    shortest = best_of(lambda: calls.append(1), 3, clock=lambda: next(ticks))
    assert shortest == 0.5, "the least-disturbed run, not the mean or the last"
    assert len(calls) == 3
