"""Benchmark helpers: best-of timing and the sections command line shared by the benchmark modules."""

import pytest

from planlearn.timing import best_of, run_sections


def test_best_of_is_the_shortest_run() -> None:
    import time

    waits = iter([0.03, 0.002, 0.02])
    shortest = best_of(lambda: time.sleep(next(waits)), 3)
    assert 0.002 <= shortest < 0.015, "the least-disturbed run, not the mean or the last"


def test_run_sections_runs_the_chosen_ones_and_writes_them(tmp_path, capsys) -> None:
    ran: list[str] = []

    def section(name: str):
        def run() -> str:
            ran.append(name)
            return f"## {name}\n"

        return run

    sections = {"a": section("a"), "b": section("b")}
    out = tmp_path / "out.md"
    assert run_sections(sections, ["--only", "b", "--out", str(out)], "demo") == 0
    assert ran == ["b"] and out.read_text() == "## b\n"
    assert "[b:" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        run_sections(sections, ["--only", "a,zz"], "demo")
    assert "unknown section(s) zz; known: a, b" in capsys.readouterr().err
    assert ran == ["b"], "nothing runs when a name is unknown"
