# Two commands do everything (see README.md):
#   make book   install into .venv, execute every notebook, build book/_build/html
#   make test   install into .venv and run the tests
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: install book notebooks html test clean

install: $(STAMP)

$(STAMP): environment.txt pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -r environment.txt
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

notebooks: $(STAMP)
	$(BIN)/python book/execute.py

html: $(STAMP)
	rm -rf book/_build
	$(BIN)/jupyter-book build book -n -W --keep-going

book: notebooks html

test: $(STAMP)
	$(BIN)/python -m pytest

clean:
	rm -rf book/_build book/chapters book/_generated
