"""The HTML report printed to PDF by headless Chromium, where it is installed."""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

from brepmatch.errors import BadInputError
from brepmatch.matching.result import write_atomic

#: the browsers tried, in order
BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def browser() -> str | None:
    """The path of the first of :data:`BROWSERS` on PATH, or None."""
    return next((p for p in (shutil.which(b) for b in BROWSERS) if p), None)


def html_to_pdf(page: str | Path, out: str | Path, timeout: float = 120.0) -> Path:
    """Print the HTML file ``page`` to ``out`` (A4, backgrounds, no header or footer), written
    atomically. :class:`BadInputError` when no Chromium is installed; RuntimeError when it fails."""
    exe = browser()
    if exe is None:
        raise BadInputError(f"--pdf needs Chromium on PATH (one of {', '.join(BROWSERS)})")
    uri = Path(page).resolve().as_uri()

    def write(tmp: str) -> None:
        with tempfile.TemporaryDirectory() as profile:  # a throw-away profile: nothing of the user's
            args = [
                exe,
                "--headless=new",
                "--no-sandbox",
                "--disable-gpu",
                f"--user-data-dir={profile}",
                "--no-pdf-header-footer",
                f"--print-to-pdf={tmp}",
                uri,
            ]
            done = subprocess.run(args, capture_output=True, timeout=timeout, check=False)
        if done.returncode != 0 or not Path(tmp).stat().st_size:
            raise RuntimeError(f"Chromium could not print {page} (exit {done.returncode})")

    write_atomic(out, write, suffix=".pdf")
    return Path(out)
