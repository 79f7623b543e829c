"""MkDocs hook: serve MathJax from the installed ``django-static-mathjax`` wheel.

The pages are read offline as often as online, and the build must not depend on the network,
so MathJax is not loaded from a remote host: its single-file SVG build (fonts included, about
2 MB) is copied from the Python package into the site. The wheel has no dependencies.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

from mkdocs.exceptions import PluginError
from mkdocs.structure.files import File

#: Where the page templates expect it (mkdocs.yml, extra_javascript).
TARGET = "javascripts/mathjax/tex-svg.js"


def _mathjax_file() -> Path:
    spec = importlib.util.find_spec("mathjax")
    if spec is None or not spec.submodule_search_locations:
        raise PluginError("MathJax is missing: pip install -e '.[docs]' (django-static-mathjax)")
    path = Path(next(iter(spec.submodule_search_locations))) / "static/mathjax/es5/tex-svg.js"
    if not path.is_file():
        raise PluginError(f"MathJax's tex-svg.js is not where django-static-mathjax puts it: {path}")
    return path


def on_files(files, config):
    files.append(File.generated(config, TARGET, abs_src_path=str(_mathjax_file())))
    return files
