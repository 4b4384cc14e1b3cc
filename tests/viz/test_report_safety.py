"""The run report is safe against whatever files a run directory holds: hostile names and contents are shown as
escaped text (never markup, never a link out of the run), and torn or wrongly shaped files become notes.

Every page is parsed with ``html.parser`` and each tag and attribute checked against what the report itself
writes (``ALLOWED``); a property-based test writes random JSON, JSONL and CSV files into a run directory. It runs
25 examples by default; ``PLANLEARN_FUZZ_EXAMPLES=2000 pytest tests/viz/test_report_safety.py``
runs more."""

from __future__ import annotations

import json
import os
import re
import tempfile
from html.parser import HTMLParser
from pathlib import Path
from typing import Any
from urllib.parse import unquote, unquote_to_bytes, urlsplit

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzing import fuzz
from planlearn.errors import InputError
from planlearn.terrain.control.evaluation import FORMAT as EVAL_FORMAT
from planlearn.terrain.learning.trees import FORMAT as TREE_FORMAT
from planlearn.terrain.learning.trees import TreeModel, model_to_json
from planlearn.viz.report import write_report

# The tags the report writes, each with the attributes it gives them; anything else in a page came from a file.
ALLOWED: dict[str, set[str]] = {
    "html": {"lang"}, "head": set(), "meta": {"charset", "name", "content"}, "title": set(), "style": set(),
    "body": set(), "nav": set(), "h1": set(), "h2": {"id"}, "h3": {"id"}, "p": {"class"}, "code": set(), "pre": set(),
    "ul": set(), "li": set(),
    "details": set(), "summary": set(), "table": set(), "thead": set(), "tbody": set(), "tr": set(),
    "th": {"class"}, "td": {"class"}, "span": {"class"}, "figure": set(), "figcaption": set(),
    "img": {"alt", "src"}, "video": {"controls", "loop", "muted", "src"}, "a": {"href"},
}  # fmt: skip
CLASSES = {"l", "ok", "bad", "muted"}
META = {"charset": {"utf-8"}, "name": {"viewport"}, "content": {"width=device-width, initial-scale=1"}}
ANCHOR = re.compile(r"[a-z0-9]+(-[a-z0-9]+)*")  # an id: a slug of the report's own headings, nothing from a file
DATA_URI = re.compile(r"data:(image/png|image/gif|video/mp4);base64,[A-Za-z0-9+/]*={0,2}")
XSS = "<script>alert(1)</script>"


class _PageChecker(HTMLParser):
    """Collects every tag, attribute and markup declaration of a page that the report would not write."""

    def __init__(self, run: Path) -> None:
        super().__init__(convert_charrefs=True)
        self.run = run.resolve()
        self.problems: list[str] = []
        self.styles = 0
        self.ids: list[str] = []
        self.fragments: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag not in ALLOWED:
            self.problems.append(f"tag <{tag}>")
            return
        self.styles += tag == "style"
        for name, value in attrs:
            if name not in ALLOWED[tag]:
                self.problems.append(f"attribute {name}= on <{tag}>")
            elif name == "class" and value not in CLASSES:
                self.problems.append(f"class {value!r}")
            elif tag == "meta" and value not in META[name]:
                self.problems.append(f"meta {name}={str(value)[:80]!r}")
            elif name == "id":
                self.ids.append(value or "")
                if not ANCHOR.fullmatch(value or ""):
                    self.problems.append(f"id {str(value)[:80]!r}")
            elif name == "src" and not DATA_URI.fullmatch(value or ""):
                self.problems.append(f"src {str(value)[:80]!r}")
            elif name == "href":
                self._check_href(value or "")

    def handle_startendtag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.handle_starttag(tag, attrs)

    def handle_endtag(self, tag: str) -> None:
        if tag not in ALLOWED:
            self.problems.append(f"end tag </{tag}>")

    def handle_comment(self, data: str) -> None:
        self.problems.append(f"comment {data[:40]!r}")

    def handle_decl(self, decl: str) -> None:
        if decl != "DOCTYPE html":
            self.problems.append(f"declaration {decl[:40]!r}")

    def handle_pi(self, data: str) -> None:
        self.problems.append(f"processing instruction {data[:40]!r}")

    def unknown_decl(self, data: str) -> None:
        self.problems.append(f"declaration {data[:40]!r}")

    def _check_href(self, href: str) -> None:
        """A link is to an anchor of the page (checked once it is read) or to a file of the run, relative to it."""
        if href.startswith("#"):
            self.fragments.append(href[1:])
            return
        parts = urlsplit(href)
        target = (self.run / os.fsdecode(unquote_to_bytes(href))).resolve()  # a file name's own bytes
        if parts.scheme or parts.netloc or ".." in href.split("/") or not target.is_relative_to(self.run):
            self.problems.append(f"href {href!r}")
        elif not target.is_file():
            self.problems.append(f"href {href!r} names no file of the run")


