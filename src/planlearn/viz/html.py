"""The report's HTML pieces: escaped text, number cells, tables, embedded (base64) figures and videos."""

from __future__ import annotations

import base64
import html
import tempfile
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

REPORT_NAME = "report.html"  # the page `planlearn report RUN_DIR` writes into RUN_DIR


def esc(v: object) -> str:
    return html.escape(str(v))


def num(v: object, digits: int = 3) -> str:
    """Numbers as a table shows them: ints plain, floats to ``digits`` decimals, None as a dash."""
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return esc(v)


def table(header: Sequence[str], rows: Iterable[Sequence[object]], left: int = 1, digits: int = 3) -> str:
    """An HTML table; the first ``left`` columns are left-aligned labels, the rest numbers."""

    def cell(tag: str, i: int, v: object) -> str:
        cls = ' class="l"' if i < left else ""
        text = v if isinstance(v, Raw) else num(v, digits)
        return f"<{tag}{cls}>{text}</{tag}>"

    head = "".join(cell("th", i, Raw(esc(h))) for i, h in enumerate(header))
    body = "".join("<tr>" + "".join(cell("td", i, v) for i, v in enumerate(r)) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


class Raw(str):
    """Already HTML: a table cell that is not escaped or formatted."""


def outcome_cell(ok: bool, text: str) -> Raw:
    return Raw(f'<span class="{"ok" if ok else "bad"}">{esc(text)}</span>')


def data_uri(data: bytes, mime: str) -> str:
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def figure(data: bytes, mime: str, caption: str) -> str:
    uri = data_uri(data, mime)
    if mime.startswith("video/"):
        media = f'<video controls loop muted src="{uri}"></video>'
    else:
        media = f'<img alt="{esc(caption)}" src="{uri}">'
    return f"<figure>{media}<figcaption>{esc(caption)}</figcaption></figure>"


def drawn_png(draw: Callable[[Path], object]) -> bytes | None:
    """PNG bytes of a figure that ``draw(path)`` writes; None (and a note in the page) if drawing fails."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "figure.png"
        try:
            draw(out)
        except Exception:  # a figure that cannot be drawn must not cost the rest of the report
            return None
        return out.read_bytes()
