"""The report as a reader finds it: a table of contents linking to every section, a page that fits a phone's
screen, the run's files linked at the end (only files inside the run), the terrain recipe's results per pattern,
and each gait result named by its learner."""

from __future__ import annotations

import json
import re
from dataclasses import replace
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote

import pytest

from planlearn.gait.learning.attempt import Attempt
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.experiment import Experiment
from planlearn.io import atomic_write_json
from planlearn.terrain.cloning.dagger import DaggerConfig
from planlearn.terrain.cloning.experiment import Recipe, run_recipe
from planlearn.terrain.control.instructor import InstructorConfig
from planlearn.terrain.world.sources import PatternMix
from planlearn.terrain.world.stepfield import FieldConfig
from planlearn.viz.report import write_report

DATA = Path(__file__).resolve().parents[1] / "data" / "fields"
# The smallest recipe of two patterns: fields of two rows of eight posts, so it runs in seconds.
TWO_PATTERNS = Recipe(
    mix=PatternMix.parse("flat=1,random=1"), fields=FieldConfig(rows_per_pallet=2, cols=8, max_units=2),
    train_fields=2, dagger_rounds=1, dagger_fields=1, test_fields=1, cv_folds=0,
    instructor=InstructorConfig(budget=30), dagger=DaggerConfig(query=InstructorConfig(budget=15), states_per_run=2),
    failure_rounds=0,
)  # fmt: skip


