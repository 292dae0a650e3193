"""report.pdf: report.html printed by headless Chromium (Debian ``chromium``).

The page's print CSS (A4, page breaks, tables that wrap, the static cell picture instead of
the WebGL view) decides the layout; Chromium only prints it. The PDF is written to a temporary
file beside the target and moved into place (no half-written report.pdf).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from cara.errors import CaraError

__all__ = ["PdfError", "find_chromium", "html_to_pdf", "pdf_bytes", "CHROMIUM_NAMES"]

#: Executables tried, in order (Debian ``chromium``, then other common names).
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


class PdfError(CaraError):
    """The PDF could not be printed (no Chromium, or Chromium failed)."""


def find_chromium() -> str | None:
    """Path of a Chromium executable (``CARA_CHROMIUM`` first), or None."""
    env = os.environ.get("CARA_CHROMIUM")
    if env:
        return env if shutil.which(env) or Path(env).is_file() else None
    for name in CHROMIUM_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


def html_to_pdf(html: str | Path, pdf: str | Path, *, timeout_s: float = 180.0) -> Path:
    """Print the HTML file ``html`` to ``pdf`` (A4 from the page's CSS); returns the path.

    Raises :class:`PdfError` naming what is missing or what Chromium said.
    """
    html, pdf = Path(html).resolve(), Path(pdf)
    exe = find_chromium()
    if exe is None:
        raise PdfError(
            "cannot print the PDF: no Chromium found",
            found="none of " + ", ".join(CHROMIUM_NAMES) + " on PATH (or CARA_CHROMIUM)",
            expected="Debian 'chromium' (apt-get install chromium); report.html is written anyway",
        )
    pdf.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".report-", suffix=".pdf", dir=pdf.parent)
    os.close(fd)
    profile = tempfile.mkdtemp(prefix="cara-chromium-")
    cmd = [
        exe,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-pdf-header-footer",
        f"--user-data-dir={profile}",
        f"--print-to-pdf={tmp}",
        html.as_uri(),
    ]
    try:
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s)
        except subprocess.TimeoutExpired:
            raise PdfError(
                "Chromium did not finish printing the PDF",
                found=f"still running after {timeout_s:g} s",
                expected="a PDF of report.html",
            ) from None
        if proc.returncode != 0 or Path(tmp).stat().st_size == 0:
            tail = (proc.stderr or "").strip().splitlines()[-3:]
            raise PdfError(
                "Chromium failed to print the PDF",
                found=f"exit {proc.returncode}: " + " | ".join(tail),
                expected="a PDF of report.html",
            )
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would differ from the other outputs
        os.replace(tmp, pdf)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
        shutil.rmtree(profile, ignore_errors=True)
    return pdf


def pdf_bytes(html_text: str, *, timeout_s: float = 180.0) -> bytes:
    """The PDF of a report page given as HTML text (printed from a temporary file)."""
    with tempfile.TemporaryDirectory(prefix="cara-pdf-") as d:
        src = Path(d) / "report.html"
        src.write_text(html_text, encoding="utf-8")
        return html_to_pdf(src, Path(d) / "report.pdf", timeout_s=timeout_s).read_bytes()
