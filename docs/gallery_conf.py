"""mkdocs-gallery's settings that mkdocs.yml cannot hold: the scraper of the examples' figures.

scallop's figures (``scallop.pipeline.figures``) are ``matplotlib.figure.Figure`` objects
built without pyplot, so that importing the package selects no backend; the examples build
theirs the same way. mkdocs-gallery's own scraper reads pyplot's list of figures and would
see none of them. This one shows, after each code block, every Figure the example holds in a
variable (or as the block's last value) and has not shown yet, in the order the names were
bound, each as a Markdown image: MkDocs then resolves (and, strict, checks) the image's path
for either URL style, which the gallery's own HTML, written for directory URLs, does not.
mkdocs.yml names this file as the plugin's ``conf_script``.
"""

from __future__ import annotations

import weakref

from matplotlib.figure import Figure

#: Figures already shown, so that a figure kept in a variable appears once.
_shown: weakref.WeakSet = weakref.WeakSet()


def held_figures(block, script) -> str:
    """Save the example's new Figures as PNG where the gallery expects its images, and
    return their Markdown."""
    from scallop.pipeline.figures import save_figure

    new = [value for value in script.run_vars.example_globals.values()
           if isinstance(value, Figure) and value not in _shown]
    images = []
    for fig, path in zip(dict.fromkeys(new), script.run_vars.image_path_iterator):
        save_figure(fig, path)
        _shown.add(fig)
        alt = " ".join(fig.get_suptitle().split()).replace("[", "(").replace("]", ")")
        where = path.relative_to(script.gallery.generated_dir).as_posix()
        images.append(f"![{alt}](./{where}){{: .mkd-glr-single-img }}\n")
    return "\n".join(images)


conf = {"image_scrapers": (held_figures,)}