class _Outline(HTMLParser):
    """The page's headings (tag, id, text), the links of its ``<nav>``, and the links of its last section."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.headings: list[tuple[str, str | None, str]] = []
        self.nav: list[tuple[str, str]] = []
        self.links: list[tuple[str, str]] = []  # every link outside the nav: (href, text)
        self._in_nav = False
        self._open: tuple[str, str | None] | None = None
        self._href: str | None = None
        self._text = ""

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if tag == "nav":
            self._in_nav = True
        elif tag in ("h2", "h3") and not self._in_nav:
            self._open, self._text = (tag, a.get("id")), ""
        elif tag == "a":
            self._href, self._text = a.get("href"), ""

    def handle_endtag(self, tag: str) -> None:
        if tag == "nav":
            self._in_nav = False
        elif tag in ("h2", "h3") and self._open is not None:
            self.headings.append((*self._open, self._text))
            self._open = None
        elif tag == "a" and self._href is not None:
            (self.nav if self._in_nav else self.links).append((self._href, self._text))
            self._href = None

    def handle_data(self, data: str) -> None:
        self._text += data


def _outline(page: str) -> _Outline:
    outline = _Outline()
    outline.feed(page)
    outline.close()
    return outline


def _gait_run(run: Path) -> None:
    run.mkdir()
    tpe = GaitConfig(optimizer="tpe")
    one = Attempt(seed=0, success=True, trials=3, best_distance_m=0.51, best_params={"eps": 1.0},
                  distances_m=(0.1, 0.2, 0.51), mass_scale=1.0, friction_scale=1.0, wall_time_s=1.0)  # fmt: skip
    attempts = (one,)
    Experiment(tpe, 0, attempts).save(run / "gait.json")
    atomic_write_json(run / "cma.json", replace(attempts[0], learner="cma-es").to_record())
    atomic_write_json(run / "old.json", attempts[0].to_record())  # from before records named their learner


def test_a_table_of_contents_links_to_every_section(tmp_path: Path, evaluation_json) -> None:
    run = tmp_path / "run"
    _gait_run(run)
    atomic_write_json(run / "eval.json", evaluation_json("random-s0"))
    (run / "broken.json").write_text("{torn")
    page = write_report(run).read_text(encoding="utf-8")  # test_report_safety checks every tag, id and link
    outline = _outline(page)
    sections = [(anchor, text) for tag, anchor, text in outline.headings if tag == "h2"]
    expected = ["Gait: learning experiments", "Gait: single attempts", "Terrain: closed-loop evaluation", "Notes",
                "Files in the run"]  # fmt: skip
    assert [text for _, text in sections] == expected
    everything = [(anchor, text) for _, anchor, text in outline.headings]
    assert all(anchor for anchor, _ in everything) and len({a for a, _ in everything}) == len(everything)
    assert outline.nav == [(f"#{anchor}", text) for anchor, text in everything], "one link per section, in order"
    assert page.index("<nav>") < page.index('id="gait-learning-experiments"'), "the contents come first"


def test_the_page_fits_a_small_screen(tmp_path: Path) -> None:
    page = write_report(tmp_path).read_text(encoding="utf-8")
    head = page[: page.index("</head>")]
    assert '<meta name="viewport" content="width=device-width, initial-scale=1">' in head
    assert "Nothing planlearn wrote was found" in page and 'id="files-in-the-run"' in page


def test_the_runs_files_are_linked_inside_the_run(tmp_path: Path) -> None:
    from PIL import Image

    run, outside = tmp_path / "run", tmp_path / "outside"
    (run / "sub dir").mkdir(parents=True)
    outside.mkdir()
    Image.new("RGB", (4, 4)).save(run / "sub dir" / "a#b?.png")
    (run / "notes.json").write_text(json.dumps({"x": 1}))
    (outside / "secret.json").write_text("{}")
    (run / "leak.json").symlink_to(outside / "secret.json")
    (run / ".hidden.json").write_text("{}")
    for page_path in (tmp_path / "pages" / "r.html", run / "report.html"):  # the page in the run is not listed
        page = write_report(run, page_path).read_text(encoding="utf-8")
        files = page[page.index('id="files-in-the-run"') :]
        hrefs = {href: text for href, text in _outline(files).links}
        assert sorted(hrefs.values()) == ["notes.json", "sub dir/a#b?.png"], "each file of the run, once"
        for href, text in hrefs.items():
            assert re.fullmatch(r"[A-Za-z0-9._~/%-]+", href), href  # percent-quoted: no scheme, no query, no #
            target = (page_path.parent / unquote(href)).resolve()
            assert target == (run / text).resolve() and target.is_relative_to(run.resolve())
        assert "<code>leak.json</code> <span" in files and "secret" not in files, "a link out is named, not linked"
        assert ".hidden.json" not in files


@pytest.fixture(scope="module")
def recipe_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    workdir = tmp_path_factory.mktemp("recipe")
    run_recipe(workdir, TWO_PATTERNS, workers=1)
    return workdir


def test_a_recipes_report_shows_each_pattern(recipe_dir: Path) -> None:
    page = write_report(recipe_dir, recipe_dir.parent / "recipe.html").read_text(encoding="utf-8")
    sections = re.split(r"<h3 ", page)
    everything = next(s for s in sections if s.startswith('id="terrain-closed-loop-evaluation-1">evaluation-1.json'))
    head = '<p>Per pattern (successes / fields = success rate):</p>\n<table><thead><tr><th class="l">pattern</th>'
    assert head + "<th>fields</th><th>tree</th><th>instructor</th>" in everything
    assert "<th>instructor: no path</th>" in everything
    rows = re.findall(r'<tr><td class="l">(flat|random)</td><td>1</td><td>(\d/1 = \d+%)</td>', everything)
    assert [pattern for pattern, _ in rows] == ["flat", "random"], rows
    one_pattern = next(s for s in sections if "evaluation-flat-1.json" in s[:120])
    assert "Per pattern" not in one_pattern, "a single pattern needs no table per pattern"


def test_gait_tables_name_the_learner(tmp_path: Path) -> None:
    run = tmp_path / "run"
    _gait_run(run)
    page = write_report(run).read_text(encoding="utf-8")
    assert "gait.json: gait experiment (tpe, plan-constrained)</h3>" in page
    assert '<td class="l">planlearn (tpe, plan-constrained)</td>' in page, "the row beside the paper's"
    assert '<th class="l">seed</th><th class="l">learner</th>' in page
    assert '<td class="l">0</td><td class="l">tpe</td>' in page, "each attempt's learner"
    assert "learner cma-es.</p>" in page and "learner (not recorded).</p>" in page


def test_every_anchor_is_made_once_whatever_the_headings() -> None:
    from planlearn.viz.html import ReportRun, contents

    run = ReportRun(Path("/run"), Path("/run/report.html"), 0, 0)
    run.add_section("Results", "<h3>a.json: x</h3>\n<h3>b.json: &lt;y&gt;</h3>")
    run.add_section("Results", "<h3>c.json</h3>")
    run.add_section("Results 2", "<h3>d.json</h3>")
    anchors = [a for s in run.sections for a in (s.anchor, *(a for a, _ in s.parts))]
    assert len(set(anchors)) == len(anchors) == 7 and anchors[:3] == ["results", "results-1", "results-2"]
    assert all(re.fullmatch(r"[a-z0-9]+(-[a-z0-9]+)*", a) for a in anchors)
    assert '<a href="#results-2">b.json: &lt;y&gt;</a>' in contents(run.sections), "escaped once, as written"
