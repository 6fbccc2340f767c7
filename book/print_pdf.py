"""Print the built book to one PDF: ``book/_build/html/coop-book.pdf`` (``make pdf``).

Headless Chromium (the browser that ``make browser-test`` drives, through Playwright) prints
every page of the table of contents, in its order, with the theme's print stylesheet: no
sidebars, and the folded proofs and solutions unfolded (the folded code cells stay folded).
MathJax is awaited on every page, so the mathematics is typeset. The pages are then joined
with pypdf, and each page of the book becomes a bookmark in the PDF's outline, titled by its
first heading.

Run after ``make book``. Exits 2 with one line when the book is not built or Chromium is
missing.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
from pathlib import Path

import yaml

BOOK = Path(__file__).resolve().parent
HTML = BOOK / "_build" / "html"
OUT = HTML / "coop-book.pdf"
BROWSER_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
#: The print preparation: unfold proofs and solutions, and wait for MathJax if the page has it.
PREPARE = """async () => {
    const style = document.createElement('style');
    style.textContent = '* { transition: none !important; } '
        + 'button.toggle-button { display: none !important; }';
    document.head.appendChild(style);
    document.querySelectorAll('.toggle-hidden').forEach(e => e.classList.remove('toggle-hidden'));
    if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
        await MathJax.startup.promise;
    }
    const h = document.querySelector('main h1');
    return h ? h.textContent.replace(/[#¶]\\s*$/, '').trim() : document.title;
}"""


def pages(toc: Path = BOOK / "_toc.yml") -> list[str]:
    """The book's pages in reading order (the root, then every part's chapters)."""
    spec = yaml.safe_load(toc.read_text())
    files = [spec["root"]]
    for part in spec.get("parts", []):
        files += [c["file"] for c in part["chapters"]]
    return files


def main() -> int:
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if not (HTML / "index.html").is_file():
        print("print_pdf: the book is not built (run `make book` first)", file=sys.stderr)
        return 2
    if chromium is None:
        print("print_pdf: no Chromium on this machine (apt-get install chromium)", file=sys.stderr)
        return 2
    from playwright.sync_api import sync_playwright
    from pypdf import PdfReader, PdfWriter

    writer = PdfWriter()
    with tempfile.TemporaryDirectory() as tmp, sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=chromium, headless=True, args=BROWSER_ARGS)
        for i, name in enumerate(pages()):
            page = browser.new_page()
            page.goto((HTML / f"{name}.html").as_uri(), wait_until="load")
            title = page.evaluate(PREPARE)
            part = Path(tmp) / f"{i:02d}.pdf"
            page.pdf(
                path=str(part),
                format="A4",
                print_background=True,
                margin={"top": "15mm", "bottom": "15mm", "left": "12mm", "right": "12mm"},
            )
            page.close()
            start = len(writer.pages)
            writer.append(PdfReader(str(part)))
            writer.add_outline_item(title=title, page_number=start)
            print(f"print_pdf: {name} ({len(writer.pages) - start} pages)", flush=True)
        browser.close()
    writer.add_metadata({"/Title": yaml.safe_load((BOOK / "_config.yml").read_text())["title"]})
    with OUT.open("wb") as f:
        writer.write(f)
    print(f"print_pdf: {OUT.relative_to(BOOK.parent)}, {len(writer.pages)} pages")
    return 0


if __name__ == "__main__":
    sys.exit(main())
