"""The built book in a real browser (headless Chromium, Debian's package, driven by Playwright).

Run after ``make book`` with ``make browser-test``. Fails on: raw TeX left unrendered, a missing
image, a console error, a broken internal link. Saves a screenshot of every page to
``book/_build/screenshots/``. Without Chromium or Playwright the tests are skipped with the
reason, except under CI (``CI=true``), where they must run.
"""

from __future__ import annotations

import functools
import os
import re
import shutil
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

ROOT = Path(__file__).resolve().parents[2]
HTML = ROOT / "book" / "_build" / "html"
SHOTS = ROOT / "book" / "_build" / "screenshots"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
IN_CI = os.environ.get("CI", "").lower() == "true"

#: Longest wait [ms] for a page to load and MathJax to typeset it. Playwright's default, 30 s,
#: was not enough for the 2 MB reference page and the theory page on a loaded 2-core host
#: (CI on 2026-12-22, the slow checks and another test run on both cores: both timed out);
#: alone they load in a few seconds. A page that never loads still fails, after this long.
PAGE_TIMEOUT_MS = 120_000


def _requirements() -> str:
    if not (HTML / "index.html").is_file():
        return "the book is not built (run `make book` first)"
    if CHROMIUM is None:
        return "no Chromium on this machine (apt-get install chromium)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "the Python package playwright is not installed"
    return ""


missing = _requirements()
if missing and IN_CI:
    raise RuntimeError(f"browser tests must run in CI: {missing}")
pytestmark = pytest.mark.skipif(bool(missing), reason=missing or "ok")


def _is_redirect(path: Path) -> bool:
    return 'http-equiv="refresh"' in path.read_text(errors="replace")[:2000].lower()


PAGES = (
    sorted(
        p.relative_to(HTML).as_posix()
        for p in HTML.rglob("*.html")
        if p.name not in ("genindex.html", "search.html")
        and "_static" not in p.parts
        and "_sources" not in p.parts
        and not _is_redirect(p)
    )
    if HTML.is_dir()
    else []
)


