"""`cara assess --pdf`: report.pdf printed by headless Chromium, checked as text and as pictures.

The PDF has the cover (with the approval lines), the risk table and the safety-function table;
every page is A4; rendered with pdftoppm, no page has ink in its side margins (nothing wider
than the page); and in Chromium's print layout at the A4 content width no element reaches past
the right edge.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from pypdf import PdfReader
from test_browser_report import Browser

from cara.cli import main

pytestmark = pytest.mark.browser

LAYOUTS = Path(__file__).resolve().parent.parent / "layouts"
A4_PT = (595.28, 841.89)
DPI = 50


@pytest.fixture(scope="module")
def printed(tmp_path_factory):
    out = tmp_path_factory.mktemp("pdf")
    layout = LAYOUTS / "ur5_safety_chain_pl_e.yaml"
    args = ["assess", str(layout), "-o", str(out), "--resolution", "0.05", "--pdf", "-q"]
    assert main(args) == 0
    return out


def test_pdf_has_cover_risk_table_and_safety_functions(printed):
    reader = PdfReader(printed / "report.pdf")
    assert len(reader.pages) >= 5
    for p in reader.pages:
        w, h = float(p.mediabox.width), float(p.mediabox.height)
        assert abs(w - A4_PT[0]) < 1.5 and abs(h - A4_PT[1]) < 1.5, (w, h)
    pages = [" ".join((p.extract_text() or "").split()) for p in reader.pages]
    cover = pages[0]
    assert "Risk assessment and safety-function verification, screw-driving cell 3" in cover
    assert "CELL-03" in cover and "Approval" in cover and "signature" in cover
    assert "Risk table" not in cover  # the cover is a page of its own
    text = " ".join(pages)
    assert "Risk table" in text and "1 mechanical: impact" in text
    assert "Safety functions: PL verification" in text and "PL achieved d < PLr e" in text
    assert "Validation plan (ISO 13849-2)" in text and "Cell view (static)" in text
    doc = json.loads((printed / "assessment.json").read_text())
    for sf in doc["safety_functions"]:
        assert sf["id"] in text


def test_pdf_pages_as_pictures_have_clean_margins(printed, tmp_path):
    assert shutil.which("pdftoppm"), "poppler-utils (pdftoppm) is needed"
    subprocess.run(
        ["pdftoppm", "-r", str(DPI), "-png", str(printed / "report.pdf"), str(tmp_path / "p")],
        check=True,
    )
    files = sorted(tmp_path.glob("p-*.png"))
    assert files
    margin = int(round(8 / 25.4 * DPI))  # the page margin is 12 mm; keep 8 mm clear
    for f in files:
        a = np.asarray(Image.open(f).convert("L"))
        assert a.shape[1] == pytest.approx(210 / 25.4 * DPI, abs=2)
        ink = a < 200
        assert ink[:, margin:-margin].any(), f"{f.name} is blank"
        assert not ink[:, -margin:].any(), f"{f.name}: content reaches the right margin"
        assert not ink[:, :margin].any(), f"{f.name}: content in the left margin"


def test_no_element_wider_than_the_page_in_print_layout(printed, tmp_path):
    b = Browser(tmp_path / "profile")
    try:
        b.call("Emulation.setEmulatedMedia", session=True, media="print")
        width = int(186 / 25.4 * 96)  # A4 minus 2 × 12 mm margins, CSS px
        b.call(
            "Emulation.setDeviceMetricsOverride",
            session=True,
            width=width,
            height=1000,
            deviceScaleFactor=1,
            mobile=False,
        )
        b.open(printed / "report.html")
        wide = b.evaluate(
            """(() => { const w = document.documentElement.clientWidth; const out = [];
            for (const el of document.querySelectorAll('body *')) {
              const r = el.getBoundingClientRect();
              if (r.width > 0 && r.height > 0 && r.right > w + 0.5)
                out.push(el.tagName + '#' + el.id + '.' + el.className + ' ' + Math.round(r.right));
            } return out.slice(0, 20); })()"""
        )
        assert wide == [], wide
        assert b.evaluate("getComputedStyle(document.querySelector('#view3d')).display") == "none"
        assert (
            b.evaluate("getComputedStyle(document.querySelector('#view-static')).display")
            == "block"
        )
    finally:
        b.close()