def check_page(page: str, run: Path) -> None:
    """Every tag and attribute in ``page`` is one the report writes; no script, no link out of the run."""
    checker = _PageChecker(run)
    checker.feed(page)
    checker.close()
    assert not checker.problems, checker.problems[:10]
    assert checker.styles == 1
    assert len(set(checker.ids)) == len(checker.ids), "every anchor once"
    assert set(checker.fragments) <= set(checker.ids), "every link to an anchor of the page reaches one"
    assert "<script" not in page.lower()  # as text it is "&lt;script"; a javascript: href is refused above


def _report(run: Path, **kwargs: Any) -> str:
    page = write_report(run, **kwargs).read_text(encoding="utf-8")
    check_page(page, run)
    return page


def _hostile_tree(model: TreeModel) -> dict[str, Any]:
    """A valid model JSON whose feature names, learner and params are HTML (classes must be the rover's actions)."""
    obj = model_to_json(model)
    rename = {n: f"<img src=x onerror=alert('{n}')>" for n in obj["feature_names"]}

    def walk(node: dict[str, Any]) -> None:
        if "feature" in node:
            node["feature"] = rename[node["feature"]]
            walk(node["left"])
            walk(node["right"])

    walk(obj["tree"])
    obj["feature_names"] = [rename[n] for n in obj["feature_names"]]
    return obj | {"learner": "<b onclick=alert(1)>x</b>", "params": {XSS: '" onmouseover="alert(1)'}}


def test_hostile_names_and_contents_are_escaped(tmp_path: Path, small_tree: TreeModel) -> None:
    from PIL import Image

    run = tmp_path / "run"
    run.mkdir()
    Image.new("RGB", (8, 6), (200, 0, 0)).save(run / "<img src=x onerror=alert(1)>.png", format="PNG")
    Image.new("RGB", (8, 6), (0, 0, 200)).save(run / 'a" onerror="alert(1).gif', format="GIF")
    (run / "javascript:alert(1).mp4").write_bytes(b"\0" * 5000)  # over the limit below: linked
    (run / "other.json").write_text(json.dumps({"</pre><script>k</script>": "</pre><script>alert(2)</script>"}))
    (run / "<script src=data:,alert(1)>.json").write_text("{torn")  # a name cannot hold a slash
    (run / "model.json").write_text(json.dumps(_hostile_tree(small_tree)))
    invalid = model_to_json(small_tree) | {"classes": ["</pre><script>alert(3)</script>"]}
    (run / "invalid-model.json").write_text(json.dumps(invalid))  # its error message quotes the class
    attempt = {"seed": XSS, "success": XSS, "trials": XSS, "best_distance_m": XSS, "distances_m": [0.1, 0.2],
               "best_params": {XSS: 1.0, "<!--": 2.0}}  # fmt: skip
    (run / "attempt.json").write_text(json.dumps(attempt))
    result = {"controller": XSS, "outcome": XSS, "reason": XSS, "actions": XSS, "distance_m": XSS}
    evaluation = {
        "format": EVAL_FORMAT, "model": XSS, "wall_time_s": XSS, "controllers": [XSS],
        "summary": {XSS: {"successes": XSS, "fields": 1, "success_rate": XSS, "mean_actions": XSS,
                          "failures": {XSS: 1}}},
        "fields": [{"field": XSS, "controllers": {XSS: result}}],
    }  # fmt: skip
    (run / "eval.json").write_text(json.dumps(evaluation))
    (run / "ex.csv").write_text(f'field,step,f1,action\n{XSS},0,0.1,{XSS}\n"{XSS}",1,0.2,forward\n')
    log = [{"field": XSS, "status": XSS, "examples": XSS, "expanded": [XSS], "search_s": {XSS: XSS}}]
    (run / "ex.fields.jsonl").write_text("".join(json.dumps(e) + "\n" for e in log) + '{"field": "x", "sta')
    page = _report(run, title=XSS, embed_video_mb=0.001)
    escaped = "&lt;script&gt;alert(1)&lt;/script&gt;"
    assert f"<title>{escaped}</title>" in page and f"<h1>{escaped}</h1>" in page
    assert f"search log ex.fields.jsonl: {escaped} 1" in page  # the status line, as text
    assert 'href="javascript%3Aalert%281%29.mp4"' in page  # a relative path, however it is named
    assert 'alt="&lt;img src=x onerror=alert(1)&gt;.png"' in page
    assert "&lt;/pre&gt;&lt;script&gt;alert(2)&lt;/script&gt;" in page
    assert "&lt;img src=x onerror=alert(&#x27;" in page  # the rules name the hostile features, escaped
    assert "cannot read the rules" in page and "&lt;/pre&gt;&lt;script&gt;alert(3)" in page
    assert "not readable JSON" in page and "skipped 1 line(s)" in page


