"""The report's HTML pieces: escaped text, number cells, tables, embedded (base64) figures and videos, links, and
:class:`ReportRun`, the report being written (its run's files embedded or linked, its sections and notes), and its
:class:`Section` s with the table of :func:`contents` that links to them.

The page is hand-written HTML: it is a dozen fixed tags, and a template engine would be a new dependency for
little. What keeps it safe against whatever files a run directory holds is one rule: every value that is not a
literal of this package reaches the page through :func:`esc`, directly or through a helper here that calls it
(:func:`num`, :func:`table`, :func:`outcome_cell`, :func:`attr`, :func:`figure`, :func:`link`). ``esc`` is the
single choke point. It escapes ``& < > " '``, so one function serves text and quoted attribute values alike; it
writes what UTF-8 cannot hold (lone surrogates, from undecodable file names or JSON's ``"\\ud800"``) as
backslash escapes and control characters as U+FFFD; and it never raises, whatever the value.

:class:`Raw` marks a string that is already HTML; only the helpers here make one, from escaped pieces. Attribute
values are always double-quoted and escaped (:func:`attr`). ``src`` is only ever a ``data:`` URI of a type in
:data:`MIME`; ``href`` only a percent-quoted relative path to a file inside the run (:func:`relative_href`), or
``#`` and an anchor this package made (``id`` values are slugs of its own headings, never of a file's content).
"""

from __future__ import annotations

import base64
import html
import os
import re
import tempfile
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import quote

from planlearn.errors import PlanlearnError

REPORT_NAME = "report.html"  # the page `planlearn report RUN_DIR` writes into RUN_DIR
# The media the page embeds, by suffix: the MIME type of a data: URI comes from here, never from a file.
MIME = {".png": "image/png", ".gif": "image/gif", ".mp4": "video/mp4"}
# The first bytes each kind of file starts with: a file that does not is not what its name says, and is not embedded.
_SIGNATURES = {"image/png": (b"\x89PNG\r\n\x1a\n",), "image/gif": (b"GIF87a", b"GIF89a")}
MAX_IMAGE_BYTES = 20_000_000  # one figure planlearn draws is well under 1 MB; a 20 MB picture is not a figure
MAX_EMBEDDED_BYTES = 200_000_000  # every embedded file together: a page a browser still opens
MAX_TEXT = 2000  # characters of one value in a cell or note: far above any benign value, far below a hostile one
# C0 and C1 controls other than tab, newline, form feed and carriage return: HTML parse errors, never content.
_CONTROLS = re.compile("[\x00-\x08\x0b\x0e-\x1f\x7f-\x9f]")


# What hostile or damaged content can raise in a section: wrong types and shapes (a list where a mapping was
# expected, text where a number was), nesting too deep for Python, a file that cannot be read, and planlearn's own
# errors from the readers the sections reuse. Each becomes a note in the page, never a traceback.
CONTENT_ERRORS: tuple[type[BaseException], ...] = (
    LookupError, TypeError, ValueError, AttributeError, ArithmeticError, RecursionError, OSError, PlanlearnError,
)  # fmt: skip


def text_of(v: object) -> str:
    """``str(v)``, except that it never raises: too deeply nested lists, or ints over Python's digit limit."""
    if isinstance(v, str):
        return v
    try:
        return str(v)
    except (RecursionError, ValueError):
        return f"(a {type(v).__name__} too large to show)"


def esc(v: object) -> str:
    """The page's one escape: any value as HTML text, safe in element content and in a double-quoted attribute."""
    text = text_of(v).encode("utf-8", "backslashreplace").decode("utf-8")
    return html.escape(_CONTROLS.sub("\ufffd", text), quote=True)


def clip(v: object, limit: int = MAX_TEXT) -> str:
    """A value's text cut to ``limit`` characters (saying how long it was), so a huge string stays one line."""
    text = text_of(v)
    return text if len(text) <= limit else f"{text[:limit]}… ({len(text)} characters)"


def num(v: object, digits: int = 3) -> str:
    """Numbers as a table shows them: ints plain, floats to ``digits`` decimals, None as a dash; other values are
    escaped text (clipped to ``MAX_TEXT``)."""
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return esc(v)
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return esc(clip(v))


class Raw(str):
    """Already HTML: a table cell that is not escaped or formatted. Made only from escaped pieces."""


