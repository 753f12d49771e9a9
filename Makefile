# boretrace: `make demo` runs the main job, `make test` runs every test.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: system-deps setup demo test lint format bench clean

# Debian packages, only when this machine lacks a Python with venv (a bare Debian).
system-deps:
	@$(PYTHON) -c "import venv, ensurepip" 2>/dev/null || { \
	  apt-get update && apt-get install -y --no-install-recommends python3 python3-venv python3-pip; }

setup: system-deps $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

demo: setup
	$(BIN)/boretrace demo --out out/demo

lint: setup
	$(BIN)/ruff check src tests bench
	$(BIN)/ruff format --check src tests bench

format: setup
	$(BIN)/ruff format src tests bench
	$(BIN)/ruff check --fix src tests bench

test: setup lint
	$(BIN)/python -m pytest

bench: setup
	$(BIN)/python bench/accuracy.py

clean:
	rm -rf $(VENV) out build src/*.egg-info
