# Two commands set everything up on a fresh machine:
#   make sweep   creates/updates .venv and runs the default sweep (snakemake -c2)
#   make test    creates/updates .venv, runs ruff and the tests (make test-fast: the fast tier)
#   make docs    builds the documentation into site/, warnings as errors
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
CORES  ?= 2
STAMP  := $(VENV)/.installed
DOCS_STAMP := $(VENV)/.installed-docs
BENCH_STAMP := $(VENV)/.installed-bench

.PHONY: venv sweep lint test test-fast docs bench bench-quadrature bench-profile bench-lean bench-field bench-chain bench-sweeps bench-files bench-viscoelastic validate-viscoelastic bench-nonlocal report report-screenshot clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

venv: $(STAMP)

sweep: $(STAMP)
	PATH=$(CURDIR)/$(BIN):$$PATH $(BIN)/snakemake -c$(CORES)

# ruff on the Python; snakefmt (its settings: pyproject.toml) and Snakemake's own linter on the
# workflow (the Snakefile stays at the top level, its rules under workflow/rules/).
lint: $(STAMP)
	$(BIN)/ruff check scallop tests workflow/scripts benchmarks tools
	$(BIN)/lint-imports --no-cache
	$(BIN)/snakefmt --check Snakefile workflow/rules
	PATH=$(CURDIR)/$(BIN):$$PATH $(BIN)/snakemake --lint

# The README's test command: ruff, the documentation built strictly, then the whole suite.
# Both tiers run a pytest worker per core (pytest-xdist), each test file on one worker, so
# that a module's fixtures (a whole workflow run) are made once. They write bytecode even
# where the environment says not to (PYTHONDONTWRITEBYTECODE): otherwise every worker
# rewrites the assertions of every test module again, and each of the suite's Python
# processes (the command line's, Snakemake's jobs) compiles the package from source; the
# fast tier takes 57 s instead of 66 to 75 s.
PYTEST := env -u PYTHONDONTWRITEBYTECODE $(BIN)/python -m pytest -n $(CORES) --dist loadfile
test: lint docs
	$(PYTEST)

test-fast: lint
	$(PYTEST) -m "not slow and not workflow"

$(DOCS_STAMP): $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[docs]'
	touch $(DOCS_STAMP)

# NO_MKDOCS_2_WARNING silences the theme's banner about its future, which is not a warning
# about these pages.
docs: $(DOCS_STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --site-dir site

# The benchmarks' extra: numba, for the compiled peer of bench_core and bench_profile.
$(BENCH_STAMP): $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	touch $(BENCH_STAMP)

bench: $(BENCH_STAMP)
	$(BIN)/python benchmarks/bench_core.py

bench-quadrature: $(STAMP)
	$(BIN)/python benchmarks/bench_quadrature.py

bench-profile: $(BENCH_STAMP)
	$(BIN)/python benchmarks/bench_profile.py

bench-lean: $(STAMP)
	$(BIN)/python benchmarks/bench_lean.py

bench-field: $(STAMP)
	$(BIN)/python benchmarks/bench_field.py

# Cost by the number of links: cold and warm `scallop simulate` processes (a few minutes).
bench-chain: $(STAMP)
	$(BIN)/python benchmarks/bench_chain.py

bench-sweeps: $(STAMP)
	$(BIN)/python benchmarks/bench_sweeps.py

# A point's trajectory and recording written 100 times, against pyarrow's and Rerun's own
# encoding of the same table and chunks (docs/performance.md).
bench-files: $(STAMP)
	$(BIN)/python benchmarks/bench_files.py

# A run with the fluid's memory against the same run without (target: at most 3 times), warm.
bench-viscoelastic: $(STAMP)
	$(BIN)/python benchmarks/bench_viscoelastic.py

# The viscoelastic model's validation tables and figures (docs/viscoelastic.md), ~10 min.
validate-viscoelastic: $(STAMP)
	$(BIN)/python tools/viscoelastic_validation.py

# The non-local hydrodynamics: Purcell's swimmer and the paper's scallop warm against their
# local runs, and the cost of one evaluation by the unknowns (a few minutes).
bench-nonlocal: $(STAMP)
	$(BIN)/python benchmarks/bench_nonlocal.py

report: $(STAMP)
	$(BIN)/snakemake -c$(CORES) --report report.html

# The docs' picture of the report on a sweep's table (docs/images/report_sweep_table.png):
# runs .test's tiny config and photographs its report in headless Chromium.
report-screenshot: $(STAMP)
	PATH=$(CURDIR)/$(BIN):$$PATH $(BIN)/python tools/report_screenshot.py --cores $(CORES)

clean:
	rm -rf results logs report.html .snakemake site
