"""The report in a real browser: Debian's Chromium, driven by Playwright, opens the page with no console error, decodes
every embedded image, and draws every section (checked on a screenshot); the contents' links reach their sections.

Playwright's own browser download is not reachable everywhere, so the system's Chromium is used (``apt-get install
chromium``); without it, or without the ``playwright`` package, the test is skipped with the reason.
"""

from __future__ import annotations

import io
import shutil
from pathlib import Path

import pytest

from planlearn.viz.report import write_report

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
# As root in a container, Chromium needs --no-sandbox; the others keep it off a network it cannot reach
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync"]  # fmt: skip

try:
    from playwright.sync_api import sync_playwright
except ImportError:
    sync_playwright = None

pytestmark = [
    pytest.mark.skipif(sync_playwright is None, reason="needs the playwright package (pip install playwright)"),
    pytest.mark.skipif(CHROMIUM is None, reason="needs a Chromium browser on PATH (apt-get install chromium)"),
]


def _ink(png: bytes, box: dict[str, float]) -> int:
    """Dark pixels of a screenshot inside a box: text drawn there."""
    import numpy as np
    from PIL import Image

    with Image.open(io.BytesIO(png)) as image:
        grey = image.convert("L").crop((int(box["x"]), int(box["y"]), int(box["x"] + box["width"]),
                                        int(box["y"] + box["height"])))  # fmt: skip
        return int((np.asarray(grey) < 128).sum())


def test_the_report_opens_in_chromium_with_every_section_drawn(run_dir: Path) -> None:
    page_path = write_report(run_dir)
    assert sync_playwright is not None and CHROMIUM is not None
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        try:
            page = browser.new_page(viewport={"width": 1000, "height": 800})
            errors: list[str] = []
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(page_path.as_uri())
            page.wait_for_load_state("load")
            assert errors == [], errors
            headings = page.locator("h2").all_inner_texts()
            assert headings[0] == "Contents" and "Gait: learning experiments" in headings
            assert "Terrain: closed-loop evaluation" in headings and "Files in the run" in headings
            broken = page.evaluate("[...document.images].filter(i => !(i.complete && i.naturalWidth > 0)).length")
            assert page.locator("img").count() > 0 and broken == 0, "every embedded image decodes"
            shot = page.screenshot(full_page=True)
            for h2 in page.locator("h2").all():
                box = h2.bounding_box()
                assert box is not None and _ink(shot, box) > 20, f"section {h2.inner_text()!r} is not drawn"
            page.locator("nav a").nth(1).click()  # the contents' first section link
            assert page.evaluate("location.hash") and page.evaluate("window.scrollY") > 0
        finally:
            browser.close()