def test_a_torn_last_log_line_is_a_note(tmp_path: Path) -> None:
    """An interrupted append leaves a partial last line (here cut inside a multi-byte character, too)."""
    (tmp_path / "ex.csv").write_text("field,step,f1,action\nrandom-s1,0,0.1,forward\nrandom-s2,0,0.2,back\n")
    done = {"field": "random-s1", "status": "done", "examples": 1, "expanded": 12, "search_s": 0.25}
    torn = json.dumps({"field": "random-s2", "status": "dоne"}).encode()[:-6]  # a Cyrillic о: cut mid-character
    (tmp_path / "ex.fields.jsonl").write_bytes(json.dumps(done).encode() + b"\n" + torn)
    page = _report(tmp_path)
    assert "search log ex.fields.jsonl: done 1</p>" in page
    assert "<td>12</td>" in page and "0.250" in page
    assert "ex.fields.jsonl: skipped 1 line(s) that are not a JSON object (line 2)" in page


_EVAL = EVAL_FORMAT
_PATH = {
    "tree": {
        "outcome": "success",
        "reason": "success",
        "actions": 1,
        "distance_m": 0.3,
        "path": [[0, 0, 0], [0.3, 0, 0]],
    }
}
HOSTILE_SHAPES: dict[str, str] = {
    "attempts-not-objects": json.dumps({"config": {}, "attempts": [1, 2], "summary": {}}),
    "summary-a-string": json.dumps({"config": {}, "attempts": [], "summary": "x"}),
    "config-a-list": json.dumps({"config": [], "attempts": [], "summary": {}}),
    "hill-null": json.dumps({"config": {"hill": None}, "attempts": [], "summary": {}}),
    "eval-fields-a-mapping": json.dumps({"format": _EVAL, "fields": {"a": 1}}),
    "eval-summary-a-string": json.dumps({"format": _EVAL, "summary": "x"}),
    "eval-text-numbers": json.dumps(
        {
            "format": _EVAL,
            "summary": {
                "t": {"successes": "many", "fields": [], "success_rate": {}, "mean_actions": 1, "failures": "none"}
            },
        }
    ),
    "eval-ragged-path": json.dumps(
        {"format": _EVAL, "summary": {}, "fields": [{"field": "f", "controllers": {"t": {"path": [[1], "x"]}}}]}
    ),
    "eval-huge-field-id": json.dumps(
        {"format": _EVAL, "summary": {}, "fields": [{"field": "randomx999999999-s1", "controllers": _PATH}]}
    ),
    "eval-huge-source": json.dumps(
        {
            "format": _EVAL,
            "summary": {},
            "fields": [
                {
                    "field": "f",
                    "controllers": _PATH,
                    "source": {"pattern": "random", "seed": 1, "config": {"cols": 10**300}},
                }
            ],
        }
    ),
    "eval-bad-source": json.dumps(
        {"format": _EVAL, "summary": {}, "fields": [{"field": "f", "controllers": _PATH, "source": [1]}]}
    ),
    "eval-outside-csv": json.dumps(
        {"format": _EVAL, "summary": {}, "fields": [{"field": "../../../etc/passwd.csv", "controllers": _PATH}]}
    ),
    "eval-long-id": json.dumps(
        {"format": _EVAL, "summary": {}, "fields": [{"field": "f" * 5000, "controllers": _PATH}]}
    ),
    "eval-controllers-a-number": json.dumps({"format": _EVAL, "controllers": 5, "fields": []}),
    "tree-params-a-list": json.dumps({"format": TREE_FORMAT, "params": [1]}),
    "tree-classes-numbers": json.dumps({"format": TREE_FORMAT, "classes": [1, 2], "feature_names": 3}),
    "tree-deep": '{"format": "' + TREE_FORMAT + '", "tree": ' + '{"left": ' * 400 + "{}" + "}" * 401,
    "attempt-text-params": json.dumps(
        {"seed": 1, "success": True, "trials": "x", "distances_m": "y", "best_distance_m": 1, "best_params": {"a": "b"}}
    ),
    "attempt-params-a-list": json.dumps(
        {"seed": 1, "success": 1, "trials": 1, "distances_m": [], "best_distance_m": 1, "best_params": [1]}
    ),
    "nan-and-infinity": '{"seed": NaN, "success": Infinity, "trials": -Infinity, "distances_m": [NaN],'
    ' "best_distance_m": NaN, "best_params": {"x": NaN}}',
    "too-deep-to-parse": "[" * 100_000 + "]" * 100_000,
    "deep-enough-to-print-badly": "[" * 700 + "]" * 700,
    "int-over-digit-limit": "1" * 5000,
    "huge-string": json.dumps({"x": "<" * 1_000_000}),
    "lone-surrogate": '{"x": "\\ud800", "\\udfff": 1}',
    "not-utf8": "\xff\xfe{}",
}


