# Two commands do everything (see README.md):
#   make book   install into .venv, execute every notebook, build book/_build/html
#   make test   install into .venv and run the tests
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
# BLAS keeps to one thread: OpenBLAS's default two threads per process oversubscribe two cores as
# soon as two processes compute (make test's workers: 2 min 20 -> 1 min 38; the slow checks and
# the notebooks side by side: no slower than each alone), and a lone suspension fit is no faster
# on two threads (4.7 s against 4.4 s).
ONE_THREAD := OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1

.PHONY: install book notebooks html pdf test test-slow browser-test clean

install: $(STAMP)

$(STAMP): environment.txt pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -r environment.txt
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

# BOOK_JOBS chapters execute side by side (each its own kernel, BLAS on one thread): on the two
# cores of the CI machine the notebooks took 2 min 13 s, against 250 s for their times added up
# (measured 2026-12-20, a host with another tenant). CI's book lane runs beside the slow checks
# and sets BOOK_JOBS=1, so that the two lanes keep a core each.
BOOK_JOBS ?= 2
notebooks: $(STAMP)
	$(ONE_THREAD) $(BIN)/python book/execute.py --jobs $(BOOK_JOBS)

# EDITION=student builds the same book without the exercise solutions (sphinx-exercise's
# hide_solutions) into book/_build/student/_build/html; run after `make notebooks` or `make book`.
EDITION ?= full
html: $(STAMP)
ifeq ($(EDITION),student)
	sed 's/^    hide_solutions: false/    hide_solutions: true/; s/^title: "\(.*\)"/title: "\1 (student edition)"/' book/_config.yml > book/_config.student.yml
	rm -rf book/_build/student
	$(BIN)/jupyter-book build book -n -W --keep-going --config book/_config.student.yml --path-output book/_build/student
else
	rm -rf book/_build
	$(BIN)/jupyter-book build book -n -W --keep-going
endif

book: notebooks html

# `make test`: every check but the slow ones (whole-log fits, the notebooks' smoke run, the
# documented commands, Ctrl-C at ten moments), in a few minutes. `make test-slow` runs those; CI
# (.ci/run) runs both, so every check runs there.
# `make test` runs on TEST_WORKERS processes (pytest-xdist; 2 = the CI machine's cores, 0 = in
# this process). `make test-slow` runs in one process, in order: the notebooks chain through
# their ledgers, and its long tests leave a second worker little to share (measured: 8.5 min
# on two workers against 9 on one).
TEST_WORKERS ?= 2
test: $(STAMP)
	$(ONE_THREAD) $(BIN)/python -m pytest -m "not slow and not notebooks" -n $(TEST_WORKERS)

test-slow: $(STAMP)
	$(ONE_THREAD) $(BIN)/python -m pytest -m "slow or notebooks" -p no:xdist --durations=12

# The whole book as one printable PDF, book/_build/html/coop-book.pdf (linked from the intro):
# headless Chromium prints every page of the toc and pypdf joins them. Run after `make book`.
pdf: $(STAMP)
	@if [ "$$CI" = "true" ] && ! command -v chromium >/dev/null; then \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; fi
	$(BIN)/python -m pip install --quiet "playwright==1.65.3"
	$(BIN)/python book/print_pdf.py

# Renders the built book (and its PDF, printed first) in headless Chromium (Debian's package; Playwright drives it and never
# downloads a browser). Under CI=true the browser is installed with apt-get if missing; elsewhere
# the tests are skipped, with the reason, when there is no Chromium.
browser-test: pdf
	@if [ "$$CI" = "true" ] && ! command -v chromium >/dev/null; then \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; fi
	$(BIN)/python -m pip install --quiet "playwright==1.65.3"
	COOP_BROWSER_TESTS=1 $(BIN)/python -m pytest tests/browser -q

clean:
	rm -rf book/_build book/chapters book/_generated book/_config.student.yml
