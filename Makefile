# Two commands on a fresh machine: `make demo` (the main job) and `make test` (lint, types, test suite).
# Both run setup.sh first, which makes .venv with the pinned CPU torch once and returns at once after that.
# The venv's own python runs everything, so the CLI the tests spawn (sys.executable -m genie_inr) is its.

VENV := .venv
BIN := $(VENV)/bin

.PHONY: demo test setup

setup:
	@bash setup.sh

demo: setup
	$(BIN)/python -m genie_inr demo

test: setup
	$(BIN)/ruff check . && $(BIN)/mypy && $(BIN)/python -m pytest -q