@pytest.mark.parametrize("content", HOSTILE_SHAPES.values(), ids=HOSTILE_SHAPES.keys())
def test_wrongly_shaped_files_become_notes(tmp_path: Path, content: str) -> None:
    path = tmp_path / "result.json"
    path.write_bytes(
        content.encode("latin-1") if content.startswith("\xff") else content.encode("utf-8", "surrogatepass")
    )
    page = _report(tmp_path)
    assert "result.json" in page and len(page) < 100_000  # a huge value is cut, not copied
    assert "Traceback" not in page


@pytest.mark.parametrize(
    ("entry", "note"),
    [
        ({"field": "randomx999999999-s1"}, "KeyError: &#x27;source&#x27;"),
        ({"field": "f", "source": {"pattern": "random", "seed": 1, "config": {"cols": 10**300, "pallets": 1e300}}},
         "FieldConfig.cols must be a whole number from 1 to 100000"),
        ({"field": "f", "source": {"pattern": "random", "seed": 1, "config": {"rows_per_pallet": 600, "cols": 600}}},
         "not drawn: its record names a field of over 250000 posts"),
    ],
)  # fmt: skip
def test_a_record_cannot_make_the_report_generate_a_huge_field(tmp_path: Path, entry: dict[str, Any],
                                                               note: str) -> None:  # fmt: skip
    evaluation = {"format": _EVAL, "controllers": ["tree"], "summary": {}, "fields": [entry | {"controllers": _PATH}]}
    (tmp_path / "eval.json").write_text(json.dumps(evaluation))
    page = _report(tmp_path)
    assert note in page and "paths from above" not in page


def test_only_files_of_the_run_are_read(tmp_path: Path) -> None:
    """A link to a file outside the run is listed, never embedded or followed; odd bytes in names survive."""
    from PIL import Image

    outside, run = tmp_path / "outside", tmp_path / "run"
    outside.mkdir()
    run.mkdir()
    Image.new("RGB", (5, 5), (1, 2, 3)).save(outside / "secret.png")
    (run / "leak.png").symlink_to(outside / "secret.png")
    (run / "leak.json").symlink_to(outside / "secret.json")
    (outside / "secret.json").write_text(json.dumps({"secret": "s3cr3t"}))
    (run / "linked-dir").symlink_to(outside, target_is_directory=True)
    Image.new("RGB", (5, 5)).save(os.fsdecode(bytes(run) + b"/\xff\xfe.png"), format="PNG")
    (Path(os.fsdecode(bytes(run) + b"/v\xff.mp4"))).write_bytes(b"\0" * 5000)
    page = _report(run, embed_video_mb=0.001)
    assert "data:image/png" in page and page.count("data:image/png") == 1  # the run's own PNG only
    assert "s3cr3t" not in page and "secret.png" not in page
    assert "leak.png: links to a file outside the run directory; not read" in page
    assert 'href="v%FF.mp4"' in page  # the file's own bytes, quoted


# ---- fuzzing ------------------------------------------------------------------------------------------------
_HOSTILE_TEXT = [XSS, "</pre><script>x</script>", "javascript:alert(1)", '"><img src=x onerror=alert(1)>', "<!--",
                 "]]>", "&amp;", "\x00", "\ud800", "forward", "success", "field", "random-s1", "x" * 3000]  # fmt: skip
