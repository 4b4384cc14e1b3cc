"""``make bench``'s registry and command line: every terrain benchmark section is in the registry, and ``--only``
/ ``--out`` / ``--list`` work (the sections themselves take minutes to hours; only the calibration one is run, on
one tiny field)."""

from __future__ import annotations

from pathlib import Path

import pytest

from planlearn.bench import registry, terrain, terrain_diagnostics
from planlearn.bench.registry import BenchSettings
from planlearn.cli.bench import main


def test_registry_runs_every_terrain_benchmark_section() -> None:
    for name in terrain.SECTIONS:
        assert f"terrain-{name}" in registry.SECTIONS
    for name in terrain_diagnostics.SECTIONS:
        assert f"terrain-diagnostics-{name}" in registry.SECTIONS
    expected = {"sim", "gait", "space", "video", "ray", "interop-scan", "terrain-calibration", "terrain-scene"}
    assert expected <= set(registry.SECTIONS)
    assert {"instructor", "overhead", "latency", "speedup", "learning", "heldout"} <= set(terrain.SECTIONS)
    assert all(callable(fn) for fn in registry.SECTIONS.values())


def test_only_and_out_write_the_chosen_sections(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    ran: list[tuple[str, BenchSettings]] = []

    def fake(name: str):
        return lambda settings: ran.append((name, settings)) or f"## {name}\n\nCommand: `x`\n"

    monkeypatch.setattr("planlearn.cli.bench.SECTIONS", {n: fake(n) for n in ("a", "b", "c")})
    out = tmp_path / "BENCH.md"
    assert main(["--only", "c,a", "--out", str(out), "--runs-dir", str(tmp_path / "runs")]) == 0
    text = out.read_text()
    assert [n for n, _ in ran] == ["c", "a"] and text.startswith("# Benchmarks\n") and "make bench" in text
    assert text.index("## c") < text.index("## a") and "## b" not in text
    assert ran[0][1].runs_dir == tmp_path / "runs", "long sections are told where their work directories go"
    capsys.readouterr()
    assert main(["--list"]) == 0 and capsys.readouterr().out.split() == ["a", "b", "c"]
    with pytest.raises(SystemExit):
        main(["--only", "a,nope"])
    assert "unknown section(s) nope; known: a, b, c" in capsys.readouterr().err
    assert len(ran) == 2, "an unknown section stops before anything runs"


def test_terrain_calibration_section_is_markdown_with_its_commands() -> None:
    text = terrain.bench_terrain_calibration(fields=1, budget=3, more_fields=1, workers=1)
    assert text.startswith("## Terrain: honest difficulty")
    assert "`.venv/bin/planlearn terrain calibrate --count 1 --seed 0 --budget 3`" in text
    assert text.count("always-forward fails: ") == 2 and "search crosses: " in text