def _browser_args() -> list[str]:
    """The offline Chromium flags of the PDF printer (``book/print_pdf.py``), one list for both."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("print_pdf", ROOT / "book" / "print_pdf.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return list(module.BROWSER_ARGS)


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        b = pw.chromium.launch(
            executable_path=CHROMIUM,
            headless=True,
            args=_browser_args(),
        )
        yield b
        b.close()


@functools.lru_cache(maxsize=None)
def _ids(path: Path) -> frozenset[str]:
    """The ids of a built page, read once: the library reference alone links 2,547 times into
    pages with anchors, and reading its 2 MB again for each link took 70 s of CI."""
    return frozenset(re.findall(r'\sid="([^"]+)"', path.read_text(errors="replace")))


@pytest.fixture(scope="module")
def typeset(browser):
    """``typeset(page_name)``: the page opened once at a 1280 x 900 window, loaded and typeset
    by MathJax, with the console errors it logged and whether it has math and loads MathJax.
    The checks of one page read the same open page (each used to load it again: three loads of
    every page, 195 s of CI on 2026-12-20)."""
    opened = {}

    def open_page(page_name):
        if page_name in opened:
            return opened[page_name]
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        errors: list[str] = []
        page.on("console", lambda msg: errors.append(msg.text) if msg.type == "error" else None)
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.goto((HTML / page_name).as_uri(), wait_until="load", timeout=PAGE_TIMEOUT_MS)
        has_math = page.evaluate("() => document.querySelector('span.math, div.math') !== null")
        loads_mathjax = page.evaluate(
            "() => Array.from(document.scripts).some(s => /mathjax/i.test(s.src))"
        )
        if has_math and loads_mathjax:  # MathJax typesets asynchronously: wait for it
            page.wait_for_function(
                "() => window.MathJax && MathJax.startup && MathJax.startup.promise",
                timeout=PAGE_TIMEOUT_MS,
            )
        if page.evaluate(
            "() => window.MathJax && MathJax.startup && MathJax.startup.promise ? true : false"
        ):
            page.evaluate("() => MathJax.startup.promise.then(() => true)")
        opened[page_name] = (page, errors, has_math, loads_mathjax)
        return opened[page_name]

    yield open_page
    for page, *_ in opened.values():
        page.close()


@pytest.mark.parametrize("page_name", PAGES)
def test_page(typeset, page_name):
    page, errors, has_math, loads_mathjax = typeset(page_name)
    # (math in the navigation of a page without math of its own is not typeset: keep titles
    # free of math)
    assert loads_mathjax or not has_math, (
        f"{page_name}: math on the page but MathJax is not loaded (raw TeX)"
    )
    raw = page.evaluate("""() => Array.from(document.querySelectorAll('span.math, div.math'))
        .filter(e => !e.querySelector('mjx-container')).map(e => e.textContent.slice(0, 60))""")
    assert not raw, f"{page_name}: unrendered TeX: {raw[:3]}"
    text = page.evaluate(
        "() => document.querySelector('main') ? document.querySelector('main').innerText : ''"
    )
    assert not re.search(r"\\\(|\\\[|\$\$", text), f"{page_name}: raw TeX delimiters in the text"
    broken = page.evaluate("""() => Array.from(document.images)
        .filter(i => !i.complete || i.naturalWidth === 0).map(i => i.getAttribute('src'))""")
    assert not broken, f"{page_name}: missing images {broken}"
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(
        path=str(SHOTS / (page_name.replace("/", "_").replace(".html", ".png"))), full_page=False
    )
    hrefs = page.evaluate(
        "() => Array.from(document.querySelectorAll('a[href]')).map(a => a.getAttribute('href'))"
    )
    assert not errors, f"{page_name}: console errors {errors[:3]}"
    here = (HTML / page_name).parent
    for href in hrefs:
        url = urlparse(href)
        if url.scheme or href.startswith("mailto:") or href.startswith("javascript:"):
            continue
        target = (here / unquote(url.path)).resolve() if url.path else (HTML / page_name)
        assert target.exists(), f"{page_name}: broken link {href}"
        if url.fragment and target.suffix == ".html":
            assert unquote(url.fragment) in _ids(target), f"{page_name}: broken anchor {href}"


def test_every_chapter_page_exists():
    for name in (
        "intro.html",
        "teaching.html",
        "chapters/01_lyapunov_h2.html",
        "chapters/02_switched_systems.html",
        "chapters/03_identification.html",
        "chapters/04_cooperative_control.html",
        "chapters/05_experiment.html",
        "chapters/06_scaling.html",
        "performance.html",
        "chapters/90_reproduced.html",
        "chapters/91_status.html",
        "references.html",
    ):
        assert (HTML / name).is_file(), name


@pytest.mark.parametrize(
    "page_name, tags",
    [
        (
            "chapters/02_switched_systems.html",
            ["(2.24)", "(2.30)", "(2.31)", "(2.36)", "(2.41)", "(2.42)"],
        ),
        (
            "chapters/04_cooperative_control.html",
            ["(4.7)", "(4.8)", "(4.14)", "(4.21)", "(4.28)", "(4.29)", "(4.30)", "(4.31)"],
        ),
    ],
)
def test_equations_carry_the_thesis_numbers(typeset, page_name, tags):
    """Display equations are numbered as in the thesis (MathJax renders each \\tag)."""
    page = typeset(page_name)[0]
    shown = page.evaluate("""() =>
    Array.from(document.querySelectorAll('mjx-container[display="true"]'))
                                  .map(e => e.textContent)""")
    for tag in tags:
        assert any(tag in t for t in shown), f"{page_name}: no display equation tagged {tag}"


STUDENT = ROOT / "book" / "_build" / "student" / "_build" / "html"
CHAPTERS = [
    "chapters/01_lyapunov_h2.html",
    "chapters/02_switched_systems.html",
    "chapters/03_identification.html",
    "chapters/04_cooperative_control.html",
    "chapters/05_experiment.html",
]


@pytest.mark.parametrize("page_name", PAGES)
def test_nothing_is_clipped(typeset, page_name):
    """At a 1280-px window no element is wider than the article without a scroll box around it."""
    page = typeset(page_name)[0]
    clipped = page.evaluate("""() => {
        const main = document.querySelector('main article') || document.querySelector('main');
        if (!main) return [];
        const width = main.getBoundingClientRect().right + 1;
        const scrolls = el => { for (let e = el; e && e !== main; e = e.parentElement) {
            const o = getComputedStyle(e).overflowX; if (o === 'auto' || o === 'scroll' || o ===
            'hidden') return true; }
            return false; };
        return Array.from(main.querySelectorAll('table, mjx-container, pre, img, .math'))
            .filter(e => e.getBoundingClientRect().right > width && !scrolls(e))
            .map(e => e.tagName + ' ' + (e.textContent || '').slice(0, 40));
    }""")
    assert not clipped, (
        f"{page_name}: content wider than the column without a scroll box: {clipped[:3]}"
    )


@pytest.mark.parametrize("page_name", PAGES)
def test_no_table_cell_is_cut_short(page_name):
    """No table cell of the built book ends in pandas' ``...``: a DataFrame's text cut to 50
    characters, or rows and columns left out (73 cells on 2026-12-21, e.g. chapter 7's
    scheduler notes and every page's list of checks). Expected: none, since every notebook
    applies ``coop.reproduce.table_style``."""
    import html

    cells = re.findall(r"<t[dh][^>]*>(.*?)</t[dh]>", (HTML / page_name).read_text(), re.S)
    text = (html.unescape(re.sub(r"<[^>]+>", "", c)).strip() for c in cells)
    cut = [t for t in text if t.endswith("...")]
    assert not cut, f"{page_name}: {len(cut)} table cells cut short, e.g. {cut[:2]}"


def test_library_reference_lists_every_public_name():
    """Every name of coop.__all__, and every function and class in a module's __all__, has an
    entry: under the module, or under ``coop`` where the public API re-exports it."""
    import importlib
    import inspect
    import pkgutil

    import coop

    html = (HTML / "reference.html").read_text()
    for name in coop.__all__:
        assert f'id="coop.{name}"' in html, f"coop.{name} has no entry in the library reference"
    missing = []
    for info in pkgutil.walk_packages(coop.__path__, "coop."):
        if info.name == "coop.__main__":
            continue
        module = importlib.import_module(info.name)
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue  # constants are documented where their docstring comment is
            where = f"{obj.__module__}.{name}"
            if getattr(coop, name, None) is obj:
                where = f"coop.{name}"
            if f'id="{where}"' not in html:
                missing.append(where)
    assert not missing, f"no entry in the library reference: {missing}"


@pytest.mark.skipif(
    not (STUDENT / "intro.html").is_file(),
    reason="student edition not built (make html EDITION=student)",
)
def test_student_edition_has_no_solutions(browser):
    for name in CHAPTERS:
        full = (HTML / name).read_text()
        student = (STUDENT / name).read_text()
        assert 'class="solution' in full, (
            f"{name}: the full edition shows no solution (the check would be empty)"
        )
        page = browser.new_page()
        page.goto((STUDENT / name).as_uri(), wait_until="load", timeout=PAGE_TIMEOUT_MS)
        n = page.evaluate("() => document.querySelectorAll('.solution').length")
        page.close()
        assert n == 0, f"{name}: the student edition shows {n} solutions"
        assert "exercise" in student


@pytest.mark.parametrize("page_name", [p for p in PAGES if p.startswith("chapters/0")])
def test_every_figure_has_a_numbered_caption_and_alt_text(page_name):
    """Every plot of a chapter is a numbered figure (a MyST figure with a name, set in the
    notebook cell's metadata) with a caption and a written alt text, not a file name."""
    html = (HTML / page_name).read_text()
    images = re.findall(r"<img [^>]*>", html)
    plots = [i for i in images if "_images/" in i or "data:image" in i]
    assert plots, f"{page_name}: no figures (the check would be empty)"
    figures = re.findall(r"<figure[^>]*>(.*?)</figure>", html, re.S)
    in_figures = sum(len(re.findall(r"<img ", f)) for f in figures)
    assert in_figures == len(plots), (
        f"{page_name}: {len(plots) - in_figures} plots outside a figure"
    )
    for f in figures:
        assert re.search(r'<span class="caption-number">Fig\. \d+\.\d+ </span>', f), (
            f"{page_name}: unnumbered figure"
        )
        alt = re.search(r'alt="([^"]*)"', f).group(1)
        assert len(alt.split()) >= 5 and not re.search(r"\.(png|svg|jpg)$", alt), (
            f"{page_name}: alt text {alt!r}"
        )


@pytest.mark.parametrize("page_name", PAGES)
def test_every_display_equation_fits_its_column(typeset, page_name):
    """At a 1280-px window every display equation lies inside its column, both edges: a wide
    equation is centred and loses its *left* part, which no scroll bar reaches (issue 23). Long
    equations are broken with ``aligned``/``split`` instead."""
    page = typeset(page_name)[0]
    if not page.evaluate(
        "() => window.MathJax && MathJax.startup && MathJax.startup.promise ? true : false"
    ):
        return
    outside = page.evaluate("""() => {
        const main = document.querySelector('main article') || document.querySelector('main');
        if (!main) return [];
        const items = MathJax.startup.document.getMathItemsWithin(document.body);
        const out = [];
        for (const item of items) {
            if (!item.display || !item.typesetRoot) continue;
            const math = item.typesetRoot.querySelector('mjx-math') || item.typesetRoot;
            if (!math.getClientRects().length) continue;            // folded (a closed dropdown)
            let column = item.typesetRoot.parentElement;
            while (column && column !== main && getComputedStyle(column).display !== 'block')
                column = column.parentElement;
            const c = (column || main).getBoundingClientRect(), r = math.getBoundingClientRect();
            if (r.left < c.left - 1 || r.right > c.right + 1) {
                const size = `${Math.round(r.width)} px in ${Math.round(c.width)} px`;
                out.push(`${size}: ${item.math.slice(0, 60)}`);
            }
        }
        return out;
    }""")
    assert not outside, f"{page_name}: display equations outside their column: {outside}"


def test_every_figure_of_the_built_book_is_drawn_at_print_width():
    """The book's own figures (the full runs, not the smoke run's): at most the print width, so
    their 9-pt text prints at 9 pt (coop.reproduce.figure_style; issue 23)."""
    from coop.reproduce.figure_style import PRINT_WIDTH_IN, figure_widths_in

    wide = {}
    for path in sorted((ROOT / "book" / "chapters").glob("*.ipynb")):
        cells = [(n, round(w, 2)) for n, w in figure_widths_in(path) if w > PRINT_WIDTH_IN + 0.25]
        if cells:
            wide[path.name] = cells
    assert not wide, f"figures wider than {PRINT_WIDTH_IN} in (cell, inches): {wide}"