_text = st.one_of(st.sampled_from(_HOSTILE_TEXT), st.text(max_size=20))
_leaf = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(allow_nan=True, allow_infinity=True), _text)
_json = st.recursive(_leaf, lambda c: st.lists(c, max_size=4) | st.dictionaries(_text, c, max_size=4), max_leaves=12)
_run_result = st.fixed_dictionaries(
    {}, optional={k: _json for k in ("outcome", "reason", "actions", "distance_m", "path")}
)
_documents = st.one_of(
    _json,
    st.fixed_dictionaries(
        {"format": st.just(EVAL_FORMAT)},
        optional={
            "summary": st.dictionaries(
                _text,
                st.dictionaries(
                    st.sampled_from(
                        ["successes", "fields", "success_rate", "failures", "mean_actions", "mean_distance_m"]
                    ),
                    _json,
                ),
            ),
            "fields": st.lists(
                st.fixed_dictionaries(
                    {"field": _json, "controllers": st.dictionaries(_text, _run_result, max_size=3)},
                    optional={"source": _json},
                )
            ),
            "controllers": _json,
            "model": _json,
            "wall_time_s": _json,
        },
    ),
    st.fixed_dictionaries(
        {"format": st.just(TREE_FORMAT)},
        optional={k: _json for k in ("learner", "params", "feature_names", "classes", "leaves", "depth", "tree")},
    ),
    st.fixed_dictionaries({"config": _json, "attempts": st.lists(_json, max_size=3), "summary": _json}),
    st.fixed_dictionaries({k: _json for k in ("seed", "success", "trials", "distances_m", "best_params")}),
)
_csv_rows = st.lists(st.lists(_text, min_size=1, max_size=4).map(",".join), max_size=5)
_contents = st.one_of(
    _documents.map(lambda d: ("json", json.dumps(d))),
    st.tuples(st.just("csv"), _csv_rows.map(lambda rows: "\n".join(["field,step,f1,action", *rows]))),
    st.tuples(st.just("fields.jsonl"), st.lists(_documents.map(json.dumps) | _text, max_size=4).map("\n".join)),
    st.tuples(st.sampled_from(["png", "gif", "mp4", "json", "csv"]), _text),
)
# Names that pair up as the report pairs files: ex.csv with ex.fields.jsonl, model.json with model.tree.png …
_names = st.sampled_from(["a", "<b>", "javascript:x", "ex", "model", "model.tree", "eval", "eval.summary"])
_files = st.lists(st.tuples(_names, _contents), max_size=4).map(
    lambda found: {f"{name}.{suffix}": content for name, (suffix, content) in found}
)


@fuzz(25)
@given(files=_files, title=_text)
def test_any_run_directory_gives_a_safe_page(files: dict[str, str], title: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp)
        for name, content in files.items():
            (run / name).write_bytes(content.encode("utf-8", "surrogatepass"))  # lone surrogates too, as bytes
        _report(run, title=title, embed_video_mb=0.00001)


def test_links_from_a_page_written_elsewhere_reach_the_runs_file(tmp_path: Path) -> None:
    run = tmp_path / "run"
    (run / "sub").mkdir(parents=True)
    (run / "sub" / "javascript:x y.mp4").write_bytes(b"\0" * 5000)
    page = write_report(run, tmp_path / "pages" / "r.html", embed_video_mb=0.001).read_text(encoding="utf-8")
    hrefs = {h for h in re.findall(r'href="([^"]*)"', page) if not h.startswith("#")}
    assert hrefs == {"../run/sub/javascript%3Ax%20y.mp4"}  # climbs out of pages/ only to reach the run
    (href,) = hrefs
    assert ((tmp_path / "pages" / unquote(href)).resolve()) == (run / "sub" / "javascript:x y.mp4").resolve()


def test_files_that_are_not_what_their_names_say_or_too_large_are_not_embedded(tmp_path: Path) -> None:
    from planlearn.viz import html as html_mod

    (tmp_path / "fake.png").write_bytes(b"<script>alert(1)</script>")
    (tmp_path / "fake.mp4").write_bytes(b"not a video at all")
    big = tmp_path / "big.png"
    with big.open("wb") as f:  # a real PNG signature, then more than an image may have (sparse: no disk used)
        f.write(b"\x89PNG\r\n\x1a\n")
        f.truncate(html_mod.MAX_IMAGE_BYTES + 1)
    page_path = write_report(tmp_path)
    page = page_path.read_text()
    assert "fake.png: not a PNG file" in page and "fake.mp4: not an MP4 file" in page
    assert "big.png: 20 MB, over the 20 MB an image may have" in page
    assert page_path.stat().st_size < 1_000_000, "nothing of them reached the page"


def test_an_empty_run_directory_name_is_refused(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="empty text"):
        write_report("")
