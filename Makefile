# Two commands set everything up on a fresh machine:
#   make sweep   creates/updates .venv and runs the default sweep (snakemake -c2)
#   make test    creates/updates .venv and runs the tests
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
CORES  ?= 2
STAMP  := $(VENV)/.installed

.PHONY: venv sweep test bench bench-sweeps report clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

venv: $(STAMP)

sweep: $(STAMP)
	PATH=$(CURDIR)/$(BIN):$$PATH $(BIN)/snakemake -c$(CORES)

test: $(STAMP)
	$(BIN)/python -m pytest

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_core.py

bench-sweeps: $(STAMP)
	$(BIN)/python benchmarks/bench_sweeps.py

report: $(STAMP)
	$(BIN)/snakemake -c$(CORES) --report report.html

clean:
	rm -rf results logs report.html .snakemake
