# The one environment every rule uses: Python with the scallop package (and its
# dependencies from pyproject.toml). `make sweep` builds the same thing in .venv without conda;
# with `snakemake --sdm conda` this file is used instead.
channels:
  - conda-forge
dependencies:
  - python>=3.11
  - pip
  - pip:
      - -e ../..