def table(header: Sequence[object], rows: Iterable[Sequence[object]], left: int = 1, digits: int = 3) -> str:
    """An HTML table; the first ``left`` columns are left-aligned labels, the rest numbers."""

    def cell(tag: str, i: int, v: object) -> str:
        cls = attr("class", "l") if i < left else ""
        text = v if isinstance(v, Raw) else num(v, digits)
        return f"<{tag}{cls}>{text}</{tag}>"

    head = "".join(cell("th", i, Raw(esc(clip(h)))) for i, h in enumerate(header))
    body = "".join("<tr>" + "".join(cell("td", i, v) for i, v in enumerate(r)) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def attr(name: str, value: object) -> str:
    """`` name="value"``: ``name`` is a literal of this package, the value always quoted and escaped."""
    return f' {name}="{esc(value)}"'


def outcome_cell(ok: bool, text: object) -> Raw:
    return Raw(f"<span{attr('class', 'ok' if ok else 'bad')}>{esc(clip(text))}</span>")


def data_uri(data: bytes, mime: str) -> str:
    if mime not in MIME.values():  # the page embeds its own kinds of media only
        raise ValueError(f"not a media type the report embeds: {mime!r}")
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def figure(data: bytes, mime: str, caption: str) -> str:
    uri = data_uri(data, mime)
    caption = clip(caption)  # a caption can hold a field id from a file
    if mime.startswith("video/"):
        media = f"<video controls loop muted{attr('src', uri)}></video>"
    else:
        media = f"<img{attr('alt', caption)}{attr('src', uri)}>"
    return f"<figure>{media}<figcaption>{esc(caption)}</figcaption></figure>"


def within(p: Path, root: Path) -> bool:
    """Whether ``p`` lies inside ``root`` (resolved) once links are resolved; a link loop does not."""
    try:
        return p.resolve().is_relative_to(root)
    except (OSError, RuntimeError):  # RuntimeError: a link loop
        return False


def relative_href(target: Path, page_dir: Path, root: Path) -> str | None:
    """The URL of ``target`` from a page in ``page_dir``: its relative POSIX path, percent-quoted (so no ``:`` can
    make a scheme); None unless ``target`` is a file inside ``root`` once links are resolved. A ``..`` appears only
    where the page itself lies outside ``root`` and the path must climb to it; the target never leaves ``root``."""
    if not within(target, root.resolve()) or not target.is_file():
        return None
    try:
        rel = os.path.relpath(target.resolve(), page_dir.resolve())
    except (OSError, RuntimeError, ValueError):  # a link loop, or no relative path between them
        return None
    parts = Path(rel).parts
    climb = next((i for i, part in enumerate(parts) if part != ".."), len(parts))
    if Path(rel).is_absolute() or climb == len(parts) or ".." in parts[climb:]:
        return None  # relpath never makes these (only leading ..); refuse rather than link oddly
    return quote(os.fsencode(Path(rel).as_posix()), safe="/")  # fsencode: a file name's own bytes, quoted


def link(href: str, text: object) -> str:
    return f"<a{attr('href', href)}>{esc(text)}</a>"


def drawn_png(draw: Callable[[Path], object]) -> bytes | None:
    """PNG bytes of a figure that ``draw(path)`` writes; None (and a note in the page) if drawing fails."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "figure.png"
        try:
            draw(out)
        except Exception:  # a figure that cannot be drawn must not cost the rest of the report
            return None
        return out.read_bytes()


NOTE_CHARS = 500  # one note's length at most: a hostile key in an error message must not fill the page
# A sub-heading as this package writes it: escaped text between literal tags (escaped text holds no "<").
_H3 = re.compile(r"<h3>([^<]*)</h3>")


@dataclass(frozen=True)
class Section:
    """One ``<h2>`` section of the page: its anchor and heading (literals of this package), its HTML, and the
    anchor and (already escaped) text of each ``<h3>`` in it, for the table of contents."""

    anchor: str
    heading: str
    body: str
    parts: tuple[tuple[str, str], ...] = ()

    def html(self) -> str:
        return f"<h2{attr('id', self.anchor)}>{esc(self.heading)}</h2>\n{self.body}"


def contents(sections: Sequence[Section]) -> str:
    """The table of contents: a link to each section's anchor, and to each of its sub-headings."""
    items = []
    for s in sections:
        # a sub-heading's text is HTML this package wrote (escaped text), copied as it is
        subs = "".join(f"<li><a{attr('href', '#' + a)}>{text}</a></li>" for a, text in s.parts)
        items.append(f"<li>{link('#' + s.anchor, s.heading)}" + (f"<ul>{subs}</ul>" if subs else "") + "</li>")
    return f"<nav><h2>Contents</h2><ul>{''.join(items)}</ul></nav>"


def _fresh(anchor: str, taken: set[str]) -> str:
    """``anchor``, or ``anchor-2``, ``anchor-3`` … when it is taken; the one returned is then taken too."""
    fresh, k = anchor, 1
    while fresh in taken:
        k += 1
        fresh = f"{anchor}-{k}"
    taken.add(fresh)
    return fresh


@dataclass
class ReportRun:
    """One report being written: the run directory and the page (both resolved), what is shown so far, the notes."""

    root: Path
    out: Path
    embed_video_bytes: int
    max_fields: int
    used: set[Path] = field(default_factory=set)  # files already shown, so the leftovers section skips them
    embedded_bytes: int = 0  # the files embedded so far (each capped, and all of them together)
    sections: list[Section] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def add_section(self, heading: str, body: str) -> Section:
        """A section of the page under ``heading`` (a literal of this package), its sub-headings given anchors."""
        taken = {a for s in self.sections for a in (s.anchor, *(a for a, _ in s.parts))}
        anchor = _fresh(re.sub(r"[^a-z0-9]+", "-", heading.lower()).strip("-") or "section", taken)
        parts: list[tuple[str, str]] = []

        def named(m: re.Match[str]) -> str:
            parts.append((_fresh(f"{anchor}-{len(parts) + 1}", taken), m.group(1)))
            return f"<h3{attr('id', parts[-1][0])}>{m.group(1)}</h3>"

        section = Section(anchor, heading, _H3.sub(named, body), tuple(parts))
        self.sections.append(section)
        return section

    def rel(self, p: Path) -> str:
        try:
            return str(p.relative_to(self.root))
        except ValueError:
            return str(p)

    def note(self, text: str) -> None:
        """A line of the page's Notes section (escaped there), clipped to ``NOTE_CHARS``."""
        self.notes.append(clip(text, NOTE_CHARS))

    def inside(self, p: Path) -> bool:
        """Whether ``p`` is a file of the run once links are resolved: nothing else is read into the page."""
        return within(p, self.root)

    def file_figure(self, p: Path, caption: str | None = None) -> str:
        """A file of the run embedded as a figure, or linked when it is a video over the embedding limit."""
        self.used.add(p)
        name = self.rel(p)
        caption = caption or name
        if not self.inside(p):
            self.note(f"{name}: links to a file outside the run directory; not shown")
            return f'<p class="muted">(not shown: {esc(name)} links outside the run)</p>'
        mime = MIME[p.suffix.lower()]
        size = p.stat().st_size
        refused = self._refusal(p, mime, size)
        if refused is not None:
            self.note(f"{name}: {refused}; not embedded")
            return f'<p class="muted">(not shown: {esc(name)}, {esc(refused)})</p>'
        if mime.startswith("video/") and size > self.embed_video_bytes:
            href = relative_href(p, self.out.parent, self.root)
            if href is None:
                self.note(f"{name}: too large to embed and cannot be linked from {self.out.name}")
                return f"<p>Video {esc(name)} ({size / 1e6:.1f} MB, not linked)</p>"
            return f"<p>Video {link(href, name)} ({size / 1e6:.1f} MB, linked)</p>"
        self.embedded_bytes += size
        return figure(p.read_bytes(), mime, caption)

    def _refusal(self, p: Path, mime: str, size: int) -> str | None:
        """Why a file is not embedded (None: it is): not the kind its name says, or over a size cap."""
        with p.open("rb") as f:
            head = f.read(12)
        if mime == "video/mp4":
            if head[4:8] != b"ftyp":
                return "not an MP4 file (no ftyp box)"
        elif not head.startswith(_SIGNATURES[mime]):
            return f"not a {mime.split('/')[1].upper()} file (its first bytes say otherwise)"
        if mime.startswith("image/") and size > MAX_IMAGE_BYTES:
            return f"{size / 1e6:.0f} MB, over the {MAX_IMAGE_BYTES / 1e6:.0f} MB an image may have"
        fits_linked = mime.startswith("video/") and size > self.embed_video_bytes
        if not fits_linked and self.embedded_bytes + size > MAX_EMBEDDED_BYTES:
            return (
                f"the page already embeds {self.embedded_bytes / 1e6:.0f} MB (at most {MAX_EMBEDDED_BYTES / 1e6:.0f})"
            )
        return None

    def drawn_figure(self, draw: Callable[[Path], object], caption: str) -> str:
        data = drawn_png(draw)
        if data is None:
            self.note(f"could not draw: {caption}")
            return f'<p class="muted">(figure could not be drawn: {esc(clip(caption))})</p>'
        return figure(data, "image/png", caption + " (drawn for this report)")

    def beside(self, json_path: Path, suffix: str) -> Path | None:
        """A figure the command wrote next to its JSON (``x.json`` → ``x<suffix>``), if there."""
        p = json_path.with_suffix("").with_name(json_path.stem + suffix)
        return p if p.is_file() else None
