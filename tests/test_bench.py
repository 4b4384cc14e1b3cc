"""``make bench``'s section registry: every terrain benchmark section is in it, and ``--only``/``--out`` work
(the sections themselves take minutes to hours; only the calibration one is run, on one tiny field)."""

from __future__ import annotations

from pathlib import Path

import pytest

from planlearn.terrain import benchmarks as terrain_benchmarks


@pytest.fixture
def bench():
    # Imported here, not at collection: importing planlearn.bench first in a process sets MUJOCO_GL=egl (before
    # MuJoCo loads), which would change the GL back-end every later test in this worker sees.
    import planlearn.bench

    return planlearn.bench


def test_registry_runs_every_terrain_benchmark_section(bench) -> None:
    for name, fn in terrain_benchmarks.SECTIONS.items():
        assert bench.SECTIONS[f"terrain-{name}"] is fn
    assert {"sim", "gait", "space", "video", "ray", "terrain-calibration", "terrain-scene"} <= set(bench.SECTIONS)
    assert {"instructor", "overhead", "latency", "speedup", "learning"} <= set(terrain_benchmarks.SECTIONS)
    from planlearn.terrain import diagnostics

    for name, fn in diagnostics.SECTIONS.items():
        assert bench.SECTIONS[f"terrain-diagnostics-{name}"] is fn
    assert all(callable(fn) for fn in bench.SECTIONS.values())


def test_only_and_out_write_the_chosen_sections(bench, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    ran: list[str] = []

    def fake(name: str):
        return lambda: ran.append(name) or f"## {name}\n\nCommand: `x`\n"

    monkeypatch.setattr(bench, "SECTIONS", {n: fake(n) for n in ("a", "b", "c")})
    out = tmp_path / "BENCH.md"
    bench.main(["--only", "c,a", "--out", str(out)])
    text = out.read_text()
    assert ran == ["c", "a"] and text.startswith("# Benchmarks\n") and "make bench" in text
    assert text.index("## c") < text.index("## a") and "## b" not in text
    with pytest.raises(SystemExit):
        bench.main(["--only", "a,nope"])
    assert ran == ["c", "a"], "an unknown section stops before anything runs"


def test_terrain_calibration_section_is_markdown_with_its_commands(bench) -> None:
    text = bench.bench_terrain_calibration(fields=1, budget=3, more_fields=1, workers=1)
    assert text.startswith("## Terrain: honest difficulty")
    assert "`.venv/bin/planlearn terrain calibrate --count 1 --seed 0 --budget 3`" in text
    assert text.count("always-forward fails: ") == 2 and "search crosses: " in text
