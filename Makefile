# Guided Exploration: `make help` lists the targets.
SHELL := /bin/bash
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export DVC_NO_ANALYTICS := 1
export MPLBACKEND := Agg
export PATH := $(abspath $(BIN)):$(PATH)

.PHONY: help install repro test params dag clean

help:  ## list the targets
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  make %-8s %s\n", $$1, $$2}'

$(STAMP): pyproject.toml requirements.lock
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade "pip>=24"
	$(BIN)/pip install --quiet -r requirements.lock
	$(BIN)/pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

install: $(STAMP)  ## create .venv/ and install the pinned dependencies (only when they changed)

repro: $(STAMP)  ## fetch the data and reproduce the whole pipeline (dvc repro)
	$(BIN)/dvc repro

test: $(STAMP)  ## run the test suite on the real data (set GUIDED_EXPLORATION_DATA to a mirror)
	$(BIN)/python -m pytest

params: $(STAMP)  ## recompose params.yaml from conf/ after editing conf/ by hand
	$(BIN)/python -m guided_exploration.params

dag: $(STAMP)  ## print the stage graph
	$(BIN)/dvc dag

clean:  ## remove the virtualenv and all derived data
	rm -rf $(VENV) data/raw data/processed
